// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferMeshSampler.h
 * @brief  Triangle mesh -> O-buffer samples (paper §3.1), the algorithm behind
 *         vtkPolyDataToOBuffer for surfaces. Plain C++ over raw arrays; threads by vtkSMPTools.
 *
 * Everything runs in grid coordinates (one unit = one cell; grid point i at i, its cell is
 * [i - 1/2, i + 1/2) on each axis, as in OBufferGrid.h).
 *
 * 0. The points and triangles are renumbered in the order of the cells (points by their own,
 *    triangles by their first corner's), since every later pass visits cells in that order and
 *    reads their triangles and corners; MeshSample::Triangle is still the input's id.
 * 1. Mark cells: every triangle is cut into its parts in the cells it passes through, slab by
 *    slab along x, y and z (so a large triangle costs its parts, not its bounding box); a cell
 *    is marked when a triangle's part of it has positive area, and each (cell, triangle)
 *    incidence keeps that part's area and centroid, which is all most cells need of it (the
 *    polygon is clipped again only where a cell needs it).
 * 2. One representative per marked cell:
 *    - the cell's triangles are split into sheets by orientation (a thin slab puts two
 *      opposite surfaces in one cell); uniform mode keeps the sheet with the most area;
 *    - a cell holding mesh vertices takes the minimizer of the quadric error of the triangles
 *      around them (Lindstrom 2000), by pseudo-inverse about the vertices' mean when flat or
 *      creased regions make the quadric rank-deficient;
 *    - a cell without vertices whose triangles are not coplanar (an edge crosses it) takes the
 *      minimizer of the clipped-area-weighted quadric of its triangles (the paper: minimise the
 *      distance to the triangles crossing the cell), which puts it on the crease;
 *    - a flat cell without vertices takes the position on its surface patch, among the
 *      patch's centroid, vertices and edge midpoints, nearest the centroid and outside the
 *      Poisson disks of the samples of its neighbour cells, the radius shrinking until one
 *      qualifies (Mao 1996, as the paper does);
 *    - the result is kept inside the cell and moved onto the nearest point of the cell's
 *      surface patch, so its distance to the mesh is that of the quantization alone;
 *    - quantization picks, among the corners of the quantization box around it, the one
 *      nearest the surface (the paper: "chosen among the quantized positions").
 * 3. Nonuniform and adaptive modes: a cell whose patch deviates from the sample's tangent plane
 *    by more than MaximumError (grid units) is split into 8 subcells, recursively up to
 *    MaximumLevel; the normal variation of the cell's triangles (Brodsky and Watson 2000)
 *    decides that before any representative is computed when the variation alone already
 *    exceeds what the error allows.
 * Cost is linear in triangles + marked cells; memory follows the marked cells (24 bytes an
 * incidence, about five a cell, while they are sorted); the renumbering adds 32 bytes a
 * triangle for the whole run (its renumbered corners and its input id) and sort buffers of
 * 32 bytes a point or triangle, freed before the cut. The output order (and so everything
 * downstream) is the same on any number of threads. A mesh of more than 2^32 - 1 triangles is
 * refused (an incidence keeps a 32-bit triangle index).
 */
#ifndef OBufferMeshSampler_h
#define OBufferMeshSampler_h

#include "OBufferBulkAllocator.h"
#include "OBufferGrid.h"

#include <cstdint>
#include <string>
#include <vector>

namespace obuffer
{
struct MeshSamplerInput
{
  const double* Points = nullptr;       ///< xyz per point, world coordinates
  std::int64_t NumberOfPoints = 0;
  const std::int64_t* Triangles = nullptr; ///< three point ids per triangle
  std::int64_t NumberOfTriangles = 0;
};

struct MeshSamplerOptions
{
  Grid BaseGrid;
  /// 0 uniform (one sample per cell), 1 nonuniform (subdivide into several samples per cell),
  /// 2 adaptive (the same refinement, reported with the sample's level).
  int Mode = 0;
  double MaximumError = 0.05; ///< grid units, for modes 1 and 2
  int MaximumLevel = 3;       ///< subdivision depth limit, for modes 1 and 2
};

/// 60 bytes: the passes over the samples (and the filter's over its output) read and write
/// each several times. Offsets are quantized levels, exact in float up to 16 bits per axis, and
/// the float offsets of 0 bits per axis are what the O-buffer stores; grids have at most 2^30
/// points per axis (Grid::Validate) and meshes fewer than 2^32 triangles (SampleMesh checks).
struct MeshSample
{
  std::int32_t GridPoint[3];
  float Offset[3];       ///< grid units from the grid point, in [-1/2, 1/2], quantized
  float Normal[3];       ///< unit, oriented like the mesh's triangles
  float Weights[3];      ///< barycentric coordinates in that triangle
  std::uint32_t Triangle; ///< the triangle the sample lies on, for attribute interpolation
  float Error;           ///< patch-to-tangent-plane deviation, grid units
  std::uint8_t Level;    ///< 0 for a base cell, L for a subcell of size 2^-L
};

/// The samples of a mesh (one per marked cell or subcell: large, filled by the threads).
using MeshSampleVector = BulkVector<MeshSample>;

struct MeshSamplerStatistics
{
  std::int64_t MarkedCells = 0;
  std::int64_t CellTrianglePairs = 0;
  std::int64_t VertexCells = 0;
  std::int64_t CreaseCells = 0;
  std::int64_t FlatCells = 0;
  std::int64_t SubdividedCells = 0;
};

/**
 * Sample the mesh. Returns "" on success, else why not (the samples are then empty).
 * `progress`, when given, is called with values in [0, 1].
 */
std::string SampleMesh(const MeshSamplerInput& input, const MeshSamplerOptions& options,
  MeshSampleVector& samples, MeshSamplerStatistics* statistics = nullptr,
  void (*progress)(void*, double) = nullptr, void* progressData = nullptr);

} // namespace obuffer

#endif
