<?xml version="1.0" encoding="UTF-8"?>
<!--
  Server-manager XML of the OBuffer ParaView plugin: one proxy per public class.

  Layout (add new proxies in the section of their group, in the same style):
    1. sources        readers                 O-Buffer Reader           vtkOBufferReader
    2. filters        conversions to O-buffers Mesh To O-Buffer         vtkPolyDataToOBuffer
                                               (Volume To O-Buffer, ... come here)
                      operations on O-buffers  (Merge O-Buffers comes here: vtkMergeOBuffers)
                      conversions from them    O-Buffer To Points       vtkOBufferToPolyData
    3. writers        writers                 O-Buffer Writer           vtkOBufferWriter
    4. representations                        (O-Buffer Splats comes here: an Extension of
                                               GeometryRepresentation, see the note there)

  Conventions:
  - Every filter shows in the "O-Buffer" category of the Filters menu (<ShowInMenu>).
  - O-buffers reach ParaView as vtkPolyData (see DESIGN.md, "What ParaView 5.11 does to a new
    data type"), so inputs are typed vtkPolyData. A proxy whose input must be an O-buffer also
    carries an InputArrayDomain on the point data. ParaView 5.11's InputArrayDomain can only ask
    for an attribute type and a number of components, not for an array name, so it asks for a
    point array of 2 or 3 components (OBufferOffsets has one component per grid dimension);
    the filter itself then checks the whole structure (vtkOBuffer::HasOBufferStructure) and
    refuses other inputs with an error naming what is missing.
  - Inputs are single data sets (composite_data_supported="0"): the filters are not
    composite-aware yet (a multiblock input would need one O-buffer per block).
  - Help text for every property: <Documentation>, as ParaView shows it in tooltips and help.
-->
<ServerManagerConfiguration>

  <!-- ================================================================================== -->
  <!-- 1. Readers                                                                          -->
  <!-- ================================================================================== -->
  <ProxyGroup name="sources">

    <SourceProxy name="OBufferReader"
                 class="vtkOBufferReader"
                 label="O-Buffer Reader">
      <Documentation
        short_help="Read an O-buffer from a .obuf file."
        long_help="Read an O-buffer (samples stored as quantized offsets to a base grid) from a .obuf file.">
        Reads a .obuf file written by the O-Buffer Writer (or by vtkOBufferWriter) into an
        O-buffer: the base grid, the quantized offsets, the brick table and every per-sample
        attribute array. The reader checks the magic number, the version, every CRC and every
        size before it allocates anything; a corrupt or truncated file gives an error and an
        empty output, never a partial O-buffer.
      </Documentation>

      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>
          The .obuf file to read.
        </Documentation>
      </StringVectorProperty>

      <Hints>
        <ReaderFactory extensions="obuf"
                       file_description="O-Buffer Files" />
        <!-- As for Mesh To O-Buffer: samples have no cells. -->
        <RepresentationType view="RenderView" type="Point Gaussian" />
      </Hints>
    </SourceProxy>

  </ProxyGroup>

  <!-- ================================================================================== -->
  <!-- 2. Filters                                                                          -->
  <!-- ================================================================================== -->
  <ProxyGroup name="filters">

    <!-- ============================ 2a. conversions to O-buffers ======================= -->

    <SourceProxy name="MeshToOBuffer"
                 class="vtkPolyDataToOBuffer"
                 label="Mesh To O-Buffer">
      <Documentation
        short_help="Convert a point cloud or a mesh's points into a 3D O-buffer."
        long_help="Convert the points of a polygonal data set (a point cloud, or a mesh's vertices) into a 3D O-buffer: each sample stored as its nearest base-grid point and a quantized offset.">
        Every point of the input becomes a sample of a 3D O-buffer (paper, sections 2 and
        3.2): its nearest point of a regular base grid and its offset from it, quantized with
        Bits Per Axis bits per axis, so that a sample is stored in a few bytes and its position
        is known to within sqrt(3)/2 x 2^-bits grid cells. Every point array of the input is
        carried to the samples. The grid is either fitted (Resolution cells along the longest
        axis of the bounds, cubic cells) or explicit (Spacing over Bounds). The output is an
        O-buffer; ParaView sees it as polygonal data whose points are the samples, so the
        Information panel, the spreadsheet and the usual filters work on it.
      </Documentation>

      <InputProperty name="Input"
                     command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          Polygonal data whose points become the samples: a point cloud, or a mesh (its
          vertices are used).
        </Documentation>
      </InputProperty>

      <IntVectorProperty name="Resolution"
                         command="SetResolution"
                         number_of_elements="1"
                         default_values="256">
        <IntRangeDomain name="range" min="1" />
        <Documentation>
          Number of grid cells along the longest axis of the bounds, used when Spacing is not
          set. The cells are cubes; the other axes get as many cells as they need. At most
          2^30 cells per axis. Memory follows the number of samples, not the number of cells.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Spacing"
                            command="SetSpacing"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" min="0 0 0" />
        <Documentation>
          Explicit size of a grid cell along x, y and z (world units). Used instead of
          Resolution when all three components are greater than zero; then points outside the
          grid (see Bounds) are dropped, with a warning that counts them. (0, 0, 0) means
          unset.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Bounds"
                            command="SetBounds"
                            number_of_elements="6"
                            default_values="1 -1 1 -1 1 -1">
        <Documentation>
          Box the grid covers: (xmin, xmax, ymin, ymax, zmin, zmax). The default, with every
          minimum greater than its maximum, means unset: the input's bounds are used.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="BitsPerAxis"
                         command="SetBitsPerAxis"
                         number_of_elements="1"
                         default_values="8">
        <IntRangeDomain name="range" min="0" max="16" />
        <Documentation>
          Bits of each quantized offset component: 1 to 16, or 0 to keep the offsets as
          floats. With b bits a sample's position is off by at most sqrt(3)/2 x 2^-b grid
          cells (8 bits, the paper's 2-byte case: 0.0034 cells).
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Mode"
                         command="SetMode"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Uniform" />
          <Entry value="1" text="Nonuniform" />
          <Entry value="2" text="Adaptive" />
        </EnumerationDomain>
        <Documentation>
          Surfaces (input with polygons or strips): Uniform puts one sample on the surface in
          every cell it passes through (quadric-error minimizer where the cell holds mesh
          vertices or an edge, a Poisson-disk position on flat patches). Nonuniform splits
          cells whose surface bends away from the sample's tangent plane by more than
          Maximum Error into subcells, each with its own sample, and keeps one sample per side
          of a slab thinner than a cell. Adaptive refines the same way and records each
          sample's level. Point clouds: Uniform keeps the input point nearest to each grid
          point, Nonuniform keeps every point; Adaptive is refused.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="MaximumError"
                            command="SetMaximumError"
                            number_of_elements="1"
                            default_values="0.05">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Largest deviation, in grid cells, between the surface in a cell and the tangent plane
          of its sample that nonuniform and adaptive surface conversion accept before they
          subdivide the cell. Not used in Uniform mode.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Mode"
                                   value="0"
                                   inverse="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="MaximumLevel"
                         command="SetMaximumLevel"
                         number_of_elements="1"
                         default_values="3">
        <IntRangeDomain name="range" min="0" max="8" />
        <Documentation>
          How many times nonuniform and adaptive surface conversion may halve a cell (a
          subcell of level L is 2^-L cells wide). Not used in Uniform mode.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Mode"
                                   value="0"
                                   inverse="1" />
        </Hints>
      </IntVectorProperty>

      <IdTypeVectorProperty name="NumberOfDroppedPoints"
                            command="GetNumberOfDroppedPoints"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Points of the last run that fell outside an explicit grid and were dropped.
        </Documentation>
      </IdTypeVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
        <!-- Samples are points without cells (vertex cells only on request), which Surface
             and Points do not draw; Point Gaussian draws points. O-Buffer Splats replaces
             this once it exists. -->
        <RepresentationType view="RenderView" type="Point Gaussian" />
      </Hints>
    </SourceProxy>

    <!-- Volume To O-Buffer (vtkImageDataToOBuffer) and Unstructured Grid To O-Buffer
         (vtkUnstructuredGridToOBuffer) come here. -->

    <!-- ============================ 2b. operations on O-buffers ======================== -->

    <!-- Merge O-Buffers (vtkMergeOBuffers) comes here: a SourceProxy with a repeatable
         Input (multiple_input="1"), the same DataTypeDomain and InputArrayDomain as
         "O-Buffer To Points", and <ShowInMenu category="O-Buffer" />. -->

    <!-- O-Buffer Error Metrics (vtkOBufferErrorMetrics). Goes into section 2b, "operations on
         O-buffers", of plugin.xml. Its output is a plain point cloud with vertex cells (not an
         O-buffer), so it needs no RepresentationType hint: Surface draws the vertices. -->
    <SourceProxy name="OBufferErrorMetrics"
                 class="vtkOBufferErrorMetrics"
                 label="O-Buffer Error Metrics">
      <Documentation
        short_help="Measure how far an O-buffer is from its triangle mesh, in grid cells."
        long_help="Distances from every sample of an O-buffer to a reference triangle mesh (accuracy), and from points spread densely over the mesh to the nearest sample (coverage and holes): mean, RMS and maximum, in grid units.">
        Compares an O-buffer with the triangle mesh it was made from (or any reference
        surface). Sample to mesh: for every sample, the exact distance from its decoded
        position to the nearest triangle; the output carries it as the point array
        SampleToMeshDistance, so the samples can be coloured by their error. Mesh to sample:
        the distance from points spread over the whole mesh (every vertex, and the centroids
        of a regular subdivision of every triangle, Mesh Samples Per Cell Area per grid-cell
        area) to the nearest sample; a large maximum means the O-buffer misses part of the
        surface, and a maximum above sqrt(3) (one cell diagonal) proves a hole. Mean, RMS and
        maximum of both are in the field arrays SampleToMeshError and MeshToSampleError
        (Information panel, spreadsheet view "Field Data"). Distances are in grid units: world
        distance divided by the O-buffer's cell size (the smallest spacing when the cells are
        not cubes). The paper's Buddha (section 8) had a mean of 0.08 and a maximum of 0.13.
        The results are the same for any number of threads.
      </Documentation>

      <InputProperty name="Input"
                     port_index="0"
                     command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <!-- Stands for "has the point array OBufferOffsets" (see the note at the top). -->
        <InputArrayDomain name="obuffer_offsets"
                          attribute_type="point"
                          number_of_components="2,3" />
        <Documentation>
          The O-buffer to measure: polygonal data carrying the point array OBufferOffsets, the
          point array OBufferLocalIndex and the OBuffer* field arrays (the output of Mesh To
          O-Buffer, of the O-Buffer Reader, ...).
        </Documentation>
      </InputProperty>

      <InputProperty name="Mesh"
                     port_index="1"
                     command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          The reference surface: polygonal data whose polygons and triangle strips are the
          mesh (triangulated when they are not triangles; vertices and lines are ignored).
        </Documentation>
      </InputProperty>

      <DoubleVectorProperty name="MeshSamplesPerCellArea"
                            command="SetMeshSamplesPerCellArea"
                            number_of_elements="1"
                            default_values="16">
        <DoubleRangeDomain name="range" min="0.1" max="10000" />
        <Documentation>
          Density of the points spread over the mesh for the mesh-to-sample (coverage)
          distances, per grid-cell area. Every triangle is cut into k x k equal sub-triangles
          with at most 1/D cell area and edges of at most 2/sqrt(D) cells, and their centroids
          are used, with every vertex and every centroid of a triangle, so small triangles are
          always covered. Every point of the mesh is then within 4/(3 sqrt(D)) cells of one of
          them (0.33 for the default 16), so the coverage maximum is found to within that
          much. Time grows linearly with D.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SampleToMeshMean"
                            command="GetSampleToMeshMean"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>
          Mean distance from the samples to the mesh in the last run, grid units. RMS and
          maximum are in the field array SampleToMeshError.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MeshToSampleMaximum"
                            command="GetMeshToSampleMax"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>
          Largest distance from the mesh to the nearest sample in the last run, grid units;
          above sqrt(3) the O-buffer has a hole. Mean and RMS are in the field array
          MeshToSampleError.
        </Documentation>
      </DoubleVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
      </Hints>
    </SourceProxy>

    <!-- ============================ 2c. conversions from O-buffers ====================== -->

    <SourceProxy name="OBufferToPoints"
                 class="vtkOBufferToPolyData"
                 label="O-Buffer To Points">
      <Documentation
        short_help="Decode an O-buffer's samples into an ordinary point cloud."
        long_help="Decode the samples of an O-buffer into a plain point cloud: decoded positions and every per-sample attribute.">
        Decodes every sample of an O-buffer (grid point plus quantized offset) into an
        explicit position, and keeps every per-sample attribute array. The O-buffer's own
        arrays (offsets, local indices, grid and brick tables) are left out unless Pass
        O-Buffer Arrays is on, so the output is an ordinary point cloud for any filter. The
        input may be an O-buffer or the output of a filter that passed its arrays on.
      </Documentation>

      <InputProperty name="Input"
                     command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <!-- Stands for "has the point array OBufferOffsets" (see the note at the top). -->
        <InputArrayDomain name="obuffer_offsets"
                          attribute_type="point"
                          number_of_components="2,3" />
        <Documentation>
          An O-buffer: polygonal data carrying the point array OBufferOffsets, the point array
          OBufferLocalIndex and the OBuffer* field arrays.
        </Documentation>
      </InputProperty>

      <IntVectorProperty name="GenerateVertices"
                         command="SetGenerateVertices"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Make one vertex cell per sample, so that the Surface and Points representations
          and cell-based filters see the samples.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="PassOBufferArrays"
                         command="SetPassOBufferArrays"
                         number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Keep the O-buffer's own arrays (OBufferOffsets, OBufferLocalIndex and the OBuffer*
          field arrays) in the output, so that a later O-buffer filter can adopt it again.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="OutputPointsPrecision"
                         command="SetOutputPointsPrecision"
                         number_of_elements="1"
                         default_values="2"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Single" />
          <Entry value="1" text="Double" />
          <Entry value="2" text="Default (double)" />
        </EnumerationDomain>
        <Documentation>
          Precision of the stored positions. They are decoded in double precision; Single
          halves the memory of the output points.
        </Documentation>
      </IntVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
      </Hints>
    </SourceProxy>

  </ProxyGroup>

  <!-- ================================================================================== -->
  <!-- 3. Writers                                                                          -->
  <!-- ================================================================================== -->
  <ProxyGroup name="writers">

    <WriterProxy name="OBufferWriter"
                 class="vtkOBufferWriter"
                 label="O-Buffer Writer">
      <Documentation
        short_help="Write an O-buffer to a .obuf file."
        long_help="Write an O-buffer to a compact .obuf file: bit-packed offsets, shuffled and zlib-compressed sections.">
        Writes an O-buffer to a .obuf file: offsets bit-packed at the O-buffer's bits per
        axis, local indices at 12 bits, then every section byte-shuffled and
        zlib-compressed, each with a CRC. Every numeric per-sample array is written. The
        O-Buffer Reader reads the file back bit-exactly.
      </Documentation>

      <InputProperty name="Input"
                     command="SetInputConnection">
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <!-- Stands for "has the point array OBufferOffsets" (see the note at the top). -->
        <InputArrayDomain name="obuffer_offsets"
                          attribute_type="point"
                          number_of_components="2,3" />
        <Documentation>
          The O-buffer to write.
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1">
        <FileListDomain name="files" />
        <Documentation>
          The .obuf file to write.
        </Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="CompressionLevel"
                         command="SetCompressionLevel"
                         number_of_elements="1"
                         default_values="6">
        <IntRangeDomain name="range" min="0" max="9" />
        <Documentation>
          zlib compression level: 0 stores the sections as they are, 1 is the fastest, 9
          the smallest; 6 is zlib's own default.
        </Documentation>
      </IntVectorProperty>

      <Hints>
        <Property name="Input" show="0" />
        <WriterFactory extensions="obuf"
                       file_description="O-Buffer Files" />
      </Hints>
    </WriterProxy>

  </ProxyGroup>

  <!-- ================================================================================== -->
  <!-- 4. Representations                                                                  -->
  <!-- ================================================================================== -->
  <!-- O-Buffer Splats comes here, as in ParaView's Examples/Plugins/Representation:
         <ProxyGroup name="representations">
           <RepresentationProxy name="OBufferSplatsRepresentation" class="..." .../>
           <Extension name="GeometryRepresentation">
             <RepresentationType subproxy="OBufferSplatsRepresentation" text="O-Buffer Splats" .../>
             ...
           </Extension>
           (and the same Extension for GeometryRepresentationWithFaces, UnstructuredGridRepresentation)
         </ProxyGroup>
       and, to make it the default for the O-buffer proxies above, in their <Hints> in place
       of the Point Gaussian one (ParaView 5.11 reads <RepresentationType type="..."> as an
       entry of the Representation combo, <Representation type="..."> as the name of a
       representation proxy):
         <RepresentationType view="RenderView" type="O-Buffer Splats" />                -->

</ServerManagerConfiguration>
