// SPDX-License-Identifier: BSD-3-Clause
// Adaptive O-buffers (paper §2, Figure 1c): samples of level L keep b bits inside a subcell
// 2^-L cells wide (their offsets have b + L bits); data model, files, mesh conversion, splatting.
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkFloatArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferReader.h"
#include "vtkOBufferToPolyData.h"
#include "vtkOBufferWriter.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPoints.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSphereSource.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace
{
struct Placed
{
  double X[3];
  int Level;
};
} // namespace

// The decode error of a level-L sample is bounded by sqrt(3)/2 2^-(b+L) cells, for every b, L.
TEST(AdaptiveOBuffer, LevelsRefineThePrecision)
{
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 7.7); // inside the box [-0.25, 7.75)
  for (int bits : { 1, 4, 8, 12 })
  {
    vtkNew<vtkOBufferBuilder> builder;
    const double origin[3] = { 0, 0, 0 }, spacing[3] = { 0.5, 0.5, 0.5 };
    const int dims[3] = { 16, 16, 16 };
    ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, bits));
    builder->SetMaximumLevel(6);
    obuffer::Grid grid;
    for (int a = 0; a < 3; ++a)
    {
      grid.Origin[a] = 0;
      grid.Spacing[a] = 0.5;
      grid.Dimensions[a] = 16;
    }
    grid.BitsPerAxis = bits;
    std::vector<Placed> placed;
    vtkNew<vtkFloatArray> id;
    id->SetName("Id");
    builder->SetNumberOfSamples(3000);
    for (int i = 0; i < 3000; ++i)
    {
      Placed p{ { u(rng), u(rng), u(rng) }, i % 7 };
      std::int64_t ijk[3];
      double o[3];
      ASSERT_TRUE(grid.Locate(p.X, ijk, o));
      ASSERT_TRUE(builder->SetSample(i, ijk, o, p.Level));
      placed.push_back(p);
      id->InsertNextValue(static_cast<float>(i));
    }
    builder->GetSampleData()->AddArray(id);
    vtkNew<vtkOBuffer> ob;
    ASSERT_TRUE(builder->Finalize(ob));
    ASSERT_TRUE(ob->IsAdaptive());
    EXPECT_EQ(ob->GetOffsetsArray()->GetDataType(),
      bits + 6 > 8 ? VTK_UNSIGNED_SHORT : VTK_UNSIGNED_CHAR);
    vtkDataArray* ids = ob->GetPointData()->GetArray("Id");
    vtkUnsignedCharArray* levels = ob->GetLevelsArray();
    for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
    {
      const Placed& p = placed[static_cast<size_t>(ids->GetTuple1(s))];
      ASSERT_EQ(levels->GetValue(s), p.Level);
      double x[3];
      ob->GetSamplePosition(s, x);
      const double error = std::sqrt(vtkMath::Distance2BetweenPoints(x, p.X)) / 0.5;
      const int sampleBits = std::min(16, bits + p.Level);
      ASSERT_LE(error, std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -sampleBits) * (1 + 1e-9))
        << "bits " << bits << " level " << p.Level;
    }
    // A level beyond MaximumLevel is refused.
    builder->SetMaximumLevel(2);
    builder->SetNumberOfSamples(1);
    const std::int64_t ijk[3] = { 1, 1, 1 };
    const double o[3] = { 0, 0, 0 };
    EXPECT_FALSE(builder->SetSample(0, ijk, o, 3));
  }
}

TEST(AdaptiveOBuffer, StructureChecksTheLevels)
{
  vtkNew<vtkOBufferBuilder> builder;
  const double origin[3] = { 0, 0, 0 }, spacing[3] = { 1, 1, 1 };
  const int dims[3] = { 4, 4, 4 };
  builder->SetGrid(origin, spacing, dims, 3, 6);
  builder->SetMaximumLevel(4);
  builder->SetNumberOfSamples(2);
  const std::int64_t a[3] = { 1, 1, 1 }, b[3] = { 2, 2, 2 };
  const double o[3] = { 0.3, -0.2, 0.1 };
  builder->SetSample(0, a, o, 4); // 10 bits: uint16 offsets
  builder->SetSample(1, b, o, 0);
  vtkNew<vtkOBuffer> ob;
  ASSERT_TRUE(builder->Finalize(ob));
  std::string why;
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(ob, &why)) << why;
  // A level above 8, or an offset beyond its sample's bits, is refused.
  vtkNew<vtkOBuffer> broken;
  broken->DeepCopy(ob);
  broken->GetLevelsArray()->SetValue(0, 9);
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(broken, &why));
  broken->DeepCopy(ob);
  broken->GetLevelsArray()->SetValue(0, 0); // now 6 bits, but the offset used 10
  broken->GetOffsetsArray()->SetComponent(0, 0, 1000);
  EXPECT_FALSE(vtkOBuffer::HasOBufferStructure(broken, &why));
  EXPECT_NE(why.find("bits"), std::string::npos);
}

// Files keep adaptive O-buffers bit for bit.
TEST(AdaptiveOBuffer, FileRoundTrip)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(48);
  sphere->SetPhiResolution(48);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(triangles->GetOutputPort());
  convert->SetModeToAdaptive();
  convert->SetResolution(12);
  convert->SetBitsPerAxis(6);
  convert->SetMaximumError(0.01);
  convert->SetMaximumLevel(4);
  convert->Update();
  vtkOBuffer* ob = convert->GetOBufferOutput();
  ASSERT_TRUE(ob->IsAdaptive());
  ASSERT_GT(ob->GetLevelsArray()->GetValueRange()[1], 0);
  for (int compression : { 0, 6 })
  {
    vtkNew<vtkOBufferWriter> writer;
    writer->SetInputData(ob);
    writer->SetWriteToOutputString(true);
    writer->SetCompressionLevel(compression);
    writer->Write();
    vtkNew<vtkOBufferReader> reader;
    reader->SetReadFromInputString(true);
    reader->SetInputString(writer->GetOutputString());
    reader->Update();
    vtkOBuffer* back = reader->GetOBufferOutput();
    ASSERT_EQ(back->GetNumberOfSamples(), ob->GetNumberOfSamples()) << reader->GetLastError();
    ASSERT_TRUE(back->IsAdaptive());
    for (const char* name : { vtkOBuffer::OffsetsArrayName(), vtkOBuffer::LocalIndexArrayName(),
           vtkOBuffer::LevelsArrayName(), "Normals" })
    {
      vtkDataArray* x = ob->GetPointData()->GetArray(name);
      vtkDataArray* y = back->GetPointData()->GetArray(name);
      ASSERT_NE(y, nullptr) << name;
      ASSERT_EQ(x->GetDataType(), y->GetDataType()) << name;
      ASSERT_EQ(x->GetNumberOfValues(), y->GetNumberOfValues()) << name;
      ASSERT_EQ(0,
        std::memcmp(x->GetVoidPointer(0), y->GetVoidPointer(0),
          static_cast<size_t>(x->GetNumberOfValues() * x->GetDataTypeSize())))
        << name;
    }
  }
}

// Adaptive mode refines like nonuniform mode, and its subcell samples keep their precision.
TEST(AdaptiveOBuffer, MeshConversion)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(64);
  sphere->SetPhiResolution(64);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  auto convert = [&](int mode) {
    vtkNew<vtkPolyDataToOBuffer> filter;
    filter->SetInputConnection(triangles->GetOutputPort());
    filter->SetMode(mode);
    filter->SetResolution(10);
    filter->SetBitsPerAxis(4);
    filter->SetMaximumError(0.01);
    filter->SetMaximumLevel(4);
    filter->Update();
    auto out = vtkSmartPointer<vtkOBuffer>::New();
    out->ShallowCopy(filter->GetOutput());
    return out;
  };
  auto nonuniform = convert(vtkPolyDataToOBuffer::NONUNIFORM);
  auto adaptive = convert(vtkPolyDataToOBuffer::ADAPTIVE);
  EXPECT_FALSE(nonuniform->IsAdaptive());
  ASSERT_TRUE(adaptive->IsAdaptive());
  EXPECT_EQ(adaptive->GetNumberOfSamples(), nonuniform->GetNumberOfSamples());
  // On the unit sphere: every adaptive sample within its level's quantization of the surface
  // (plus the tessellation's chord error), nonuniform ones only within the base cell's.
  const double h = adaptive->GetSpacing()[0];
  const double chord = (1.0 - std::cos(vtkMath::Pi() / 64)) / h;
  vtkUnsignedCharArray* levels = adaptive->GetLevelsArray();
  int deep = 0;
  double worstAdaptive = 0, worstNonuniform = 0;
  for (vtkIdType s = 0; s < adaptive->GetNumberOfSamples(); ++s)
  {
    double x[3];
    adaptive->GetSamplePosition(s, x);
    const double d = std::fabs(vtkMath::Norm(x) - 1.0) / h;
    const int level = levels->GetValue(s);
    EXPECT_LE(d, chord + std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -(4 + level)) + 1e-9);
    deep += level >= 2 ? 1 : 0;
    worstAdaptive = std::max(worstAdaptive, level >= 2 ? d : 0.0);
    nonuniform->GetSamplePosition(s, x);
    worstNonuniform = std::max(worstNonuniform, std::fabs(vtkMath::Norm(x) - 1.0) / h);
  }
  EXPECT_GT(deep, 0);
  EXPECT_LT(worstAdaptive, worstNonuniform);
}

// An adaptive O-buffer as a point cloud: its positions at their levels' precision, and none
// of the O-buffer's own arrays (the levels among them) unless they are asked for.
TEST(AdaptiveOBuffer, ToPolyDataDropsTheStructureArrays)
{
  vtkNew<vtkSphereSource> sphere;
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(triangles->GetOutputPort());
  convert->SetMode(vtkPolyDataToOBuffer::ADAPTIVE);
  convert->SetResolution(8);
  convert->SetBitsPerAxis(4);
  convert->SetMaximumError(0.01);
  convert->SetMaximumLevel(3);
  vtkNew<vtkOBufferToPolyData> points;
  points->SetInputConnection(convert->GetOutputPort());
  points->Update();
  vtkOBuffer* ob = convert->GetOutput();
  ASSERT_TRUE(ob->IsAdaptive());
  vtkPolyData* cloud = points->GetOutput();
  obuffer_test::ExpectPointsAtSamples(ob, cloud);
  for (int a = 0; a < cloud->GetPointData()->GetNumberOfArrays(); ++a)
  {
    EXPECT_FALSE(vtkOBuffer::IsStructurePointArrayName(cloud->GetPointData()->GetArrayName(a)))
      << cloud->GetPointData()->GetArrayName(a);
  }
  for (int a = 0; a < cloud->GetFieldData()->GetNumberOfArrays(); ++a)
  {
    EXPECT_FALSE(vtkOBuffer::IsStructureFieldArrayName(cloud->GetFieldData()->GetArrayName(a)))
      << cloud->GetFieldData()->GetArrayName(a);
  }
  EXPECT_NE(cloud->GetPointData()->GetNormals(), nullptr);
  points->PassOBufferArraysOn();
  points->Update();
  EXPECT_NE(points->GetOutput()->GetPointData()->GetArray(vtkOBuffer::LevelsArrayName()), nullptr);
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(points->GetOutput()));
}
