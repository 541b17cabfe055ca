// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferSplatRenderer.h
 * @brief  Object-order splatting of an O-buffer into an RGBA image (paper §4, §7); the engine
 *         behind vtkOBufferVolumeMapper. Plain C++ over raw arrays; threads by vtkSMPTools.
 *
 * - Visibility order from the base grid: non-empty bricks are sorted front to back by the
 *   distance of their centres from the eye (along the view direction for a parallel camera);
 *   inside a brick, slices, rows and cells go front to back along each axis from the eye's
 *   position (for a regular grid this is the order a ray meets the cells).
 * - Warping (equations 1-2, in 3D): a sample's clip coordinates are the brick's start plus
 *   integer steps along the three axes plus one lookup-table entry per axis for its quantized
 *   offset: start + i xincr + j yincr + k zincr + table_x[u] + table_y[v] + table_z[w]. The
 *   full per-sample transform (decode the position, multiply by the 4x4 matrix) is the switch
 *   for comparison. The row origin is computed in double, the per-sample sum in float (four
 *   lanes of one SSE register), which loses nothing on screen however far the grid is from the
 *   world origin. Samples are warped and projected 64 at a time (their loads and divisions
 *   overlap) and then splatted one by one in the same order, so the order is unchanged.
 * - Reconstruction: a footprint sized from the grid spacing and the projection (perspective:
 *   spacing x focal scale / w), for volume samples the image of a Gaussian whose sigma along
 *   each grid axis follows that axis's spacing (an ellipse for cells that are not cubes), cut
 *   at 2 sigma and normalized by that cut kernel's integral (a layer of samples sums to one), a
 *   disk for surface samples; "over" compositing front to back, premultiplied. A translucent
 *   surface adds its opacity once per pixel however many of its disks overlap there (a
 *   per-pixel layer memory).
 * - Skipping: bricks marked invisible (transparent for the transfer function) are never
 *   visited, and in the others only the samples that are not transparent; bricks outside the
 *   view frustum are culled; a pixel stops accumulating once it is opaque (early termination),
 *   a brick is not visited when the 8 x 8-pixel tiles its rectangle covers are all opaque,
 *   nor a slab (one z of a brick) or a row of cells whose projected box is off the strip or
 *   behind opaque tiles or pixels, nor a small footprint over pixels that are opaque already,
 *   and a strip of the image stops when all its pixels are.
 * - Maximum intensity projection (SplatOptions::MaximumIntensity): the same traversal, each
 *   pixel keeping the largest scalar of the samples whose projected cell covers it, mapped
 *   through the transfer functions at the end; order-independent, so nothing is skipped but
 *   the frustum. A cell projects to a hexagon, the sum of its three edges' images (a
 *   zonotope), tested exactly per pixel; the cells of a volume tile space, so their images
 *   cover the volume's without holes or overlaps at any zoom (a cell's image is cut 64 pixels
 *   from its sample, which only the cells right at the eye reach).
 * - The depth buffer of the opaque geometry already drawn is respected per pixel.
 * - The frame's inner loops come in an x86-64-v3 (AVX2, FMA) and a baseline form; the CPU's
 *   is picked when the library is loaded.
 * - Threads work on horizontal strips of the image (one per thread, bounds at equal shares of
 *   the estimated work), each compositing every brick that covers it in the same order, so
 *   the image does not depend on the number of threads.
 */
#ifndef OBufferSplatRenderer_h
#define OBufferSplatRenderer_h

#include "OBufferGrid.h"

#include <cstdint>
#include <vector>

namespace obuffer
{
/// How one class of samples (one source of a merged O-buffer) is drawn.
struct SplatMaterial
{
  bool Surface = false; ///< disk footprint (surfaces, points) instead of a Gaussian (volumes)
  bool Shade = false;
  double Ambient = 0.1, Diffuse = 0.7, Specular = 0.2, SpecularPower = 10.0;
  /// Maximum intensity projection: a sample's scalar is IntensityShift + Intensity x
  /// IntensityStep (so that samples of different materials compare by their scalars), and the
  /// pixel takes IntensityColors[4 Intensity ..] of the sample of the largest scalar:
  /// premultiplied (r, g, b, a), IntensityEntries entries. Null: the material is not drawn then.
  double IntensityShift = 0.0, IntensityStep = 1.0;
  const float* IntensityColors = nullptr;
  int IntensityEntries = 0;
  /// The entries up to this one are transparent, as is every entry below them: a sample
  /// there can only be the maximum of a pixel that stays transparent, so it is left out
  /// (-1: none).
  int IntensityFloor = -1;
};

/// What the renderer reads of a sample besides its position: one 16-byte record, so that
/// one cache line brings four samples' opacity, colour, material and normal (the walk in
/// visibility order is not the storage order, and separate arrays cost a miss each).
struct SplatSample
{
  float Opacity = 0.0f;                  ///< 0: transparent
  std::uint8_t Color[3] = { 0, 0, 0 };   ///< rgb x 255 (the image is 8 bits per channel)
  std::uint8_t Material = 0;             ///< index into SplatInput::Materials
  std::int16_t Normal[3] = { 0, 0, 0 };  ///< unit normal x NormalScale
  /// The scalar as an entry of the material's IntensityColors (maximum intensity projection;
  /// NoIntensity: none).
  std::uint16_t Intensity = NoIntensity;
  static constexpr float NormalScale = 32767.0f;
  static constexpr std::uint16_t NoIntensity = 0xFFFF;
};

struct SplatInput
{
  Grid BaseGrid;
  std::int64_t NumberOfBricks = 0;
  const std::int64_t* BrickKeys = nullptr;
  const std::int64_t* BrickStarts = nullptr; ///< NumberOfBricks + 1 entries
  const std::uint16_t* LocalIndex = nullptr;
  const std::uint8_t* Offsets8 = nullptr;  ///< one of the three, Dimension per sample
  const std::uint16_t* Offsets16 = nullptr;
  const float* OffsetsFloat = nullptr;
  /// Adaptive O-buffers: each sample's level (its offsets have BitsPerAxis + level bits), and
  /// the largest level present. Null: every sample has level 0.
  const std::uint8_t* Levels = nullptr;
  int MaximumLevel = 0;
  /// Classified samples, one record each.
  const SplatSample* Samples = nullptr;
  bool Normals = false; ///< whether the records' normals are set (for shading and disk shape)
  const SplatMaterial* Materials = nullptr;
  int NumberOfMaterials = 0;
  /// The samples of each brick that are not transparent, when known: brick b's are
  /// BrickStarts[b] + VisibleOffsets[k] for k in [BrickStarts[b], VisibleEnds[b]), in the
  /// brick's order (the list of a brick has the brick's own place, so that the classification
  /// writes it in the same pass); a brick without any is transparent. Used with
  /// SkipInvisibleBricks; null: every brick and every sample is visited.
  const std::int64_t* VisibleEnds = nullptr; ///< NumberOfBricks entries
  const std::uint32_t* VisibleOffsets = nullptr;
  /// Maximum intensity projection: per brick, the largest scalar of its samples above their
  /// materials' IntensityFloor (-infinity: none, the brick is left out with
  /// SkipInvisibleBricks). Bricks are then visited from the largest down, and one whose
  /// rectangle's pixels all hold more already is left out with EarlyTermination. Null: every
  /// brick is visited, in visibility order.
  const float* BrickMaximum = nullptr;
};

struct SplatCamera
{
  double WorldToClip[16]; ///< row-major, clip = M (x, y, z, 1)
  bool Parallel = false;
  double Eye[3] = { 0, 0, 0 };
  double Direction[3] = { 0, 0, -1 }; ///< view direction (unit)
  double Light[3] = { 0, 0, 1 };      ///< direction towards the light (unit)
  int Width = 0;
  int Height = 0;
  /// Window depth in [0, 1] of the opaque geometry per pixel (row-major from the bottom), or
  /// null for none.
  const float* Depth = nullptr;
};

struct SplatOptions
{
  bool LookupTableWarping = true;
  bool CullOutsideFrustum = true;
  bool EarlyTermination = true;
  bool SkipInvisibleBricks = true;
  double VolumeFootprint = 0.75; ///< Gaussian sigma = 0.6 x this x the spacing, per axis
  double SurfaceFootprint = 1.0; ///< disk radius in projected cells
  /// Disks of one surface material closer than this many cells along the view (plus their
  /// diameter times the surface's slope, from its normal) are one layer of that surface: a
  /// pixel takes its opacity once (see CompositeDisk).
  double SurfaceLayerThickness = 2.0;
  /// Accumulated opacity at which a pixel counts as opaque: where VTK's FixedPoint ray caster
  /// ends a ray (remaining opacity under 255 / 32768). Frames are 3 % faster than at 0.995,
  /// and the images differ by 57 dB PSNR.
  double OpaqueThreshold = 1.0 - 255.0 / 32768.0;
  /// Maximum intensity projection instead of "over": each pixel shows the sample of the
  /// largest scalar whose cell, projected, covers the pixel's centre and that is in front of
  /// the opaque geometry (equal scalars: the lower material), coloured by its material's
  /// IntensityColors: what a ray caster with nearest-neighbour interpolation shows. The
  /// largest scalar may be one the transfer functions make transparent (as in VTK's ray
  /// casters), so transparent samples are visited too, except those at or below their
  /// material's IntensityFloor; the skips are SplatInput::BrickMaximum's. Surface materials
  /// (no IntensityColors) are not drawn.
  bool MaximumIntensity = false;
};

struct SplatStatistics
{
  std::int64_t Bricks = 0;
  std::int64_t BricksInvisible = 0;
  std::int64_t BricksCulled = 0;
  std::int64_t BricksOccluded = 0;
  std::int64_t RowsSkipped = 0; ///< brick rows outside the strip or behind opaque pixels
  std::int64_t SamplesWarped = 0;
  std::int64_t SamplesSplatted = 0;
  std::int64_t Handovers = 0; ///< rows handed from one strip's thread to another
  /// The pixels a splat can have changed lie in columns [Drawn[0], Drawn[2]] and rows
  /// [Drawn[1], Drawn[3]]: the union of the visited bricks' screen rectangles (their
  /// footprints included); every pixel outside it is transparent. Drawn[2] < Drawn[0]: none.
  int Drawn[4] = { 0, 0, -1, -1 };
};

/**
 * Render into `rgba` (Width x Height x 4 floats, premultiplied, cleared here). Returns false
 * only for an inconsistent input (arrays missing).
 */
bool RenderSplats(const SplatInput& input, const SplatCamera& camera, const SplatOptions& options,
  float* rgba, SplatStatistics* statistics = nullptr);

} // namespace obuffer

#endif
