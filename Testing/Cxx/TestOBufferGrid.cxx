// SPDX-License-Identifier: BSD-3-Clause
// The base grid and the quantization contract of OBufferGrid.h (paper §2.1).
#include "OBufferGrid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <random>

namespace
{
obuffer::Grid MakeGrid(int dimension, int bits, double spacing = 1.0, double origin = 0.0)
{
  obuffer::Grid g;
  g.Dimension = dimension;
  g.BitsPerAxis = bits;
  for (int a = 0; a < 3; ++a)
  {
    g.Origin[a] = origin;
    g.Spacing[a] = spacing;
    g.Dimensions[a] = a < dimension ? 37 : 1;
  }
  return g;
}

/// Encode and decode x; return the error in grid units (max per axis) and the Euclidean one.
void RoundTrip(const obuffer::Grid& g, const double x[3], double& perAxis, double& euclid)
{
  std::int64_t ijk[3];
  double o[3];
  ASSERT_TRUE(g.Locate(x, ijk, o));
  double q[3] = { 0, 0, 0 };
  for (int a = 0; a < g.Dimension; ++a)
  {
    q[a] = g.BitsPerAxis ? obuffer::DequantizeOffset(obuffer::QuantizeOffset(o[a], g.BitsPerAxis),
                             g.BitsPerAxis)
                         : static_cast<double>(obuffer::ClampFloatOffset(o[a]));
  }
  double y[3];
  g.Position(ijk, q, y);
  perAxis = 0.0;
  euclid = 0.0;
  for (int a = 0; a < g.Dimension; ++a)
  {
    const double e = std::fabs(y[a] - x[a]) / g.Spacing[a];
    perAxis = std::max(perAxis, e);
    euclid += e * e;
  }
  euclid = std::sqrt(euclid);
}
} // namespace

// Every bit count 1..16, 2D and 3D: no sample farther than sqrt(d)/2 * 2^-b grid units from
// where it was, and the bound is nearly reached (so the test would see a looser encoding).
TEST(OBufferGrid, QuantizationErrorBoundForEveryBitCount)
{
  std::mt19937_64 rng(7);
  for (int d = 2; d <= 3; ++d)
  {
    for (int bits = 1; bits <= 16; ++bits)
    {
      const obuffer::Grid g = MakeGrid(d, bits, 0.37, -2.5);
      std::uniform_real_distribution<double> u(g.Origin[0] - 0.5 * g.Spacing[0],
        g.Origin[0] + (g.Dimensions[0] - 0.5) * g.Spacing[0]);
      const double bound = std::sqrt(static_cast<double>(d)) / 2.0 * std::ldexp(1.0, -bits);
      const double axisBound = obuffer::QuantizationErrorPerAxis(bits);
      double worst = 0.0;
      for (int i = 0; i < 20000; ++i)
      {
        const double x[3] = { u(rng), u(rng), d == 3 ? u(rng) : g.Origin[2] };
        double perAxis, euclid;
        RoundTrip(g, x, perAxis, euclid);
        ASSERT_LE(perAxis, axisBound * (1 + 1e-9) + 1e-12) << "bits " << bits << " d " << d;
        ASSERT_LE(euclid, bound * (1 + 1e-9) + 1e-12) << "bits " << bits << " d " << d;
        worst = std::max(worst, euclid);
      }
      EXPECT_GT(worst, 0.8 * bound) << "the bound is far from tight at bits " << bits;
    }
  }
}

// The paper's one-byte 2D case: 4 bits per axis, at most sqrt(2)/32 pixel.
// QuantizeOffset and Locate floor by truncation; std::floor is the independent reference, on
// level boundaries, their neighbours one ulp either side, signed zeros, NaN, infinities and
// values far outside the cell.
TEST(OBufferGrid, QuantizationFloorsAsStdFloor)
{
  for (int bits = 1; bits <= obuffer::MaximumBitsPerAxis; ++bits)
  {
    const double levels = static_cast<double>(std::uint32_t(1) << bits);
    std::vector<double> values = { -0.0, 0.0, -0.5, 0.5, -1e300, 1e300, 3.0, -3.0,
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity() };
    for (int q = 0; q <= (1 << std::min(bits, 8)); ++q)
    {
      const double boundary = q / levels - 0.5;
      values.push_back(boundary);
      values.push_back(std::nextafter(boundary, -1.0));
      values.push_back(std::nextafter(boundary, 1.0));
    }
    for (double o : values)
    {
      double reference = std::floor((o + 0.5) * levels);
      reference = !(reference >= 0.0) ? 0.0 : std::min(reference, levels - 1.0);
      EXPECT_EQ(obuffer::QuantizeOffset(o, bits), static_cast<std::uint32_t>(reference))
        << "bits " << bits << " offset " << o;
    }
  }
  const obuffer::Grid g = MakeGrid(3, 8, 0.25, -1.0);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> position(-1.2, -1.0 + 0.25 * 37);
  for (int k = 0; k < 20000; ++k)
  {
    double x[3] = { position(random), position(random), position(random) };
    if (k % 3 == 0)
    {
      x[k % 2] = -1.0 + 0.25 * (0.5 + (k % 37)); // on a cell boundary
    }
    std::int64_t ijk[3];
    double offset[3];
    if (!g.Locate(x, ijk, offset))
    {
      continue;
    }
    for (int a = 0; a < 3; ++a)
    {
      const double u = (x[a] - g.Origin[a]) / g.Spacing[a];
      const double i = std::max(0.0, std::min(36.0, std::floor(u + 0.5))); // 37 grid points
      EXPECT_EQ(ijk[a], static_cast<std::int64_t>(i)) << x[a];
    }
  }
}

TEST(OBufferGrid, PaperOneByteCase)
{
  const obuffer::Grid g = MakeGrid(2, 4);
  EXPECT_DOUBLE_EQ(obuffer::QuantizationErrorPerAxis(4) * std::sqrt(2.0), std::sqrt(2.0) / 32.0);
  for (double x = -0.5; x <= 36.5; x += 0.01)
  {
    const double p[3] = { x, (36.5 - x) * 0.97 - 0.4, 0.0 };
    double perAxis, euclid;
    RoundTrip(g, p, perAxis, euclid);
    ASSERT_LE(euclid, std::sqrt(2.0) / 32.0 + 1e-12);
  }
}

// Half-way positions go to the upper grid point with offset -1/2; grid edges stay inside.
TEST(OBufferGrid, CellBoundariesAndGridEdges)
{
  const obuffer::Grid g = MakeGrid(3, 8);
  std::int64_t ijk[3];
  double o[3];
  const double half[3] = { 2.5, 0.5, 10.5 };
  ASSERT_TRUE(g.Locate(half, ijk, o));
  EXPECT_EQ(ijk[0], 3);
  EXPECT_EQ(ijk[1], 1);
  EXPECT_EQ(ijk[2], 11);
  EXPECT_DOUBLE_EQ(o[0], -0.5);
  EXPECT_EQ(obuffer::QuantizeOffset(-0.5, 8), 0u);

  const double lowCorner[3] = { -0.5, -0.5, -0.5 };
  ASSERT_TRUE(g.Locate(lowCorner, ijk, o));
  EXPECT_EQ(ijk[0], 0);
  EXPECT_DOUBLE_EQ(o[0], -0.5);

  const double highCorner[3] = { 36.5, 36.5, 36.5 }; // far faces: last point, offset +1/2
  ASSERT_TRUE(g.Locate(highCorner, ijk, o));
  EXPECT_EQ(ijk[0], 36);
  EXPECT_DOUBLE_EQ(o[0], 0.5);
  EXPECT_EQ(obuffer::QuantizeOffset(0.5, 8), 255u);

  const double outside[3] = { 36.6, 0, 0 };
  EXPECT_FALSE(g.Locate(outside, ijk, o));
  const double below[3] = { -0.6, 0, 0 };
  EXPECT_FALSE(g.Locate(below, ijk, o));
  const double nan[3] = { std::nan(""), 0, 0 };
  EXPECT_FALSE(g.Locate(nan, ijk, o));
  const double inf[3] = { 0, INFINITY, 0 };
  EXPECT_FALSE(g.Locate(inf, ijk, o));

  // Level centres: quantize(dequantize(q)) == q for every level.
  for (int bits = 1; bits <= 16; ++bits)
  {
    for (std::uint32_t q = 0; q < (1u << bits); q += 1 + (1u << bits) / 512)
    {
      ASSERT_EQ(obuffer::QuantizeOffset(obuffer::DequantizeOffset(q, bits), bits), q);
    }
  }
}

TEST(OBufferGrid, NegativeCoordinates)
{
  const obuffer::Grid g = MakeGrid(3, 6, 0.25, -100.0);
  const double x[3] = { -99.13, -95.0, -91.0001 };
  double perAxis, euclid;
  RoundTrip(g, x, perAxis, euclid);
  EXPECT_LE(perAxis, obuffer::QuantizationErrorPerAxis(6));
  std::int64_t ijk[3];
  double o[3];
  ASSERT_TRUE(g.Locate(x, ijk, o));
  EXPECT_EQ(ijk[0], 3); // -99.13 is 3.48 cells above the origin
  EXPECT_NEAR(o[0], 0.48, 1e-9);
}

// Huge and tiny spacing give the same result in grid units.
TEST(OBufferGrid, HugeAndTinySpacing)
{
  for (double spacing : { 1e12, 1e-12 })
  {
    for (int bits : { 1, 8, 16 })
    {
      const obuffer::Grid g = MakeGrid(3, bits, spacing, -3.0 * spacing);
      ASSERT_STREQ(g.Validate(), "");
      const double x[3] = { 0.123456 * spacing, 7.777 * spacing, 30.5 * spacing };
      double perAxis, euclid;
      RoundTrip(g, x, perAxis, euclid);
      EXPECT_LE(perAxis, obuffer::QuantizationErrorPerAxis(bits) * (1 + 1e-6));
    }
  }
}

TEST(OBufferGrid, SortKeyRoundTripsThroughBricks)
{
  for (int d = 2; d <= 3; ++d)
  {
    obuffer::Grid g = MakeGrid(d, 8);
    g.Dimensions[0] = 1000;
    g.Dimensions[1] = 70;
    if (d == 3)
    {
      g.Dimensions[2] = 33;
    }
    std::mt19937 rng(3);
    for (int i = 0; i < 10000; ++i)
    {
      const std::int64_t p[3] = { static_cast<std::int64_t>(rng() % g.Dimensions[0]),
        static_cast<std::int64_t>(rng() % g.Dimensions[1]),
        static_cast<std::int64_t>(rng() % g.Dimensions[2]) };
      const std::uint64_t key = g.SortKey(p);
      std::int64_t q[3];
      g.GridPoint(static_cast<std::int64_t>(key >> obuffer::LocalIndexBits),
        static_cast<std::uint32_t>(key & obuffer::LocalIndexMask), q);
      ASSERT_EQ(p[0], q[0]);
      ASSERT_EQ(p[1], q[1]);
      ASSERT_EQ(p[2], q[2]);
      ASSERT_LT(key >> obuffer::LocalIndexBits, static_cast<std::uint64_t>(g.NumberOfBricks()));
    }
  }
}

TEST(OBufferGrid, ValidateRejectsBadGrids)
{
  obuffer::Grid g = MakeGrid(3, 8);
  EXPECT_STREQ(g.Validate(), "");
  obuffer::Grid bad = g;
  bad.Spacing[1] = 0.0;
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Spacing[2] = -1.0;
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Spacing[0] = std::nan("");
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Spacing[0] = 1e-320; // denormal: 1/spacing overflows
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Origin[0] = INFINITY;
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.BitsPerAxis = 17;
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Dimensions[0] = 0;
  EXPECT_STRNE(bad.Validate(), "");
  bad = g;
  bad.Dimensions[0] = bad.Dimensions[1] = bad.Dimensions[2] = std::int64_t(1) << 30;
  EXPECT_STRNE(bad.Validate(), ""); // 2^90 points
  bad = g;
  bad.Dimension = 2; // z must be 1
  EXPECT_STRNE(bad.Validate(), "");
}

TEST(OBufferGrid, FitGrid)
{
  obuffer::Grid g;
  const double bounds[6] = { -1.0, 3.0, 0.0, 1.0, 2.0, 2.5 };
  ASSERT_STREQ(obuffer::FitGrid(bounds, 64, nullptr, 3, 8, g), "");
  EXPECT_DOUBLE_EQ(g.Spacing[0], 4.0 / 64);
  EXPECT_EQ(g.Dimensions[0], 64);
  EXPECT_EQ(g.Dimensions[1], 16);
  EXPECT_EQ(g.Dimensions[2], 8);
  EXPECT_DOUBLE_EQ(g.Origin[0], -1.0 + 0.5 * 4.0 / 64);
  // Every corner of the bounds lies in the grid.
  for (int c = 0; c < 8; ++c)
  {
    const double x[3] = { bounds[c & 1], bounds[2 + ((c >> 1) & 1)], bounds[4 + ((c >> 2) & 1)] };
    std::int64_t ijk[3];
    double o[3];
    EXPECT_TRUE(g.Locate(x, ijk, o));
  }
  const double spacing[3] = { 0.5, 0.25, 0.125 };
  ASSERT_STREQ(obuffer::FitGrid(bounds, 64, spacing, 3, 8, g), "");
  EXPECT_EQ(g.Dimensions[0], 8);
  EXPECT_EQ(g.Dimensions[1], 4);
  EXPECT_EQ(g.Dimensions[2], 4);

  const double flat[6] = { 1, 1, 2, 2, 3, 3 };
  EXPECT_STRNE(obuffer::FitGrid(flat, 64, nullptr, 3, 8, g), "");
  EXPECT_STREQ(obuffer::FitGrid(flat, 64, spacing, 3, 8, g), ""); // explicit spacing is fine
  const double inverted[6] = { 1, 0, 0, 1, 0, 1 };
  EXPECT_STRNE(obuffer::FitGrid(inverted, 64, nullptr, 3, 8, g), "");
  const double nonFinite[6] = { 0, INFINITY, 0, 1, 0, 1 };
  EXPECT_STRNE(obuffer::FitGrid(nonFinite, 64, nullptr, 3, 8, g), "");
  const double tinySpacing[3] = { 1e-12, 1e-12, 1e-12 };
  EXPECT_STRNE(obuffer::FitGrid(bounds, 64, tinySpacing, 3, 8, g), ""); // 4e12 cells per axis
}
