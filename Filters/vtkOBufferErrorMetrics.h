// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOBufferErrorMetrics
 * @brief   How far an O-buffer is from the triangle mesh it stands for: sample -> mesh
 *          distances (accuracy) and mesh -> sample distances (coverage and holes), in grid
 *          units.
 *
 * Inputs: port 0 an O-buffer (a vtkOBuffer, or a vtkPolyData carrying the O-buffer arrays,
 * adopted with vtkOBuffer::Adopt); port 1 the reference mesh, a vtkPolyData whose polygons and
 * triangle strips are the surface (triangulated with vtkTriangleFilter when they are not all
 * triangles; vertices and lines are ignored).
 *
 * Output: the samples as a plain vtkPolyData (decoded positions in double precision, one
 * vertex cell per sample, every per-sample attribute array of the input; the O-buffer's own
 * point arrays OBufferOffsets and OBufferLocalIndex are left out, as vtkOBufferToPolyData
 * does, so the output is not an O-buffer; VTK's executive still passes the input's field
 * arrays, the OBuffer* grid arrays among them, on to it) with
 * - point array "SampleToMeshDistance" (double): each sample's distance to the mesh;
 * - field arrays "SampleToMeshError" and "MeshToSampleError" (double, 3 components named
 *   Mean, RMS, Max, one tuple), the six numbers below.
 *
 * What the numbers mean:
 * - Sample -> mesh (the paper's error, §8: "the distance from the offset samples to the
 *   triangle mesh"): for every sample, the exact Euclidean distance from its decoded position
 *   to the nearest point of the nearest triangle (vtkStaticCellLocator::FindClosestPoint, which
 *   evaluates vtkTriangle::EvaluatePosition: projection onto the plane, else the nearest edge
 *   or vertex). Mean, RMS and maximum over the samples. Triangles of exactly zero area are
 *   skipped (their points lie on the edges of their neighbours in a valid mesh); a mesh whose
 *   triangles all have zero area is an error.
 * - Mesh -> sample (coverage): the distance from points spread over the mesh to the nearest
 *   sample (vtkStaticPointLocator). Mean, RMS and maximum over these mesh samples, all weighted
 *   alike. A large maximum means the O-buffer misses part of the surface: every point of a
 *   surface lies in some grid cell, and a sample in that cell is at most one cell diagonal
 *   (sqrt(3)) away, so a maximum above sqrt(3) (GetHasHole()) proves that some cell the surface
 *   passes through holds no sample. (The converse does not hold: a hole narrower than the
 *   distance to the samples around it can stay below sqrt(3).)
 *
 * The mesh samples, deterministic and independent of the number of threads: every point used
 * by a triangle (once), and on every triangle the centroids of its k x k congruent
 * sub-triangles (the triangle cut by k - 1 lines parallel to each edge), plus the triangle's
 * own centroid when k is a multiple of 3 (otherwise it is one of them). With D =
 * MeshSamplesPerCellArea, A the triangle's area in grid-cell areas and L its longest edge in
 * grid units, k is the smallest integer >= 1 with k^2 >= D A (at most 1/D cell area per
 * sub-triangle) and k >= L sqrt(D) / 2 (sub-triangle edges at most 2/sqrt(D) grid units, so
 * that slivers are sampled along their length too). Every point of the mesh is then within
 * 4 / (3 sqrt(D)) grid units of a mesh sample (2/3 of a sub-triangle's longest median), so,
 * the distance to the nearest sample being 1-Lipschitz, the reported coverage maximum is
 * below the true supremum over the surface by at most that much (0.33 grid units for the
 * default D = 16). GetNumberOfMeshSamples() counts them.
 *
 * Grid units: distances are divided by the O-buffer's cell size. The mesh conversions make
 * cubic cells, where that is the spacing along x. A grid with different spacings per axis
 * has no single length unit (dividing each axis by its own spacing does not give a distance),
 * so the smallest spacing over the grid's axes is the unit (GetGridUnit()): the numbers are
 * then conservative (never smaller than in any other axis's units).
 *
 * Both passes run in vtkSMPTools threads; sums are taken over fixed blocks in a fixed order,
 * so every number is bit-identical for any number of threads. Progress is reported between
 * blocks, from the calling thread.
 *
 * Errors (no output, the numbers reset to 0): port 0 is not an O-buffer (the message says
 * what is missing) or has no samples; the mesh is missing, empty, has no polygons or strips,
 * has a non-finite coordinate in a point its triangles use, or only zero-area triangles; or
 * the mesh would need more than 10^11 mesh samples (lower MeshSamplesPerCellArea).
 */
#ifndef vtkOBufferErrorMetrics_h
#define vtkOBufferErrorMetrics_h

#include "vtkOBufferFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class VTKOBUFFERFILTERS_EXPORT vtkOBufferErrorMetrics : public vtkPolyDataAlgorithm
{
public:
  static vtkOBufferErrorMetrics* New();
  vtkTypeMacro(vtkOBufferErrorMetrics, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Names of the arrays the output carries.
  static const char* SampleToMeshDistanceArrayName() { return "SampleToMeshDistance"; }
  static const char* SampleToMeshErrorArrayName() { return "SampleToMeshError"; }
  static const char* MeshToSampleErrorArrayName() { return "MeshToSampleError"; }
  ///@}

  ///@{
  /// The reference mesh (input port 1). The O-buffer is input port 0 (SetInputConnection).
  void SetMeshConnection(vtkAlgorithmOutput* output);
  void SetMeshData(vtkDataObject* mesh);
  ///@}

  ///@{
  /**
   * Density of the mesh samples of the coverage pass: samples per grid-cell area (see the
   * class comment for the scheme and the resolution bound it gives). Default 16, range
   * [0.1, 10000].
   */
  vtkSetClampMacro(MeshSamplesPerCellArea, double, 0.1, 10000.0);
  vtkGetMacro(MeshSamplesPerCellArea, double);
  ///@}

  ///@{
  /// Sample -> mesh distance over the samples, grid units (results of the last run).
  vtkGetMacro(SampleToMeshMean, double);
  vtkGetMacro(SampleToMeshRms, double);
  vtkGetMacro(SampleToMeshMax, double);
  ///@}

  ///@{
  /// Mesh -> nearest sample distance over the mesh samples, grid units (last run).
  vtkGetMacro(MeshToSampleMean, double);
  vtkGetMacro(MeshToSampleRms, double);
  vtkGetMacro(MeshToSampleMax, double);
  ///@}

  /// Mesh samples of the coverage pass in the last run.
  vtkGetMacro(NumberOfMeshSamples, vtkIdType);

  /// World length of one grid unit in the last run: the O-buffer's smallest spacing.
  vtkGetMacro(GridUnit, double);

  /// The coverage maximum above which the O-buffer certainly has a hole: sqrt(3).
  static double GetHoleThreshold();

  /// Whether the last run found a hole: GetMeshToSampleMax() > GetHoleThreshold().
  bool GetHasHole();

protected:
  vtkOBufferErrorMetrics();
  ~vtkOBufferErrorMetrics() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  void ResetResults();

  double MeshSamplesPerCellArea = 16.0;
  double SampleToMeshMean = 0.0;
  double SampleToMeshRms = 0.0;
  double SampleToMeshMax = 0.0;
  double MeshToSampleMean = 0.0;
  double MeshToSampleRms = 0.0;
  double MeshToSampleMax = 0.0;
  vtkIdType NumberOfMeshSamples = 0;
  double GridUnit = 0.0;

private:
  vtkOBufferErrorMetrics(const vtkOBufferErrorMetrics&) = delete;
  void operator=(const vtkOBufferErrorMetrics&) = delete;
};

#endif
