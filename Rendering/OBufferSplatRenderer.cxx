// SPDX-License-Identifier: BSD-3-Clause
#include "OBufferSplatRenderer.h"

#include "OBufferPrefetch.h"

#include "vtkSMPTools.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>

namespace obuffer
{
namespace
{
using Vec4 = std::array<double, 4>;

/// The functions of the frame's inner loops are compiled twice, for x86-64-v3 (AVX2, FMA) and
/// for the baseline x86-64, and the loader picks the one the CPU runs (GCC's function
/// multiversioning; the callees they inline come in both forms, the others stay baseline):
/// volume frames 6-9 % faster in the rendering benchmark on an AMD EPYC, and the library
/// still runs on any x86-64. The sanitizer build compiles the baseline only, so that between
/// them CI's two builds run both forms on a CPU that has AVX2.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&                          \
  !defined(__SANITIZE_ADDRESS__)
#define OBUFFER_SPLAT_HOT __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define OBUFFER_SPLAT_HOT
#endif
/// For callees of those that GCC would otherwise keep out of line, and so baseline: the
/// Gaussian's pixel loop ran at the baseline's speed when it stopped being inlined (the CT
/// frame 36.6 -> 39.7 ms).
#if defined(__GNUC__)
#define OBUFFER_SPLAT_INLINE __attribute__((always_inline)) inline
#else
#define OBUFFER_SPLAT_INLINE inline
#endif

/// Four floats in one SSE register (GCC/Clang vector extension): a sample's clip coordinates.
/// Per-sample warping adds small table entries to a row origin computed in double, so float
/// loses nothing that matters on screen even for grids far from the world origin.
typedef float Float4 __attribute__((vector_size(16)));
typedef int Int4 __attribute__((vector_size(16)));
inline Float4 ToFloat4(const Vec4& v)
{
  return Float4{ static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
    static_cast<float>(v[3]) };
}

inline Vec4 Add(const Vec4& a, const Vec4& b)
{
  return { a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3] };
}
inline Vec4 Scale(const Vec4& a, double s)
{
  return { a[0] * s, a[1] * s, a[2] * s, a[3] * s };
}

constexpr double Pi = 3.14159265358979323846;
/// The share of a 2D Gaussian's integral in the footprint, the square of +-2 sigma:
/// erf(sqrt 2)^2 = 0.911. Normalized by the full integral, a layer of samples summed to 0.911
/// only, which cost 0.14 dB against FixedPoint and, opaque later, 5 % of the CT frame's time.
const double GaussianMassInFootprint = std::pow(std::erf(std::sqrt(2.0)), 2);

/// exp(-x/2) for x = d^2 / sigma^2 in [0, 4] (the footprint ends at 2 sigma), 0 past it (and
/// for NaN), four lanes: a polynomial of degree 5 (Chebyshev fit, error under 4e-5; the table
/// of 1024 entries it replaced was off by up to 2e-3, and no faster).
inline Float4 CutGaussian(const Float4& x)
{
  Float4 p = Float4{ 0, 0, 0, 0 } - 9.954902607614568e-05f;
  p = p * x + 0.001997907301140755f;
  p = p * x - 0.01965860103952999f;
  p = p * x + 0.12389110187783307f;
  p = p * x - 0.49957308094389286f;
  p = p * x + 0.9999604420232234f;
  return x <= 4.0f ? p : Float4{ 0, 0, 0, 0 };
}

/// exp(-x/2) for x = (first + k - centre)^2 inverse, k in [0, n), into out[0, n rounded up to
/// 4), 0 past 2 sigma, four lanes at a time: a row of a footprint's weights.
inline void GaussianRow(int first, float centre, int n, float inverse, float* out)
{
  for (int k = 0; k < n; k += 4)
  {
    const Int4 lane = Int4{ 0, 1, 2, 3 } + (first + k);
    const Float4 d = __builtin_convertvector(lane, Float4) - centre;
    const Float4 value = CutGaussian(d * d * inverse);
    std::memcpy(out + k, &value, sizeof(value));
  }
}

/// v in all four lanes.
inline Float4 Broadcast(float v)
{
  return Float4{ v, v, v, v };
}

/// The smallest of four floats.
inline float HorizontalMin(const Float4& v)
{
  const Float4 a = __builtin_shufflevector(v, v, 2, 3, 0, 1);
  const Float4 m = v < a ? v : a;
  const Float4 b = __builtin_shufflevector(m, m, 1, 0, 3, 2);
  const Float4 r = m < b ? m : b;
  return r[0];
}

/// The largest of four floats.
inline float HorizontalMax(const Float4& v)
{
  const Float4 a = __builtin_shufflevector(v, v, 2, 3, 0, 1);
  const Float4 m = v > a ? v : a;
  const Float4 b = __builtin_shufflevector(m, m, 1, 0, 3, 2);
  const Float4 r = m > b ? m : b;
  return r[0];
}

/// The x, y and w clip coordinates of a box's eight corners, four to a register.
struct BoxCorners
{
  Float4 Lanes[3][2];
};

/// A visible brick of the current frame.
struct FrameBrick
{
  std::int64_t Index;
  double SortKey;
  int YMin, YMax; // screen rows it may touch
  int XMin, XMax; // and columns
  std::int64_t Corner[3];
};

/// Front-to-back order of the 'edge' cells of one axis of a brick starting at grid index g0,
/// for an eye at grid coordinate e (perspective) or a view direction component d (parallel).
void AxisOrder(std::int64_t g0, int edge, bool parallel, double e, double d, int* order)
{
  if (parallel)
  {
    for (int i = 0; i < edge; ++i)
    {
      order[i] = d >= 0 ? i : edge - 1 - i;
    }
    return;
  }
  // Outward from the eye: by |g0 + i - e|, ties to the lower index. The distances grow both
  // ways from the cell nearest the eye, so merging the two runs sorts them (no allocation,
  // unlike std::stable_sort, and this runs three times per brick and strip).
  const double local = e - static_cast<double>(g0);
  int right = std::max(0, std::min(edge, static_cast<int>(std::ceil(local)))); // first i >= e
  int left = right - 1;
  for (int k = 0; k < edge; ++k)
  {
    if (left < 0)
    {
      order[k] = right++;
    }
    else if (right >= edge)
    {
      order[k] = left--;
    }
    else
    {
      order[k] = local - left <= right - local ? left-- : right++;
    }
  }
}

/// floor and ceil to int without a libm call (x86-64's baseline, SSE2, has no rounding
/// instruction, and these run several times per sample); clamped to +-2e9 first.
template <typename Real>
inline int FloorToInt(Real x)
{
  x = std::max(Real(-2e9), std::min(Real(2e9), x));
  const int i = static_cast<int>(x);
  return i - (x < i);
}
template <typename Real>
inline int CeilToInt(Real x)
{
  x = std::max(Real(-2e9), std::min(Real(2e9), x));
  const int i = static_cast<int>(x);
  return i + (x > i);
}

/// The same for four floats already within the int range (a true lane of a comparison is -1).
inline Int4 FloorToInt4(const Float4& x)
{
  const Int4 i = __builtin_convertvector(x, Int4);
  return i + (x < __builtin_convertvector(i, Float4));
}
inline Int4 CeilToInt4(const Float4& x)
{
  const Int4 i = __builtin_convertvector(x, Int4);
  return i - (x > __builtin_convertvector(i, Float4));
}

/// A splat's footprint in pixels: A dx^2 + 2 B dx dy + C dy^2 <= 1 about its centre.
struct Ellipse
{
  double A = 1.0, B = 0.0, C = 1.0;
};

class Renderer
{
public:
  Renderer(const SplatInput& in, const SplatCamera& cam, const SplatOptions& opt, float* rgba)
    : In(in)
    , Cam(cam)
    , Opt(opt)
    , Image(rgba)
    , Threshold(static_cast<float>(opt.OpaqueThreshold))
  {
    const Grid& g = in.BaseGrid;
    const double* m = cam.WorldToClip;
    this->Origin = { m[0] * g.Origin[0] + m[1] * g.Origin[1] + m[2] * g.Origin[2] + m[3],
      m[4] * g.Origin[0] + m[5] * g.Origin[1] + m[6] * g.Origin[2] + m[7],
      m[8] * g.Origin[0] + m[9] * g.Origin[1] + m[10] * g.Origin[2] + m[11],
      m[12] * g.Origin[0] + m[13] * g.Origin[1] + m[14] * g.Origin[2] + m[15] };
    for (int a = 0; a < 3; ++a)
    {
      this->Step[a] = { m[a] * g.Spacing[a], m[4 + a] * g.Spacing[a], m[8 + a] * g.Spacing[a],
        m[12 + a] * g.Spacing[a] };
    }
    this->StepX = ToFloat4(this->Step[0]);
    for (int a = 0; a < 3; ++a)
    {
      this->StepFloat[a] = ToFloat4(this->Step[a]);
    }
    const double edge = static_cast<double>(g.BrickEdge());
    for (int k = 0; k < 8; ++k)
    {
      Vec4 corner = Scale(this->Step[0], k & 1 ? edge - 0.5 : -0.5);
      Vec4 slab = corner;
      corner = Add(corner, Scale(this->Step[1], k & 2 ? 0.5 : -0.5));
      slab = Add(slab, Scale(this->Step[1], k & 2 ? edge - 0.5 : -0.5));
      if (g.Dimension == 3)
      {
        corner = Add(corner, Scale(this->Step[2], k & 4 ? 0.5 : -0.5));
        slab = Add(slab, Scale(this->Step[2], k & 4 ? 0.5 : -0.5));
      }
      for (int a = 0; a < 3; ++a)
      {
        const int lane = a < 2 ? a : 3; // x, y, w
        this->RowCorners.Lanes[a][k / 4][k % 4] = static_cast<float>(corner[lane]);
        this->SlabCorners.Lanes[a][k / 4][k % 4] = static_cast<float>(slab[lane]);
      }
    }
    // Equation 2's tables: the clip-space displacement of every quantized offset, per axis
    // and per refinement level (adaptive O-buffers quantize a level-L sample with b + L bits).
    if (g.BitsPerAxis > 0)
    {
      const int top = in.Levels ? std::max(0, std::min(MaximumLevel, in.MaximumLevel)) : 0;
      this->Table.resize(static_cast<size_t>(top + 1));
      for (int level = 0; level <= top; ++level)
      {
        const int bits = SampleBits(g.BitsPerAxis, level);
        const int count = 1 << bits;
        for (int a = 0; a < 3; ++a)
        {
          auto& table = this->Table[static_cast<size_t>(level)][a];
          table.resize(static_cast<size_t>(count));
          for (int q = 0; q < count; ++q)
          {
            table[static_cast<size_t>(q)] =
              ToFloat4(Scale(this->Step[a], DequantizeOffset(static_cast<std::uint32_t>(q), bits)));
          }
        }
      }
    }
    // Pixels per world unit at w = 1, along x and y (square pixels assumed: the larger).
    const double sx = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) * 0.5 * cam.Width;
    const double sy = std::sqrt(m[4] * m[4] + m[5] * m[5] + m[6] * m[6]) * 0.5 * cam.Height;
    // Volume samples: a kernel whose integral is the cell's volume to the power 2/3 (the
    // mapper corrects the opacity for the matching length, volume^(1/3)), so the optical depth
    // per unit length is right from every direction, for anisotropic cells too. Surface
    // samples: disks as large as the largest cell edge, which leaves no holes.
    const double volume = g.Spacing[0] * g.Spacing[1] * (g.Dimension == 3 ? g.Spacing[2] : 1.0);
    const double h = std::cbrt(volume);
    const double hmax =
      std::max({ g.Spacing[0], g.Spacing[1], g.Dimension == 3 ? g.Spacing[2] : 0.0 });
    this->CellPixels = static_cast<float>(std::max(sx, sy) * h);
    this->SurfaceCellPixels = std::max(sx, sy) * hmax;
    this->DiskPixels = static_cast<float>(opt.SurfaceFootprint * this->SurfaceCellPixels);
    this->ShapeVolumeFootprint(g, m, cam, 0.6 * opt.VolumeFootprint);
    this->HalfWidth = 0.5f * static_cast<float>(cam.Width);
    this->HalfHeight = 0.5f * static_cast<float>(cam.Height);
    // Surface layers (CompositeDisk): distance along the view is measured by clip w (perspective)
    // or clip z (parallel), both affine in the world position; LayerScale is one cell of it.
    const double* row = cam.Parallel ? m + 8 : m + 12;
    this->LayerScale = hmax * std::sqrt(row[0] * row[0] + row[1] * row[1] + row[2] * row[2]);
    bool surfaces = false;
    for (int k = 0; k < in.NumberOfMaterials; ++k)
    {
      surfaces = surfaces || in.Materials[k].Surface;
      this->SurfacesOnly = this->SurfacesOnly && in.Materials[k].Surface;
    }
    this->VolumesOnly = !surfaces;
    if (surfaces)
    {
      const size_t pixels = static_cast<size_t>(cam.Width) * static_cast<size_t>(cam.Height);
      // Cleared by the strips (RenderStrip); a depth is only read where a material is set.
      this->LayerDepth.reset(new float[pixels]);
      this->LayerMaterial.reset(new std::uint8_t[pixels]);
    }
    const size_t pixels = static_cast<size_t>(cam.Width) * static_cast<size_t>(cam.Height);
    this->PixelOpaque.reset(new std::uint8_t[pixels + 8]); // + the slack AnyOpen reads
    std::fill(this->PixelOpaque.get() + pixels, this->PixelOpaque.get() + pixels + 8, 0);
    for (int a = 0; a < 3; ++a)
    {
      this->EyeGrid[a] = (cam.Eye[a] - g.Origin[a]) / g.Spacing[a];
    }
    // Specular term per material over n.l in ShadeSteps steps: pow per sample costs more than
    // the rest of the sample's setup.
    this->SpecularTable.resize(static_cast<size_t>(std::max(0, in.NumberOfMaterials)));
    for (int k = 0; k < in.NumberOfMaterials; ++k)
    {
      auto& table = this->SpecularTable[static_cast<size_t>(k)];
      for (int q = 0; q <= ShadeSteps; ++q)
      {
        table[static_cast<size_t>(q)] = in.Materials[k].Specular *
          std::pow(static_cast<double>(q) / ShadeSteps, in.Materials[k].SpecularPower);
      }
    }
  }

  Vec4 Clip(const std::int64_t ijk[3]) const
  {
    Vec4 c = this->Origin;
    for (int a = 0; a < 3; ++a)
    {
      c = Add(c, Scale(this->Step[a], static_cast<double>(ijk[a])));
    }
    return c;
  }

  /**
   * The volume samples' footprint at w = 1 (VolumeShape): the image of an ellipsoidal
   * Gaussian whose sigma along each grid axis is `sigmaPerSpacing` times the spacing there,
   * E = J diag(sigma_a^2) J^T with J the pixels per world unit along the image's axes (the
   * clip matrix's x and y rows; E scales with 1/w^2). An isotropic kernel of the cube root of
   * the cell's volume, as before, left the slices of a CT with 1.5 x its in-plane spacing
   * (the cranium) a third of a slice wide, which showed them as rings where a surface crosses
   * them (PSNR against FixedPoint 29.7 dB before, see Benchmarks/HISTORY.md). The weight
   * keeps a layer of samples summing to one: cell^2 over the footprint's integral, with cell^2
   * the image of the cube root of the cell's volume squared, so the mapper's opacity for that
   * length stays right. As separable rows: q = (dx - shear dy)^2 / (E_xx - E_xy^2 / E_yy) +
   * dy^2 / E_yy, shear = E_xy / E_yy, each row a 1D Gaussian centred at sx + shear dy, cut at
   * 2 sigma per factor (GaussianMassInFootprint, as for the isotropic kernel: a shear keeps
   * the mass).
   */
  void ShapeVolumeFootprint(const Grid& g, const double* m, const SplatCamera& cam,
    double sigmaPerSpacing)
  {
    double xx = 0.0, xy = 0.0, yy = 0.0;
    for (int a = 0; a < g.Dimension; ++a)
    {
      const double s = sigmaPerSpacing * g.Spacing[a];
      const double jx = m[a] * 0.5 * cam.Width, jy = m[4 + a] * 0.5 * cam.Height;
      xx += s * s * jx * jx;
      xy += s * s * jx * jy;
      yy += s * s * jy * jy;
    }
    const double det = std::max(1e-300, xx * yy - xy * xy);
    yy = std::max(1e-300, yy);
    const double rowVariance = std::max(1e-300, det / yy); // of dx - shear dy
    VolumeShape& v = this->Volume;
    v.InverseY = static_cast<float>(1.0 / yy);
    v.InverseX = static_cast<float>(1.0 / rowVariance);
    // A shear moving the rows by under 1/1000 pixel across the largest footprint is none.
    v.Shear = std::fabs(xy / yy) * 64.0 < 1e-3 ? 0.0f : static_cast<float>(xy / yy);
    v.HalfRow = static_cast<float>(2.0 * std::sqrt(rowVariance));
    v.RadiusY = static_cast<float>(2.0 * std::sqrt(yy));
    v.RadiusX = v.HalfRow + std::fabs(v.Shear) * v.RadiusY;
    v.SmallestVariance =
      static_cast<float>(0.5 * (xx + yy) - std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy));
    v.Weight = static_cast<float>(std::min(1.0, this->CellPixels * this->CellPixels /
      (2.0 * Pi * std::sqrt(det) * GaussianMassInFootprint)));
  }

  /// Cull, order and bound the bricks of this frame.
  void PrepareBricks(SplatStatistics& stats)
  {
    const Grid& g = this->In.BaseGrid;
    const std::int64_t nb = this->In.NumberOfBricks;
    const int edge = static_cast<int>(g.BrickEdge());
    std::vector<FrameBrick> all(static_cast<size_t>(nb));
    std::vector<char> keep(static_cast<size_t>(nb), 0);
    std::vector<int> reason(static_cast<size_t>(nb), 0); // 1 invisible, 2 culled
    vtkSMPTools::For(0, nb, [&](std::int64_t b0, std::int64_t b1) {
      for (std::int64_t b = b0; b < b1; ++b)
      {
        FrameBrick& fb = all[static_cast<size_t>(b)];
        fb.Index = b;
        const bool invisible = this->Opt.MaximumIntensity
          ? this->In.BrickMaximum && std::isinf(this->In.BrickMaximum[b])
          : this->In.VisibleEnds && this->In.VisibleEnds[b] == this->In.BrickStarts[b];
        if (this->Opt.SkipInvisibleBricks && invisible)
        {
          reason[static_cast<size_t>(b)] = 1;
          continue;
        }
        g.GridPoint(this->In.BrickKeys[b], 0, fb.Corner);
        // The brick's box: its grid points +- half a cell.
        double lo[3], hi[3], center[3];
        for (int a = 0; a < 3; ++a)
        {
          const std::int64_t n = a < g.Dimension ? edge : 1;
          lo[a] = static_cast<double>(fb.Corner[a]) - 0.5;
          hi[a] = static_cast<double>(std::min(fb.Corner[a] + n, g.Dimensions[a])) - 0.5;
          center[a] = g.Origin[a] + 0.5 * (lo[a] + hi[a]) * g.Spacing[a];
        }
        int outside[6] = { 0, 0, 0, 0, 0, 0 };
        bool allInFront = true;
        double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300, wmin = 1e300;
        for (int c = 0; c < 8; ++c)
        {
          Vec4 p = this->Origin;
          for (int a = 0; a < 3; ++a)
          {
            p = Add(p, Scale(this->Step[a], (c >> a) & 1 ? hi[a] : lo[a]));
          }
          outside[0] += p[0] > p[3];
          outside[1] += p[0] < -p[3];
          outside[2] += p[1] > p[3];
          outside[3] += p[1] < -p[3];
          outside[4] += p[2] > p[3];
          outside[5] += p[2] < -p[3];
          if (p[3] <= 1e-12)
          {
            allInFront = false;
            continue;
          }
          const double x = (p[0] / p[3] + 1.0) * 0.5 * this->Cam.Width;
          const double y = (p[1] / p[3] + 1.0) * 0.5 * this->Cam.Height;
          xmin = std::min(xmin, x);
          xmax = std::max(xmax, x);
          ymin = std::min(ymin, y);
          ymax = std::max(ymax, y);
          wmin = std::min(wmin, p[3]);
        }
        if (this->Opt.CullOutsideFrustum)
        {
          bool culled = false;
          for (int k = 0; k < 6; ++k)
          {
            culled = culled || outside[k] == 8;
          }
          if (culled)
          {
            reason[static_cast<size_t>(b)] = 2;
            continue;
          }
        }
        if (allInFront)
        {
          const double margin =
            2.0 * this->Footprint() * this->SurfaceCellPixels / wmin + 2.0;
          fb.YMin = static_cast<int>(std::max(0.0, std::floor(ymin - margin)));
          fb.YMax = static_cast<int>(
            std::min(static_cast<double>(this->Cam.Height - 1), std::ceil(ymax + margin)));
          fb.XMin = static_cast<int>(std::max(0.0, std::floor(xmin - margin)));
          fb.XMax = static_cast<int>(
            std::min(static_cast<double>(this->Cam.Width - 1), std::ceil(xmax + margin)));
        }
        else
        {
          fb.YMin = 0; // crosses the eye plane: anything can happen on screen
          fb.YMax = this->Cam.Height - 1;
          fb.XMin = 0;
          fb.XMax = this->Cam.Width - 1;
        }
        if (fb.YMin > fb.YMax || fb.XMin > fb.XMax)
        {
          reason[static_cast<size_t>(b)] = 2;
          continue;
        }
        double key = 0.0;
        for (int a = 0; a < 3; ++a)
        {
          key += this->Cam.Parallel
            ? center[a] * this->Cam.Direction[a]
            : (center[a] - this->Cam.Eye[a]) * (center[a] - this->Cam.Eye[a]);
        }
        // Maximum intensity projection needs no order; the largest scalars first leave the
        // pixels of bricks of smaller ones full already (Dominated).
        fb.SortKey = this->Opt.MaximumIntensity && this->In.BrickMaximum
          ? -static_cast<double>(this->In.BrickMaximum[b])
          : key;
        keep[static_cast<size_t>(b)] = 1;
      }
    });
    for (std::int64_t b = 0; b < nb; ++b)
    {
      if (keep[static_cast<size_t>(b)])
      {
        this->Bricks.push_back(all[static_cast<size_t>(b)]);
      }
      stats.BricksInvisible += reason[static_cast<size_t>(b)] == 1;
      stats.BricksCulled += reason[static_cast<size_t>(b)] == 2;
    }
    std::stable_sort(this->Bricks.begin(), this->Bricks.end(),
      [](const FrameBrick& a, const FrameBrick& b) { return a.SortKey < b.SortKey; });
    stats.Bricks = nb;
  }

  /// SplatStatistics::Drawn: the union of the frame's bricks' rectangles (PrepareBricks).
  void DrawnRectangle(int drawn[4]) const
  {
    drawn[0] = drawn[1] = INT_MAX;
    drawn[2] = drawn[3] = INT_MIN;
    for (const FrameBrick& fb : this->Bricks)
    {
      drawn[0] = std::min(drawn[0], fb.XMin);
      drawn[1] = std::min(drawn[1], fb.YMin);
      drawn[2] = std::max(drawn[2], fb.XMax);
      drawn[3] = std::max(drawn[3], fb.YMax);
    }
    if (this->Bricks.empty())
    {
      drawn[0] = drawn[1] = 0;
      drawn[2] = drawn[3] = -1;
    }
  }

  double Footprint() const
  {
    return std::max(this->Opt.VolumeFootprint * 1.2, this->Opt.SurfaceFootprint);
  }

  /// Samples of one brick in visibility order, about to be warped together (Warp).
  struct WarpBatch
  {
    static constexpr int Capacity = 64; // whole groups of four (ProjectBatch)
    int Count = 0;
    std::int64_t Sample[Capacity];
    Float4 RowClip[Capacity]; ///< clip coordinates of the sample's row's first grid point
    /// The sample's, from Warp; past Count, finite (zero, or an earlier batch's), so that
    /// ProjectBatch may take all four of a partial group.
    Float4 Clip[Capacity] = {};
    Float4 Screen[Capacity]; ///< and on the screen (ProjectBatch)
    static_assert(Capacity % 4 == 0, "ProjectBatch takes whole groups of four");
  };

  /// A strip's rows and what of them is still open: pixels not yet opaque, in all and per
  /// tile of TileSize x TileSize pixels (rows counted from the strip's first), so that a brick
  /// whose rectangle is opaque already is not visited (early termination by region).
  struct StripState
  {
    WarpBatch Batch;
    int Y0 = 0, Y1 = 0, TilesPerRow = 0;
    std::int64_t Open = 0;
    std::vector<int> TileOpen;
    /// One byte per pixel of the image, set once the pixel is opaque: the test of a small
    /// footprint (AnyOpen) reads this, not the 16-byte pixels.
    std::uint8_t* PixelOpaque = nullptr;
    int Width = 0;
    void Opaque(int px, int py)
    {
      this->PixelOpaque[static_cast<std::int64_t>(py) * this->Width + px] = 1;
      --this->Open;
      --this->TileOpen[static_cast<size_t>(
        ((py - this->Y0) / TileSize) * this->TilesPerRow + px / TileSize)];
    }
    /// All (or, with All false, some) of the strip's tiles within [xmin, xmax] x [ymin, ymax]
    /// (inside the image) are opaque: the pixels there cannot take any more colour.
    template <bool All>
    bool TilesOpaque(int xmin, int xmax, int ymin, int ymax) const
    {
      const int r0 = (std::max(ymin, this->Y0) - this->Y0) / TileSize;
      const int r1 = (std::min(ymax, this->Y1 - 1) - this->Y0) / TileSize;
      for (int r = r0; r <= r1; ++r)
      {
        for (int t = xmin / TileSize; t <= xmax / TileSize; ++t)
        {
          if ((this->TileOpen[static_cast<size_t>(r * this->TilesPerRow + t)] <= 0) != All)
          {
            return !All;
          }
        }
      }
      return All;
    }
  };
  static constexpr int TileSize = 8;

  /// Rows handed over from a busy strip's thread to an idle one (RenderStrip, HandOver), with
  /// their state, to be composited from the frame's brick Next on.
  struct StripHandover
  {
    StripState Strip;
    size_t Next = 0;
  };

  /// Where the strips' threads hand rows over (RenderSplats), so that they finish together
  /// although the strips' bounds come from an estimate that misses early termination: a thread
  /// whose strip is done asks a busy one, which answers at its next brick, when its pixels hold
  /// every brick before it. Each pixel still takes the bricks in the same order, from one thread
  /// at a time, so the image is the same with or without handovers. A thread that waits for an
  /// answer is not busy, so no thread waits for a waiting one.
  class StripExchange
  {
  public:
    explicit StripExchange(int slots)
      : Slots(new Slot[static_cast<size_t>(slots)])
      , Count(slots)
    {
    }
    void Begin(int s)
    {
      std::lock_guard<std::mutex> lock(this->Slots[s].Lock);
      this->Slots[s].Busy = true;
    }
    /// Whether a thread waits for slot s's answer: read before each brick, so cheap.
    bool Asked(int s) const { return this->Slots[s].Waiting.load(std::memory_order_relaxed); }
    /// Answers with `handOver()` (which may give nothing) if still asked.
    template <class HandOver>
    void Answer(int s, HandOver&& handOver)
    {
      this->Respond(s, handOver, true);
    }
    /// Slot s has nothing left: a pending question is answered with nothing, and no other
    /// comes (in one step, or a question asked in between would wait for ever).
    void End(int s)
    {
      this->Respond(s, []() { return StripHandover(); }, false);
    }
    /// Asks the busy slots in turn for rows, for slot s; true with the first rows given.
    bool Take(int s, StripState& strip, size_t& next)
    {
      for (int k = 1; k < this->Count; ++k)
      {
        Slot& slot = this->Slots[(s + k) % this->Count];
        std::unique_lock<std::mutex> lock(slot.Lock);
        if (!slot.Busy || slot.Asked)
        {
          continue;
        }
        slot.Asked = true;
        slot.Waiting.store(true, std::memory_order_relaxed);
        slot.Ready.wait(lock, [&slot]() { return slot.Answered; });
        StripHandover given = std::move(slot.Handover);
        slot.Asked = slot.Answered = false;
        if (given.Strip.Y0 < given.Strip.Y1)
        {
          strip = std::move(given.Strip);
          next = given.Next;
          return true;
        }
      }
      return false;
    }

  private:
    template <class HandOver>
    void Respond(int s, const HandOver& handOver, bool busy)
    {
      Slot& slot = this->Slots[s];
      {
        std::lock_guard<std::mutex> lock(slot.Lock);
        slot.Busy = busy;
        if (!slot.Asked || slot.Answered)
        {
          return;
        }
        slot.Handover = handOver();
        slot.Answered = true;
        slot.Waiting.store(false, std::memory_order_relaxed);
      }
      slot.Ready.notify_all();
    }
    struct Slot
    {
      std::mutex Lock;
      std::condition_variable Ready;
      bool Busy = false, Asked = false, Answered = false; // under Lock
      std::atomic<bool> Waiting{ false };                 // Asked and not Answered
      StripHandover Handover;
    };
    std::unique_ptr<Slot[]> Slots;
    int Count;
  };

  /// Composite every brick that touches rows [y0, y1), then (with an exchange) whatever rows
  /// other strips' threads hand over, until none is left.
  OBUFFER_SPLAT_HOT
  void RenderStrip(int y0, int y1, StripExchange* exchange, int slot, SplatStatistics& stats) const
  {
    const int width = this->Cam.Width;
    // The strip's rows are cleared by its own thread, which then finds them in its cache.
    const std::int64_t p0 = static_cast<std::int64_t>(y0) * width;
    const std::int64_t p1 = static_cast<std::int64_t>(y1) * width;
    std::fill(this->Image + 4 * p0, this->Image + 4 * p1, 0.0f);
    if (this->LayerMaterial)
    {
      std::fill(this->LayerMaterial.get() + p0, this->LayerMaterial.get() + p1, std::uint8_t(0));
    }
    std::fill(this->PixelOpaque.get() + p0, this->PixelOpaque.get() + p1, std::uint8_t(0));
    StripState strip;
    strip.Y0 = y0;
    strip.Y1 = y1;
    strip.Open = static_cast<std::int64_t>(y1 - y0) * width;
    strip.TilesPerRow = (width + TileSize - 1) / TileSize;
    const int tileRows = (y1 - y0 + TileSize - 1) / TileSize;
    strip.TileOpen.resize(static_cast<size_t>(tileRows) * strip.TilesPerRow);
    for (int r = 0; r < tileRows; ++r)
    {
      const int rows = std::min(TileSize, y1 - y0 - r * TileSize);
      for (int t = 0; t < strip.TilesPerRow; ++t)
      {
        strip.TileOpen[static_cast<size_t>(r * strip.TilesPerRow + t)] =
          rows * std::min(TileSize, width - t * TileSize);
      }
    }
    strip.PixelOpaque = this->PixelOpaque.get();
    strip.Width = width;
    size_t first = 0;
    std::vector<std::int64_t> rowStart;
    for (;;)
    {
      if (exchange)
      {
        exchange->Begin(slot);
      }
      for (size_t k = first; k < this->Bricks.size(); ++k)
      {
        if (exchange && exchange->Asked(slot))
        {
          exchange->Answer(slot, [&]() { return this->HandOver(k, strip); });
        }
        const FrameBrick& fb = this->Bricks[k];
        if (fb.YMax < strip.Y0 || fb.YMin >= strip.Y1)
        {
          continue;
        }
        const bool occluded = this->Opt.MaximumIntensity
          ? this->In.BrickMaximum && this->Dominated(fb, strip.Y0, strip.Y1)
          : strip.Open <= 0 || strip.TilesOpaque<true>(fb.XMin, fb.XMax, fb.YMin, fb.YMax);
        if (this->Opt.EarlyTermination && occluded)
        {
          ++stats.BricksOccluded;
          continue;
        }
        this->RenderBrick(fb, strip.Y0, strip.Y1, rowStart, strip, stats);
      }
      if (exchange)
      {
        exchange->End(slot);
      }
      // Each row is resolved once, by the thread that composited its last brick.
      if (this->Opt.MaximumIntensity)
      {
        this->ResolveMaximum(static_cast<std::int64_t>(strip.Y0) * width,
          static_cast<std::int64_t>(strip.Y1) * width);
      }
      if (!exchange || !exchange->Take(slot, strip, first))
      {
        return;
      }
      ++stats.Handovers;
    }
  }

  /// The estimated work of each row in [y0, y1) from the frame's brick `first` on: each
  /// brick's samples, plus its own traversal, spread evenly over its rows.
  std::vector<double> RowWork(size_t first, int y0, int y1) const
  {
    std::vector<double> work(static_cast<size_t>(y1 - y0) + 1, 0.0);
    for (size_t k = first; k < this->Bricks.size(); ++k)
    {
      const FrameBrick& fb = this->Bricks[k];
      const int r0 = std::max(fb.YMin, y0), r1 = std::min(fb.YMax, y1 - 1);
      if (r0 > r1)
      {
        continue;
      }
      const double n =
        static_cast<double>(this->In.BrickStarts[fb.Index + 1] - this->In.BrickStarts[fb.Index]);
      const double perRow = (n + 64.0) / (fb.YMax - fb.YMin + 1);
      work[static_cast<size_t>(r0 - y0)] += perRow;
      work[static_cast<size_t>(r1 + 1 - y0)] -= perRow;
    }
    double running = 0.0;
    for (double& row : work)
    {
      running += row;
      row = running;
    }
    work.pop_back();
    return work;
  }

  /// The rows of `strip` to hand over before its brick `next`: the lower tile rows holding
  /// about half of its remaining work (RowWork of the remaining bricks, times the share of
  /// the tile row still open), with their state; the strip keeps the rest. None (an empty
  /// strip) when too little work is left to pay for it.
  StripHandover HandOver(size_t next, StripState& strip) const
  {
    StripHandover out;
    const int tileRows = (strip.Y1 - strip.Y0 + TileSize - 1) / TileSize;
    if (tileRows < 2 || strip.Open <= 0)
    {
      return out;
    }
    const std::vector<double> rowWork = this->RowWork(next, strip.Y0, strip.Y1);
    std::vector<double> tileWork(static_cast<size_t>(tileRows), 0.0);
    double total = 0.0;
    for (int y = 0; y < strip.Y1 - strip.Y0; ++y)
    {
      tileWork[static_cast<size_t>(y / TileSize)] += rowWork[static_cast<size_t>(y)];
    }
    for (int r = 0; r < tileRows; ++r)
    {
      std::int64_t open = 0;
      for (int t = 0; t < strip.TilesPerRow; ++t)
      {
        open += strip.TileOpen[static_cast<size_t>(r * strip.TilesPerRow + t)];
      }
      const int rows = std::min(TileSize, strip.Y1 - strip.Y0 - r * TileSize);
      tileWork[static_cast<size_t>(r)] *= static_cast<double>(open) / (rows * strip.Width);
      total += tileWork[static_cast<size_t>(r)];
    }
    if (total < MinimumHandover)
    {
      return out;
    }
    int keep = 0;
    for (double done = 0.0; keep < tileRows && done < 0.5 * total; ++keep)
    {
      done += tileWork[static_cast<size_t>(keep)];
    }
    keep = std::max(1, std::min(tileRows - 1, keep));
    out.Next = next;
    out.Strip.Y0 = strip.Y0 + keep * TileSize;
    out.Strip.Y1 = strip.Y1;
    out.Strip.TilesPerRow = strip.TilesPerRow;
    out.Strip.PixelOpaque = strip.PixelOpaque;
    out.Strip.Width = strip.Width;
    out.Strip.TileOpen.assign(strip.TileOpen.begin() + keep * strip.TilesPerRow,
      strip.TileOpen.begin() + tileRows * strip.TilesPerRow);
    for (const int open : out.Strip.TileOpen)
    {
      out.Strip.Open += open;
    }
    strip.Y1 = out.Strip.Y0;
    strip.Open -= out.Strip.Open;
    strip.TileOpen.resize(static_cast<size_t>(keep) * strip.TilesPerRow);
    return out;
  }
  /// Remaining work (samples, as HandOver counts them) below which a strip keeps its rows: a
  /// handover costs the wait for the next brick and the bricks then warped by both threads.
  static constexpr double MinimumHandover = 4096.0;

  void RenderBrick(const FrameBrick& fb, int y0, int y1, std::vector<std::int64_t>& rowStart,
    StripState& strip, SplatStatistics& stats) const
  {
    // Maximum intensity projection takes transparent samples too, but those above the floor
    // only (MayShow).
    if (this->Opt.MaximumIntensity)
    {
      this->RenderBrickSamples<false>(fb, y0, y1, rowStart, strip, stats, true);
      return;
    }
    // A brick whose samples are all visible is walked directly, not through its list.
    const std::int64_t b = fb.Index;
    const bool allVisible =
      this->In.VisibleEnds && this->In.VisibleEnds[b] == this->In.BrickStarts[b + 1];
    if (this->Opt.SkipInvisibleBricks && this->In.VisibleEnds && !allVisible)
    {
      this->RenderBrickSamples<true>(fb, y0, y1, rowStart, strip, stats, false);
    }
    else
    {
      this->RenderBrickSamples<false>(fb, y0, y1, rowStart, strip, stats, !allVisible);
    }
  }

  /// The samples of a brick in visibility order: all of them, or (Listed) only those the
  /// transfer functions leave visible, through the brick's list of visible samples;
  /// `transparent`: whether some of the samples walked may be transparent (each is then
  /// tested and left out).
  template <bool Listed>
  void RenderBrickSamples(const FrameBrick& fb, int y0, int y1,
    std::vector<std::int64_t>& rowStart, StripState& strip, SplatStatistics& stats,
    bool transparent) const
  {
    const Grid& g = this->In.BaseGrid;
    const int edge = static_cast<int>(g.BrickEdge());
    const int shift = g.BrickShift();
    const int rows = g.Dimension == 3 ? edge * edge : edge;
    // Positions [begin, end) of the brick's samples, or of its entries in the visible list
    // (which has the brick's own place, SplatInput::VisibleEnds).
    const std::int64_t begin = this->In.BrickStarts[fb.Index];
    const std::int64_t end =
      Listed ? this->In.VisibleEnds[fb.Index] : this->In.BrickStarts[fb.Index + 1];
    auto sample = [&](std::int64_t position) -> std::int64_t {
      return Listed ? begin + this->In.VisibleOffsets[position] : position;
    };
    // Row table of the brick: samples are sorted by local index, x fastest. The walk below
    // visits the records slab by slab, forwards or backwards, which the hardware prefetcher
    // does not follow: each is asked for as it is counted. (Asking for a brick's whole range
    // at once, up to 64 KB, stalled on the outstanding misses: paired, this is 0.4-2.8 %
    // faster in cases 1 and 2, and 2.6 % in case 6, where a listed brick leaves 90 % of its
    // range unread.)
    rowStart.assign(static_cast<size_t>(rows + 1), 0);
    for (std::int64_t k = begin; k < end; ++k)
    {
      const std::int64_t i = sample(k);
      Prefetch(this->In.Samples + i);
      ++rowStart[static_cast<size_t>((this->In.LocalIndex[i] >> shift) + 1)];
    }
    for (int r = 0; r < rows; ++r)
    {
      rowStart[static_cast<size_t>(r + 1)] += rowStart[static_cast<size_t>(r)];
    }
    int order[3][64];
    for (int a = 0; a < 3; ++a)
    {
      const int n = a < g.Dimension ? edge : 1;
      AxisOrder(fb.Corner[a], n, this->Cam.Parallel, this->EyeGrid[a], this->Cam.Direction[a],
        order[a]);
    }
    const Vec4 start = this->Clip(fb.Corner);
    const int nz = g.Dimension == 3 ? edge : 1;
    const double ex = this->Cam.Parallel ? (this->Cam.Direction[0] >= 0 ? -1e300 : 1e300)
                                         : this->EyeGrid[0] - static_cast<double>(fb.Corner[0]);
    auto column = [&](std::int64_t position) {
      return static_cast<double>(this->In.LocalIndex[sample(position)] & (edge - 1));
    };
    // Rows wholly on one side of the eye's x are walked in one direction.
    const bool ascending = ex <= 0.0, descending = ex >= edge - 1;
    // Testing the box of a row or a slab pays where it can fail: in a brick that crosses the
    // strip's edge or whose rectangle is partly opaque already.
    const bool straddles = fb.YMin < y0 || fb.YMax >= y1;
    std::int64_t warped = 0, splatted = 0;
    // Samples are warped a batch at a time (Warp), then splatted in the same order; returns
    // true when the strip is opaque.
    WarpBatch& batch = strip.Batch;
    batch.Count = 0;
    auto flush = [&]() {
      this->Warp(fb, batch);
      const int n = batch.Count;
      batch.Count = 0;
      for (int j = 0; j < n; ++j)
      {
        ++warped;
        splatted += this->Opt.MaximumIntensity
          ? this->SplatMaximum(batch.Sample[j], batch.Clip[j], batch.Screen[j], y0, y1)
          : this->Splat(batch.Sample[j], batch.Clip[j], batch.Screen[j], y0, y1, strip);
        if (this->Opt.EarlyTermination && strip.Open <= 0)
        {
          return true;
        }
      }
      return false;
    };
    for (int zi = 0; zi < nz; ++zi)
    {
      const int z = order[2][zi];
      const bool testBoxes = straddles ||
        (this->Opt.EarlyTermination &&
          strip.TilesOpaque<false>(fb.XMin, fb.XMax, fb.YMin, fb.YMax));
      if (testBoxes && g.Dimension == 3)
      {
        const size_t slab = static_cast<size_t>(edge * z);
        if (rowStart[slab + edge] - rowStart[slab] >= BoxTestSamples &&
          !this->BoxMayShow(ToFloat4(Add(start, Scale(this->Step[2], z))), this->SlabCorners, y0,
            y1, strip))
        {
          for (int y = 0; y < edge; ++y)
          {
            stats.RowsSkipped += rowStart[slab + y + 1] > rowStart[slab + y];
          }
          continue;
        }
      }
      for (int yi = 0; yi < edge; ++yi)
      {
        const int y = order[1][yi];
        const int row = y + (g.Dimension == 3 ? edge * z : 0);
        const std::int64_t r0 = begin + rowStart[static_cast<size_t>(row)];
        const std::int64_t r1 = begin + rowStart[static_cast<size_t>(row + 1)];
        if (r0 == r1)
        {
          continue;
        }
        // The clip coordinates of the row's first cell: a sample adds x steps and its offsets.
        Vec4 rowClip = Add(start, Scale(this->Step[1], y));
        if (g.Dimension == 3)
        {
          rowClip = Add(rowClip, Scale(this->Step[2], z));
        }
        const Float4 rowClipFloat = ToFloat4(rowClip);
        if (testBoxes && r1 - r0 >= BoxTestSamples &&
          !this->BoxMayShow(rowClipFloat, this->RowCorners, y0, y1, strip))
        {
          ++stats.RowsSkipped;
          continue;
        }
        // Adds the k-th entry to the batch; true when a full batch made the strip opaque.
        auto enqueue = [&](std::int64_t k) {
          const std::int64_t i = sample(k);
          if (transparent && !this->MayShow(this->In.Samples[i]))
          {
            return false;
          }
          batch.Sample[batch.Count] = i;
          batch.RowClip[batch.Count] = rowClipFloat;
          return ++batch.Count == WarpBatch::Capacity && flush();
        };
        bool done = false;
        if (ascending)
        {
          for (std::int64_t k = r0; k < r1 && !done; ++k)
          {
            done = enqueue(k);
          }
        }
        else if (descending)
        {
          for (std::int64_t k = r1 - 1; k >= r0 && !done; --k)
          {
            done = enqueue(k);
          }
        }
        else
        {
          // Along x: outward from the eye; cells of one row are sorted by x, so split the row
          // where the eye is and walk both halves.
          std::int64_t split = r0;
          while (split < r1 && column(split) < ex)
          {
            ++split;
          }
          std::int64_t left = split - 1, right = split;
          while ((left >= r0 || right < r1) && !done)
          {
            std::int64_t k;
            if (left < r0)
            {
              k = right++;
            }
            else if (right >= r1)
            {
              k = left--;
            }
            else
            {
              k = ex - column(left) <= column(right) - ex ? left-- : right++;
            }
            done = enqueue(k);
          }
        }
        if (done)
        {
          stats.SamplesWarped += warped;
          stats.SamplesSplatted += splatted;
          return;
        }
      }
      // A slab's samples are splatted before the next slab's rows are tested against the
      // strip's opaque tiles.
      if (batch.Count > 0 && flush())
      {
        break;
      }
    }
    stats.SamplesWarped += warped;
    stats.SamplesSplatted += splatted;
  }

  /// Whether the samples of a brick's row or slab of cells, whose first grid point has clip
  /// coordinates `origin`, can touch a pixel of the strip that is not opaque: the box of its
  /// cells is projected through its corners and grown by the largest footprint there, then
  /// tested against the opaque tiles and, where some are still open, against the pixels (a
  /// row in front of a partly opaque tile: 12 % fewer samples warped, 5-6 % faster frames in
  /// cases 1 and 2). Conservative: a box that crosses the eye plane may always show. The
  /// corners are projected four at a time (PixelLanes; one scalar division per corner made
  /// this test a third of its cost; paired, 3.4 % faster frames in case 2).
  OBUFFER_SPLAT_HOT
  bool BoxMayShow(const Float4& origin, const BoxCorners& corners, int y0, int y1,
    const StripState& strip) const
  {
    const Float4 ox = Broadcast(origin[0]), oy = Broadcast(origin[1]), ow = Broadcast(origin[3]);
    const Float4 w0 = ow + corners.Lanes[2][0], w1 = ow + corners.Lanes[2][1];
    const Int4 front = (w0 > 1e-6f) & (w1 > 1e-6f);
    if (!(front[0] & front[1] & front[2] & front[3]))
    {
      return true;
    }
    Float4 px0, py0, px1, py1; // the pixels of corners 0-3 and 4-7
    this->PixelLanes(ox + corners.Lanes[0][0], oy + corners.Lanes[1][0], 1.0f / w0, px0, py0);
    this->PixelLanes(ox + corners.Lanes[0][1], oy + corners.Lanes[1][1], 1.0f / w1, px1, py1);
    const float xmin = HorizontalMin(px0 < px1 ? px0 : px1);
    const float xmax = HorizontalMax(px0 > px1 ? px0 : px1);
    const float ymin = HorizontalMin(py0 < py1 ? py0 : py1);
    const float ymax = HorizontalMax(py0 > py1 ? py0 : py1);
    const float wmin = HorizontalMin(w0 < w1 ? w0 : w1);
    const float margin = this->MaximumRadius(1.0f / wmin) + 1.0f;
    const int xa = std::max(0, FloorToInt(xmin - margin));
    const int xb = std::min(this->Cam.Width - 1, CeilToInt(xmax + margin));
    const int ya = std::max(y0, FloorToInt(ymin - margin));
    const int yb = std::min(y1 - 1, CeilToInt(ymax + margin));
    if (xa > xb || ya > yb)
    {
      return false;
    }
    if (!this->Opt.EarlyTermination)
    {
      return true;
    }
    if (strip.TilesOpaque<true>(xa, xb, ya, yb))
    {
      return false;
    }
    return this->AnyFlagOpen(xa, xb, ya, yb);
  }

  /// Whether a pixel of the rectangle is not yet marked opaque. A row's flags are read 8 at a
  /// time (PixelOpaque has 8 bytes of slack); a word of them is closed when each of its n bytes
  /// is 1. The mask's first n bytes in memory are 0xff, on any byte order.
  bool AnyFlagOpen(int px0, int px1, int py0, int py1) const
  {
    constexpr std::uint64_t AllOpaque = 0x0101010101010101ull;
    const int width = this->Cam.Width;
    const int n = px1 - px0 + 1;
    static const std::uint8_t ones[16] = { 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff };
    const std::uint8_t* opaque =
      this->PixelOpaque.get() + static_cast<std::int64_t>(py0) * width + px0;
    std::uint64_t mask, flags;
    if (n <= 8)
    {
      // Most footprints: one load a row, without the word loop below (one loop for all
      // widths, with a zero-trip word loop here, made frames 2 % slower, paired, in cases 1-2).
      std::memcpy(&mask, ones + 8 - n, sizeof(mask));
      const std::uint64_t closed = mask & AllOpaque;
      for (int py = py0; py <= py1; ++py, opaque += width)
      {
        std::memcpy(&flags, opaque, sizeof(flags));
        if ((flags & mask) != closed)
        {
          return true;
        }
      }
      return false;
    }
    std::memcpy(&mask, ones + 8 - (n & 7), sizeof(mask));
    const std::uint64_t closed = mask & AllOpaque;
    for (int py = py0; py <= py1; ++py, opaque += width)
    {
      int k = 0;
      for (; k + 8 <= n; k += 8)
      {
        std::memcpy(&flags, opaque + k, sizeof(flags));
        if (flags != AllOpaque)
        {
          return true;
        }
      }
      std::memcpy(&flags, opaque + k, sizeof(flags));
      if ((flags & mask) != closed)
      {
        return true;
      }
    }
    return false;
  }

  /// Footprint radii in pixels at 1/w = inv: a surface disk, and the half box of a volume
  /// sample's Gaussian (cut at 2 sigma, at least one pixel: sigma held at half a pixel, at
  /// most 31: the pixel loop's rows are 64 long).
  float DiskRadius(float inv) const { return std::max(0.5f, this->DiskPixels * inv); }
  static float GaussianRadius(float r) { return std::min(31.0f, std::max(1.0f, r)); }

  /// The largest footprint radius (pixels) of any sample at 1/w = inv.
  float MaximumRadius(float inv) const
  {
    // A cell's image (maximum intensity projection) reaches half its diagonal from the
    // sample, under 0.9 x SurfaceCellPixels.
    const float cell = this->Opt.MaximumIntensity
      ? static_cast<float>(this->SurfaceCellPixels) * inv
      : 0.0f;
    return std::max({ this->DiskRadius(inv), cell,
      GaussianRadius(std::max(this->Volume.RadiusX, this->Volume.RadiusY) * inv) });
  }

  /// Warp a batch of samples of brick `fb` to clip coordinates and the screen. The samples
  /// are independent, so the loads, table lookups and sums of one overlap those of the next.
  OBUFFER_SPLAT_HOT
  void Warp(const FrameBrick& fb, WarpBatch& batch) const
  {
    const Grid& g = this->In.BaseGrid;
    const int d = g.Dimension;
    const int mask = static_cast<int>(g.BrickEdge() - 1);
    const int shift = g.BrickShift();
    if (this->Opt.LookupTableWarping && g.BitsPerAxis > 0)
    {
      // The axis count and offset type fixed at compile time: no loop or branch per offset
      // (paired with the projection four at a time: 6 % faster frames in case 1).
      if (d == 3)
      {
        this->In.Offsets8 ? this->WarpByTables<3>(this->In.Offsets8, mask, batch)
                          : this->WarpByTables<3>(this->In.Offsets16, mask, batch);
      }
      else
      {
        this->In.Offsets8 ? this->WarpByTables<2>(this->In.Offsets8, mask, batch)
                          : this->WarpByTables<2>(this->In.Offsets16, mask, batch);
      }
      this->ProjectBatch(batch);
      return;
    }
    // The full transform: decode the world position, multiply by the matrix.
    const double* m = this->Cam.WorldToClip;
    for (int j = 0; j < batch.Count; ++j)
    {
      const std::int64_t i = batch.Sample[j];
      const int index = this->In.LocalIndex[i];
      const std::int64_t local[3] = { index & mask, (index >> shift) & mask,
        d == 3 ? index >> (2 * shift) : 0 };
      double world[3];
      for (int a = 0; a < 3; ++a)
      {
        double o = 0.0;
        if (a < d)
        {
          if (this->In.OffsetsFloat)
          {
            o = this->In.OffsetsFloat[d * i + a];
          }
          else
          {
            const std::uint32_t q = this->In.Offsets8 ? this->In.Offsets8[d * i + a]
                                                      : this->In.Offsets16[d * i + a];
            o = DequantizeOffset(
              q, SampleBits(g.BitsPerAxis, this->In.Levels ? this->In.Levels[i] : 0));
          }
        }
        world[a] = g.Origin[a] + (static_cast<double>(fb.Corner[a] + local[a]) + o) * g.Spacing[a];
      }
      Float4 c;
      for (int r = 0; r < 4; ++r)
      {
        c[r] = static_cast<float>(
          m[4 * r] * world[0] + m[4 * r + 1] * world[1] + m[4 * r + 2] * world[2] + m[4 * r + 3]);
      }
      batch.Clip[j] = c;
    }
    this->ProjectBatch(batch);
  }

  /// Equation 2: start + x xincr + y yincr + z zincr + table[u] + table[v] + table[w], the
  /// row's start and its y, z increments summed already (WarpBatch::RowClip).
  template <int D, typename Offset>
  void WarpByTables(const Offset* offsets, int mask, WarpBatch& batch) const
  {
    for (int j = 0; j < batch.Count; ++j)
    {
      const std::int64_t i = batch.Sample[j];
      const int x = this->In.LocalIndex[i] & mask;
      Float4 c = batch.RowClip[j] + this->StepX * static_cast<float>(x);
      const auto& tables = this->Table[this->In.Levels ? this->In.Levels[i] : 0];
      const Offset* q = offsets + D * i;
      for (int a = 0; a < D; ++a)
      {
        c += tables[a][q[a]];
      }
      batch.Clip[j] = c;
    }
  }

  /// The screen coordinates of the batch's clip coordinates: pixel x and y, window depth and
  /// 1/w, where 1/w = -1 for a sample behind the eye, before the near plane or beyond the far
  /// plane. Four samples at a time, transposed so that one division serves four (a scalar
  /// division per sample stalled the warp, a sixth of its time); a partial last group is
  /// taken whole (WarpBatch::Clip).
  void ProjectBatch(WarpBatch& batch) const
  {
    const Float4 one = Broadcast(1.0f);
    for (int j = 0; j < batch.Count; j += 4)
    {
      const Float4* c = batch.Clip + j;
      const Float4 lo01 = __builtin_shufflevector(c[0], c[1], 0, 4, 1, 5);
      const Float4 hi01 = __builtin_shufflevector(c[0], c[1], 2, 6, 3, 7);
      const Float4 lo23 = __builtin_shufflevector(c[2], c[3], 0, 4, 1, 5);
      const Float4 hi23 = __builtin_shufflevector(c[2], c[3], 2, 6, 3, 7);
      const Float4 x = __builtin_shufflevector(lo01, lo23, 0, 1, 4, 5);
      const Float4 y = __builtin_shufflevector(lo01, lo23, 2, 3, 6, 7);
      const Float4 z = __builtin_shufflevector(hi01, hi23, 0, 1, 4, 5);
      const Float4 w = __builtin_shufflevector(hi01, hi23, 2, 3, 6, 7);
      const Int4 inside = (w > 1e-12f) & (z >= -w) & (z <= w);
      const Float4 inv = one / (inside ? w : one);
      Float4 sx, sy;
      this->PixelLanes(x, y, inv, sx, sy);
      const Float4 sz = (z * inv + 1.0f) * 0.5f;
      const Float4 sw = inside ? inv : -one;
      const Float4 xy01 = __builtin_shufflevector(sx, sy, 0, 4, 1, 5);
      const Float4 zw01 = __builtin_shufflevector(sz, sw, 0, 4, 1, 5);
      const Float4 xy23 = __builtin_shufflevector(sx, sy, 2, 6, 3, 7);
      const Float4 zw23 = __builtin_shufflevector(sz, sw, 2, 6, 3, 7);
      Float4* screen = batch.Screen + j;
      screen[0] = __builtin_shufflevector(xy01, zw01, 0, 1, 4, 5);
      screen[1] = __builtin_shufflevector(xy01, zw01, 2, 3, 6, 7);
      screen[2] = __builtin_shufflevector(xy23, zw23, 0, 1, 4, 5);
      screen[3] = __builtin_shufflevector(xy23, zw23, 2, 3, 6, 7);
    }
  }

  /// Pixel coordinates (centres at integers) of four points' clip x and y at 1/w = inv.
  void PixelLanes(const Float4& x, const Float4& y, const Float4& inv, Float4& px,
    Float4& py) const
  {
    px = (x * inv + 1.0f) * this->HalfWidth - 0.5f;
    py = (y * inv + 1.0f) * this->HalfHeight - 0.5f;
  }

  /// The pixels {px0, py0, px1, py1} within `radius` of (sx, sy) along each axis, clipped
  /// to the image's columns and the rows [y0, y1): the ceil of the low ends and the floor of
  /// the high ends, all four in one register (this runs for every sample warped). The
  /// coordinates are first clamped to one pixel outside the clip rectangle, which changes no
  /// result and keeps the conversion to int in range.
  Int4 FootprintBox(float sx, float sy, float rx, float ry, int y0, int y1) const
  {
    const float w = static_cast<float>(this->Cam.Width);
    const Float4 lo = { -1.0f, static_cast<float>(y0) - 1.0f, -1.0f,
      static_cast<float>(y0) - 1.0f };
    const Float4 hi = { w, static_cast<float>(y1), w, static_cast<float>(y1) };
    Float4 v = Float4{ sx, sy, sx, sy } + Float4{ -rx, -ry, rx, ry };
    v = v < lo ? lo : v;
    v = v > hi ? hi : v;
    Int4 box = __builtin_shufflevector(CeilToInt4(v), FloorToInt4(v), 0, 1, 6, 7);
    const Int4 first = { 0, y0, INT_MIN, INT_MIN };                      // the low ends' max
    const Int4 last = { INT_MAX, INT_MAX, this->Cam.Width - 1, y1 - 1 }; // the high ends' min
    box = box < first ? first : box;
    return box > last ? last : box;
  }

  /// Composite the footprint of sample i, warped to clip coordinates c and the screen
  /// (ProjectBatch), into rows [y0, y1); returns whether anything was drawn.
  OBUFFER_SPLAT_HOT
  bool Splat(
    std::int64_t i, const Float4& c, const Float4& screen, int y0, int y1, StripState& strip) const
  {
    const float inv = screen[3];
    if (!(inv > 0.0f))
    {
      return false; // behind the eye, before the near plane or beyond the far plane
    }
    const float sx = screen[0], sy = screen[1], depth = screen[2];
    // With surfaces only or volumes only, the footprint does not depend on the sample's
    // record, which the samples that the occlusion test below rejects then leave unread: most
    // of an opaque surface's, and half of the CT's in case 1 (paired, 1.6-2.0 % faster frames).
    bool surface = this->SurfacesOnly;
    float rx, ry;
    GaussianRows rows;
    if (!this->SurfacesOnly && !this->VolumesOnly)
    {
      surface = this->In.Materials[this->In.Samples[i].Material].Surface;
    }
    if (surface)
    {
      rx = ry = this->DiskRadius(inv);
    }
    else if (this->Volume.SmallestVariance * (inv * inv) >= 0.25f)
    {
      // Every sigma of the footprint at least half a pixel: its shape (ShapeVolumeFootprint).
      const VolumeShape& v = this->Volume;
      const float w2 = c[3] * c[3];
      rx = GaussianRadius(v.RadiusX * inv);
      ry = GaussianRadius(v.RadiusY * inv);
      rows = { v.InverseX * w2, v.InverseY * w2, v.Shear, v.HalfRow * inv, v.Weight };
    }
    else
    {
      // Smaller: sigma held at half a pixel, round (the image cannot show a finer shape), the
      // weight still cell^2 over the footprint's integral.
      const float cell = this->CellPixels * inv;
      rx = ry = 1.0f;
      rows = { 4.0f, 4.0f, 0.0f, 1.0f, std::min(1.0f, cell * cell * this->HeldSigmaWeight) };
    }
    const Int4 box = this->FootprintBox(sx, sy, rx, ry, y0, y1);
    const int px0 = box[0], py0 = box[1], px1 = box[2], py1 = box[3];
    if (py0 > py1 || px0 > px1)
    {
      return false;
    }
    // A footprint over pixels that are all opaque or behind the opaque geometry already adds
    // nothing: leave before the colour, shading, shape or weights are worked out. Most samples
    // of an opaque surface are such (several fall on each pixel), and half of those of the
    // rendering benchmark's CT (case 1: 6 % faster frames with this test). Up to 64 pixels
    // for disks too (they had 16: paired, 11 % faster frames in case 2 and 6 % in case 3,
    // whose disks cover about 28 pixels; 144 was 1-2 % slower than 64, 36 the same).
    if ((px1 - px0 + 1) * (py1 - py0 + 1) <= 64 &&
      !(this->Cam.Depth ? this->AnyOpen<true>(px0, px1, py0, py1, depth)
                        : this->AnyOpen<false>(px0, px1, py0, py1, depth)))
    {
      return false;
    }
    const SplatSample& record = this->In.Samples[i];
    const float alpha = record.Opacity;
    const int m = record.Material;
    const SplatMaterial& mat = this->In.Materials[m];
    const float scale = 1.0f / SplatSample::NormalScale;
    const float normal[3] = { record.Normal[0] * scale, record.Normal[1] * scale,
      record.Normal[2] * scale };
    // The colour as (r, g, b, 1), so that "over" updates colour and opacity in one vector
    // operation; shaded by the headlight when asked (two-sided, as volume shading is). Worked
    // out when a pixel first takes it: a disk of a translucent surface often falls on pixels
    // its own surface has covered already.
    Float4 rgb1;
    bool shaded = false;
    auto colour = [&]() -> const Float4& {
      if (shaded)
      {
        return rgb1;
      }
      shaded = true;
      rgb1 = Float4{ record.Color[0] * (1.0f / 255.0f), record.Color[1] * (1.0f / 255.0f),
        record.Color[2] * (1.0f / 255.0f), 1.0f };
      if (mat.Shade && this->In.Normals)
      {
        const float* n = normal;
        const double ndl = std::fabs(n[0] * this->Cam.Light[0] + n[1] * this->Cam.Light[1] +
          n[2] * this->Cam.Light[2]);
        const double diffuse = mat.Ambient + mat.Diffuse * ndl;
        const size_t step = static_cast<size_t>(std::min(1.0, ndl) * ShadeSteps + 0.5);
        const double specular = this->SpecularTable[static_cast<size_t>(m)][step];
        for (int k = 0; k < 3; ++k)
        {
          rgb1[k] = static_cast<float>(std::min(1.0, rgb1[k] * diffuse + specular));
        }
      }
      return rgb1;
    };
    if (mat.Surface)
    {
      // |cos| of the angle between the surface and the view (clamped at 76 degrees; no
      // normal: face-on), for the two uses below.
      const float* n = this->In.Normals ? normal : nullptr;
      const double cosine = n ? std::max(0.25, std::fabs(n[0] * this->Cam.Direction[0] +
                                  n[1] * this->Cam.Direction[1] + n[2] * this->Cam.Direction[2]))
                              : 1.0;
      // Overlapping disks of one surface differ in depth by up to their diameter times the
      // slope of the surface against the view.
      const double thickness = this->Opt.SurfaceLayerThickness +
        2.0 * this->Opt.SurfaceFootprint * std::sqrt(1.0 - cosine * cosine) / cosine;
      // The disk lies in the surface's tangent plane, so it projects to an ellipse whose minor
      // axis, along the normal's image, is cos(angle to the view) times the radius: at a
      // silhouette the splats do not spill past the surface's outline.
      Ellipse e;
      const double radius = rx; // a disk's: rx = ry
      e.A = e.C = 1.0 / (radius * radius);
      if (n && radius > 1.5) // a splat of a pixel or two has no shape to speak of
      {
        const double* w = this->Cam.WorldToClip;
        const double ex = (w[0] * n[0] + w[1] * n[1] + w[2] * n[2]) * this->Cam.Width;
        const double ey = (w[4] * n[0] + w[5] * n[1] + w[6] * n[2]) * this->Cam.Height;
        const double length = std::sqrt(ex * ex + ey * ey);
        // A little wider than the exact projection: neighbours are not evenly spaced.
        const double minor = std::min(1.0, cosine + 0.1);
        if (length > 0.0 && minor < 1.0)
        {
          const double k = (1.0 / (minor * minor) - 1.0) / (radius * radius);
          const double ux = ex / length, uy = ey / length;
          e.A += k * ux * ux;
          e.B = k * ux * uy;
          e.C += k * uy * uy;
        }
      }
      const float layer = static_cast<float>(this->Cam.Parallel ? c[2] : c[3]);
      this->CompositeDisk(sx, sy, e, px0, px1, py0, py1, depth, layer,
        static_cast<float>(thickness * this->LayerScale), static_cast<std::uint8_t>(m + 1), alpha,
        colour, strip);
    }
    else
    {
      this->CompositeGaussian(
        sx, sy, rows, px0, px1, py0, py1, depth, alpha, colour(), strip);
    }
    return true;
  }

  /// Whether a sample can change a pixel: one that is not transparent, or with maximum
  /// intensity projection one with a scalar above its material's floor (SplatMaterial).
  bool MayShow(const SplatSample& record) const
  {
    if (!this->Opt.MaximumIntensity)
    {
      return record.Opacity > 0.0f;
    }
    const SplatMaterial& mat = this->In.Materials[record.Material];
    return mat.IntensityColors && record.Intensity < mat.IntensityEntries &&
      static_cast<int>(record.Intensity) > mat.IntensityFloor;
  }

  /// Maximum intensity projection: sample i, warped to clip coordinates c and the screen,
  /// offers its scalar to the pixels of rows [y0, y1) whose centres its projected cell covers
  /// and that it is in front of; a pixel keeps the largest (of equals, the lower material's,
  /// so that the order does not matter) as (scalar, entry, material, 1), which ResolveMaximum
  /// turns into colour. Returns whether the sample had a pixel in its box.
  OBUFFER_SPLAT_HOT
  bool SplatMaximum(
    std::int64_t i, const Float4& c, const Float4& screen, int y0, int y1) const
  {
    const float inv = screen[3];
    if (!(inv > 0.0f))
    {
      return false;
    }
    const SplatSample& record = this->In.Samples[i];
    const SplatMaterial& mat = this->In.Materials[record.Material];
    // The images of the cell's edges (pixels): the projection's derivative at the sample
    // applied to each grid step. The cell's image is the set of sums of -1/2..1/2 of each,
    // a zonotope: inside it iff |n_k . d| <= h_k for the normal n_k of each edge image k,
    // h_k being half the sum of |n_k . e| over the three.
    float ex[3], ey[3];
    const float nx = c[0] * inv, ny = c[1] * inv;
    for (int a = 0; a < 3; ++a)
    {
      const Float4& step = this->StepFloat[a];
      ex[a] = (step[0] - nx * step[3]) * inv * this->HalfWidth;
      ey[a] = (step[1] - ny * step[3]) * inv * this->HalfHeight;
    }
    const int axes = this->In.BaseGrid.Dimension;
    float h[3];
    float reachX = 0.0f, reachY = 0.0f;
    for (int k = 0; k < 3; ++k)
    {
      h[k] = 0.0f;
      for (int a = 0; a < axes; ++a)
      {
        h[k] += 0.5f * std::fabs(-ey[k] * ex[a] + ex[k] * ey[a]);
      }
      reachX += k < axes ? 0.5f * std::fabs(ex[k]) : 0.0f;
      reachY += k < axes ? 0.5f * std::fabs(ey[k]) : 0.0f;
    }
    const float sx = screen[0], sy = screen[1], depth = screen[2];
    const Int4 box =
      this->FootprintBox(sx, sy, std::min(64.0f, reachX), std::min(64.0f, reachY), y0, y1);
    if (box[1] > box[3] || box[0] > box[2])
    {
      return false;
    }
    const float value =
      static_cast<float>(mat.IntensityShift + record.Intensity * mat.IntensityStep);
    const int width = this->Cam.Width;
    for (int py = box[1]; py <= box[3]; ++py)
    {
      const float dy = static_cast<float>(py) - sy;
      if (std::fabs(dy) > reachY)
      {
        continue;
      }
      const std::int64_t first = static_cast<std::int64_t>(py) * width;
      for (int px = box[0]; px <= box[2]; ++px)
      {
        // Bricks come from the largest scalar down, so most pixels hold more already: that
        // test first.
        float* pixel = this->Image + 4 * (first + px);
        if (pixel[3] != 0.0f &&
          (value < pixel[0] || (value == pixel[0] && record.Material >= pixel[2])))
        {
          continue;
        }
        const float dx = static_cast<float>(px) - sx;
        bool inside = std::fabs(dx) <= reachX;
        for (int k = 0; k < axes && inside; ++k)
        {
          inside = std::fabs(-ey[k] * dx + ex[k] * dy) <= h[k];
        }
        if (inside && !(this->Cam.Depth && depth >= this->Cam.Depth[first + px]))
        {
          pixel[0] = value;
          pixel[1] = static_cast<float>(record.Intensity);
          pixel[2] = static_cast<float>(record.Material);
          pixel[3] = 1.0f;
        }
      }
    }
    return true;
  }

  /// Maximum intensity projection: whether every pixel of the strip's part of brick fb's
  /// rectangle holds a scalar no sample of the brick can replace (larger than its maximum, or
  /// equal and of material 0, which wins ties).
  bool Dominated(const FrameBrick& fb, int y0, int y1) const
  {
    const float maximum = this->In.BrickMaximum[fb.Index];
    const int width = this->Cam.Width;
    for (int py = std::max(y0, fb.YMin); py <= std::min(y1 - 1, fb.YMax); ++py)
    {
      const float* pixel = this->Image + 4 * (static_cast<std::int64_t>(py) * width + fb.XMin);
      for (int px = fb.XMin; px <= fb.XMax; ++px, pixel += 4)
      {
        if (pixel[3] == 0.0f || pixel[0] < maximum || (pixel[0] == maximum && pixel[2] > 0.0f))
        {
          return false;
        }
      }
    }
    return true;
  }

  /// The colour of each pixel [p0, p1) from the largest scalar it kept (SplatMaximum).
  void ResolveMaximum(std::int64_t p0, std::int64_t p1) const
  {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      float* pixel = this->Image + 4 * p;
      if (pixel[3] == 0.0f)
      {
        continue; // nothing covered it: stays (0, 0, 0, 0)
      }
      const SplatMaterial& mat = this->In.Materials[static_cast<int>(pixel[2])];
      const float* rgba = mat.IntensityColors + 4 * static_cast<std::int64_t>(pixel[1]);
      std::copy(rgba, rgba + 4, pixel);
    }
  }

  /// Whether a pixel of the rectangle can still take colour at this depth (with early
  /// termination; without it, pixels are not marked opaque and this is true).
  template <bool DepthTest>
  bool AnyOpen(int px0, int px1, int py0, int py1, float depth) const
  {
    if (!DepthTest)
    {
      return this->AnyFlagOpen(px0, px1, py0, py1);
    }
    const int width = this->Cam.Width;
    for (int py = py0; py <= py1; ++py)
    {
      const std::int64_t first = static_cast<std::int64_t>(py) * width;
      const std::uint8_t* opaque = this->PixelOpaque.get() + first;
      const float* z = DepthTest ? this->Cam.Depth + first : nullptr;
      for (int px = px0; px <= px1; ++px)
      {
        if (!opaque[px] && !(DepthTest && depth >= z[px]))
        {
          return true;
        }
      }
    }
    return false;
  }

  /// "Over", front to back, premultiplied; returns true when the pixel just became opaque.
  inline bool Over(float* pixel, float a, const Float4& rgb1) const
  {
    Float4 p;
    std::memcpy(&p, pixel, sizeof(p));
    p += ((1.0f - p[3]) * a) * rgb1;
    std::memcpy(pixel, &p, sizeof(p));
    return p[3] >= this->Threshold;
  }

  /// A volume sample's Gaussian footprint as rows (VolumeShape): per pixel of row dy and
  /// column dx, Weight exp(-((dx - Shear dy)^2 InverseX + dy^2 InverseY) / 2), the row factor
  /// cut at HalfRow from its centre.
  struct GaussianRows
  {
    float InverseX = 4.0f, InverseY = 4.0f, Shear = 0.0f, HalfRow = 1.0f, Weight = 1.0f;
  };

  /// A Gaussian footprint: one row of weights for the columns and one for the rows (sheared,
  /// each row its own, CompositeGaussianRows).
  OBUFFER_SPLAT_INLINE void CompositeGaussian(float sx, float sy, const GaussianRows& rows,
    int px0, int px1, int py0, int py1, float depth, float alpha, const Float4& rgb1,
    StripState& strip) const
  {
    if (this->Cam.Depth)
    {
      this->CompositeGaussianRows<true>(
        sx, sy, rows, px0, px1, py0, py1, depth, alpha, rgb1, strip);
    }
    else
    {
      this->CompositeGaussianRows<false>(
        sx, sy, rows, px0, px1, py0, py1, depth, alpha, rgb1, strip);
    }
  }

  /// The pixel loop, without the depth test when no opaque geometry is drawn. Unsheared, the
  /// column factor is one row of weights for every row. Sheared, each row's factor is a
  /// Gaussian centred at its own x and cut at HalfRow from it; its weights come by
  /// recurrence, g(k + 1) = g(k) rho(k), rho(k + 1) = rho(k) exp(-InverseX), from each row's
  /// first g and rho, four rows at a time, for rows of up to 5 pixels. Case 1 of
  /// BenchmarkHybridRendering took 45 ms a frame with a row of weights from the polynomial per
  /// pixel row, 42 ms with all rows' first, 38 ms by recurrence from a general vector exp,
  /// 36.7-37.6 ms from CutGaussian alone (30-32 ms with the shear forced to zero).
  template <bool DepthTest>
  OBUFFER_SPLAT_INLINE void CompositeGaussianRows(float sx, float sy, const GaussianRows& rows,
    int px0, int px1, int py0, int py1, float depth, float alpha, const Float4& rgb1,
    StripState& strip) const
  {
    const int nx = std::min(64, px1 - px0 + 1), ny = std::min(64, py1 - py0 + 1);
    float gx[64 + 4], gy[64 + 4];
    GaussianRow(py0, sy, ny, rows.InverseY, gy);
    const bool sheared = rows.Shear != 0.0f;
    // Sheared rows of up to 5 pixels (HalfRow <= 2: sigma <= 1, InverseX >= 1) take their
    // weights by recurrence, within 1e-3 of exact at a row's end; longer ones, where a
    // recurrence's error grows with the square of the length, a row of weights each.
    const bool recurrence = rows.HalfRow <= 2.0f;
    alignas(16) float g0[64 + 4], rho0[64 + 4], centres[64 + 4];
    alignas(16) int span0[64 + 4], span1[64 + 4];
    float step = 1.0f;
    if (sheared)
    {
      // Every pixel of a row's span is within 2 sigma of its centre, so CutGaussian gives each
      // row's first weight g and the next one's (rho = their ratio), and, with InverseX <= 4
      // (sigma at least half a pixel), exp(-InverseX) = CutGaussian(InverseX)^2.
      step = CutGaussian(Float4{ 0, 0, 0, 0 } + rows.InverseX)[0];
      step *= step;
      for (int r = 0; r < ny; r += 4)
      {
        const Float4 y = __builtin_convertvector(Int4{ 0, 1, 2, 3 } + (py0 + r), Float4) - sy;
        const Float4 centre = sx + rows.Shear * y;
        Int4 k0 = CeilToInt4(centre - rows.HalfRow) - px0;
        Int4 k1 = FloorToInt4(centre + rows.HalfRow) - px0;
        k0 = k0 < 0 ? Int4{ 0, 0, 0, 0 } : k0;
        k1 = k1 > nx - 1 ? Int4{ 0, 0, 0, 0 } + (nx - 1) : k1;
        std::memcpy(span0 + r, &k0, sizeof(k0));
        std::memcpy(span1 + r, &k1, sizeof(k1));
        std::memcpy(centres + r, &centre, sizeof(centre));
        if (recurrence)
        {
          const Float4 u = __builtin_convertvector(k0 + px0, Float4) - centre;
          const Float4 g = CutGaussian(u * u * rows.InverseX);
          const Float4 rho = CutGaussian((u + 1.0f) * (u + 1.0f) * rows.InverseX) / g;
          std::memcpy(g0 + r, &g, sizeof(g));
          std::memcpy(rho0 + r, &rho, sizeof(rho));
        }
      }
    }
    else
    {
      GaussianRow(px0, sx, nx, rows.InverseX, gx);
    }
    const float scale = alpha * rows.Weight;
    const int width = this->Cam.Width;
    for (int r = 0; r < ny; ++r)
    {
      const int py = py0 + r;
      const float wy = scale * gy[r];
      if (wy < 1e-4f)
      {
        continue;
      }
      const std::int64_t first = static_cast<std::int64_t>(py) * width + px0;
      const float* z = DepthTest ? this->Cam.Depth + first : nullptr;
      int k0 = 0, k1 = nx - 1;
      if (sheared)
      {
        k0 = span0[r];
        k1 = span1[r];
        if (k0 > k1)
        {
          continue;
        }
      }
      float* pixel = this->Image + 4 * (first + k0);
      if (!sheared || !recurrence)
      {
        if (sheared)
        {
          GaussianRow(px0 + k0, centres[r], k1 - k0 + 1, rows.InverseX, gx + k0);
        }
        for (int k = k0; k <= k1; ++k, pixel += 4)
        {
          if (pixel[3] >= this->Threshold || (DepthTest && depth >= z[k]))
          {
            continue;
          }
          const float a = std::min(1.0f, wy * gx[k]);
          if (this->Over(pixel, a, rgb1) && this->Opt.EarlyTermination)
          {
            strip.Opaque(px0 + k, py);
          }
        }
        continue;
      }
      float g = wy * g0[r], rho = rho0[r];
      for (int k = k0; k <= k1; ++k, pixel += 4, g *= rho, rho *= step)
      {
        if (pixel[3] >= this->Threshold || (DepthTest && depth >= z[k]))
        {
          continue;
        }
        const float a = std::min(1.0f, g);
        if (this->Over(pixel, a, rgb1) && this->Opt.EarlyTermination)
        {
          strip.Opaque(px0 + k, py);
        }
      }
    }
  }

  /**
   * A disk footprint of full weight (surface samples), an ellipse on the image (Splat). The
   * disks of one surface overlap (they
   * must, or it has holes), so a translucent surface would compound its opacity where two
   * cover a pixel and show the overlap pattern. A pixel therefore remembers the last surface
   * it received (material + 1) and where along the view (`layer`): a disk of the same material
   * within `tolerance` of it belongs to the same surface and adds nothing; the first one,
   * the nearest in visibility order, gives the surface's colour and opacity. A surface seen
   * again farther on (the back of a head) or another surface composites as usual.
   */
  template <typename Colour>
  void CompositeDisk(double sx, double sy, const Ellipse& e, int px0, int px1, int py0, int py1,
    float depth, float layer, float tolerance, std::uint8_t material, float alpha,
    const Colour& colour, StripState& strip) const
  {
    const int width = this->Cam.Width;
    Int4 spanFirst = {}, spanLast = {};
    for (int py = py0; py <= py1; ++py)
    {
      if ((py - py0) % 4 == 0)
      {
        EllipseSpans(sx, sy, e, px0, px1, py, spanFirst, spanLast);
      }
      const int a0 = spanFirst[(py - py0) % 4], a1 = spanLast[(py - py0) % 4];
      const std::int64_t first = static_cast<std::int64_t>(py) * width;
      float* pixel = this->Image + 4 * (first + a0);
      const float* z = this->Cam.Depth ? this->Cam.Depth + first : nullptr;
      float* layerDepth = this->LayerDepth.get() + first;
      std::uint8_t* layerMaterial = this->LayerMaterial.get() + first;
      for (int px = a0; px <= a1; ++px, pixel += 4)
      {
        if (pixel[3] >= this->Threshold || (z && depth >= z[px]))
        {
          continue;
        }
        const bool sameLayer = layerMaterial[px] == material &&
          std::fabs(layer - layerDepth[px]) <= tolerance;
        layerMaterial[px] = material;
        layerDepth[px] = layer; // chained: a surface seen at a grazing angle stays one layer
        if (sameLayer)
        {
          continue;
        }
        if (this->Over(pixel, alpha, colour()) && this->Opt.EarlyTermination)
        {
          strip.Opaque(px, py);
        }
      }
    }
  }

  /// The pixel spans [first, last] within [px0, px1] of rows py .. py + 3 of the ellipse
  /// A dx^2 + 2 B dx dy + C dy^2 <= 1 about (sx, sy), in float four rows at a time: a disk's
  /// five rows took one double square root each (paired: 3-5 % faster frames in cases 2
  /// and 3). A row the ellipse misses, or a NaN ellipse, has last < first.
  static void EllipseSpans(double sx, double sy, const Ellipse& e, int px0, int px1, int py,
    Int4& first, Int4& last)
  {
    const float a = static_cast<float>(e.A), b = static_cast<float>(e.B);
    const float c = static_cast<float>(e.C), inverseA = 1.0f / a;
    const Float4 dy = Float4{ 0.0f, 1.0f, 2.0f, 3.0f } + static_cast<float>(py - sy);
    const Float4 discriminant = b * b * dy * dy - a * (c * dy * dy - 1.0f);
    const Float4 root =
      __builtin_ia32_sqrtps(discriminant > 0.0f ? discriminant : Float4{}) * inverseA;
    const Float4 mid = static_cast<float>(sx) - (b * inverseA) * dy;
    const Float4 left = Broadcast(static_cast<float>(px0));
    const Float4 right = Broadcast(static_cast<float>(px1));
    // Clamped to [px0 - 1, px1 + 1] first, so that the conversions below cannot overflow
    // (a disk near the eye plane can be wider than an int, and off to the side); a span off
    // the box stays empty.
    const Float4 one = Broadcast(1.0f);
    Float4 lo = mid - root, hi = mid + root;
    lo = lo > left ? lo : left;
    lo = lo < right + one ? lo : right + one;
    hi = hi < right ? hi : right;
    hi = hi > left - one ? hi : left - one;
    first = CeilToInt4(lo);
    last = discriminant >= 0.0f ? FloorToInt4(hi) : first - 1; // NaN: empty too
  }

  std::vector<FrameBrick> Bricks;

private:
  const SplatInput& In;
  const SplatCamera& Cam;
  const SplatOptions& Opt;
  float* Image;
  float Threshold; // SplatOptions::OpaqueThreshold
  Vec4 Origin;
  Vec4 Step[3];
  Float4 StepX;                                          // Step[0] in float
  Float4 StepFloat[3];                                   // Step in float
  // Corners of the box of a brick's row of cells and of its slab (one z), from their first
  // grid point.
  BoxCorners RowCorners, SlabCorners;
  // A row or slab with fewer samples is splatted without testing its box (the test costs
  // about as much as warping two samples).
  static constexpr int BoxTestSamples = 4;
  std::vector<std::array<std::vector<Float4>, 3>> Table; // [level][axis][quantized offset]
  float CellPixels = 1.0f;       // projected cell edge (cube root of its volume) at w = 1
  double SurfaceCellPixels = 1.0; // projected largest cell edge at w = 1
  float DiskPixels = 1.0f;        // surface disk radius at w = 1
  /// The volume samples' Gaussian footprint on the image at w = 1 (ShapeVolumeFootprint);
  /// variances scale with 1/w^2, lengths with 1/w.
  struct VolumeShape
  {
    float InverseX = 1.0f, InverseY = 1.0f; // of the row factor and the column factor, at w = 1
    float Shear = 0.0f;                     // a row's centre moves by Shear per pixel of dy
    float HalfRow = 1.0f;                   // 2 sigma of the row factor
    float RadiusX = 1.0f, RadiusY = 1.0f;   // the footprint's half box
    float SmallestVariance = 1.0f;          // along the ellipse's minor axis, pixels^2
    float Weight = 1.0f; // cell^2 over the footprint's integral, at most 1 (w-independent)
  } Volume;
  // The same per pixel^2 of cell^2 for sigma held at half a pixel.
  const float HeldSigmaWeight = static_cast<float>(4.0 / (2.0 * Pi * GaussianMassInFootprint));
  float HalfWidth = 0.5f, HalfHeight = 0.5f;
  double EyeGrid[3];
  // Per pixel, the last surface composited (CompositeDisk); strips own disjoint rows.
  std::unique_ptr<float[]> LayerDepth;
  std::unique_ptr<std::uint8_t[]> LayerMaterial;
  std::unique_ptr<std::uint8_t[]> PixelOpaque; // see StripState
  bool SurfacesOnly = true; // every material is a surface (disks)
  bool VolumesOnly = false; // no material is (Gaussians)
  double LayerScale = 0.0; // clip w (or z) per cell along the view
  static constexpr int ShadeSteps = 1024;
  std::vector<std::array<double, ShadeSteps + 1>> SpecularTable; // [material][n.l step]
};
} // namespace

bool RenderSplats(const SplatInput& input, const SplatCamera& camera, const SplatOptions& options,
  float* rgba, SplatStatistics* statistics)
{
  if (!rgba || camera.Width <= 0 || camera.Height <= 0 || !input.BrickKeys ||
    !input.BrickStarts || !input.LocalIndex || !input.Samples ||
    !input.Materials || input.NumberOfMaterials < 1 ||
    (!input.Offsets8 && !input.Offsets16 && !input.OffsetsFloat))
  {
    return false;
  }
  SplatStatistics stats;
  Renderer renderer(input, camera, options, rgba);
  renderer.PrepareBricks(stats);
  renderer.DrawnRectangle(stats.Drawn);
  // Horizontal strips of the image, one per thread, each compositing every brick that touches
  // it in the same front-to-back order (so the image does not depend on where strips end). A
  // brick touching two strips is warped by both, so few strips are best: two per thread
  // warped 2.8 times as many samples that fell outside their strip, and made frames 4-9 %
  // slower in every case of the rendering benchmark. The bounds are put at equal shares of
  // the work, estimated as each brick's samples spread over its rows; where that misses (early
  // termination, a thread slowed by others), a thread done early takes over rows of a busy one
  // (StripExchange): the slower of two strips took 1.06x their mean time without this, 1.002x
  // with it, and frames were 4-21 % faster (paired, cases 1-3 of the rendering benchmark).
  const int height = camera.Height;
  const std::vector<double> rowWork = renderer.RowWork(0, 0, height);
  double total = 0.0;
  for (const double row : rowWork)
  {
    total += row;
  }
  const int strips = std::max(1, std::min(height, vtkSMPTools::GetEstimatedNumberOfThreads()));
  std::vector<int> bounds(static_cast<size_t>(strips) + 1, height);
  bounds[0] = 0;
  double done = 0.0;
  for (int y = 0, s = 1; y < height && s < strips; ++y)
  {
    done += rowWork[static_cast<size_t>(y)];
    while (s < strips && done >= total * s / strips)
    {
      bounds[static_cast<size_t>(s++)] = y + 1;
    }
  }
  std::vector<SplatStatistics> stripStats(static_cast<size_t>(strips));
  Renderer::StripExchange exchange(strips);
  vtkSMPTools::For(0, strips, 1, [&](int s0, int s1) {
    for (int s = s0; s < s1; ++s)
    {
      const int y0 = bounds[static_cast<size_t>(s)], y1 = bounds[static_cast<size_t>(s) + 1];
      if (y0 < y1)
      {
        renderer.RenderStrip(y0, y1, strips > 1 ? &exchange : nullptr, s,
          stripStats[static_cast<size_t>(s)]);
      }
    }
  });
  for (const SplatStatistics& s : stripStats)
  {
    stats.SamplesWarped += s.SamplesWarped;
    stats.SamplesSplatted += s.SamplesSplatted;
    stats.BricksOccluded += s.BricksOccluded;
    stats.RowsSkipped += s.RowsSkipped;
    stats.Handovers += s.Handovers;
  }
  if (statistics)
  {
    *statistics = stats;
  }
  return true;
}

} // namespace obuffer
