// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkPolyDataToOBuffer
 * @brief   Point clouds (paper §3.2) and triangle meshes (paper §3.1) to a 3D O-buffer.
 *
 * The base grid (properties of vtkOBufferConversionFilter) is either
 * - fitted: Resolution cells along the longest axis of Bounds (or of the input's bounds when
 *   Bounds are not set), cubic cells, the first grid point half a cell inside the minimum
 *   corner; or
 * - explicit: Spacing (all components > 0) over Bounds (or the input's bounds).
 * Offsets are quantized with BitsPerAxis bits per axis (0 keeps float offsets).
 *
 * Input with polygons or strips is a surface (triangulated on the fly; its vertices and lines
 * are ignored); anything else is a point cloud made of all its points.
 *
 * Point clouds: every point becomes a sample with all its point arrays. Points outside an
 * explicit grid are dropped, with a warning that counts them.
 * - Uniform (default): one sample per grid cell, the input point nearest to the grid point
 *   (ties: the lowest point id), with that point's attributes;
 * - Nonuniform: every point is kept, several samples per cell where they fall together;
 * - Adaptive: not defined for point clouds; refused with an error.
 *
 * Surfaces (the algorithm is documented in OBufferMeshSampler.h): every cell the surface
 * passes through gets a sample on the surface — at the quadric-error minimizer of the
 * triangles around the cell's vertices (Lindstrom 2000), on the crease where an edge crosses
 * the cell, or on a flat patch away from its neighbours (Poisson disks) — quantized to the
 * position nearest the surface.
 * - Uniform: one sample per marked cell;
 * - Nonuniform: cells whose surface deviates from the sample's tangent plane by more than
 *   MaximumError (grid units) are split into 8 subcells, up to MaximumLevel times, each with a
 *   sample of its own (several samples per base cell); a thin slab keeps a sample per side;
 * - Adaptive: the same refinement, each sample also recording its level.
 * The samples carry "Normals" (from the triangles, oriented like them), the input's point
 * arrays interpolated on the sample's triangle (integers rounded), its cell arrays taken from
 * the sample's cell, and in the refining modes "SplatError" (the deviation above).
 *
 * Input with non-finite coordinates, empty input, zero-extent bounds without an explicit
 * spacing, inverted bounds, a zero or negative spacing, grids beyond 2^30 points per axis and
 * surfaces with no area are errors: no output.
 */
#ifndef vtkPolyDataToOBuffer_h
#define vtkPolyDataToOBuffer_h

#include "vtkOBufferConversionFilter.h"
#include "vtkOBufferFiltersModule.h" // for export macro

#include <cstdint> // for std::int64_t

class vtkOBuffer;
class vtkPointData;
class vtkPoints;
class vtkPolyData;
namespace obuffer
{
struct Grid;
struct MeshSample;
}

class VTKOBUFFERFILTERS_EXPORT vtkPolyDataToOBuffer : public vtkOBufferConversionFilter
{
public:
  static vtkPolyDataToOBuffer* New();
  vtkTypeMacro(vtkPolyDataToOBuffer, vtkOBufferConversionFilter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Cells along the longest axis of the bounds, when Spacing is not set. Default 256.
  vtkSetClampMacro(Resolution, int, 1, 1 << 30);
  vtkGetMacro(Resolution, int);
  ///@}

  ///@{
  /// Points dropped because they fell outside an explicit grid, in the last run.
  vtkGetMacro(NumberOfDroppedPoints, vtkIdType);
  ///@}

protected:
  vtkPolyDataToOBuffer();
  ~vtkPolyDataToOBuffer() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  bool FitBaseGrid(vtkPoints* points, obuffer::Grid& grid);
  bool ConvertPoints(vtkPolyData* input, const obuffer::Grid& grid, vtkOBuffer* output);
  bool ConvertSurface(vtkPolyData* input, const obuffer::Grid& grid, vtkOBuffer* output);
  void InterpolateAttributes(vtkPolyData* input, const obuffer::MeshSample* samples,
    vtkIdType numberOfSamples, const std::int64_t* triangles, const vtkIdType* sourceCell,
    vtkPointData* sampleData);

  int Resolution = 256;
  vtkIdType NumberOfDroppedPoints = 0;

private:
  vtkPolyDataToOBuffer(const vtkPolyDataToOBuffer&) = delete;
  void operator=(const vtkPolyDataToOBuffer&) = delete;
};

#endif
