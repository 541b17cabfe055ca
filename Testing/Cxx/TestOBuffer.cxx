// SPDX-License-Identifier: BSD-3-Clause
// vtkOBuffer and vtkOBufferBuilder: render form, cell lookup, copies, adoption, memory.
#include "OBufferBulkAllocator.h"
#include "OBufferGrid.h"
#include "vtkBitArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferPositionArray.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <tuple>

namespace
{
struct Sample
{
  double X[3];
  double Value;
};

std::vector<Sample> RandomSamples(int n, const double lo, const double hi, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<Sample> s(n);
  for (int i = 0; i < n; ++i)
  {
    s[i] = { { u(rng), u(rng), u(rng) }, static_cast<double>(i) };
  }
  return s;
}

/// A grid of cells^3 (cells^2 in 2D) cells of edge `spacing` from the origin.
bool SetCubeGrid(
  vtkOBufferBuilder* builder, int cells, double spacing, int bits, int dimension = 3)
{
  const double origin[3] = { 0, 0, 0 };
  const double h[3] = { spacing, spacing, spacing };
  const int d[3] = { cells, cells, dimension == 3 ? cells : 1 };
  return builder->SetGrid(origin, h, d, dimension, bits);
}

/// An O-buffer with a "Value" attribute equal to the insertion id.
void Build(vtkOBuffer* out, const std::vector<Sample>& samples, int bits, int rule, int dims = 40,
  double spacing = 0.25, int dimension = 3)
{
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(SetCubeGrid(builder, dims, spacing, bits, dimension));
  builder->SetCellRule(rule);
  vtkNew<vtkDoubleArray> value;
  value->SetName("Value");
  for (const Sample& s : samples)
  {
    double x[3] = { s.X[0], s.X[1], dimension == 3 ? s.X[2] : 0.0 };
    const vtkIdType id = builder->InsertNextSample(x);
    if (id >= 0)
    {
      value->InsertValue(id, s.Value);
    }
  }
  value->SetNumberOfTuples(builder->GetNumberOfSamples());
  builder->GetSampleData()->AddArray(value);
  builder->GetSampleData()->SetActiveScalars("Value");
  ASSERT_TRUE(builder->Finalize(out));
}
} // namespace

TEST(OBuffer, RenderFormIsSortedAndDecodesWithinTheBound)
{
  const auto samples = RandomSamples(5000, -0.1, 9.8, 1); // inside [-0.125, 9.875]
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 8, vtkOBufferBuilder::KEEP_ALL);
  ASSERT_EQ(ob->GetNumberOfSamples(), 5000);
  EXPECT_EQ(ob->GetDimension(), 3);
  EXPECT_EQ(ob->GetBitsPerAxis(), 8);
  EXPECT_EQ(ob->GetDimensions()[0], 40);
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(ob));
  EXPECT_EQ(ob->GetPointData()->GetScalars()->GetName(), std::string("Value"));

  // Order: bricks increasing, grid points increasing inside a brick, ids within a cell.
  vtkDataArray* value = ob->GetPointData()->GetArray("Value");
  std::uint64_t last = 0;
  const double bound = std::sqrt(3.0) / 2.0 / 256.0 * 0.25;
  obuffer::Grid grid;
  ob->GetGrid(grid);
  for (vtkIdType b = 0; b < ob->GetNumberOfBricks(); ++b)
  {
    vtkIdType range[2];
    ob->GetBrickSampleRange(b, range);
    ASSERT_LT(range[0], range[1]);
    for (vtkIdType i = range[0]; i < range[1]; ++i)
    {
      int ijk[3];
      ob->GetSampleGridPoint(i, ijk);
      const std::int64_t p[3] = { ijk[0], ijk[1], ijk[2] };
      const std::uint64_t key = grid.SortKey(p);
      ASSERT_GE(key, last);
      if (key == last && i > 0)
      {
        ASSERT_GT(value->GetTuple1(i), value->GetTuple1(i - 1)); // insertion order
      }
      last = key;
      const Sample& s = samples[static_cast<size_t>(value->GetTuple1(i))];
      double x[3];
      ob->GetSamplePosition(i, x);
      ASSERT_LE(std::sqrt(vtkMath::Distance2BetweenPoints(x, s.X)), bound * (1 + 1e-9));
      double y[3];
      ob->GetPoint(i, y); // the vtkPoints path decodes the same position
      ASSERT_EQ(x[0], y[0]);
      ASSERT_EQ(x[1], y[1]);
      ASSERT_EQ(x[2], y[2]);
      // The nearest grid point of the original position is the sample's grid point.
      ASSERT_EQ(ijk[0], static_cast<int>(std::floor(s.X[0] / 0.25 + 0.5)));
    }
  }
}

TEST(OBuffer, FindCellSamplesMatchesABruteForceIndex)
{
  const auto samples = RandomSamples(3000, 0.0, 4.0, 2); // dense: several per cell
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 4, vtkOBufferBuilder::KEEP_ALL, 20, 0.25);
  std::map<std::tuple<int, int, int>, int> count;
  for (const Sample& s : samples)
  {
    count[{ static_cast<int>(std::floor(s.X[0] / 0.25 + 0.5)),
      static_cast<int>(std::floor(s.X[1] / 0.25 + 0.5)),
      static_cast<int>(std::floor(s.X[2] / 0.25 + 0.5)) }]++;
  }
  int nonEmpty = 0;
  for (int k = 0; k < 20; ++k)
  {
    for (int j = 0; j < 20; ++j)
    {
      for (int i = 0; i < 20; ++i)
      {
        const int ijk[3] = { i, j, k };
        vtkIdType range[2];
        const bool found = ob->FindCellSamples(ijk, range);
        const auto it = count.find({ i, j, k });
        const int expected = it == count.end() ? 0 : it->second;
        ASSERT_EQ(found, expected > 0);
        ASSERT_EQ(range[1] - range[0], expected);
        for (vtkIdType s = range[0]; s < range[1]; ++s)
        {
          int p[3];
          ob->GetSampleGridPoint(s, p);
          ASSERT_EQ(p[0], i);
          ASSERT_EQ(p[1], j);
          ASSERT_EQ(p[2], k);
        }
        nonEmpty += found ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(nonEmpty, static_cast<int>(count.size()));
  const int outside[3] = { 20, 0, 0 };
  vtkIdType range[2];
  EXPECT_FALSE(ob->FindCellSamples(outside, range));
}

TEST(OBuffer, KeepNearestKeepsOneSamplePerCellByTheDocumentedRule)
{
  const auto samples = RandomSamples(4000, 0.0, 2.0, 3);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 16, vtkOBufferBuilder::KEEP_NEAREST, 10, 0.25);
  // Brute force: per cell, the sample nearest its grid point (exact doubles), lowest id on ties.
  std::map<std::tuple<int, int, int>, std::pair<double, int>> best;
  for (int id = 0; id < static_cast<int>(samples.size()); ++id)
  {
    const Sample& s = samples[id];
    int c[3];
    double r2 = 0;
    for (int a = 0; a < 3; ++a)
    {
      c[a] = static_cast<int>(std::floor(s.X[a] / 0.25 + 0.5));
      const double o = obuffer::DequantizeOffset(
        obuffer::QuantizeOffset(s.X[a] / 0.25 - c[a], 16), 16);
      r2 += o * o;
    }
    auto key = std::make_tuple(c[0], c[1], c[2]);
    auto it = best.find(key);
    if (it == best.end() || r2 < it->second.first)
    {
      best[key] = { r2, id };
    }
  }
  ASSERT_EQ(ob->GetNumberOfSamples(), static_cast<vtkIdType>(best.size()));
  vtkDataArray* value = ob->GetPointData()->GetArray("Value");
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    int p[3];
    ob->GetSampleGridPoint(i, p);
    const auto key = std::make_tuple(p[0], p[1], p[2]);
    ASSERT_EQ(static_cast<int>(value->GetTuple1(i)), best[key].second);
  }
}

TEST(OBuffer, TwoDimensionalOffsetImage)
{
  const auto samples = RandomSamples(2000, 0.0, 30.0, 4);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 4, vtkOBufferBuilder::KEEP_ALL, 121, 0.25, 2);
  EXPECT_EQ(ob->GetDimension(), 2);
  EXPECT_EQ(ob->GetOffsetsArray()->GetNumberOfComponents(), 2);
  EXPECT_EQ(ob->GetDimensions()[2], 1);
  EXPECT_EQ(ob->GetBrickEdge(), 64);
  vtkDataArray* value = ob->GetPointData()->GetArray("Value");
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    const Sample& s = samples[static_cast<size_t>(value->GetTuple1(i))];
    double x[3];
    ob->GetSamplePosition(i, x);
    // The paper's 1-byte 2D case: within sqrt(2)/32 of a pixel.
    ASSERT_LE(std::hypot(x[0] - s.X[0], x[1] - s.X[1]) / 0.25, std::sqrt(2.0) / 32 + 1e-12);
    ASSERT_EQ(x[2], 0.0);
  }
}

TEST(OBuffer, FloatOffsets)
{
  const auto samples = RandomSamples(1000, 0.0, 9.0, 5);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 0, vtkOBufferBuilder::KEEP_ALL);
  EXPECT_EQ(ob->GetOffsetsArray()->GetDataType(), VTK_FLOAT);
  vtkDataArray* value = ob->GetPointData()->GetArray("Value");
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    const Sample& s = samples[static_cast<size_t>(value->GetTuple1(i))];
    double x[3];
    ob->GetSamplePosition(i, x);
    ASSERT_LE(std::sqrt(vtkMath::Distance2BetweenPoints(x, s.X)), 1e-7 * 0.25);
  }
}

TEST(OBuffer, BuilderDropsOutsideAndDeletedSamples)
{
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(SetCubeGrid(builder, 4, 1.0, 8));
  const double in[3] = { 1, 1, 1 };
  const double out[3] = { 10, 1, 1 };
  const double nan[3] = { NAN, 1, 1 };
  EXPECT_EQ(builder->InsertNextSample(in), 0);
  EXPECT_EQ(builder->InsertNextSample(out), -1);
  EXPECT_EQ(builder->InsertNextSample(nan), -1);
  EXPECT_EQ(builder->InsertNextSample(in), 1);
  const int ijk[3] = { 3, 3, 3 };
  const double offset[3] = { 0.25, -0.25, 0.0 };
  EXPECT_EQ(builder->InsertNextSample(ijk, offset), 2);
  const int bad[3] = { 4, 0, 0 };
  EXPECT_EQ(builder->InsertNextSample(bad, offset), -1);
  builder->DeleteSample(1);
  vtkNew<vtkOBuffer> ob;
  ASSERT_TRUE(builder->Finalize(ob));
  EXPECT_EQ(ob->GetNumberOfSamples(), 2);
  double x[3];
  ob->GetSamplePosition(1, x);
  EXPECT_NEAR(x[0], 3.25, 0.5 / 256 + 1e-12);
  EXPECT_NEAR(x[1], 2.75, 0.5 / 256 + 1e-12);

  // Attributes that do not match the samples are an error, not a silent truncation.
  ASSERT_TRUE(SetCubeGrid(builder, 4, 1.0, 8));
  builder->InsertNextSample(in);
  vtkNew<vtkFloatArray> wrong;
  wrong->SetName("wrong");
  wrong->SetNumberOfTuples(5);
  builder->GetSampleData()->AddArray(wrong);
  EXPECT_FALSE(builder->Finalize(ob));
  EXPECT_EQ(ob->GetNumberOfSamples(), 0);

  const double origin[3] = { 0, 0, 0 };
  const double zero[3] = { 0, 1, 1 };
  const int d[3] = { 4, 4, 4 };
  EXPECT_FALSE(builder->SetGrid(origin, zero, d, 3, 8));
  EXPECT_FALSE(SetCubeGrid(builder, 4, 1.0, 17));
}

// SetNumberOfSamples starts every id unset, also when it reuses the memory of samples set
// before (its arrays are resized without zeroing and then filled by the threads): only the
// ids set afterwards are in the output.
TEST(OBuffer, SetNumberOfSamplesForgetsEarlierSamples)
{
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(SetCubeGrid(builder, 64, 1.0, 8));
  const vtkIdType n = 100000;
  auto position = [](vtkIdType i, double x[3]) {
    x[0] = static_cast<double>(i % 61) + 0.3;
    x[1] = static_cast<double>((i / 61) % 59) - 0.2;
    x[2] = static_cast<double>(i % 53) + 0.1;
  };
  builder->SetNumberOfSamples(n);
  double x[3];
  for (vtkIdType i = 0; i < n; ++i)
  {
    position(i, x);
    ASSERT_TRUE(builder->SetSample(i, x));
  }
  builder->SetNumberOfSamples(n);
  for (vtkIdType i = 0; i < n; i += 2)
  {
    position(i, x);
    builder->SetSample(i, x);
  }
  vtkNew<vtkOBuffer> ob;
  ASSERT_TRUE(builder->Finalize(ob));
  ASSERT_EQ(ob->GetNumberOfSamples(), n / 2);
  // And they are where they were put, within the quantization bound (no stale offsets).
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    double p[3];
    ob->GetSamplePosition(s, p);
    EXPECT_NEAR(p[0] - std::floor(p[0]), 0.3, 0.5 / 256 + 1e-12);
    EXPECT_NEAR(p[1] - std::floor(p[1]), 0.8, 0.5 / 256 + 1e-12);
    EXPECT_NEAR(p[2] - std::floor(p[2]), 0.1, 0.5 / 256 + 1e-12);
  }
}

TEST(OBufferBulkAllocator, FreedLargeBlocksAreReusedWithinTheCacheBound)
{
  obuffer::BulkBlockCache& cache = obuffer::BulkBlockCache::Instance();
  const std::size_t before = cache.KeptBytes();
  const std::size_t bytes = (std::size_t(70) << 20) + 123; // a size no other test frees
  const std::size_t n = bytes / sizeof(double);
  const double* first = nullptr;
  {
    obuffer::BulkVector<double> v(n);
    std::fill(v.begin(), v.end(), 1.0);
    first = v.data();
  }
  EXPECT_EQ(cache.KeptBytes(), before + obuffer::BulkBlockBytes(n * sizeof(double)));
  {
    // A slightly smaller request takes the same block back (its pages are there already).
    obuffer::BulkVector<double> w(n - 1000);
    EXPECT_EQ(w.data(), first);
    EXPECT_EQ(cache.KeptBytes(), before);
  }
  {
    // One of less than half its size does not: a small array would hold a large block.
    obuffer::BulkVector<double> small(n / 3);
    EXPECT_NE(small.data(), first);
  }
  {
    // A block handed out for a smaller request is kept under its own size again, where a
    // request of that size finds it (kept under the smaller size, it would be out of its
    // reach, and each such request would take fresh memory).
    const std::size_t keptBefore = cache.KeptBytes();
    {
      obuffer::BulkVector<double> smaller(n * 2 / 3);
      EXPECT_EQ(smaller.data(), first);
    }
    EXPECT_EQ(cache.KeptBytes(), keptBefore);
  }
  {
    obuffer::BulkVector<double> again(n);
    EXPECT_EQ(again.data(), first);
  }
  // A block just under BulkBytes has 4 KiB pages, rounded up to BulkBytes: the same request
  // finds it again (it is not taken for a huge-page request, which takes huge-page blocks).
  for (std::size_t under : { std::size_t(16), std::size_t(1) })
  {
    void* block = obuffer::AllocateBulk(obuffer::BulkBytes - under);
    obuffer::ReleaseBulk(block, obuffer::BulkBytes - under);
    void* again = obuffer::AllocateBulk(obuffer::BulkBytes - under);
    EXPECT_EQ(again, block) << under;
    obuffer::ReleaseBulk(again, obuffer::BulkBytes - under);
  }
  // Huge-page blocks go to huge-page requests only (a smaller array in one would write past
  // what its last owners touched). 5 MiB + 12 KiB is no block size of BulkBlockBytes, so only
  // this block has it; blocks of other requests below BulkBytes are at most 4 MiB.
  {
    const std::size_t odd = obuffer::BulkBytes + (std::size_t(1) << 20) + 3 * 4096;
    void* block = std::malloc(odd);
    ASSERT_TRUE(cache.Keep(block, odd, true));
    EXPECT_EQ(cache.Take(odd - 4096, false), nullptr);
    EXPECT_EQ(cache.Take(odd, true), block);
    std::free(block);
  }
  // Small blocks are freed, not kept; nothing is kept beyond the bound.
  const std::size_t kept = cache.KeptBytes();
  obuffer::ReleaseBulk(obuffer::AllocateBulk(1000), 1000);
  EXPECT_EQ(cache.KeptBytes(), kept);
  void* p = std::malloc(64);
  EXPECT_FALSE(cache.Keep(p, cache.Capacity() + 1, false));
  std::free(p);
  EXPECT_EQ(cache.KeptBytes(), kept);
  EXPECT_LE(cache.KeptBytes(), cache.Capacity());
}

TEST(OBufferBulkAllocator, LargeBlocksStartOnAHugePageAndBelongToTheirArrays)
{
  // Blocks from BulkBytes on start on a 2 MiB boundary (a huge page can back them whole).
  for (std::size_t bytes : { obuffer::BulkBytes, obuffer::BulkBytes + 12345 })
  {
    void* p = obuffer::AllocateBulk(bytes);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % obuffer::HugePageBytes, 0u) << bytes;
    std::memset(p, 0x5a, bytes);
    std::free(p);
  }
  void* empty = obuffer::AllocateBulk(0);
  EXPECT_NE(empty, nullptr) << "an empty block is still a block to free";
  std::free(empty);

  // A VTK array given bulk tuples has them, owns them and grows as usual (VTK copies into a
  // block of its own and frees the old one through the array's free function, which the
  // sanitizer build checks): the block it lets go of goes back to the cache.
  const vtkIdType tuples = 700000; // 8.4 MB: a huge-page block
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfComponents(3);
  obuffer::AllocateBulkTuples(a.Get(), tuples);
  ASSERT_EQ(a->GetNumberOfTuples(), tuples);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a->GetPointer(0)) % obuffer::HugePageBytes, 0u);
  float* f = a->GetPointer(0);
  for (vtkIdType i = 0; i < 3 * tuples; ++i)
  {
    f[i] = static_cast<float>(i % 1000);
  }
  const float extra[3] = { -1.0f, -2.0f, -3.0f };
  obuffer::BulkBlockCache& cache = obuffer::BulkBlockCache::Instance();
  const std::size_t keptBefore = cache.KeptBytes();
  a->InsertNextTuple(extra);
  EXPECT_EQ(cache.KeptBytes(), keptBefore + obuffer::BulkBlockBytes(3 * tuples * sizeof(float)));
  EXPECT_EQ(obuffer::AllocateBulk(3 * tuples * sizeof(float)), static_cast<void*>(f))
    << "the next request of that size reuses the array's old block";
  obuffer::ReleaseBulk(f, 3 * tuples * sizeof(float));
  ASSERT_EQ(a->GetNumberOfTuples(), tuples + 1);
  EXPECT_EQ(a->GetValue(3 * tuples - 1), static_cast<float>((3 * tuples - 1) % 1000));
  EXPECT_EQ(a->GetValue(3 * tuples + 2), -3.0f);

  // Another layout (bits) is sized the usual way.
  vtkNew<vtkBitArray> bits;
  obuffer::AllocateBulkTuples(bits.Get(), 100);
  EXPECT_EQ(bits->GetNumberOfTuples(), 100);

  // The vector keeps its values when it grows into a huge-page block.
  obuffer::BulkVector<std::uint64_t> v(16, 7u);
  v.resize(obuffer::BulkBytes / sizeof(std::uint64_t));
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % obuffer::HugePageBytes, 0u);
  EXPECT_EQ(v[15], 7u);
}

TEST(OBuffer, ShallowAndDeepCopies)
{
  const auto samples = RandomSamples(2000, 0.0, 9.0, 6);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 12, vtkOBufferBuilder::KEEP_ALL);

  vtkNew<vtkOBuffer> shallow;
  shallow->ShallowCopy(ob);
  EXPECT_EQ(shallow->GetOffsetsArray(), ob->GetOffsetsArray()); // shared
  EXPECT_EQ(shallow->GetBitsPerAxis(), 12);

  vtkNew<vtkOBuffer> deep;
  deep->DeepCopy(ob);
  EXPECT_NE(deep->GetOffsetsArray(), ob->GetOffsetsArray());
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(deep));
  auto* positions = vtkOBufferPositionArray::SafeDownCast(deep->GetPoints()->GetData());
  ASSERT_NE(positions, nullptr);
  EXPECT_TRUE(positions->IsDecoding()); // a deep copy does not materialize positions
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    double a[3], b[3];
    ob->GetSamplePosition(i, a);
    deep->GetSamplePosition(i, b);
    ASSERT_EQ(a[0], b[0]);
    ASSERT_EQ(a[1], b[1]);
    ASSERT_EQ(a[2], b[2]);
  }
  // Changing the original does not change the deep copy.
  ob->GetPointData()->GetArray("Value")->SetTuple1(0, -1.0);
  EXPECT_NE(deep->GetPointData()->GetArray("Value")->GetTuple1(0), -1.0);
  EXPECT_EQ(shallow->GetPointData()->GetArray("Value")->GetTuple1(0), -1.0);
}

// What ParaView does: ShallowCopy into a plain vtkPolyData, then O-buffer-aware code adopts it.
TEST(OBuffer, SurvivesAPlainPolyDataAndIsAdopted)
{
  const auto samples = RandomSamples(1500, 0.0, 9.0, 7);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 8, vtkOBufferBuilder::KEEP_ALL);
  vtkNew<vtkPolyData> plain;
  plain->ShallowCopy(ob);
  EXPECT_EQ(plain->GetNumberOfPoints(), ob->GetNumberOfSamples());
  std::string why;
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(plain, &why)) << why;
  vtkNew<vtkOBuffer> adopted;
  ASSERT_TRUE(adopted->Adopt(plain, &why)) << why;
  EXPECT_EQ(adopted->GetNumberOfBricks(), ob->GetNumberOfBricks());
  double b1[6], b2[6];
  ob->GetBounds(b1);
  plain->GetBounds(b2);
  for (int i = 0; i < 6; ++i)
  {
    EXPECT_EQ(b1[i], b2[i]);
  }
  // A deep copy into a plain vtkPolyData materializes positions the VTK way.
  vtkNew<vtkPolyData> plainDeep;
  plainDeep->DeepCopy(ob);
  double x[3], y[3];
  ob->GetPoint(17, x);
  plainDeep->GetPoint(17, y);
  EXPECT_NEAR(x[0], y[0], 1e-6);

  // Broken structures are refused with a reason, and the adopter ends empty.
  vtkNew<vtkPolyData> broken;
  broken->ShallowCopy(ob);
  broken->GetFieldData()->RemoveArray(vtkOBuffer::SpacingArrayName());
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(broken, &why));
  EXPECT_NE(why.find("missing"), std::string::npos);
  EXPECT_FALSE(adopted->Adopt(broken, &why));
  EXPECT_EQ(adopted->GetNumberOfSamples(), 0);

  vtkNew<vtkOBuffer> copy;
  copy->DeepCopy(ob);
  copy->GetLocalIndexArray()->SetValue(0, 4095);
  copy->GetLocalIndexArray()->SetValue(1, 0); // unsorted inside the first brick
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(copy, &why));
  EXPECT_NE(why.find("not sorted inside a brick"), std::string::npos) << why;

  // A brick start far past the samples, the next one back in range: refused from the table
  // alone, before any sample of the brick before it is read (under ASan, a read past the
  // local index array fails the test).
  ASSERT_GE(ob->GetNumberOfBricks(), 3);
  vtkNew<vtkOBuffer> starts;
  starts->DeepCopy(ob);
  starts->GetBrickStartsArray()->SetValue(1, 1000 * ob->GetNumberOfSamples());
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(starts, &why));
  EXPECT_NE(why.find("brick table"), std::string::npos) << why;

  // Offsets beyond the bits per axis are found wherever they are (the check runs in blocks).
  vtkNew<vtkOBuffer> coarse;
  Build(coarse, samples, 4, vtkOBufferBuilder::KEEP_ALL);
  ASSERT_TRUE(vtkOBuffer::HasOBufferStructure(coarse, &why)) << why;
  vtkDataArray* offsets = coarse->GetPointData()->GetArray(vtkOBuffer::OffsetsArrayName());
  offsets->SetComponent(offsets->GetNumberOfTuples() - 1, 2, 16); // 4 bits hold 0..15
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(coarse, &why));
  EXPECT_NE(why.find("exceeds the bits per axis"), std::string::npos) << why;
}

// Raw-pointer and write access turn the position array into a plain double array.
TEST(OBuffer, PositionArrayMaterializesOnRawAccess)
{
  const auto samples = RandomSamples(500, 0.0, 9.0, 8);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 8, vtkOBufferBuilder::KEEP_ALL);
  auto* positions = vtkOBufferPositionArray::SafeDownCast(ob->GetPoints()->GetData());
  ASSERT_TRUE(positions->IsDecoding());
  EXPECT_LE(positions->GetActualMemorySize(), 1u);
  double before[3];
  positions->GetTypedTuple(42, before);
  auto* raw = static_cast<double*>(positions->GetVoidPointer(0));
  EXPECT_FALSE(positions->IsDecoding());
  EXPECT_EQ(raw[3 * 42], before[0]);
  EXPECT_EQ(raw[3 * 42 + 2], before[2]);
  EXPECT_GE(positions->GetActualMemorySize(), 500u * 24 / 1024);
  positions->SetTypedComponent(42, 0, 123.0);
  EXPECT_EQ(positions->GetTypedComponent(42, 0), 123.0);
}

// vtkDataArray's pointer-returning GetTuple(id) (what vtkPoints::GetPoint(id) and many VTK
// filters call) gives the decoded position in a buffer of three components (it held one, and
// an AddressSanitizer run found the overflow).
TEST(OBuffer, PositionArrayPointerTuplesHoldThreeComponents)
{
  const auto samples = RandomSamples(100, -3.0, 3.0, 8);
  vtkNew<vtkOBuffer> ob;
  Build(ob, samples, 8, vtkOBufferBuilder::KEEP_ALL);
  vtkDataArray* positions = ob->GetPoints()->GetData();
  ASSERT_EQ(positions->GetNumberOfComponents(), 3);
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    double expected[3];
    positions->GetTuple(i, expected);
    const double* tuple = positions->GetTuple(i);
    const double* point = ob->GetPoint(i);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_EQ(tuple[a], expected[a]);
      EXPECT_EQ(point[a], expected[a]);
    }
  }
}

// Memory follows samples, never cells: 1M samples on a sphere in a 1024^3 grid (10^9 cells)
// cost at most 16 bytes a sample beyond the attribute arrays, and the same in a 64^3 grid.
TEST(OBuffer, MemoryFollowsSamplesNotCells)
{
  auto bytesPerSample = [](int dims, int bits) {
    vtkNew<vtkOBufferBuilder> builder;
    EXPECT_TRUE(SetCubeGrid(builder, dims, 1.0 / dims, bits));
    const vtkIdType n = 1000000;
    builder->SetNumberOfSamples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      // A Fibonacci sphere of radius 0.45 about the grid's centre.
      const double z = 1.0 - 2.0 * (i + 0.5) / n;
      const double r = std::sqrt(1.0 - z * z);
      const double phi = i * 2.399963229728653;
      const double x[3] = { 0.5 + 0.45 * r * std::cos(phi), 0.5 + 0.45 * r * std::sin(phi),
        0.5 + 0.45 * z };
      builder->SetSample(i, x);
    }
    builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL);
    vtkNew<vtkOBuffer> ob;
    builder->Finalize(ob);
    EXPECT_EQ(ob->GetNumberOfSamples(), n);
    const double kib = static_cast<double>(ob->GetActualMemorySize());
    return kib * 1024.0 / static_cast<double>(n);
  };
  for (int bits : { 8, 16 })
  {
    const double fine = bytesPerSample(1024, bits);
    const double coarse = bytesPerSample(64, bits);
    EXPECT_LE(fine, 16.0) << bits << " bits";
    // The grid's size shows only through the brick table (one entry per non-empty brick).
    EXPECT_LE(fine - coarse, 2.0) << bits << " bits";
  }
}

// The bounds (vtkPoints::ComputeBounds, through the position array's own range) are the
// extremes of the decoded positions, in 3D, in 2D, with float offsets and once materialized.
TEST(OBuffer, BoundsAreTheExtremesOfTheDecodedPositions)
{
  const auto samples = RandomSamples(20000, -1.0, 11.0, 23);
  for (int dimension : { 3, 2 })
  {
    for (int bits : { 8, 3, 0 })
    {
      vtkNew<vtkOBuffer> ob;
      Build(ob, samples, bits, vtkOBufferBuilder::KEEP_ALL, 40, 0.25, dimension);
      ASSERT_GT(ob->GetNumberOfSamples(), 1000);
      double expected[6] = { VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX,
        VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
      for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
      {
        double x[3];
        ob->GetSamplePosition(i, x);
        for (int a = 0; a < 3; ++a)
        {
          expected[2 * a] = std::min(expected[2 * a], x[a]);
          expected[2 * a + 1] = std::max(expected[2 * a + 1], x[a]);
        }
      }
      double bounds[6];
      ob->GetBounds(bounds);
      for (int k = 0; k < 6; ++k)
      {
        EXPECT_EQ(bounds[k], expected[k]) << "dimension " << dimension << ", bits " << bits;
      }
      // DecodeAll (brick by brick) gives each position as GetSamplePosition does.
      auto* positions = vtkOBufferPositionArray::SafeDownCast(ob->GetPoints()->GetData());
      ASSERT_NE(positions, nullptr);
      std::vector<double> all(static_cast<size_t>(3 * ob->GetNumberOfSamples()));
      std::vector<float> allFloat(all.size());
      positions->DecodeAll(all.data());
      positions->DecodeAll(allFloat.data());
      for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
      {
        double x[3];
        ob->GetSamplePosition(i, x);
        for (int a = 0; a < 3; ++a)
        {
          ASSERT_EQ(all[static_cast<size_t>(3 * i + a)], x[a]);
          ASSERT_EQ(allFloat[static_cast<size_t>(3 * i + a)], static_cast<float>(x[a]));
        }
      }
      double range[2];
      ob->GetPoints()->GetData()->GetRange(range, 1);
      EXPECT_EQ(range[0], expected[2]);
      EXPECT_EQ(range[1], expected[3]);
      // Materialized (a raw pointer asked for), the plain array's range is the same.
      vtkNew<vtkOBuffer> copy;
      copy->DeepCopy(ob);
      copy->GetPoints()->GetData()->GetVoidPointer(0);
      copy->GetPoints()->Modified();
      copy->GetBounds(bounds);
      for (int k = 0; k < 6; ++k)
      {
        EXPECT_EQ(bounds[k], expected[k]);
      }
    }
  }
}
