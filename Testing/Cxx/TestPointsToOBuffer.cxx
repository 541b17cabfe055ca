// SPDX-License-Identifier: BSD-3-Clause
// Point clouds to O-buffers (vtkPolyDataToOBuffer) and back (vtkOBufferToPolyData).
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferToPolyData.h"
#include "vtkPLYReader.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

namespace
{
vtkSmartPointer<vtkPolyData> ReadScan(const char* name = "bun000")
{
  vtkNew<vtkPLYReader> reader;
  reader->SetFileName((std::string(OBUFFER_DATA_DIR) + "/bunny_scans/" + name + ".ply").c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> pd = reader->GetOutput();
  // A per-point attribute to follow through the conversion: the input id, and a colour.
  vtkNew<vtkDoubleArray> id;
  id->SetName("InputId");
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetName("Colors");
  rgb->SetNumberOfComponents(3);
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i)
  {
    id->InsertNextValue(static_cast<double>(i));
    rgb->InsertNextTuple3(i % 256, (i / 256) % 256, 7);
  }
  pd->GetPointData()->AddArray(id);
  pd->GetPointData()->SetScalars(rgb);
  return pd;
}

vtkSmartPointer<vtkPolyData> Cloud(const std::vector<std::array<double, 3>>& xyz)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& x : xyz)
  {
    points->InsertNextPoint(x.data());
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  return pd;
}

/// Convert; returns false when the filter reported an error (which must leave no samples).
bool Convert(vtkPolyData* input, vtkOBuffer* out, int mode, int resolution, int bits,
  const double* spacing = nullptr, const double* bounds = nullptr)
{
  vtkNew<vtkPolyDataToOBuffer> filter;
  vtkNew<obuffer_test::ErrorObserver> errors;
  errors->Watch(filter);
  errors->Watch(filter->GetExecutive());
  filter->SetInputData(input);
  filter->SetMode(mode);
  filter->SetResolution(resolution);
  filter->SetBitsPerAxis(bits);
  if (spacing)
  {
    filter->SetSpacing(spacing[0], spacing[1], spacing[2]);
  }
  if (bounds)
  {
    filter->SetBounds(bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5]);
  }
  filter->Update();
  out->ShallowCopy(filter->GetOutput());
  if (errors->Errors > 0)
  {
    EXPECT_EQ(out->GetNumberOfSamples(), 0) << "an error left samples behind";
    EXPECT_FALSE(errors->LastError.empty());
  }
  return errors->Errors == 0;
}

/// Largest distance, in grid units, between each sample and the input point it came from.
double MaxDecodeError(vtkOBuffer* ob, vtkPolyData* input)
{
  vtkDataArray* id = ob->GetPointData()->GetArray("InputId");
  double worst = 0.0;
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    double x[3], y[3];
    ob->GetSamplePosition(i, x);
    input->GetPoint(static_cast<vtkIdType>(id->GetTuple1(i)), y);
    worst = std::max(worst, std::sqrt(vtkMath::Distance2BetweenPoints(x, y)) / ob->GetSpacing()[0]);
  }
  return worst;
}

} // namespace

TEST(PointsToOBuffer, NonuniformKeepsEveryPointAndItsAttributes)
{
  auto scan = ReadScan();
  ASSERT_EQ(scan->GetNumberOfPoints(), 40256);
  for (int bits : { 4, 8, 16, 0 })
  {
    vtkNew<vtkOBuffer> ob;
    ASSERT_TRUE(Convert(scan, ob, vtkPolyDataToOBuffer::NONUNIFORM, 256, bits));
    ASSERT_EQ(ob->GetNumberOfSamples(), 40256);
    EXPECT_EQ(ob->GetDimensions()[0], 256); // the longest axis of the bunny is x
    const double bound = bits ? std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -bits) : 1e-6;
    const double err = MaxDecodeError(ob, scan);
    EXPECT_LE(err, bound * (1 + 1e-9)) << bits << " bits";
    if (bits)
    {
      EXPECT_GT(err, 0.5 * bound) << "suspiciously exact at " << bits << " bits";
    }
    // Each input id appears once, and the colour travelled with it.
    vtkDataArray* id = ob->GetPointData()->GetArray("InputId");
    auto* rgb = vtkUnsignedCharArray::SafeDownCast(ob->GetPointData()->GetScalars());
    ASSERT_NE(rgb, nullptr);
    ASSERT_STREQ(rgb->GetName(), "Colors");
    std::vector<char> seen(40256, 0);
    for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
    {
      const auto k = static_cast<vtkIdType>(id->GetTuple1(i));
      ASSERT_FALSE(seen[k]);
      seen[k] = 1;
      ASSERT_EQ(rgb->GetValue(3 * i), k % 256);
      ASSERT_EQ(rgb->GetValue(3 * i + 1), (k / 256) % 256);
    }
  }
}

TEST(PointsToOBuffer, UniformKeepsThePointNearestToEachGridPoint)
{
  auto scan = ReadScan();
  vtkNew<vtkOBuffer> ob;
  ASSERT_TRUE(Convert(scan, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8));
  // Brute force over the same grid.
  obuffer::Grid grid;
  ob->GetGrid(grid);
  std::map<std::uint64_t, std::pair<double, vtkIdType>> best;
  for (vtkIdType i = 0; i < scan->GetNumberOfPoints(); ++i)
  {
    double x[3];
    scan->GetPoint(i, x);
    std::int64_t ijk[3];
    double o[3];
    ASSERT_TRUE(grid.Locate(x, ijk, o));
    double r2 = 0;
    for (double v : o)
    {
      const double q = obuffer::DequantizeOffset(obuffer::QuantizeOffset(v, 8), 8);
      r2 += q * q;
    }
    const std::uint64_t key = grid.SortKey(ijk);
    auto it = best.find(key);
    if (it == best.end() || r2 < it->second.first)
    {
      best[key] = { r2, i };
    }
  }
  ASSERT_EQ(ob->GetNumberOfSamples(), static_cast<vtkIdType>(best.size()));
  ASSERT_LT(ob->GetNumberOfSamples(), scan->GetNumberOfPoints());
  vtkDataArray* id = ob->GetPointData()->GetArray("InputId");
  auto it = best.begin();
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i, ++it)
  {
    ASSERT_EQ(static_cast<vtkIdType>(id->GetTuple1(i)), it->second.second);
  }
}

TEST(PointsToOBuffer, SameResultOnOneAndTwoThreads)
{
  auto scan = ReadScan("bun045");
  vtkNew<vtkOBuffer> one, two;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 },
    [&]() { Convert(scan, one, vtkPolyDataToOBuffer::UNIFORM, 512, 8); });
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2 },
    [&]() { Convert(scan, two, vtkPolyDataToOBuffer::UNIFORM, 512, 8); });
  ASSERT_EQ(one->GetNumberOfSamples(), two->GetNumberOfSamples());
  for (const char* name :
    { vtkOBuffer::OffsetsArrayName(), vtkOBuffer::LocalIndexArrayName(), "InputId" })
  {
    vtkDataArray* a = one->GetPointData()->GetArray(name);
    vtkDataArray* b = two->GetPointData()->GetArray(name);
    for (vtkIdType v = 0; v < a->GetNumberOfValues(); ++v)
    {
      ASSERT_EQ(a->GetComponent(v / a->GetNumberOfComponents(), v % a->GetNumberOfComponents()),
        b->GetComponent(v / b->GetNumberOfComponents(), v % b->GetNumberOfComponents()));
    }
  }
}

TEST(PointsToOBuffer, ExplicitGridDropsPointsOutside)
{
  auto scan = ReadScan();
  double b[6];
  scan->GetBounds(b);
  const double half[6] = { b[0], 0.5 * (b[0] + b[1]), b[2], b[3], b[4], b[5] };
  const double spacing[3] = { 0.001, 0.001, 0.001 };
  vtkNew<vtkPolyDataToOBuffer> filter;
  filter->SetInputData(scan);
  filter->SetModeToNonuniform();
  filter->SetSpacing(spacing[0], spacing[1], spacing[2]);
  filter->SetBounds(half[0], half[1], half[2], half[3], half[4], half[5]);
  vtkNew<obuffer_test::ErrorObserver> warnings;
  warnings->Watch(filter);
  filter->Update();
  EXPECT_EQ(warnings->Warnings, 1); // the drop is reported
  EXPECT_EQ(warnings->Errors, 0);
  vtkOBuffer* ob = filter->GetOBufferOutput();
  vtkIdType inside = 0;
  for (vtkIdType i = 0; i < scan->GetNumberOfPoints(); ++i)
  {
    // The grid covers whole cells of 1 mm from half[0]: everything up to ceil(extent / 1 mm).
    const double limit = half[0] + std::ceil((half[1] - half[0]) / 0.001) * 0.001;
    inside += scan->GetPoint(i)[0] <= limit + 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(ob->GetNumberOfSamples(), inside);
  EXPECT_EQ(filter->GetNumberOfDroppedPoints(), scan->GetNumberOfPoints() - inside);
  EXPECT_DOUBLE_EQ(ob->GetSpacing()[0], 0.001);
}

// The same cloud moved by 1e9 or shrunk by 1e-9 gives the same samples in grid units.
TEST(PointsToOBuffer, HugeAndTinyCoordinatesGiveTheSameGridResult)
{
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::array<double, 3>> base(3000);
  for (auto& x : base)
  {
    x = { u(rng), u(rng), 0.5 * u(rng) };
  }
  auto reference = Cloud(base);
  vtkNew<vtkOBuffer> ref;
  ASSERT_TRUE(Convert(reference, ref, vtkPolyDataToOBuffer::NONUNIFORM, 64, 8));
  for (double scale : { 1e-9, 1e9, 1e12 })
  {
    for (double shift : { 0.0, 1e9 * scale })
    {
      std::vector<std::array<double, 3>> moved = base;
      for (auto& x : moved)
      {
        for (double& c : x)
        {
          c = c * scale + shift;
        }
      }
      auto cloud = Cloud(moved);
      vtkNew<vtkOBuffer> ob;
      ASSERT_TRUE(Convert(cloud, ob, vtkPolyDataToOBuffer::NONUNIFORM, 64, 8));
      ASSERT_EQ(ob->GetNumberOfSamples(), ref->GetNumberOfSamples());
      // The shifted bounds carry the round-off of numbers 1e9 times the extent (about 2^-23
      // relative); unshifted ones only a few ulps.
      EXPECT_NEAR(ob->GetSpacing()[0] / scale / ref->GetSpacing()[0], 1.0,
        shift == 0.0 ? 1e-14 : 1e-6);
      // Grid points agree exactly except where round-off of the shifted input (1e9 needs
      // 30 bits of the 53) moved a point across a cell face; offsets agree to that round-off.
      vtkIdType same = 0;
      for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
      {
        int a[3], b[3];
        ob->GetSampleGridPoint(i, a);
        ref->GetSampleGridPoint(i, b);
        same += (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) ? 1 : 0;
      }
      EXPECT_GE(same, ob->GetNumberOfSamples() - 3) << "scale " << scale << " shift " << shift;
    }
  }
}

TEST(PointsToOBuffer, BadInputIsAClearErrorWithNoOutput)
{
  vtkNew<vtkOBuffer> ob;
  // Empty.
  vtkNew<vtkPolyData> empty;
  EXPECT_FALSE(Convert(empty, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8));
  EXPECT_EQ(ob->GetNumberOfSamples(), 0);
  // NaN and Inf coordinates.
  for (double bad : { NAN, INFINITY, -INFINITY })
  {
    auto cloud = Cloud({ { 0, 0, 0 }, { 1, 1, 1 }, { 0.5, bad, 0.5 } });
    EXPECT_FALSE(Convert(cloud, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8));
    EXPECT_EQ(ob->GetNumberOfSamples(), 0);
  }
  // One point (zero extent) without a spacing; with a spacing it works.
  auto single = Cloud({ { 3, 4, 5 } });
  EXPECT_FALSE(Convert(single, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8));
  const double spacing[3] = { 0.5, 0.5, 0.5 };
  EXPECT_TRUE(Convert(single, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8, spacing));
  EXPECT_EQ(ob->GetNumberOfSamples(), 1);
  double x[3];
  ob->GetSamplePosition(0, x);
  EXPECT_NEAR(x[0], 3.0, 0.5 * 0.5 / 256);
  // Inverted explicit bounds.
  auto cloud = Cloud({ { 0, 0, 0 }, { 1, 1, 1 } });
  const double inverted[6] = { 1, 0, 0, 1, 0, 1 };
  EXPECT_FALSE(Convert(cloud, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8, spacing, inverted));
  const double unset[6] = { 1, -1, 1, -1, 1, -1 }; // the default: the input's bounds
  EXPECT_TRUE(Convert(cloud, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8, nullptr, unset));
  // Spacing is unset only as (0, 0, 0); a zero, negative or NaN component is an error.
  for (const auto& bad : { std::array<double, 3>{ 0.1, -0.1, 0.1 },
         std::array<double, 3>{ 0.5, 0.0, 0.5 }, std::array<double, 3>{ NAN, 0.1, 0.1 } })
  {
    EXPECT_FALSE(Convert(cloud, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8, bad.data()));
  }
  // A grid too fine to index.
  const double tiny[3] = { 1e-12, 1e-12, 1e-12 };
  EXPECT_FALSE(Convert(cloud, ob, vtkPolyDataToOBuffer::UNIFORM, 64, 8, tiny));
  EXPECT_EQ(ob->GetNumberOfSamples(), 0);
  // Adaptive has no meaning for a point cloud.
  EXPECT_FALSE(Convert(cloud, ob, vtkPolyDataToOBuffer::ADAPTIVE, 64, 8));
}

TEST(PointsToOBuffer, BackToPolyData)
{
  auto scan = ReadScan();
  vtkNew<vtkPolyDataToOBuffer> toOB;
  toOB->SetInputData(scan);
  toOB->SetModeToNonuniform();
  toOB->SetResolution(128);
  vtkNew<vtkOBufferToPolyData> back;
  back->SetInputConnection(toOB->GetOutputPort());
  back->Update();
  vtkPolyData* pd = back->GetOutput();
  EXPECT_STREQ(pd->GetClassName(), "vtkPolyData");
  ASSERT_EQ(pd->GetNumberOfPoints(), 40256);
  EXPECT_EQ(pd->GetNumberOfVerts(), 40256);
  EXPECT_EQ(pd->GetPointData()->GetArray(vtkOBuffer::OffsetsArrayName()), nullptr);
  EXPECT_EQ(pd->GetFieldData()->GetArray(vtkOBuffer::BrickKeysArrayName()), nullptr);
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(pd));
  EXPECT_NE(pd->GetPointData()->GetArray("InputId"), nullptr);
  EXPECT_EQ(pd->GetPoints()->GetDataType(), VTK_DOUBLE);
  vtkOBuffer* ob = toOB->GetOBufferOutput();
  obuffer_test::ExpectPointsAtSamples(ob, pd, 97);
  back->SetOutputPointsPrecision(vtkAlgorithm::SINGLE_PRECISION);
  back->GenerateVerticesOff();
  back->PassOBufferArraysOn();
  back->Update();
  EXPECT_EQ(back->GetOutput()->GetPoints()->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(back->GetOutput()->GetNumberOfVerts(), 0);
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(back->GetOutput()));

  // A non-O-buffer input is refused.
  vtkNew<vtkOBufferToPolyData> refuse;
  vtkNew<obuffer_test::ErrorObserver> errors;
  errors->Watch(refuse);
  errors->Watch(refuse->GetExecutive());
  refuse->SetInputData(scan);
  refuse->Update();
  EXPECT_EQ(refuse->GetOutput()->GetNumberOfPoints(), 0);
  EXPECT_NE(errors->AllErrors.find("not an O-buffer"), std::string::npos) << errors->AllErrors;
}
