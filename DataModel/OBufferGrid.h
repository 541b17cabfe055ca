// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferGrid.h
 * @brief  The base grid of an O-buffer and the encoding of sample positions (paper §2, §2.1).
 *
 * Plain C++ with no VTK types (the hot loops of every filter and of the renderer use it), in the
 * style of TTK's core/base.
 *
 * Conventions, the contract every part of the project relies on:
 * - Grid point (i,j,k) sits at Origin + (i,j,k) * Spacing, 0 <= i < Dimensions[0] etc. Its cell
 *   is the box of one spacing centred on it, so every position inside the grid's box
 *   [Origin - Spacing/2, Origin + (Dimensions - 1/2) * Spacing] has one nearest grid point.
 * - A sample stores that grid point and its offset o = (x - gridpoint) / Spacing in [-1/2, 1/2)
 *   per axis. Positions exactly half way between two points go to the upper one (o = -1/2); the
 *   far faces of the grid's box map to the last point with o = +1/2, the only place o reaches it.
 * - With b bits per axis the offset is quantized to L = 2^b levels, q = floor((o + 1/2) L)
 *   clamped to [0, L-1], and decoded at the level's centre (q + 1/2)/L - 1/2. The error per axis
 *   is at most 1/(2L) grid units, so at most sqrt(d)/2 * 2^-b grid units in d dimensions (the
 *   paper's 1-byte 2D case, b = 4: sqrt(2)/32). b = 0 keeps the offset as a float.
 * - Adaptive O-buffers (paper §2, Figure 1c) refine cells as an octree: a sample of level L
 *   stands for a subcell 2^-L cells wide, and its offset is quantized with b + L bits (at most
 *   16), so that it keeps b bits inside its subcell; the top L bits of the quantized offset name
 *   the subcell. Levels are stored per sample (vtkOBuffer's "OBufferLevels"); without them
 *   every sample has level 0. Float offsets need no levels.
 * - Grid points are grouped in bricks of 16^3 (3D) or 64^2 (2D) points. The render form stores
 *   samples sorted by (brick, point within the brick, insertion order); a sample keeps the
 *   12-bit index of its point inside the brick, the brick table keeps one key and one first
 *   sample per non-empty brick. Memory therefore follows samples, never grid points.
 */
#ifndef OBufferGrid_h
#define OBufferGrid_h

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace obuffer
{
/// Largest number of bits per axis of a quantized offset.
constexpr int MaximumBitsPerAxis = 16;
/// Bits of a point's index inside its brick (16^3 = 64^2 = 4096 points).
constexpr int LocalIndexBits = 12;
constexpr std::uint64_t LocalIndexMask = (std::uint64_t(1) << LocalIndexBits) - 1;
/// Largest number of points along one axis, so that every sort key fits in 63 bits.
constexpr std::int64_t MaximumDimension = std::int64_t(1) << 30;
/// Largest number of grid points: brick keys times 4096 must stay below 2^63.
constexpr double MaximumGridPoints = 4.0e18;
/// Sort key of a sample that is not in the grid (outside it, or deleted).
constexpr std::uint64_t InvalidKey = std::numeric_limits<std::uint64_t>::max();

/// Largest refinement level of an adaptive sample.
constexpr int MaximumLevel = 8;

/// Bits of a quantized offset of an adaptive sample of `level` (0 for float offsets).
inline int SampleBits(int bitsPerAxis, int level)
{
  return bitsPerAxis == 0 ? 0 : std::min(MaximumBitsPerAxis, bitsPerAxis + level);
}

/// Quantize an offset o (grid units, nominally in [-1/2, 1/2]) to one of 2^bits levels:
/// floor((o + 1/2) 2^bits), clamped to the levels. (Truncation is the floor once the value is
/// known to be in [0, 2^bits): no libm call, as x86-64's baseline has no rounding instruction.)
inline std::uint32_t QuantizeOffset(double o, int bits)
{
  const double levels = static_cast<double>(std::uint32_t(1) << bits);
  const double v = (o + 0.5) * levels;
  if (!(v >= 0.0)) // also catches NaN
  {
    return 0;
  }
  if (v >= levels)
  {
    return (std::uint32_t(1) << bits) - 1;
  }
  return static_cast<std::uint32_t>(v);
}

/// The offset (grid units) a quantized level stands for: the centre of the level.
inline double DequantizeOffset(std::uint32_t q, int bits)
{
  // Times 2^-bits, made from its exponent: the quotient by 2^bits exactly (a power of two),
  // without a division (nine per sample of a mesh conversion).
  const std::uint64_t exponent = static_cast<std::uint64_t>(1023 - bits) << 52;
  double scale;
  std::memcpy(&scale, &exponent, sizeof(scale));
  return (static_cast<double>(q) + 0.5) * scale - 0.5;
}

/// The bound on the per-axis decode error of a quantized offset, in grid units.
inline double QuantizationErrorPerAxis(int bits)
{
  return bits == 0 ? 0.0 : 0.5 / static_cast<double>(std::uint32_t(1) << bits);
}

struct Grid
{
  double Origin[3] = { 0.0, 0.0, 0.0 };
  double Spacing[3] = { 1.0, 1.0, 1.0 };
  std::int64_t Dimensions[3] = { 1, 1, 1 };
  int Dimension = 3;  ///< 2 (offset image) or 3 (offset volume)
  int BitsPerAxis = 8; ///< 0: float offsets, else 1..16

  int BrickShift() const { return this->Dimension == 3 ? 4 : 6; }
  std::int64_t BrickEdge() const { return std::int64_t(1) << this->BrickShift(); }
  std::int64_t BrickDimension(int axis) const
  {
    if (axis >= this->Dimension)
    {
      return 1;
    }
    return (this->Dimensions[axis] + this->BrickEdge() - 1) >> this->BrickShift();
  }
  std::int64_t NumberOfBricks() const
  {
    return this->BrickDimension(0) * this->BrickDimension(1) * this->BrickDimension(2);
  }

  /// Empty when valid; otherwise why the grid cannot be used.
  const char* Validate() const
  {
    if (this->Dimension != 2 && this->Dimension != 3)
    {
      return "dimension must be 2 or 3";
    }
    if (this->BitsPerAxis < 0 || this->BitsPerAxis > MaximumBitsPerAxis)
    {
      return "bits per axis must be 0 (float offsets) or 1..16";
    }
    double points = 1.0;
    for (int a = 0; a < 3; ++a)
    {
      if (!std::isfinite(this->Origin[a]))
      {
        return "origin is not finite";
      }
      if (!(this->Spacing[a] > 0.0) || !std::isfinite(this->Spacing[a]) ||
        !std::isfinite(1.0 / this->Spacing[a]))
      {
        return "spacing must be positive, finite and invertible";
      }
      if (this->Dimensions[a] < 1 || this->Dimensions[a] > MaximumDimension)
      {
        return "dimensions must be in 1..2^30 along each axis";
      }
      points *= static_cast<double>(this->Dimensions[a]);
    }
    if (this->Dimension == 2 && this->Dimensions[2] != 1)
    {
      return "a 2D grid has one point along z";
    }
    const double brickPoints = 4096.0 * static_cast<double>(this->BrickDimension(0)) *
      static_cast<double>(this->BrickDimension(1)) * static_cast<double>(this->BrickDimension(2));
    if (points > MaximumGridPoints || brickPoints > MaximumGridPoints)
    {
      return "too many grid points (at most 4e18)";
    }
    return "";
  }

  /// Continuous grid coordinate of a world coordinate along one axis.
  double GridCoordinate(int axis, double x) const
  {
    return (x - this->Origin[axis]) / this->Spacing[axis];
  }

  /**
   * Nearest grid point and offset (grid units) of a world position. Returns false when the
   * position is not finite or lies outside the grid's box.
   */
  bool Locate(const double x[3], std::int64_t ijk[3], double offset[3]) const
  {
    // Positions a round-off outside the box (the bounds a grid was fitted to, computed in
    // double from coordinates that may be large next to the cell size) belong to the boundary
    // cells, with the offset clamped to 1/2.
    for (int a = 0; a < this->Dimension; ++a)
    {
      if (!std::isfinite(x[a]))
      {
        return false;
      }
      // The box test in world units (the tolerance times the spacing), so that the one
      // division per axis is the grid coordinate's: this runs for every point converted.
      const double d = x[a] - this->Origin[a];
      const double top = static_cast<double>(this->Dimensions[a]) - 0.5;
      const double slack = 1e-9 * this->Spacing[a] +
        8.0 * std::numeric_limits<double>::epsilon() *
          (std::fabs(x[a]) + std::fabs(this->Origin[a]));
      if (!(d >= -0.5 * this->Spacing[a] - slack) || !(d <= top * this->Spacing[a] + slack))
      {
        return false;
      }
      const double u = this->GridCoordinate(a, x[a]);
      // floor(u + 1/2) by truncation (u is in range here: no libm call, as in QuantizeOffset)
      double i = static_cast<double>(static_cast<std::int64_t>(u + 0.5));
      i = i > u + 0.5 ? i - 1.0 : i;
      i = i < 0.0 ? 0.0 : i;
      i = i > top - 0.5 ? top - 0.5 : i;
      ijk[a] = static_cast<std::int64_t>(i);
      const double o = u - i;
      offset[a] = o < -0.5 ? -0.5 : (o > 0.5 ? 0.5 : o);
    }
    for (int a = this->Dimension; a < 3; ++a)
    {
      ijk[a] = 0;
      offset[a] = 0.0;
    }
    return true;
  }

  /// Sort key of a grid point: brick key * 4096 + index of the point inside its brick.
  std::uint64_t SortKey(const std::int64_t ijk[3]) const
  {
    const int s = this->BrickShift();
    const std::int64_t m = this->BrickEdge() - 1;
    const std::uint64_t brick = static_cast<std::uint64_t>((ijk[0] >> s) +
      this->BrickDimension(0) * ((ijk[1] >> s) + this->BrickDimension(1) * (ijk[2] >> s)));
    std::uint64_t local = static_cast<std::uint64_t>((ijk[0] & m) | ((ijk[1] & m) << s));
    if (this->Dimension == 3)
    {
      local |= static_cast<std::uint64_t>((ijk[2] & m) << (2 * s));
    }
    return (brick << LocalIndexBits) | local;
  }

  /// Grid point of a brick key and a local index (the inverse of SortKey).
  void GridPoint(std::int64_t brickKey, std::uint32_t local, std::int64_t ijk[3]) const
  {
    const int s = this->BrickShift();
    const std::int64_t m = this->BrickEdge() - 1;
    const std::int64_t nbx = this->BrickDimension(0);
    const std::int64_t nby = this->BrickDimension(1);
    const std::int64_t bi = brickKey % nbx;
    const std::int64_t bj = (brickKey / nbx) % nby;
    const std::int64_t bk = brickKey / (nbx * nby);
    ijk[0] = (bi << s) | (local & m);
    ijk[1] = (bj << s) | ((local >> s) & m);
    ijk[2] = this->Dimension == 3 ? ((bk << s) | ((local >> (2 * s)) & m)) : 0;
  }

  /// World position of a grid point plus an offset in grid units.
  void Position(const std::int64_t ijk[3], const double offset[3], double x[3]) const
  {
    for (int a = 0; a < 3; ++a)
    {
      x[a] = this->Origin[a] +
        (static_cast<double>(ijk[a]) + (a < this->Dimension ? offset[a] : 0.0)) *
          this->Spacing[a];
    }
  }
};

/**
 * The grid-request properties the conversion filters share: Spacing (0, 0, 0) = unset, or
 * positive and finite on every axis; Bounds with every minimum above its maximum = unset, or
 * none inverted. Sets what is set; returns "" or why the request is wrong.
 */
inline const char* CheckGridRequest(
  const double spacing[3], const double bounds[6], bool& spacingSet, bool& boundsSet)
{
  int inverted = 0;
  for (int a = 0; a < 3; ++a)
  {
    inverted += bounds[2 * a] > bounds[2 * a + 1] ? 1 : 0;
  }
  if (inverted == 1 || inverted == 2)
  {
    return "Bounds are inverted on one or two axes: each minimum must not exceed its maximum "
           "(leave all three inverted for 'unset')";
  }
  boundsSet = inverted == 0;
  spacingSet = spacing[0] != 0.0 || spacing[1] != 0.0 || spacing[2] != 0.0;
  for (int a = 0; a < 3 && spacingSet; ++a)
  {
    if (!(spacing[a] > 0.0) || !std::isfinite(spacing[a]))
    {
      return "Spacing must be positive and finite on every axis, or (0, 0, 0) for 'unset'";
    }
  }
  return "";
}

/**
 * Fit a base grid to bounds (xmin, xmax, ymin, ymax, zmin, zmax): with spacing[a] > 0 on every
 * axis that spacing is used; otherwise the longest axis of the bounds gets `resolution` cells
 * and the others as many cells of the same size as cover them. The cells cover the bounds,
 * the first grid point sits half a cell inside the minimum corner. Returns "" or why not.
 */
inline const char* FitGrid(const double bounds[6], int resolution, const double spacing[3],
  int dimension, int bitsPerAxis, Grid& grid)
{
  grid.Dimension = dimension;
  grid.BitsPerAxis = bitsPerAxis;
  double extent[3] = { 0.0, 0.0, 0.0 };
  double longest = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(bounds[2 * a]) || !std::isfinite(bounds[2 * a + 1]))
    {
      return "bounds are not finite";
    }
    if (bounds[2 * a] > bounds[2 * a + 1])
    {
      return "bounds are inverted (minimum above maximum)";
    }
    extent[a] = a < dimension ? bounds[2 * a + 1] - bounds[2 * a] : 0.0;
    if (!std::isfinite(extent[a]))
    {
      return "bounds are too large to take their difference";
    }
    longest = extent[a] > longest ? extent[a] : longest;
  }
  const bool explicitSpacing = spacing && spacing[0] > 0.0 && spacing[1] > 0.0 &&
    (dimension == 2 || spacing[2] > 0.0);
  if (!explicitSpacing)
  {
    if (resolution < 1)
    {
      return "resolution must be at least 1";
    }
    if (!(longest > 0.0))
    {
      return "bounds have zero extent: set the spacing explicitly";
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    const double h = explicitSpacing ? (a < dimension ? spacing[a] : 1.0)
                                     : longest / static_cast<double>(resolution);
    if (!(h > 0.0) || !std::isfinite(h) || !std::isfinite(1.0 / h))
    {
      return "spacing must be positive, finite and invertible";
    }
    grid.Spacing[a] = h;
    double cells = a < dimension ? std::ceil(extent[a] / h) : 1.0;
    if (!explicitSpacing && extent[a] == longest)
    {
      cells = static_cast<double>(resolution);
    }
    cells = cells < 1.0 ? 1.0 : cells;
    if (!(cells <= static_cast<double>(MaximumDimension)))
    {
      return "the grid needs more than 2^30 points along an axis";
    }
    grid.Dimensions[a] = static_cast<std::int64_t>(cells);
    grid.Origin[a] = a < dimension ? bounds[2 * a] + 0.5 * h : bounds[2 * a];
  }
  return grid.Validate();
}

/// A float offset, clamped to [-1/2, 1/2] so that rounding to float never leaves the cell.
inline float ClampFloatOffset(double o)
{
  const float lo = -0.5f;
  const float hi = 0.5f;
  float f = static_cast<float>(o);
  return f < lo ? lo : (f > hi ? hi : f);
}

} // namespace obuffer

#endif
