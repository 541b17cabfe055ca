// SPDX-License-Identifier: BSD-3-Clause
// Merging O-buffers (paper §7, vtkMergeOBuffers): placement by re-quantization only, the
// output grid, the overlap rules, source ids, the union of the attributes, bad input, and the
// independence from the number of threads and from the input order.
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkMergeOBuffers.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkShortArray.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkStringArray.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace
{
using Configure = std::function<void(vtkMergeOBuffers*)>;

/// Random points in a box, with "PointId" (the point's index, to find it again after the
/// merge) and "Value" (float, a function of the position).
vtkSmartPointer<vtkPolyData> Cloud(vtkIdType n, unsigned seed, const double lo[3],
  const double hi[3])
{
  std::mt19937_64 random(seed);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkIntArray> ids;
  ids->SetName("PointId");
  vtkNew<vtkFloatArray> value;
  value->SetName("Value");
  for (vtkIdType i = 0; i < n; ++i)
  {
    double x[3];
    for (int a = 0; a < 3; ++a)
    {
      x[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(random);
    }
    points->InsertNextPoint(x);
    ids->InsertNextValue(static_cast<int>(i));
    value->InsertNextValue(static_cast<float>(x[0] + 2 * x[1] + 3 * x[2]));
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->GetPointData()->AddArray(ids);
  pd->GetPointData()->AddArray(value);
  return pd;
}

vtkSmartPointer<vtkPolyData> Points(const std::vector<std::array<double, 3>>& xyz)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkIntArray> ids;
  ids->SetName("PointId");
  for (const auto& x : xyz)
  {
    ids->InsertNextValue(static_cast<int>(points->InsertNextPoint(x.data())));
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->GetPointData()->AddArray(ids);
  return pd;
}

/// A point cloud as an O-buffer with cells of size h covering [lo, hi] (first grid point at
/// lo + h/2), every point kept unless mode is uniform.
vtkSmartPointer<vtkOBuffer> ToOBuffer(vtkPolyData* pd, double h, const double lo[3],
  const double hi[3], int bits, int mode = vtkPolyDataToOBuffer::NONUNIFORM)
{
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputData(pd);
  convert->SetSpacing(h, h, h);
  convert->SetBounds(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
  convert->SetBitsPerAxis(bits);
  convert->SetMode(mode);
  convert->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(convert->GetOutput());
  return ob;
}

void SetName(vtkDataObject* data, const char* name)
{
  vtkNew<vtkStringArray> names;
  names->SetName(vtkMergeOBuffers::InputNameArrayName());
  names->InsertNextValue(name);
  data->GetFieldData()->AddArray(names);
}

struct Merged
{
  vtkSmartPointer<vtkOBuffer> Output;
  int Errors = 0;
  int Warnings = 0;
  std::string LastError;
  std::string AllErrors;
  std::string LastWarning;
  vtkIdType Dropped = 0;
  vtkIdType Removed = 0;
  int Sources = 0;
};

Merged Merge(const std::vector<vtkDataObject*>& inputs, const Configure& configure = nullptr)
{
  vtkNew<vtkMergeOBuffers> merge;
  vtkNew<obuffer_test::ErrorObserver> observer;
  observer->Watch(merge);
  observer->Watch(merge->GetExecutive());
  for (vtkDataObject* input : inputs)
  {
    merge->AddInputData(input);
  }
  if (configure)
  {
    configure(merge);
  }
  merge->Update();
  Merged m;
  m.Output = vtkSmartPointer<vtkOBuffer>::New();
  m.Output->ShallowCopy(merge->GetOutput());
  m.Errors = observer->Errors;
  m.Warnings = observer->Warnings;
  m.LastError = observer->LastError;
  m.AllErrors = observer->AllErrors;
  m.LastWarning = observer->LastWarning;
  m.Dropped = merge->GetNumberOfDroppedSamples();
  m.Removed = merge->GetNumberOfRemovedSamples();
  m.Sources = merge->GetNumberOfSources();
  return m;
}

int SourceOf(vtkOBuffer* ob, vtkIdType s)
{
  return static_cast<int>(
    ob->GetPointData()->GetArray(vtkMergeOBuffers::SourceIdArrayName())->GetComponent(s, 0));
}

/// Sample index by "PointId".
std::map<int, vtkIdType> ByPointId(vtkOBuffer* ob)
{
  std::map<int, vtkIdType> map;
  vtkDataArray* ids = ob->GetPointData()->GetArray("PointId");
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    map[static_cast<int>(ids->GetComponent(s, 0))] = s;
  }
  return map;
}

/// The largest per-axis distance, in output cells, between each merged sample and the input
/// sample it came from (found by SourceId and PointId); every merged sample must have one.
double LargestPlacementError(vtkOBuffer* merged, const std::vector<vtkOBuffer*>& inputs)
{
  std::vector<std::map<int, vtkIdType>> maps;
  for (vtkOBuffer* in : inputs)
  {
    maps.push_back(in ? ByPointId(in) : std::map<int, vtkIdType>());
  }
  vtkDataArray* ids = merged->GetPointData()->GetArray("PointId");
  const double* h = merged->GetSpacing();
  double largest = 0.0;
  for (vtkIdType s = 0; s < merged->GetNumberOfSamples(); ++s)
  {
    const int source = SourceOf(merged, s);
    const auto found = maps.at(source).find(static_cast<int>(ids->GetComponent(s, 0)));
    EXPECT_NE(found, maps.at(source).end());
    double x[3], y[3];
    merged->GetSamplePosition(s, x);
    inputs[source]->GetSamplePosition(found->second, y);
    for (int a = 0; a < 3; ++a)
    {
      largest = std::max(largest, std::fabs(x[a] - y[a]) / h[a]);
    }
  }
  return largest;
}

/// Samples per output cell, each described by its quantized offsets and the given attributes.
using CellMap = std::map<std::array<int, 3>, std::multiset<std::vector<double>>>;
CellMap Cells(vtkOBuffer* ob, const std::vector<std::string>& attributes)
{
  CellMap cells;
  vtkDataArray* offsets = ob->GetOffsetsArray();
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    std::array<int, 3> ijk;
    ob->GetSampleGridPoint(s, ijk.data());
    std::vector<double> d;
    for (int a = 0; a < 3; ++a)
    {
      d.push_back(offsets->GetComponent(s, a));
    }
    for (const std::string& name : attributes)
    {
      d.push_back(ob->GetPointData()->GetArray(name.c_str())->GetComponent(s, 0));
    }
    cells[ijk].insert(d);
  }
  return cells;
}

/// Sources present per cell.
std::map<std::array<int, 3>, std::multiset<int>> SourcesPerCell(vtkOBuffer* ob)
{
  std::map<std::array<int, 3>, std::multiset<int>> cells;
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    std::array<int, 3> ijk;
    ob->GetSampleGridPoint(s, ijk.data());
    cells[ijk].insert(SourceOf(ob, s));
  }
  return cells;
}

const double Lo[3] = { 0.0, 0.0, 0.0 };
const double Hi[3] = { 1.0, 1.0, 1.0 };
} // namespace

// Two point clouds on grids of the same spacing whose origins are whole cells apart: every
// sample keeps its quantized offset exactly, and every sample is kept.
TEST(MergeOBuffers, AlignedGridsCopyTheQuantizedOffsets)
{
  const double h = 0.05;
  const double loB[3] = { 0.5, 0.25, 0.0 }, hiB[3] = { 1.5, 1.25, 1.0 };
  auto a = ToOBuffer(Cloud(3000, 1, Lo, Hi), h, Lo, Hi, 8);
  auto b = ToOBuffer(Cloud(2000, 2, loB, hiB), h, loB, hiB, 8);
  ASSERT_EQ(a->GetNumberOfSamples(), 3000);
  ASSERT_EQ(b->GetNumberOfSamples(), 2000);
  const Merged m = Merge({ a, b });
  ASSERT_EQ(m.Errors, 0) << m.AllErrors;
  vtkOBuffer* out = m.Output;
  EXPECT_EQ(out->GetNumberOfSamples(), 5000); // KEEP_ALL, nothing outside
  EXPECT_EQ(out->GetBitsPerAxis(), 8);
  EXPECT_EQ(out->GetSpacing()[0], h);
  // The origin is input A's (the first of the two equally fine grids) moved by whole cells.
  for (int k = 0; k < 3; ++k)
  {
    const double cells = (out->GetOrigin()[k] - a->GetOrigin()[k]) / h;
    EXPECT_NEAR(cells, std::round(cells), 1e-9);
  }
  EXPECT_LE(LargestPlacementError(out, { a, b }), 1e-9);
  // Bit-exact offsets.
  auto mapA = ByPointId(a), mapB = ByPointId(b);
  vtkDataArray* ids = out->GetPointData()->GetArray("PointId");
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    vtkOBuffer* in = SourceOf(out, s) == 0 ? a.Get() : b.Get();
    auto& map = SourceOf(out, s) == 0 ? mapA : mapB;
    const vtkIdType t = map[static_cast<int>(ids->GetComponent(s, 0))];
    for (int k = 0; k < 3; ++k)
    {
      ASSERT_EQ(
        out->GetOffsetsArray()->GetComponent(s, k), in->GetOffsetsArray()->GetComponent(t, k));
    }
  }
}

// Misaligned grids (shifted by a fraction of a cell, another spacing, fewer bits) re-quantize:
// every sample decodes within the output's quantization bound of its input position.
TEST(MergeOBuffers, MisalignedGridsRequantizeWithinTheBound)
{
  const double loB[3] = { 0.013, -0.21, 0.37 }, hiB[3] = { 1.1, 0.9, 1.2 };
  for (int bits : { 0, 4, 8, 12 })
  {
    auto a = ToOBuffer(Cloud(3000, 3, Lo, Hi), 0.04, Lo, Hi, bits);
    auto b = ToOBuffer(Cloud(2500, 4, loB, hiB), 0.0537, loB, hiB, 6);
    const Merged m = Merge({ b, a });
    ASSERT_EQ(m.Errors, 0) << m.AllErrors;
    vtkOBuffer* out = m.Output;
    EXPECT_EQ(out->GetNumberOfSamples(), 5500);
    // Finest grid: A's (input 1); bits: the largest (float offsets count as the largest).
    EXPECT_EQ(out->GetSpacing()[0], 0.04);
    EXPECT_EQ(out->GetBitsPerAxis(), bits == 0 ? 0 : std::max(bits, 6));
    const double bound = obuffer::QuantizationErrorPerAxis(out->GetBitsPerAxis());
    // Float offsets: float rounding, 2^-24 of a cell.
    const double tolerance = bits == 0 ? 1e-7 : 1e-9;
    EXPECT_LE(LargestPlacementError(out, { b, a }), bound + tolerance) << "bits " << bits;
    // Every position of the box has its nearest grid point in the grid.
    double bounds[6];
    out->GetPoints()->GetBounds(bounds);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_LE(out->GetOrigin()[k] - 0.5 * out->GetSpacing()[k], std::min(loB[k], Lo[k]));
      EXPECT_GE(out->GetOrigin()[k] + (out->GetDimensions()[k] - 0.5) * out->GetSpacing()[k],
        bounds[2 * k + 1]);
    }
  }
}

// A 2D O-buffer (an offset image in the plane z = 0.5) among 3D inputs: its samples are placed
// by their positions, in that plane, and it never gives the grid.
TEST(MergeOBuffers, TwoDimensionalInputsArePlacedByPosition)
{
  const double origin[3] = { 0.02, 0.03, 0.5 }, spacing[3] = { 0.05, 0.05, 1.0 };
  const int dims[3] = { 20, 20, 1 };
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 2, 8));
  vtkNew<vtkIntArray> ids;
  ids->SetName("PointId");
  std::mt19937_64 random(21);
  for (int i = 0; i < 500; ++i)
  {
    const double x[3] = { std::uniform_real_distribution<double>(0.0, 0.99)(random),
      std::uniform_real_distribution<double>(0.01, 1.0)(random), 0.5 };
    ASSERT_EQ(builder->InsertNextSample(x), i);
    ids->InsertNextValue(i);
  }
  builder->GetSampleData()->AddArray(ids);
  vtkNew<vtkOBuffer> image;
  ASSERT_TRUE(builder->Finalize(image));
  ASSERT_EQ(image->GetDimension(), 2);
  auto volume = ToOBuffer(Cloud(1000, 22, Lo, Hi), 0.04, Lo, Hi, 8);
  const Merged m = Merge({ image, volume });
  ASSERT_EQ(m.Errors, 0) << m.AllErrors;
  EXPECT_EQ(m.Output->GetDimension(), 3);
  EXPECT_EQ(m.Output->GetSpacing()[0], 0.04);
  EXPECT_EQ(m.Output->GetNumberOfSamples(), 1500);
  EXPECT_LE(LargestPlacementError(m.Output, { image, volume }),
    obuffer::QuantizationErrorPerAxis(8) + 1e-9);
}

// A CT-like volume (float offsets of zero, int16 scalars, as vtkImageDataToOBuffer makes them)
// and a mesh converted on the way: the voxels stay exactly on their grid points, the scalars
// are promoted to float without loss, and the mesh's normals survive.
TEST(MergeOBuffers, VolumeAndMeshConvertedOnTheWay)
{
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.1, 0.1, 0.1 };
  const int dims[3] = { 10, 10, 10 };
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 0));
  vtkNew<vtkShortArray> density;
  density->SetName("Scalars");
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
      {
        const int ijk[3] = { i, j, k };
        const double zero[3] = { 0.0, 0.0, 0.0 };
        builder->InsertNextSample(ijk, zero);
        density->InsertNextValue(static_cast<short>(-1000 + 30 * (i + 10 * j + 100 * k)));
      }
  builder->GetSampleData()->SetScalars(density);
  vtkNew<vtkOBuffer> ct;
  ASSERT_TRUE(builder->Finalize(ct));
  SetName(ct, "CT");

  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(0.45, 0.45, 0.45);
  sphere->SetRadius(0.3);
  sphere->SetThetaResolution(48);
  sphere->SetPhiResolution(48);
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(sphere->GetOutputPort());
  triangles->Update();
  vtkNew<vtkPolyData> mesh;
  mesh->ShallowCopy(triangles->GetOutput());
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("Scalars");
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    scalars->InsertNextValue(0.25f);
  }
  mesh->GetPointData()->SetScalars(scalars);

  const Merged m = Merge({ ct, mesh });
  ASSERT_EQ(m.Errors, 0) << m.AllErrors;
  vtkOBuffer* out = m.Output;
  EXPECT_EQ(out->GetBitsPerAxis(), 0);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(out->GetOrigin()[k], 0.0); // the CT's grid covers the sphere
    EXPECT_EQ(out->GetSpacing()[k], 0.1);
  }
  vtkDataArray* outScalars = out->GetPointData()->GetArray("Scalars");
  ASSERT_NE(outScalars, nullptr);
  EXPECT_EQ(outScalars->GetDataType(), VTK_FLOAT); // int16 and float
  EXPECT_EQ(out->GetPointData()->GetScalars(), outScalars);
  vtkDataArray* normals = out->GetPointData()->GetNormals();
  ASSERT_NE(normals, nullptr);
  EXPECT_STREQ(normals->GetName(), "Normals");

  // The mesh as the converter makes it on the same grid, for comparison.
  vtkNew<vtkPolyDataToOBuffer> alone;
  alone->SetInputData(mesh);
  alone->SetSpacing(0.1, 0.1, 0.1);
  alone->SetBounds(-0.05, 0.95, -0.05, 0.95, -0.05, 0.95);
  alone->SetBitsPerAxis(0);
  alone->Update();
  const vtkIdType meshSamples = alone->GetOBufferOutput()->GetNumberOfSamples();
  ASSERT_GT(meshSamples, 100);
  EXPECT_EQ(out->GetNumberOfSamples(), 1000 + meshSamples);

  vtkIdType voxels = 0, surface = 0;
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    double x[3], o[3], n[3];
    out->GetSamplePosition(s, x);
    out->GetSampleOffset(s, o);
    normals->GetTuple(s, n);
    int ijk[3];
    out->GetSampleGridPoint(s, ijk);
    if (SourceOf(out, s) == 0)
    {
      ++voxels;
      for (int k = 0; k < 3; ++k)
      {
        ASSERT_EQ(o[k], 0.0); // exactly on the grid point
        ASSERT_EQ(x[k], 0.1 * ijk[k]);
        ASSERT_TRUE(std::isnan(n[k])); // the CT has no normals
      }
      ASSERT_EQ(outScalars->GetComponent(s, 0), -1000 + 30 * (ijk[0] + 10 * ijk[1] + 100 * ijk[2]));
    }
    else
    {
      ++surface;
      const double r[3] = { x[0] - 0.45, x[1] - 0.45, x[2] - 0.45 };
      // On the (faceted) sphere: the facets are within 0.3 (1 - cos(pi/48)) = 0.0007 of it.
      EXPECT_NEAR(vtkMath::Norm(r), 0.3, 0.002);
      EXPECT_NEAR(vtkMath::Norm(n), 1.0, 1e-5);
      EXPECT_GT(vtkMath::Dot(n, r), 0.9 * 0.3); // outward
      EXPECT_FLOAT_EQ(outScalars->GetComponent(s, 0), 0.25f);
    }
  }
  EXPECT_EQ(voxels, 1000);
  EXPECT_EQ(surface, meshSamples);

  // Names and which source supplied which array.
  auto* names = vtkStringArray::SafeDownCast(
    out->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceNamesArrayName()));
  ASSERT_NE(names, nullptr);
  ASSERT_EQ(names->GetNumberOfValues(), 2);
  EXPECT_EQ(names->GetValue(0), "CT");
  EXPECT_EQ(names->GetValue(1), "Source 1");
  auto* has = vtkUnsignedCharArray::SafeDownCast(
    out->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceHasArrayArrayName()));
  ASSERT_NE(has, nullptr);
  ASSERT_EQ(has->GetNumberOfTuples(), 2);
  std::map<std::string, int> column;
  for (int c = 0; c < has->GetNumberOfComponents(); ++c)
  {
    column[has->GetComponentName(c)] = c;
  }
  ASSERT_EQ(column.count("Scalars"), 1u);
  ASSERT_EQ(column.count("Normals"), 1u);
  EXPECT_EQ(has->GetTypedComponent(0, column["Scalars"]), 1);
  EXPECT_EQ(has->GetTypedComponent(0, column["Normals"]), 0);
  EXPECT_EQ(has->GetTypedComponent(1, column["Scalars"]), 1);
  EXPECT_EQ(has->GetTypedComponent(1, column["Normals"]), 1);
}

namespace
{
// Grids of cells of 0.1 over [0, 1]^3: grid point i at 0.05 + 0.1 i. Input A is nonuniform with
// two samples in the cells of 0.25 and 0.55; input B has one in each: nearer than A's at 0.55,
// farther at 0.25; both have one sample alone in a cell of their own.
struct TwoInputs
{
  vtkSmartPointer<vtkOBuffer> A, B;
  TwoInputs()
  {
    auto a = Points({ { 0.25 + 0.02, 0.25, 0.25 }, { 0.25 - 0.03, 0.25, 0.25 },
      { 0.55 + 0.03, 0.55, 0.55 }, { 0.55 - 0.04, 0.55, 0.55 }, { 0.85, 0.15, 0.15 } });
    auto b = Points({ { 0.25 + 0.04, 0.25, 0.25 }, { 0.55 + 0.01, 0.55, 0.55 },
      { 0.15, 0.85, 0.15 } });
    A = ToOBuffer(a, 0.1, Lo, Hi, 8);
    B = ToOBuffer(b, 0.1, Lo, Hi, 8);
  }
};

/// The output cell of a world position.
std::array<int, 3> CellAt(vtkOBuffer* ob, double x, double y, double z)
{
  const double p[3] = { x, y, z };
  std::array<int, 3> ijk;
  for (int a = 0; a < 3; ++a)
  {
    ijk[a] = static_cast<int>(std::floor((p[a] - ob->GetOrigin()[a]) / ob->GetSpacing()[a] + 0.5));
  }
  return ijk;
}

/// Sources of the samples in the output cell of a world position.
std::multiset<int> At(vtkOBuffer* ob, double x, double y, double z)
{
  return SourcesPerCell(ob)[CellAt(ob, x, y, z)];
}
} // namespace

// The rules decide between inputs; the samples of one input are never thinned.
TEST(MergeOBuffers, CellRulesDecideBetweenInputsNotWithin)
{
  TwoInputs in;
  ASSERT_EQ(in.A->GetNumberOfSamples(), 5);
  ASSERT_EQ(in.B->GetNumberOfSamples(), 3);
  const std::multiset<int> a1{ 0 }, a2{ 0, 0 }, b1{ 1 }, all{ 0, 0, 1 };
  {
    Merged m = Merge({ in.A, in.B });
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 8);
    EXPECT_EQ(At(m.Output, 0.25, 0.25, 0.25), all);
    EXPECT_EQ(At(m.Output, 0.55, 0.55, 0.55), all);
    EXPECT_EQ(m.Removed, 0);
    // Order inside a cell: input order, then the input's own order.
    const std::array<int, 3> ijk = CellAt(m.Output, 0.55, 0.55, 0.55);
    vtkIdType range[2];
    ASSERT_TRUE(m.Output->FindCellSamples(ijk.data(), range));
    ASSERT_EQ(range[1] - range[0], 3);
    EXPECT_EQ(SourceOf(m.Output, range[0]), 0);
    EXPECT_EQ(SourceOf(m.Output, range[0] + 1), 0);
    EXPECT_EQ(SourceOf(m.Output, range[0] + 2), 1);
  }
  {
    Merged m = Merge({ in.A, in.B }, [](vtkMergeOBuffers* f) { f->SetCellRuleToKeepNearest(); });
    // A's nearest (0.02) beats B's (0.04): both A samples stay.
    EXPECT_EQ(At(m.Output, 0.25, 0.25, 0.25), a2);
    EXPECT_EQ(At(m.Output, 0.55, 0.55, 0.55), b1); // B's (0.01) beats A's (0.03)
    EXPECT_EQ(At(m.Output, 0.85, 0.15, 0.15), a1); // alone
    EXPECT_EQ(At(m.Output, 0.15, 0.85, 0.15), b1);
    EXPECT_EQ(m.Removed, 3);
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 5);
  }
  {
    // Later inputs win by default.
    Merged m = Merge({ in.A, in.B }, [](vtkMergeOBuffers* f) { f->SetCellRuleToKeepByPriority(); });
    EXPECT_EQ(At(m.Output, 0.25, 0.25, 0.25), b1);
    EXPECT_EQ(At(m.Output, 0.55, 0.55, 0.55), b1);
    EXPECT_EQ(At(m.Output, 0.85, 0.15, 0.15), a1);
    EXPECT_EQ(m.Removed, 4);
  }
  {
    Merged m = Merge({ in.A, in.B }, [](vtkMergeOBuffers* f) {
      f->SetCellRuleToKeepByPriority();
      f->SetInputPriority(0, 5.0);
    });
    EXPECT_EQ(At(m.Output, 0.25, 0.25, 0.25), a2);
    EXPECT_EQ(At(m.Output, 0.55, 0.55, 0.55), a2);
    EXPECT_EQ(At(m.Output, 0.15, 0.85, 0.15), b1);
    EXPECT_EQ(m.Removed, 2);
  }
  {
    // Equal priorities: the nearest decides.
    Merged m = Merge({ in.A, in.B }, [](vtkMergeOBuffers* f) {
      f->SetCellRuleToKeepByPriority();
      f->SetInputPriority(0, 1.0);
      f->SetInputPriority(1, 1.0);
    });
    EXPECT_EQ(At(m.Output, 0.25, 0.25, 0.25), a2);
    EXPECT_EQ(At(m.Output, 0.55, 0.55, 0.55), b1);
  }
}

// Priorities and the nearest rule on clouds that overlap everywhere, against an independent
// count from the KEEP_ALL merge.
TEST(MergeOBuffers, RulesAgreeWithTheKeepAllMerge)
{
  auto pA = Cloud(4000, 5, Lo, Hi);
  auto pB = Cloud(4000, 6, Lo, Hi);
  auto a = ToOBuffer(pA, 0.05, Lo, Hi, 8, vtkPolyDataToOBuffer::UNIFORM);
  auto b = ToOBuffer(pB, 0.05, Lo, Hi, 8, vtkPolyDataToOBuffer::UNIFORM);
  Merged all = Merge({ a, b });
  ASSERT_EQ(all.Errors, 0) << all.AllErrors;
  // Expected per cell from KEEP_ALL: the input of the higher priority / of the nearest sample.
  std::map<std::array<int, 3>, std::array<double, 2>> nearest; // per input, squared offset
  for (vtkIdType s = 0; s < all.Output->GetNumberOfSamples(); ++s)
  {
    std::array<int, 3> ijk;
    all.Output->GetSampleGridPoint(s, ijk.data());
    double o[3];
    all.Output->GetSampleOffset(s, o);
    auto& e = nearest.emplace(ijk, std::array<double, 2>{ { INFINITY, INFINITY } }).first->second;
    e[SourceOf(all.Output, s)] = std::min(e[SourceOf(all.Output, s)], vtkMath::Dot(o, o));
  }
  vtkIdType shared = 0, aWins = 0, ties = 0;
  for (auto& c : nearest)
  {
    if (std::isfinite(c.second[0]) && std::isfinite(c.second[1]))
    {
      ++shared;
      aWins += c.second[0] < c.second[1] ? 1 : 0;
      ties += c.second[0] == c.second[1] ? 1 : 0;
    }
  }
  ASSERT_GT(shared, 1000);
  Merged later = Merge({ a, b }, [](vtkMergeOBuffers* f) { f->SetCellRuleToKeepByPriority(); });
  EXPECT_EQ(later.Removed, shared);
  Merged first = Merge({ a, b }, [](vtkMergeOBuffers* f) {
    f->SetCellRuleToKeepByPriority();
    f->SetInputPriority(0, 2.5);
  });
  EXPECT_EQ(first.Removed, shared);
  Merged near = Merge({ a, b }, [](vtkMergeOBuffers* f) { f->SetCellRuleToKeepNearest(); });
  EXPECT_EQ(near.Removed, shared - ties);
  auto laterCells = SourcesPerCell(later.Output);
  auto firstCells = SourcesPerCell(first.Output);
  auto nearCells = SourcesPerCell(near.Output);
  vtkIdType aKept = 0;
  for (auto& c : nearest)
  {
    const bool inA = std::isfinite(c.second[0]), inB = std::isfinite(c.second[1]);
    const std::multiset<int> expectLater = inB ? std::multiset<int>{ 1 } : std::multiset<int>{ 0 };
    const std::multiset<int> expectFirst = inA ? std::multiset<int>{ 0 } : std::multiset<int>{ 1 };
    ASSERT_EQ(laterCells[c.first], expectLater);
    ASSERT_EQ(firstCells[c.first], expectFirst);
    std::multiset<int> expectNear;
    if (inA && (!inB || c.second[0] <= c.second[1]))
    {
      expectNear.insert(0);
    }
    if (inB && (!inA || c.second[1] <= c.second[0]))
    {
      expectNear.insert(1);
    }
    ASSERT_EQ(nearCells[c.first], expectNear);
    aKept += (inA && inB && expectNear.count(0) && !expectNear.count(1)) ? 1 : 0;
  }
  EXPECT_EQ(aKept, aWins);
}

// A+B and B+A hold the same samples in every cell (up to the source ids) under KEEP_ALL and
// KEEP_NEAREST, exact ties included (they keep both inputs).
TEST(MergeOBuffers, InputOrderDoesNotChangeTheSamplesOfACell)
{
  const double loB[3] = { 0.02, 0.03, -0.01 }, hiB[3] = { 1.02, 1.03, 0.99 };
  auto pA = Cloud(3000, 7, Lo, Hi);
  auto pB = Cloud(3000, 8, loB, hiB);
  auto a = ToOBuffer(pA, 0.05, Lo, Hi, 8);
  auto b = ToOBuffer(pB, 0.045, loB, hiB, 8);
  for (int rule : { vtkMergeOBuffers::KEEP_ALL, vtkMergeOBuffers::KEEP_NEAREST })
  for (bool explicitGrid : { false, true })
  {
    // The default grid is B's (the finer) both ways; the explicit one suits neither input.
    auto configure = [rule, explicitGrid](vtkMergeOBuffers* f) {
      f->SetCellRule(rule);
      if (explicitGrid)
      {
        f->SetSpacing(0.05, 0.05, 0.05);
        f->SetBounds(-0.1, 1.1, -0.1, 1.1, -0.1, 1.1);
      }
    };
    Merged ab = Merge({ a, b }, configure);
    Merged ba = Merge({ b, a }, configure);
    ASSERT_EQ(ab.Errors + ba.Errors, 0) << ab.AllErrors << ba.AllErrors;
    EXPECT_EQ(ab.Output->GetNumberOfSamples(), ba.Output->GetNumberOfSamples());
    if (rule == vtkMergeOBuffers::KEEP_ALL)
    {
      EXPECT_EQ(ab.Output->GetNumberOfSamples(), 6000);
    }
    else
    {
      EXPECT_GT(ab.Removed, 500);
    }
    EXPECT_EQ(Cells(ab.Output, { "Value" }), Cells(ba.Output, { "Value" })) << "rule " << rule;
  }
  // Exact ties (the same O-buffer twice) keep both inputs.
  Merged twice = Merge({ a, a }, [](vtkMergeOBuffers* f) { f->SetCellRuleToKeepNearest(); });
  EXPECT_EQ(twice.Removed, 0);
  EXPECT_EQ(twice.Output->GetNumberOfSamples(), 2 * a->GetNumberOfSamples());
}

// SourceId and SourceNames, through a merge of a merge; an invalid SourceId is ignored.
TEST(MergeOBuffers, SourceIdsComposeThroughMergesOfMerges)
{
  TwoInputs in;
  auto c = ToOBuffer(Points({ { 0.45, 0.45, 0.45 }, { 0.75, 0.75, 0.75 } }), 0.1, Lo, Hi, 8);
  SetName(in.A, "scan A");
  SetName(in.B, "scan B");
  Merged first = Merge({ in.A, in.B });
  ASSERT_EQ(first.Sources, 2);
  vtkNew<vtkPolyData> empty;
  SetName(empty, "nothing");
  // SetInputName names a plain source, not a merge's sources.
  Merged second = Merge({ c, empty, first.Output }, [](vtkMergeOBuffers* f) {
    f->SetInputName(0, "probe");
    f->SetInputName(2, "ignored");
  });
  ASSERT_EQ(second.Errors, 0) << second.AllErrors;
  EXPECT_EQ(second.Sources, 4);
  auto* names = vtkStringArray::SafeDownCast(
    second.Output->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceNamesArrayName()));
  ASSERT_NE(names, nullptr);
  ASSERT_EQ(names->GetNumberOfValues(), 4);
  EXPECT_EQ(names->GetValue(0), "probe");
  EXPECT_EQ(names->GetValue(1), "nothing");
  EXPECT_EQ(names->GetValue(2), "scan A");
  EXPECT_EQ(names->GetValue(3), "scan B");
  vtkDataArray* ids =
    second.Output->GetPointData()->GetArray(vtkMergeOBuffers::SourceIdArrayName());
  ASSERT_NE(ids, nullptr);
  EXPECT_EQ(ids->GetDataType(), VTK_INT);
  std::map<int, int> count;
  for (vtkIdType s = 0; s < second.Output->GetNumberOfSamples(); ++s)
  {
    ++count[SourceOf(second.Output, s)];
  }
  EXPECT_EQ(count, (std::map<int, int>{ { 0, 2 }, { 2, 5 }, { 3, 3 } }));
  // Each sample of sources 2 and 3 is at the position of its sample in A or B.
  EXPECT_LE(LargestPlacementError(second.Output, { c, nullptr, in.A, in.B }), 1e-9);

  // A SourceId that is not one: floats.
  vtkNew<vtkOBuffer> odd;
  odd->ShallowCopy(in.A);
  vtkNew<vtkFloatArray> bogus;
  bogus->SetName(vtkMergeOBuffers::SourceIdArrayName());
  bogus->SetNumberOfTuples(odd->GetNumberOfSamples());
  bogus->Fill(0.5);
  odd->GetPointData()->AddArray(bogus);
  Merged third = Merge({ in.B, odd });
  EXPECT_EQ(third.Errors, 0);
  EXPECT_GE(third.Warnings, 1);
  EXPECT_NE(third.LastWarning.find("SourceId"), std::string::npos);
  EXPECT_EQ(third.Sources, 2);
  for (vtkIdType s = 0; s < third.Output->GetNumberOfSamples(); ++s)
  {
    const int id = SourceOf(third.Output, s);
    ASSERT_TRUE(id == 0 || id == 1);
  }
}

// The union of the attributes: promotion, defaults, dropped arrays, and the record of which
// source had what.
TEST(MergeOBuffers, AttributeUnionPromotesAndFillsDefaults)
{
  auto a = Points({ { 0.15, 0.15, 0.15 }, { 0.35, 0.35, 0.35 } });
  auto b = Points({ { 0.55, 0.55, 0.55 } });
  auto add = [](vtkPolyData* pd, vtkDataArray* array, int components, double value) {
    array->SetNumberOfComponents(components);
    array->SetNumberOfTuples(pd->GetNumberOfPoints());
    array->Fill(value);
    pd->GetPointData()->AddArray(array);
  };
  vtkNew<vtkShortArray> shortA;
  shortA->SetName("I16");
  add(a, shortA, 1, -7);
  vtkNew<vtkUnsignedShortArray> ushortB;
  ushortB->SetName("I16");
  add(b, ushortB, 1, 60000);
  vtkNew<vtkFloatArray> onlyA;
  onlyA->SetName("OnlyA");
  add(a, onlyA, 1, 1.5);
  vtkNew<vtkIntArray> onlyB;
  onlyB->SetName("OnlyB");
  add(b, onlyB, 1, 42);
  vtkNew<vtkDoubleArray> vecA;
  vecA->SetName("Mixed");
  add(a, vecA, 3, 1.0);
  vtkNew<vtkDoubleArray> vecB;
  vecB->SetName("Mixed");
  add(b, vecB, 2, 1.0);
  vtkNew<vtkIntArray> i32;
  i32->SetName("I32F");
  add(a, i32, 1, 16777217); // 2^24 + 1: not a float
  vtkNew<vtkFloatArray> f32;
  f32->SetName("I32F");
  add(b, f32, 1, 0.5);
  vtkNew<vtkFloatArray> normals;
  normals->SetName("Normals");
  add(b, normals, 3, 0.0);
  normals->SetComponent(0, 2, 1.0);

  auto obA = ToOBuffer(a, 0.1, Lo, Hi, 8);
  auto obB = ToOBuffer(b, 0.1, Lo, Hi, 8);
  Merged m = Merge({ obA, obB });
  ASSERT_EQ(m.Errors, 0) << m.AllErrors;
  EXPECT_GE(m.Warnings, 1); // "Mixed"
  vtkPointData* pd = m.Output->GetPointData();
  EXPECT_EQ(pd->GetArray("Mixed"), nullptr);
  ASSERT_NE(pd->GetArray("I16"), nullptr);
  EXPECT_EQ(pd->GetArray("I16")->GetDataType(), VTK_INT);
  EXPECT_EQ(pd->GetArray("OnlyA")->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(pd->GetArray("OnlyB")->GetDataType(), VTK_INT);
  EXPECT_EQ(pd->GetArray("I32F")->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(pd->GetNormals(), pd->GetArray("Normals")); // made active
  for (vtkIdType s = 0; s < m.Output->GetNumberOfSamples(); ++s)
  {
    const bool fromA = SourceOf(m.Output, s) == 0;
    EXPECT_EQ(pd->GetArray("I16")->GetComponent(s, 0), fromA ? -7 : 60000);
    const double onlyAValue = pd->GetArray("OnlyA")->GetComponent(s, 0);
    EXPECT_TRUE(fromA ? onlyAValue == 1.5 : std::isnan(onlyAValue));
    EXPECT_EQ(pd->GetArray("OnlyB")->GetComponent(s, 0), fromA ? 0 : 42);
    EXPECT_EQ(pd->GetArray("I32F")->GetComponent(s, 0), fromA ? 16777217.0 : 0.5);
    const double nz = pd->GetArray("Normals")->GetComponent(s, 2);
    EXPECT_TRUE(fromA ? std::isnan(nz) : nz == 1.0);
  }
  auto* has = vtkUnsignedCharArray::SafeDownCast(
    m.Output->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceHasArrayArrayName()));
  ASSERT_NE(has, nullptr);
  std::map<std::string, std::array<int, 2>> table;
  for (int c = 0; c < has->GetNumberOfComponents(); ++c)
  {
    table[has->GetComponentName(c)] = { { has->GetTypedComponent(0, c),
      has->GetTypedComponent(1, c) } };
  }
  const std::map<std::string, std::array<int, 2>> expected{ { "PointId", { { 1, 1 } } },
    { "I16", { { 1, 1 } } }, { "OnlyA", { { 1, 0 } } }, { "OnlyB", { { 0, 1 } } },
    { "I32F", { { 1, 1 } } }, { "Normals", { { 0, 1 } } } };
  EXPECT_EQ(table, expected);

  // A merge of this merge keeps the record per source.
  auto c = ToOBuffer(Points({ { 0.75, 0.75, 0.75 } }), 0.1, Lo, Hi, 8);
  Merged again = Merge({ m.Output, c });
  has = vtkUnsignedCharArray::SafeDownCast(
    again.Output->GetFieldData()->GetAbstractArray(vtkMergeOBuffers::SourceHasArrayArrayName()));
  ASSERT_NE(has, nullptr);
  ASSERT_EQ(has->GetNumberOfTuples(), 3);
  for (int col = 0; col < has->GetNumberOfComponents(); ++col)
  {
    const std::string name = has->GetComponentName(col);
    EXPECT_EQ(has->GetTypedComponent(0, col), expected.at(name)[0]) << name;
    EXPECT_EQ(has->GetTypedComponent(1, col), expected.at(name)[1]) << name;
    EXPECT_EQ(has->GetTypedComponent(2, col), name == "PointId" ? 1 : 0) << name;
  }
}

// The grid: GridInput, explicit spacing and bounds (samples outside dropped and counted),
// explicit bits.
TEST(MergeOBuffers, ExplicitAndChosenGrids)
{
  auto a = ToOBuffer(Cloud(2000, 9, Lo, Hi), 0.05, Lo, Hi, 8);
  auto b = ToOBuffer(Cloud(1000, 10, Lo, Hi), 0.1, Lo, Hi, 4);
  {
    Merged m = Merge({ a, b }, [](vtkMergeOBuffers* f) { f->SetGridInput(1); });
    ASSERT_EQ(m.Errors, 0) << m.AllErrors;
    EXPECT_EQ(m.Output->GetSpacing()[0], 0.1);
    EXPECT_EQ(m.Output->GetBitsPerAxis(), 8);
    for (int k = 0; k < 3; ++k)
    {
      const double cells = (m.Output->GetOrigin()[k] - b->GetOrigin()[k]) / 0.1;
      EXPECT_NEAR(cells, std::round(cells), 1e-9);
    }
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 3000);
    EXPECT_LE(
      LargestPlacementError(m.Output, { a, b }), obuffer::QuantizationErrorPerAxis(8) + 1e-9);
  }
  {
    // Half of the unit cube, in cells of 1/16 (exact in binary: 8 cells across x).
    Merged m = Merge({ a, b }, [](vtkMergeOBuffers* f) {
      f->SetSpacing(0.0625, 0.0625, 0.0625);
      f->SetBounds(0.0, 0.5, 0.0, 1.0, 0.0, 1.0);
      f->SetBitsPerAxis(10);
    });
    ASSERT_EQ(m.Errors, 0) << m.AllErrors;
    EXPECT_EQ(m.Output->GetBitsPerAxis(), 10);
    EXPECT_EQ(m.Output->GetDimensions()[0], 8);
    EXPECT_EQ(m.Output->GetOrigin()[0], 0.03125);
    vtkIdType outside = 0;
    for (vtkOBuffer* in : { a.Get(), b.Get() })
    {
      for (vtkIdType s = 0; s < in->GetNumberOfSamples(); ++s)
      {
        outside += in->GetPoints()->GetPoint(s)[0] > 0.5 ? 1 : 0;
      }
    }
    ASSERT_GT(outside, 1000);
    EXPECT_EQ(m.Dropped, outside);
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 3000 - outside);
    EXPECT_GE(m.Warnings, 1);
    EXPECT_LE(
      LargestPlacementError(m.Output, { a, b }), obuffer::QuantizationErrorPerAxis(10) + 1e-9);
  }
  {
    // Only plain inputs: Resolution cells along the longest axis, 8 bits.
    Merged m = Merge({ Cloud(100, 11, Lo, Hi) }, [](vtkMergeOBuffers* f) {
      f->SetResolution(20);
      f->SetConversionModeToNonuniform();
    });
    ASSERT_EQ(m.Errors, 0) << m.AllErrors;
    EXPECT_EQ(m.Output->GetBitsPerAxis(), 8);
    EXPECT_NEAR(m.Output->GetSpacing()[0] * 20, 1.0, 0.01);
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 100);
  }
}

// Bad input: a clear error and no output.
TEST(MergeOBuffers, BadInputIsAClearErrorWithNoOutput)
{
  auto good = ToOBuffer(Cloud(200, 12, Lo, Hi), 0.1, Lo, Hi, 8);
  auto expectError = [](const Merged& m, const char* words) {
    EXPECT_GE(m.Errors, 1) << words;
    EXPECT_NE(m.AllErrors.find(words), std::string::npos) << m.AllErrors;
    EXPECT_EQ(m.Output->GetNumberOfSamples(), 0) << words;
  };
  expectError(Merge({}), "No input");
  auto nan = Cloud(50, 13, Lo, Hi);
  nan->GetPoints()->SetPoint(17, 0.5, std::nan(""), 0.5);
  expectError(Merge({ good, nan }), "Input 1: point 17");
  expectError(Merge({ good }, [](vtkMergeOBuffers* f) { f->SetSpacing(0.1, -0.1, 0.1); }),
    "Spacing must be positive");
  expectError(Merge({ good }, [](vtkMergeOBuffers* f) { f->SetBounds(0, 1, 1, 0, 0, 1); }),
    "inverted");
  expectError(Merge({ good }, [](vtkMergeOBuffers* f) {
    f->SetSpacing(1e-10, 1e-10, 1e-10);
  }),
    "2^30");
  expectError(Merge({ good }, [](vtkMergeOBuffers* f) {
    f->SetSpacing(0.1, 0.1, 0.1);
    f->SetBounds(5, 6, 5, 6, 5, 6);
  }),
    "None of the inputs' samples");
  expectError(
    Merge({ good, Cloud(10, 14, Lo, Hi) }, [](vtkMergeOBuffers* f) { f->SetGridInput(1); }),
    "GridInput 1");
  vtkNew<vtkPolyData> broken;
  broken->ShallowCopy(good);
  broken->GetFieldData()->RemoveArray(vtkOBuffer::BrickStartsArrayName());
  expectError(Merge({ good, broken }), "Input 1 carries O-buffer arrays");
  vtkNew<vtkPolyData> empty;
  expectError(Merge({ empty }), "Every input is empty");
  // The converter's refusal, repeated with the input's index.
  expectError(Merge({ good, Cloud(10, 15, Lo, Hi) },
                [](vtkMergeOBuffers* f) { f->SetConversionModeToAdaptive(); }),
    "Input 1 (a plain vtkPolyData) could not be converted");
  // The same filter runs again after an error.
  Merged ok = Merge({ good, Cloud(10, 16, Lo, Hi) });
  EXPECT_EQ(ok.Errors, 0) << ok.AllErrors;
  EXPECT_EQ(ok.Output->GetNumberOfSamples(), 200 + 10);
}

// The output is bit for bit the same on one and on two threads.
TEST(MergeOBuffers, SameResultOnOneAndTwoThreads)
{
  const double loB[3] = { 0.011, 0.02, 0.03 }, hiB[3] = { 1.1, 1.2, 1.3 };
  auto a = ToOBuffer(Cloud(120000, 17, Lo, Hi), 0.01, Lo, Hi, 8);
  auto b = ToOBuffer(Cloud(80000, 18, loB, hiB), 0.013, loB, hiB, 8);
  auto c = Cloud(50000, 19, Lo, hiB);
  for (int rule : { vtkMergeOBuffers::KEEP_ALL, vtkMergeOBuffers::KEEP_NEAREST,
         vtkMergeOBuffers::KEEP_BY_PRIORITY })
  {
    auto configure = [rule](vtkMergeOBuffers* f) { f->SetCellRule(rule); };
    Merged one, two;
    int threads = 0;
    vtkSMPTools::LocalScope(
      vtkSMPTools::Config{ 1 }, [&]() { one = Merge({ a, b, c }, configure); });
    vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2 }, [&]() {
      threads = vtkSMPTools::GetEstimatedNumberOfThreads();
      two = Merge({ a, b, c }, configure);
    });
    EXPECT_EQ(threads, 2) << "the two-thread run was not threaded (backend "
                          << vtkSMPTools::GetBackend() << ")";
    ASSERT_EQ(one.Errors + two.Errors, 0) << one.AllErrors << two.AllErrors;
    EXPECT_EQ(one.Removed, two.Removed);
    if (rule != vtkMergeOBuffers::KEEP_ALL)
    {
      EXPECT_GT(one.Removed, 1000);
    }
    obuffer_test::ExpectIdentical(one.Output, two.Output);
  }
}
