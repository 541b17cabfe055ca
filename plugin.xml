<?xml version="1.0" encoding="UTF-8"?>
<!--
  Server-manager XML of the OBuffer ParaView plugin: one proxy per public class.

  Layout (add new proxies in the section of their group, in the same style):
    1. sources        readers                 O-Buffer Reader           vtkOBufferReader
                                              Range Grid PLY Reader     vtkRangeGridPLYReader
    2. filters        conversions to O-buffers Mesh To O-Buffer         vtkPolyDataToOBuffer
                                               Volume To O-Buffer       vtkImageDataToOBuffer
                      operations on O-buffers  Merge O-Buffers          vtkMergeOBuffers
                                               Coarsen O-Buffer         vtkCoarsenOBuffer
                      conversions from them    O-Buffer To Points       vtkOBufferToPolyData
    3. writers        writers                 O-Buffer Writer           vtkOBufferWriter
    4. representations                        O-Buffer Splats           vtkOBufferSplatsRepresentation
                                               (an entry of GeometryRepresentation's
                                               Representation combo, see the note there)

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
        <!-- As for Mesh To O-Buffer: splatted by vtkOBufferVolumeMapper. -->
        <RepresentationType view="RenderView" type="O-Buffer Splats" />
      </Hints>
    </SourceProxy>

    <!-- No ReaderFactory hint: ParaView's own PLY reader owns the .ply extension in File >
         Open, and a second factory for it would make ParaView ask which reader to use for
         every .ply file. The reader is in the Sources menu (O-Buffer category); its FileName
         is shown on the panel, with a file chooser. -->
    <SourceProxy name="RangeGridPLYReader"
                 class="vtkRangeGridPLYReader"
                 label="Range Grid PLY Reader">
      <Documentation
        short_help="Read a PLY range image (Stanford range_grid) as an image of 3D points."
        long_help="Read a binary PLY range scan with a range_grid element (such as the Stanford bunny scans) into a num_cols x num_rows image whose pixels hold their 3D points, with an optional pose from a Stanford .conf file.">
        Reads a range scan stored as binary little-endian PLY with a vertex element and a
        range_grid element (num_cols x num_rows cells, row-major, each listing 0 or 1 vertex),
        as the Stanford 3D Scanning Repository's range data are. ParaView's PLY reader keeps
        only the vertices; this reader keeps the grid: the output is an image of num_cols x
        num_rows pixels (pixel coordinates, spacing 1) with the point array Points (the
        pixel's 3D point, NaN where the cell is empty), the mask Valid (1 where there is a
        point) and every other vertex property (e.g. confidence). With a Conf File Name (a
        Stanford .conf file), the scan's bmesh line gives its pose and the points are put in
        world coordinates: world = R^T p + t, R the rotation of the quaternion (q0, q1, q2, q3)
        = (x, y, z, w). Volume To O-Buffer turns the result into surface samples. ASCII and
        big-endian files, damaged headers and truncated files are refused with an error that
        says why.
      </Documentation>

      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0">
        <FileListDomain name="files" />
        <Documentation>
          The PLY range scan to read.
        </Documentation>
        <Hints>
          <FileChooser extensions="ply" file_description="PLY range scans" />
        </Hints>
      </StringVectorProperty>

      <StringVectorProperty name="ConfFileName"
                            command="SetConfFileName"
                            number_of_elements="1"
                            default_values=""
                            animateable="0">
        <FileListDomain name="files" />
        <Documentation>
          Optional Stanford .conf file with the poses of the scans (lines "bmesh file tx ty tz
          q0 q1 q2 q3"). Empty: the points stay as they are in the file.
        </Documentation>
        <Hints>
          <FileChooser extensions="conf" file_description="Stanford scan poses" />
        </Hints>
      </StringVectorProperty>

      <StringVectorProperty name="ScanName"
                            command="SetScanName"
                            number_of_elements="1"
                            default_values=""
                            panel_visibility="advanced">
        <Documentation>
          Name of the scan's bmesh line in the conf file, with or without ".ply". Empty: the
          file's own name.
        </Documentation>
      </StringVectorProperty>

      <IdTypeVectorProperty name="NumberOfValidPixels"
                            command="GetNumberOfValidPixels"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Pixels holding a point in the last read.
        </Documentation>
      </IdTypeVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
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
        <!-- The O-buffer's own rendering (section 4). ParaView 5.11 takes the default
             representation from <RepresentationType type="..."> (an entry of the Representation
             combo); <Representation type="..."> would name a representation proxy. Samples
             have no cells, so Surface and Points draw nothing; Point Gaussian also works. -->
        <RepresentationType view="RenderView" type="O-Buffer Splats" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="VolumeToOBuffer"
                 class="vtkImageDataToOBuffer"
                 label="Volume To O-Buffer">
      <Documentation
        short_help="Convert a volume (CT, MRI) or depth images into a 3D O-buffer."
        long_help="Convert a regular volume into a 3D O-buffer with one sample per visible voxel (zero offsets on the volume's own grid, with normals and gradient magnitude), or depth images / point images into surface samples through a triangle mesh.">
        Volumes (paper, section 3: "regular volumes are 3D O-buffers with zero offsets"):
        every voxel that can be seen becomes a sample on the volume's own grid, so a CT costs
        what its visible part costs. A voxel is kept when its value lies in Scalar Range (when
        set) and when the Opacity Function (when set, from Python: filter.OpacityFunction =
        GetOpacityTransferFunction('name')) gives it an opacity above 0; NaN and infinite
        values are never kept. The samples carry every point array of the volume, plus
        Normals (pointing from high to low values, out of bone and skin, computed by central
        differences as vtkImageGradient does) and GradientMagnitude, for shading. With 8 bits
        per axis a voxel is decoded 2^-9 cells from its centre (the quantization bound); 0
        bits store it exactly. Setting Resolution, Spacing or Bounds puts every voxel at its
        own position on another grid (Nonuniform: all voxels, several per cell on a coarser
        grid; Uniform: the voxel nearest each grid point).
        Depth images (an image with one slice whose pixels give 3D points: a Points array,
        as the Range Grid PLY Reader makes, or depths with a camera in the field arrays
        CameraIntrinsics fx fy cx cy and CameraToWorld, or in the properties below) become a
        triangle mesh, two triangles per pixel quad, broken where an edge is longer than Depth
        Discontinuity pixel footprints (silhouettes), then surface samples as in Mesh To
        O-Buffer. Several depth images (views) can be inputs at once: they are merged into one
        O-buffer in world coordinates, each sample tagged with its SourceId.
      </Documentation>

      <InputProperty name="Input"
                     command="AddInputConnection"
                     clean_command="RemoveAllInputs"
                     multiple_input="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array"
                          attribute_type="point" />
        <Documentation>
          One volume (image data with point scalars), or one or more depth images (one z
          slice each, with a Points array or depths and a camera).
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars"
                            label="Scalars"
                            command="SetInputArrayToProcess"
                            number_of_elements="5"
                            element_types="0 0 0 0 2"
                            animateable="0">
        <ArrayListDomain name="array_list"
                         attribute_type="Scalars"
                         input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The point array whose values select the voxels and give the normals (volumes), or
          the depths (depth images with a camera).
        </Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="ArrayComponent"
                         command="SetArrayComponent"
                         number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" />
        <Documentation>
          The component of a multi-component Scalars array to use.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="InputType"
                         command="SetInputType"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic" />
          <Entry value="1" text="Volume" />
          <Entry value="2" text="Depth Image" />
        </EnumerationDomain>
        <Documentation>
          Automatic takes an image with one z slice that has a 3-component Points array or a
          camera as a depth image, and anything else as a volume.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ScalarRange"
                            command="SetScalarRange"
                            number_of_elements="2"
                            default_values="1 -1">
        <Documentation>
          Volumes: keep the voxels with min &lt;= value &lt;= max. The default (1, -1), with min
          above max, means unset: every voxel (that the opacity function keeps).
        </Documentation>
      </DoubleVectorProperty>

      <ProxyProperty name="OpacityFunction"
                     command="SetOpacityFunction"
                     panel_visibility="never">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions" />
        </ProxyGroupDomain>
        <Documentation>
          Volumes: keep the voxels whose opacity in this function is above 0 (e.g. the volume
          representation's opacity transfer function). Set from Python.
        </Documentation>
      </ProxyProperty>

      <IntVectorProperty name="Resolution"
                         command="SetResolution"
                         number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" />
        <Documentation>
          Cells along the longest axis of the bounds. 0: volumes keep their own grid (one
          grid point per voxel) unless Spacing or Bounds are set; depth images use 256.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Spacing"
                            command="SetSpacing"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" min="0 0 0" />
        <Documentation>
          Explicit cell size along x, y and z (world units), used when all three are above 0;
          samples outside the grid (see Bounds) are dropped and counted. (0, 0, 0): unset.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Bounds"
                            command="SetBounds"
                            number_of_elements="6"
                            default_values="1 -1 1 -1 1 -1">
        <Documentation>
          Box the grid covers: (xmin, xmax, ymin, ymax, zmin, zmax). Unset (every minimum
          above its maximum, the default): the input's bounds (for a volume, the box of its
          voxels' cells). For a volume with only Bounds set, the cells keep the volume's
          spacing.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="BitsPerAxis"
                         command="SetBitsPerAxis"
                         number_of_elements="1"
                         default_values="8">
        <IntRangeDomain name="range" min="0" max="16" />
        <Documentation>
          Bits of each quantized offset component: 1 to 16, or 0 for float offsets. With b
          bits a position is off by at most 2^-(b+1) cells per axis; a voxel's zero offset is
          stored exactly that far off (0.002 cells for 8 bits), or exactly with 0 bits.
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
          Depth images: as in Mesh To O-Buffer. Volumes on another grid: Nonuniform keeps
          every voxel (several per cell on a coarser grid), Uniform the voxel nearest each
          grid point; on their own grid both keep every voxel. Adaptive: depth images only.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="MaximumError"
                            command="SetMaximumError"
                            number_of_elements="1"
                            default_values="0.05"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Depth images, Nonuniform and Adaptive modes: the largest deviation (grid cells)
          accepted before a cell is subdivided, as in Mesh To O-Buffer.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="MaximumLevel"
                         command="SetMaximumLevel"
                         number_of_elements="1"
                         default_values="3"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="8" />
        <Documentation>
          Depth images, Nonuniform and Adaptive modes: how many times a cell may be halved.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="DepthDiscontinuity"
                            command="SetDepthDiscontinuity"
                            number_of_elements="1"
                            default_values="5">
        <DoubleRangeDomain name="range" min="1" />
        <Documentation>
          Depth images: a triangle is dropped when one of its edges is longer than this many
          pixel footprints (the edge's length on a plane facing the camera at its depth; for
          a point image without a camera, the median spacing of its neighbouring points). An
          edge k footprints long is a surface seen about acos(1/k) from head-on: 5 keeps
          surfaces up to 78 degrees and breaks the mesh at silhouettes.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CameraIntrinsics"
                            command="SetCameraIntrinsics"
                            number_of_elements="4"
                            default_values="0 0 0 0"
                            panel_visibility="advanced">
        <Documentation>
          Depth images: fx, fy, cx, cy in pixels; pixel (i, j) at depth d is the camera-frame
          point ((i - cx) d / fx, (j - cy) d / fy, d). VTK images have row 0 at the bottom:
          for v-down intrinsics (OpenCV, Kinect) use -fy and rows - 1 - cy. (0, 0, 0, 0):
          unset, the image's field array CameraIntrinsics is used.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CameraToWorld"
                            command="SetCameraToWorld"
                            argument_is_array="1"
                            number_of_elements="16"
                            default_values="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"
                            panel_visibility="advanced">
        <Documentation>
          Depth images: the camera-to-world 4x4 matrix, row-major, used with Camera
          Intrinsics (otherwise the image's field array CameraToWorld, or the identity).
        </Documentation>
      </DoubleVectorProperty>

      <StringVectorProperty name="PointsArrayName"
                            command="SetPointsArrayName"
                            number_of_elements="1"
                            default_values="Points"
                            panel_visibility="advanced">
        <Documentation>
          Depth images: the 3-component point array of a point image.
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="ValidArrayName"
                            command="SetValidArrayName"
                            number_of_elements="1"
                            default_values="Valid"
                            panel_visibility="advanced">
        <Documentation>
          Depth images: the mask of a point image (0: no point at the pixel).
        </Documentation>
      </StringVectorProperty>

      <IdTypeVectorProperty name="NumberOfVoxels"
                            command="GetNumberOfVoxels"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Voxels of the volume in the last run.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfKeptSamples"
                            command="GetNumberOfKeptSamples"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Samples in the O-buffer of the last run.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfNonFiniteValues"
                            command="GetNumberOfNonFiniteValues"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Voxels dropped in the last run because their value was NaN or infinite.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfBrokenTriangles"
                            command="GetNumberOfBrokenTriangles"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Depth images: triangles dropped at depth discontinuities in the last run.
        </Documentation>
      </IdTypeVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
        <!-- As for Mesh To O-Buffer: splatted by vtkOBufferVolumeMapper (a CT's samples carry
             GradientMagnitude, so they are drawn as a volume). -->
        <RepresentationType view="RenderView" type="O-Buffer Splats" />
      </Hints>
    </SourceProxy>

    <!-- Unstructured Grid To O-Buffer (vtkUnstructuredGridToOBuffer) comes here. -->

    <!-- ============================ 2b. operations on O-buffers ======================== -->

    <!-- Merge O-Buffers: goes in section 2b (operations on O-buffers) of plugin.xml.
         The input is repeatable like ParaView's Append Geometry (AddInputConnection /
         RemoveAllInputs, multiple_input="1"). Unlike O-Buffer To Points it carries no
         InputArrayDomain on OBufferOffsets: plain meshes and point clouds are accepted too and
         converted on the way. Input Names uses the pattern of ParaView's Group Datasets
         (SetInputName with use_index, the pipeline browser's names as default values). -->
    <SourceProxy name="MergeOBuffers"
                 class="vtkMergeOBuffers"
                 label="Merge O-Buffers">
      <Documentation
        short_help="Premix O-buffers, meshes and point clouds into one 3D nonuniform O-buffer."
        long_help="Merge volumes, meshes, point clouds and depth images, each an O-buffer or converted on the way, into one 3D nonuniform O-buffer on one base grid, each sample remembering its source.">
        Premixes several models into one 3D O-buffer on one base grid (paper, section 7), so
        that a single splatting pass renders them in visibility order. Every input that is an
        O-buffer (Mesh To O-Buffer, Volume To O-Buffer, the O-Buffer Reader, another Merge
        O-Buffers) is taken as it is; any other polygonal data (a mesh or a point cloud) is
        converted on the way onto the output grid. Each sample goes to its own position on the
        output grid: offsets are re-quantized, never resampled, so a sample is off by at most
        sqrt(3)/2 x 2^-bits cells, and a voxel on a grid point stays on it. By default the grid
        is the one of the O-buffer input with the smallest cells, moved by whole cells to cover
        every input. Where samples of different inputs share a cell, Cell Rule decides what is
        kept; one input's own samples are never thinned. Every sample carries the point array
        SourceId (the input's index; a merged input keeps its own sources after those of the
        inputs before it), and the field array SourceNames names each source, so a renderer
        can give each source its own colour, opacity and shading. Point arrays are merged by
        name; a sample whose input lacks an array gets NaN (floating types) or 0 (integers),
        and the field array SourceHasArray records which source had which array.
      </Documentation>

      <InputProperty name="Input"
                     command="AddInputConnection"
                     clean_command="RemoveAllInputs"
                     multiple_input="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          The models to merge, in order (the order gives the source ids): O-buffers, and
          polygonal meshes or point clouds, which are converted on the way.
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="InputNames"
                            command="SetInputName"
                            clean_command="RemoveAllInputNames"
                            number_of_elements_per_command="1"
                            repeat_command="1"
                            use_index="1"
                            panel_visibility="advanced">
        <RegistrationNamesDomain name="names_list"
                                 registration_group="sources">
          <RequiredProperties>
            <Property name="Input" function="Proxies" />
          </RequiredProperties>
        </RegistrationNamesDomain>
        <Documentation>
          Name of each input's source in the field array SourceNames; by default the names of
          the inputs in the Pipeline Browser. An input that is itself a merge keeps the names
          of its sources.
        </Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="CellRule"
                         command="SetCellRule"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Keep All" />
          <Entry value="1" text="Keep Nearest" />
          <Entry value="2" text="Keep By Priority" />
        </EnumerationDomain>
        <Documentation>
          What is kept where samples of different inputs fall into one grid cell. Keep All:
          every sample (a nonuniform O-buffer). Keep Nearest: the input whose sample is nearest
          to the cell's grid point keeps its samples of the cell, the others lose theirs (exact
          ties keep every tied input, so the result does not depend on the input order). Keep
          By Priority: the input of highest Input Priorities value keeps its samples (equal
          priorities: the nearest); without priorities, later inputs win. The samples of one
          input are never thinned: an input that is nonuniform stays so.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="InputPriorities"
                            command="SetInputPriority"
                            clean_command="RemoveAllInputPriorities"
                            number_of_elements="0"
                            number_of_elements_per_command="1"
                            repeat_command="1"
                            use_index="1">
        <Documentation>
          Priority of each input, in input order, for Keep By Priority: larger wins. An input
          without a value has its index as priority, so with none given later inputs win.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="CellRule"
                                   value="2" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="BitsPerAxis"
                         command="SetBitsPerAxis"
                         number_of_elements="1"
                         default_values="-1">
        <IntRangeDomain name="range" min="-1" max="16" />
        <Documentation>
          Bits of each quantized offset component of the output: 1 to 16, 0 to keep the offsets
          as floats, or -1 (default) for the largest of the O-buffer inputs' (float offsets
          count as the largest; 8 when no input is an O-buffer).
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="GridInput"
                         command="SetGridInput"
                         number_of_elements="1"
                         default_values="-1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="-1" />
        <Documentation>
          Index of the 3D O-buffer input whose grid the output uses (its spacing, its origin
          moved by whole cells), when Spacing is not set: choose a CT here to keep its voxels on
          grid points. -1 (default): the O-buffer input with the smallest cells.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Spacing"
                            command="SetSpacing"
                            number_of_elements="3"
                            default_values="0 0 0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0 0 0" />
        <Documentation>
          Explicit size of a grid cell along x, y and z (world units), used instead of an
          input's grid when all three components are greater than zero. (0, 0, 0) means unset.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Bounds"
                            command="SetBounds"
                            number_of_elements="6"
                            default_values="1 -1 1 -1 1 -1"
                            panel_visibility="advanced">
        <Documentation>
          Box the grid covers: (xmin, xmax, ymin, ymax, zmin, zmax). The default, with every
          minimum greater than its maximum, means unset: the union of the inputs' bounds.
          Samples outside the grid are dropped, with a warning that counts them.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Resolution"
                         command="SetResolution"
                         number_of_elements="1"
                         default_values="256"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" />
        <Documentation>
          Number of grid cells along the longest axis of the box, used only when no input is a
          3D O-buffer and Spacing is not set.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ConversionMode"
                         command="SetConversionMode"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Uniform" />
          <Entry value="1" text="Nonuniform" />
          <Entry value="2" text="Adaptive" />
        </EnumerationDomain>
        <Documentation>
          Mode of the conversion of inputs that are not O-buffers, as in Mesh To O-Buffer:
          Uniform keeps one sample per cell (for point clouds the point nearest to the grid
          point), Nonuniform keeps every point of a cloud and refines a mesh where it bends.
        </Documentation>
      </IntVectorProperty>

      <IdTypeVectorProperty name="NumberOfRemovedSamples"
                            command="GetNumberOfRemovedSamples"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Samples of the last run removed by the cell rule.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfDroppedSamples"
                            command="GetNumberOfDroppedSamples"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Samples (and points of converted inputs) of the last run that fell outside the grid.
        </Documentation>
      </IdTypeVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
        <!-- As for Mesh To O-Buffer: the O-buffer's own rendering, each source with its own
             transfer functions by SourceId. -->
        <RepresentationType view="RenderView" type="O-Buffer Splats" />
      </Hints>
    </SourceProxy>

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

    <SourceProxy name="CoarsenOBuffer"
                 class="vtkCoarsenOBuffer"
                 label="Coarsen O-Buffer">
      <Documentation
        short_help="A lower-resolution level of a hierarchical O-buffer (paper section 5)."
        long_help="Gather an O-buffer's samples on a grid whose cells are 2^Levels times larger: one sample per coarse cell, source and sheet, placed where the samples' tangent planes meet.">
        Makes a level of a hierarchical O-buffer: the base grid's cells become 2^Levels times
        larger, and the samples of each coarse cell become one sample (one per source, by
        Source Array, and one per sheet where two sides of a thin part share the cell). With
        normals, the sample goes where the samples' tangent planes meet (the quadric of Mesh
        To O-Buffer, minimized over the samples), or to the sample nearest that point where
        the planes disagree; without normals (a volume) to the samples' mean. Every attribute
        is averaged (integral types rounded, normals renormalized), so a CT's scalars become
        the box filter of the voxels of a coarse cell. The O-Buffer Splats representation
        builds these levels itself for its level of detail; this filter shows or stores them.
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

      <IntVectorProperty name="Levels"
                         command="SetLevels"
                         number_of_elements="1"
                         default_values="1">
        <IntRangeDomain name="range" min="1" max="10" />
        <Documentation>
          How many times the cells are doubled along each axis: 1 gives cells twice as large
          (about a quarter of a surface's samples, an eighth of a volume's).
        </Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="SourceArrayName"
                            command="SetSourceArrayName"
                            number_of_elements="1"
                            default_values="SourceId"
                            panel_visibility="advanced">
        <Documentation>
          The point array whose values keep samples of different sources apart (the SourceId
          of Merge O-Buffers); without it every sample is one source.
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="GradientMagnitudeArrayName"
                            command="SetGradientMagnitudeArrayName"
                            number_of_elements="1"
                            default_values="GradientMagnitude"
                            panel_visibility="advanced">
        <Documentation>
          The point array whose finite values mark volume samples (Volume To O-Buffer writes
          GradientMagnitude): they are averaged, not placed on their gradients' planes.
        </Documentation>
      </StringVectorProperty>

      <Hints>
        <ShowInMenu category="O-Buffer" />
        <RepresentationType view="RenderView" type="O-Buffer Splats" />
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
  <ProxyGroup name="representations">

    <!-- The representation behind "O-Buffer Splats": not used directly, but through the
         Extension of GeometryRepresentation below (ParaView shows vtkPolyData, hence every
         O-buffer, with GeometryRepresentation). Its properties with the names of the Surface
         representation's (ColorArrayName, LookupTable, DiffuseColor, Opacity, Ambient,
         Diffuse, Specular, SpecularPower, Position, ...) are shared with it, so the colour
         and lighting controls act on both. -->
    <RepresentationProxy name="OBufferSplatsRepresentation"
                         class="vtkOBufferSplatsRepresentation"
                         processes="client|renderserver|dataserver">
      <Documentation
        short_help="Splat an O-buffer with vtkOBufferVolumeMapper."
        long_help="Draw an O-buffer by object-order splatting in visibility order (vtkOBufferVolumeMapper), coloured and made transparent by the colour map and opacity transfer function of the chosen point array.">
        Draws an O-buffer the way the paper does (sections 4 and 7): its samples are warped
        through the base grid in visibility order and splatted with disk (surfaces) or
        Gaussian (volumes) footprints, composited front to back with "over", behind the
        opaque geometry of the view. The samples are classified by the colour array's colour
        map and opacity transfer function (the colour map editor edits both); without a
        colour array every sample has the solid colour and opacity. Only O-buffers are drawn:
        for any other input the outline is shown, with an error.
      </Documentation>

      <InputProperty name="Input"
                     command="SetInputConnection">
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array_any"
                          attribute_type="point"
                          optional="1" />
        <Documentation>
          The O-buffer: polygonal data carrying the O-buffer arrays.
        </Documentation>
      </InputProperty>

      <IntVectorProperty name="Visibility"
                         command="SetVisibility"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Show or hide the representation.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ForceUseCache"
                         command="SetForceUseCache"
                         number_of_elements="1"
                         default_values="0"
                         is_internal="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Cache irrespective of the view (comparative views), as ParaView's representations do.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ForcedCacheKey"
                            command="SetForcedCacheKey"
                            number_of_elements="1"
                            default_values="none"
                            is_internal="1">
        <DoubleRangeDomain name="range" />
        <Documentation>
          The cache key used when ForceUseCache is on.
        </Documentation>
      </DoubleVectorProperty>

      <StringVectorProperty name="ColorArrayName"
                            command="SetInputArrayToProcess"
                            number_of_elements="5"
                            element_types="0 0 0 0 2"
                            no_custom_default="1">
        <RepresentedArrayListDomain name="array_list"
                                    input_domain_name="input_array_any">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </RepresentedArrayListDomain>
        <Documentation>
          The point array that classifies the samples (colour and opacity). A
          multi-component array is mapped as the colour map maps it: one component or the
          magnitude. None: the solid colour and opacity.
        </Documentation>
      </StringVectorProperty>

      <ProxyProperty name="LookupTable"
                     command="SetColor">
        <ProxyGroupDomain name="groups">
          <Group name="transfer_functions" />
        </ProxyGroupDomain>
        <Documentation>
          The colour transfer function of the colour array, on every component (SourceId) of
          the O-buffer.
        </Documentation>
      </ProxyProperty>

      <ProxyProperty name="ScalarOpacityFunction"
                     command="SetScalarOpacity">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions" />
        </ProxyGroupDomain>
        <Documentation>
          The opacity transfer function of the colour array, on every component. Surface
          samples take its value as their opacity; volume samples take it per
          ScalarOpacityUnitDistance and are corrected for their cell's size.
        </Documentation>
      </ProxyProperty>

      <DoubleVectorProperty name="ScalarOpacityUnitDistance"
                            command="SetOpacityUnitDistance"
                            number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          The distance (world units) over which a volume reaches the opacity that the opacity
          transfer function gives. 0 means one grid cell of the O-buffer (the cube root of
          its cell volume), so that every volume sample keeps the function's value.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="DiffuseColor"
                            command="SetDiffuseColor"
                            number_of_elements="3"
                            default_values="1 1 1">
        <DoubleRangeDomain name="range" min="0 0 0" max="1 1 1" />
        <Documentation>
          The colour of every sample when no colour array is chosen (Solid Color).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Opacity"
                            command="SetOpacity"
                            number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          The opacity of every sample when no colour array is chosen (Solid Color). With a
          colour array the opacity transfer function decides.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Shade"
                         command="SetShade"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Shade the samples with the headlight from their normals (the point array
          "Normals": surface normals of meshes, gradient directions of volumes), two-sided;
          samples without normals are not shaded.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="BlendMode"
                         command="SetBlendMode"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry text="Composite" value="0" />
          <Entry text="Maximum Intensity" value="1" />
        </EnumerationDomain>
        <Documentation>
          Composite: the samples composited front to back with "over". Maximum Intensity: each
          pixel shows the largest scalar of the volume cells its ray crosses, through the
          colour map and opacity function (no shading; surface samples are not drawn).
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Ambient"
                            command="SetAmbient"
                            number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Ambient coefficient of the shading.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Diffuse"
                            command="SetDiffuse"
                            number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Diffuse coefficient of the shading.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Specular"
                            command="SetSpecular"
                            number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Specular coefficient of the shading.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SpecularPower"
                            command="SetSpecularPower"
                            number_of_elements="1"
                            default_values="100">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          Specular exponent of the shading.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Position"
                            command="SetPosition"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Translation of the O-buffer.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Scale"
                            command="SetScale"
                            number_of_elements="3"
                            default_values="1 1 1">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Scale of the O-buffer along x, y and z.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Orientation"
                            command="SetOrientation"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Rotation of the O-buffer about x, y and z (degrees).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Origin"
                            command="SetOrigin"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Centre of rotation and scaling.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Pickable"
                         command="SetPickable"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Whether the O-buffer can be picked.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="AutomaticSurfaceComponents"
                         command="SetAutomaticSurfaceComponents"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Decide from the data which components (values 0..3 of the point array SourceId, 0
          without it) are drawn as surfaces: a component is a volume when its samples carry
          the gradient magnitude array that Volume To O-Buffer writes (for a merged O-buffer,
          as its field array SourceHasArray records), and a surface otherwise (meshes, point
          clouds, depth images). Off: Surface Components decides.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SurfaceComponents"
                         command="SetSurfaceComponents"
                         number_of_elements="4"
                         default_values="1 1 1 1">
        <IntRangeDomain name="range" min="0 0 0 0" max="1 1 1 1" />
        <Documentation>
          For components 0..3 (SourceId; sources above 3 share component 3): 1 draws the
          component as a surface (disk footprints, opacity as the transfer function gives it),
          0 as a volume (Gaussian footprints, opacity per unit distance). Used when Automatic
          Surface Components is off.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="AutomaticSurfaceComponents"
                                   value="0" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="SurfaceFootprint"
                            command="SetSurfaceFootprint"
                            number_of_elements="1"
                            default_values="1.0">
        <DoubleRangeDomain name="range" min="0.25" max="4" />
        <Documentation>
          Radius of the disk of a surface sample, in projected grid cells. The default, 1,
          leaves no holes: neighbouring samples of a surface can be up to two cells apart.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="VolumeFootprint"
                            command="SetVolumeFootprint"
                            number_of_elements="1"
                            default_values="0.75">
        <DoubleRangeDomain name="range" min="0.25" max="4" />
        <Documentation>
          Size of the Gaussian of a volume sample: its sigma along each grid axis is 0.6 times
          this times the spacing there (an ellipse on the image where cells are not cubes).
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="LevelOfDetail"
                         command="SetLevelOfDetail"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          When the O-buffer's cells project to less than a pixel, render a coarser level of it
          (Coarsen O-Buffer, built when first needed): a surface with several samples per
          pixel shows only the nearest of them, so the others cost time and add nothing. A
          volume's coarse samples take the colour and opacity of the full-resolution samples
          they gather, classified first and then combined (averaging the scalars first would
          lose structures a few voxels thin), again after each transfer-function edit.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="LevelOfDetailCellPixels"
                            command="SetLevelOfDetailCellPixels"
                            number_of_elements="1"
                            default_values="2.5">
        <DoubleRangeDomain name="range" min="1" max="8" />
        <Documentation>
          The coarsest level whose cells project to at most this many pixels, where they are
          largest, is rendered. The default, 2.5, coarsens once the finer level's cells are
          under 1.25 pixels; 1 coarsens only below half a pixel.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseLookupTableWarping"
                         command="SetUseLookupTableWarping"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Warp the samples incrementally with lookup tables over the quantized offsets (the
          paper's equations 1-2) instead of transforming each decoded position. The image is
          the same; only the work differs.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SkipTransparentBricks"
                         command="SetSkipTransparentBricks"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Never visit bricks whose scalar range the opacity transfer function makes fully
          transparent.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="CullOutsideFrustum"
                         command="SetCullOutsideFrustum"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Skip the bricks outside the view frustum.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="EarlyTermination"
                         command="SetEarlyTermination"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Stop compositing into a pixel once it is opaque.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="IntermixIntersectingGeometry"
                         command="SetIntermixIntersectingGeometry"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Hide the samples behind the opaque geometry of the view (its depth buffer), so that
          the O-buffer mixes with surfaces shown in the same view.
        </Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="SourceArrayName"
                            command="SetSourceArrayName"
                            number_of_elements="1"
                            default_values="SourceId">
        <Documentation>
          The point array that gives each sample its component (0..3), as Merge O-Buffers
          writes it. Without it every sample is component 0.
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="GradientMagnitudeArrayName"
                            command="SetGradientMagnitudeArrayName"
                            number_of_elements="1"
                            default_values="GradientMagnitude">
        <Documentation>
          The point array of scalar gradient magnitudes of volume samples (Volume To
          O-Buffer writes it). Volume samples are then classified by the transfer functions'
          average across their cell, which keeps sharp opacity functions from showing the
          slices; it also marks the volume components for Automatic Surface Components.
          Empty: classification at the sample's value.
        </Documentation>
      </StringVectorProperty>

      <IdTypeVectorProperty name="NumberOfSplatSamples"
                            command="GetNumberOfSamples"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Samples of the O-buffer drawn in the last render (0 where none is present).
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfSamplesSplatted"
                            command="GetLastSamplesSplatted"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Samples that the last render splatted (the others were transparent, outside the
          view, behind opaque pixels, or in skipped bricks).
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfBricks"
                            command="GetLastNumberOfBricks"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Non-empty bricks of the O-buffer in the last render.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfBricksTransparent"
                            command="GetLastBricksTransparent"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Bricks that the last render skipped as fully transparent.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="NumberOfBricksCulled"
                            command="GetLastBricksCulled"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>
          Bricks that the last render culled outside the view frustum.
        </Documentation>
      </IdTypeVectorProperty>

      <IntVectorProperty name="SplatsDrawnInOverlay"
                         command="GetLastRenderedInOverlay"
                         number_of_elements="1"
                         default_values="0"
                         information_only="1">
        <SimpleIntInformationHelper />
        <Documentation>
          1 when the last render drew the splats in the overlay step, over the translucent
          geometry, because the view peeled it (Depth Peeling with Depth Peeling For
          Volumes); 0 when they were drawn in the volume pass.
        </Documentation>
      </IntVectorProperty>
    </RepresentationProxy>

    <!-- "O-Buffer Splats" in the Representation combo of polygonal data (every O-buffer), as
         ParaView's Examples/Plugins/Representation and Plugins/StreamLinesRepresentation add
         theirs. No subtype: that would be passed to a "SetRepresentation" of the subproxy,
         which this one does not have. O-buffers are always vtkPolyData, which ParaView shows
         with GeometryRepresentation only, so the other composite representations
         (UnstructuredGridRepresentation, ...) are not extended. -->
    <Extension name="GeometryRepresentation">
      <Documentation>
        Adds O-Buffer Splats (vtkOBufferSplatsRepresentation) to the representation types of
        polygonal data.
      </Documentation>
      <RepresentationType subproxy="OBufferSplatsRepresentation"
                          text="O-Buffer Splats" />
      <SubProxy>
        <Proxy name="OBufferSplatsRepresentation"
               proxygroup="representations"
               proxyname="OBufferSplatsRepresentation" />
        <ShareProperties subproxy="SurfaceRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
        </ShareProperties>
        <ExposedProperties>
          <!-- Set by ColorBy to the colour array's opacity function (GetOpacityTransferFunction),
               edited in the colour map editor; not a panel widget of its own. -->
          <Property name="ScalarOpacityFunction"
                    panel_visibility="never" />
          <!-- What the last render did (information only; for scripts and tests). -->
          <Property name="NumberOfSplatSamples"
                    panel_visibility="never" />
          <Property name="NumberOfSamplesSplatted"
                    panel_visibility="never" />
          <Property name="NumberOfBricks"
                    panel_visibility="never" />
          <Property name="NumberOfBricksTransparent"
                    panel_visibility="never" />
          <Property name="NumberOfBricksCulled"
                    panel_visibility="never" />
          <Property name="SplatsDrawnInOverlay"
                    panel_visibility="never" />
          <PropertyGroup label="O-Buffer Splats">
            <Property name="Shade" />
            <Property name="BlendMode" />
            <Property name="ScalarOpacityUnitDistance"
                      panel_visibility="advanced" />
            <Property name="AutomaticSurfaceComponents"
                      panel_visibility="advanced" />
            <Property name="SurfaceComponents"
                      panel_visibility="advanced" />
            <Property name="SurfaceFootprint"
                      panel_visibility="advanced" />
            <Property name="VolumeFootprint"
                      panel_visibility="advanced" />
            <Property name="LevelOfDetail"
                      panel_visibility="advanced" />
            <Property name="LevelOfDetailCellPixels"
                      panel_visibility="advanced" />
            <Property name="UseLookupTableWarping"
                      panel_visibility="advanced" />
            <Property name="SkipTransparentBricks"
                      panel_visibility="advanced" />
            <Property name="CullOutsideFrustum"
                      panel_visibility="advanced" />
            <Property name="EarlyTermination"
                      panel_visibility="advanced" />
            <Property name="IntermixIntersectingGeometry"
                      panel_visibility="advanced" />
            <Property name="SourceArrayName"
                      panel_visibility="advanced" />
            <Property name="GradientMagnitudeArrayName"
                      panel_visibility="advanced" />
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator"
                                       mode="visibility"
                                       property="Representation"
                                       value="O-Buffer Splats" />
            </Hints>
          </PropertyGroup>
        </ExposedProperties>
      </SubProxy>
    </Extension>

  </ProxyGroup>

</ServerManagerConfiguration>
