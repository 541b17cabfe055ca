// SPDX-License-Identifier: BSD-3-Clause
// Coarse levels of an O-buffer (paper §5, vtkCoarsenOBuffer): the coarse grid, a sphere's
// surface kept on the surface and without holes, a volume's box filter of a linear field,
// sources and sheets kept apart, attribute means, bad input, field data, and the independence
// from the number of threads. Every expectation is computed here from the input samples.
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkCoarsenOBuffer.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkImageDataToOBuffer.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkStaticPointLocator.h"
#include "vtkStringArray.h"
#include "vtkTriangleFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace
{
struct Coarsened
{
  vtkSmartPointer<vtkOBuffer> Output;
  vtkSmartPointer<vtkIdTypeArray> Map; // with `map`: the input-to-output map, else null
  int Errors = 0;
  int Warnings = 0;
  std::string AllErrors;
  std::string LastWarning;
};

/// Run the filter on `input`, recording its errors and warnings (and its map, with `map`).
Coarsened Coarsen(vtkDataObject* input, int levels = 1, bool map = false)
{
  vtkNew<vtkCoarsenOBuffer> coarsen;
  vtkNew<obuffer_test::ErrorObserver> observer;
  observer->Watch(coarsen);
  observer->Watch(coarsen->GetExecutive());
  coarsen->SetInputData(input);
  coarsen->SetLevels(levels);
  coarsen->SetGenerateFineToCoarseMap(map);
  coarsen->Update();
  Coarsened c;
  c.Output = vtkSmartPointer<vtkOBuffer>::New();
  c.Output->ShallowCopy(coarsen->GetOutput());
  c.Map = coarsen->GetFineToCoarseMap();
  c.Errors = observer->Errors;
  // The map exists when asked for and the filter ran.
  EXPECT_EQ(c.Map != nullptr, map && c.Errors == 0);
  c.Warnings = observer->Warnings;
  c.AllErrors = observer->AllErrors;
  c.LastWarning = observer->LastWarning;
  return c;
}

using Point = std::array<double, 3>;
using Cell = std::array<std::int64_t, 3>;

Point PositionOf(vtkOBuffer* ob, vtkIdType s)
{
  Point x;
  ob->GetSamplePosition(s, x.data());
  return x;
}

/// The grid point of a grid (origin, spacing, dims) nearest to x, by the conventions of
/// OBufferGrid.h (half way goes up), computed directly rather than with obuffer::Grid.
Cell NearestGridPoint(const Point& x, const double origin[3], const double spacing[3],
  const int dims[3], int dimension = 3)
{
  Cell ijk{ { 0, 0, 0 } };
  for (int a = 0; a < dimension; ++a)
  {
    const double u = (x[a] - origin[a]) / spacing[a];
    ijk[a] = std::min<std::int64_t>(
      dims[a] - 1, std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(u + 0.5))));
  }
  return ijk;
}

Cell GridPointOf(vtkOBuffer* ob, vtkIdType s)
{
  int ijk[3];
  ob->GetSampleGridPoint(s, ijk);
  return { { ijk[0], ijk[1], ijk[2] } };
}

vtkSmartPointer<vtkPolyData> Triangulate(vtkAlgorithm* source)
{
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(source->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}

/// The unit sphere, finely tessellated, as a uniform O-buffer of `resolution` cells across.
vtkSmartPointer<vtkOBuffer> SphereOBuffer(int resolution)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(200);
  sphere->SetPhiResolution(200);
  auto mesh = Triangulate(sphere);
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputData(mesh);
  convert->SetResolution(resolution);
  convert->SetBitsPerAxis(8);
  convert->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(convert->GetOutput());
  return ob;
}

/// A 32^3 image of the linear field s = 2x + 3y - z + 5 (double), anisotropic spacing, as an
/// O-buffer of every voxel (zero offsets quantized with 8 bits).
const double FieldGradient[3] = { 2.0, 3.0, -1.0 };
double Field(const Point& x)
{
  return FieldGradient[0] * x[0] + FieldGradient[1] * x[1] + FieldGradient[2] * x[2] + 5.0;
}

vtkSmartPointer<vtkOBuffer> LinearVolume()
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(32, 32, 32);
  image->SetOrigin(0.3, -1.0, 2.0);
  image->SetSpacing(0.1, 0.2, 0.15);
  vtkNew<vtkDoubleArray> field;
  field->SetName("Field");
  field->SetNumberOfTuples(32 * 32 * 32);
  for (vtkIdType v = 0; v < field->GetNumberOfTuples(); ++v)
  {
    Point x;
    image->GetPoint(v, x.data());
    field->SetValue(v, Field(x));
  }
  image->GetPointData()->SetScalars(field);
  vtkNew<vtkImageDataToOBuffer> convert;
  convert->SetInputData(image);
  convert->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(convert->GetOutput());
  return ob;
}

/// Coarsen a volume of the linear field one level: one sample per coarse cell that holds
/// voxels (counted here: the coarse grid points nearest to the decoded voxels, 17 per axis, as
/// coarse point I holds voxels 2I - 1 and 2I, point 0 voxel 0, point 16 voxel 31), and, when
/// `values`, each sample's value (the mean of its voxels') equal to the field at its position.
void ExpectBoxFilterOfTheLinearField(vtkOBuffer* input, bool values)
{
  const Coarsened c = Coarsen(input, 1);
  ASSERT_EQ(c.Errors, 0) << c.AllErrors;
  vtkOBuffer* out = c.Output;
  std::set<Cell> expectedCells;
  for (vtkIdType s = 0; s < input->GetNumberOfSamples(); ++s)
  {
    expectedCells.insert(NearestGridPoint(
      PositionOf(input, s), out->GetOrigin(), out->GetSpacing(), out->GetDimensions()));
  }
  EXPECT_EQ(expectedCells.size(), 17u * 17u * 17u);
  ASSERT_EQ(out->GetNumberOfSamples(), static_cast<vtkIdType>(expectedCells.size()));
  std::set<Cell> gotCells;
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    gotCells.insert(GridPointOf(out, s));
  }
  EXPECT_TRUE(gotCells == expectedCells) << "the output's cells are not the voxels' cells";
  vtkDataArray* field = out->GetPointData()->GetArray("Field");
  ASSERT_NE(field, nullptr);
  EXPECT_EQ(field->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(out->GetPointData()->GetScalars(), field) << "the scalars stay active";
  if (!values)
  {
    return;
  }
  // The mean of a linear field over the voxels is its value at their centroid. The position
  // error per axis is at most the fine decoding error (2^-9 fine cells, kept by the mean) plus
  // the coarse quantization (2^-9 coarse cells), so the value error is at most
  // q sum_a |g_a| (h_a + H_a), q = 2^-9, plus a round-off of 1e-9.
  const double q = obuffer::QuantizationErrorPerAxis(8);
  double tolerance = 1e-9;
  for (int a = 0; a < 3; ++a)
  {
    tolerance += q * std::fabs(FieldGradient[a]) * (input->GetSpacing()[a] + out->GetSpacing()[a]);
  }
  double worst = 0.0;
  vtkIdType wrong = 0;
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    const double e = std::fabs(field->GetComponent(s, 0) - Field(PositionOf(out, s)));
    worst = std::max(worst, e);
    wrong += e > tolerance ? 1 : 0;
  }
  EXPECT_LE(worst, tolerance) << wrong << " of " << out->GetNumberOfSamples()
                              << " samples are not at their voxels' centroid";
}
} // namespace

// The coarse grid: the input's origin and bits, the spacing times 2^Levels, just enough points
// to hold the input's box (D = ceil((d - 1/2) / 2^L + 1/2)), every sample inside its box. The
// samples include the corners of the input's box, where that formula is tight.
TEST(CoarsenOBuffer, CoarseGridHoldsTheInputBox)
{
  for (int dimension : { 3, 2 })
  {
    const double origin[3] = { 0.3, -1.2, dimension == 3 ? 2.5 : 0.75 };
    const double spacing[3] = { 0.1, 0.25, dimension == 3 ? 0.07 : 1.0 };
    const int dims[3] = { 37, 20, dimension == 3 ? 5 : 1 };
    vtkNew<vtkOBufferBuilder> builder;
    ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, dimension, 6));
    std::mt19937_64 random(7);
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = a < dimension ? origin[a] - 0.5 * spacing[a] : origin[a];
      hi[a] = a < dimension ? origin[a] + (dims[a] - 0.5) * spacing[a] : origin[a];
    }
    for (int c = 0; c < 8; ++c)
    {
      const double x[3] = { c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2] };
      ASSERT_GE(builder->InsertNextSample(x), 0) << "corner " << c;
    }
    for (int i = 0; i < 3000; ++i)
    {
      double x[3];
      for (int a = 0; a < 3; ++a)
      {
        x[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(random);
      }
      ASSERT_GE(builder->InsertNextSample(x), 0);
    }
    vtkNew<vtkOBuffer> input;
    ASSERT_TRUE(builder->Finalize(input));
    for (int levels : { 1, 2 })
    {
      const Coarsened c = Coarsen(input, levels);
      ASSERT_EQ(c.Errors, 0) << c.AllErrors;
      vtkOBuffer* out = c.Output;
      const double factor = std::ldexp(1.0, levels);
      EXPECT_EQ(out->GetDimension(), dimension);
      EXPECT_EQ(out->GetBitsPerAxis(), 6);
      ASSERT_GT(out->GetNumberOfSamples(), 0);
      EXPECT_LE(out->GetNumberOfSamples(), input->GetNumberOfSamples());
      for (int a = 0; a < 3; ++a)
      {
        EXPECT_EQ(out->GetOrigin()[a], origin[a]) << "axis " << a;
        // Times a power of two: exact. The z axis of a 2D grid is not a grid axis.
        EXPECT_EQ(out->GetSpacing()[a], a < dimension ? spacing[a] * factor : spacing[a])
          << "axis " << a << " levels " << levels;
        const int expected =
          a < dimension ? static_cast<int>(std::ceil((dims[a] - 0.5) / factor + 0.5)) : 1;
        EXPECT_EQ(out->GetDimensions()[a], expected) << "axis " << a << " levels " << levels;
      }
      // Inside the coarse box, to a round-off of the decoding (1e-9 coarse cells).
      for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
      {
        const Point x = PositionOf(out, s);
        for (int a = 0; a < dimension; ++a)
        {
          const double h = out->GetSpacing()[a];
          ASSERT_GE(x[a], origin[a] - 0.5 * h - 1e-9 * h) << "sample " << s << " axis " << a;
          ASSERT_LE(x[a], origin[a] + (out->GetDimensions()[a] - 0.5) * h + 1e-9 * h)
            << "sample " << s << " axis " << a;
        }
      }
    }
  }
}

// A sphere's surface, one level up: about a quarter of the samples (a surface's cells go as
// the resolution squared), still on the sphere, with radial unit normals, and no holes.
TEST(CoarsenOBuffer, SphereSurfaceStaysOnTheSphereWithoutHoles)
{
  auto fine = SphereOBuffer(128);
  const vtkIdType n = fine->GetNumberOfSamples();
  ASSERT_GT(n, 10000);
  ASSERT_NE(fine->GetPointData()->GetNormals(), nullptr);
  const Coarsened c = Coarsen(fine, 1);
  ASSERT_EQ(c.Errors, 0) << c.AllErrors;
  vtkOBuffer* out = c.Output;
  const vtkIdType m = out->GetNumberOfSamples();
  EXPECT_GE(m, 0.15 * n) << m << " of " << n;
  EXPECT_LE(m, 0.4 * n) << m << " of " << n;
  const double h = out->GetSpacing()[0];
  ASSERT_EQ(h, 2.0 * fine->GetSpacing()[0]);

  // On the sphere: the tessellation is 1 - cos(pi/200) = 1.2e-4 (0.004 coarse cells) inside it,
  // the fine samples within 0.05 fine cells, the coarse quantization 2^-9 coarse cells per axis.
  vtkDataArray* normals = out->GetPointData()->GetNormals();
  ASSERT_NE(normals, nullptr);
  double worst = 0.0, sum = 0.0, worstLength = 0.0, worstAngle = 0.0;
  for (vtkIdType s = 0; s < m; ++s)
  {
    const Point x = PositionOf(out, s);
    const double r = vtkMath::Norm(x.data());
    const double e = std::fabs(r - 1.0) / h;
    worst = std::max(worst, e);
    sum += e;
    double normal[3];
    normals->GetTuple(s, normal);
    const double length = vtkMath::Norm(normal);
    worstLength = std::max(worstLength, std::fabs(length - 1.0));
    const double cosine = vtkMath::Dot(normal, x.data()) / (length * r);
    worstAngle =
      std::max(worstAngle, vtkMath::DegreesFromRadians(std::acos(std::min(1.0, cosine))));
  }
  EXPECT_LE(worst, 0.2) << "largest distance to the sphere, coarse cells";
  EXPECT_LE(sum / static_cast<double>(m), 0.01) << "mean distance to the sphere, coarse cells";
  EXPECT_LE(worstLength, 1e-3) << "normal length";
  EXPECT_LE(worstAngle, 10.0) << "normal to radial direction, degrees";

  // No holes: the coarse cell of every input sample holds an output sample (its group's), and
  // the nearest output sample is within 1.5 coarse cell diagonals of every input sample.
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (vtkIdType s = 0; s < m; ++s)
  {
    points->InsertNextPoint(PositionOf(out, s).data());
  }
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(points);
  vtkNew<vtkStaticPointLocator> locator;
  locator->SetDataSet(cloud);
  locator->BuildLocator();
  const double reach = 1.5 * std::sqrt(3.0) * h;
  vtkIdType far = 0, emptyCells = 0;
  double farthest = 0.0;
  for (vtkIdType s = 0; s < n; ++s)
  {
    const Point x = PositionOf(fine, s);
    const vtkIdType nearest = locator->FindClosestPoint(x.data());
    const double d =
      std::sqrt(vtkMath::Distance2BetweenPoints(x.data(), points->GetPoint(nearest)));
    farthest = std::max(farthest, d / h);
    far += d > reach ? 1 : 0;
    const Cell ijk = NearestGridPoint(x, out->GetOrigin(), out->GetSpacing(), out->GetDimensions());
    const int cell[3] = { static_cast<int>(ijk[0]), static_cast<int>(ijk[1]),
      static_cast<int>(ijk[2]) };
    vtkIdType range[2];
    emptyCells += out->FindCellSamples(cell, range) ? 0 : 1;
  }
  EXPECT_EQ(far, 0) << "input samples farther than 1.5 coarse diagonals from the output; "
                    << "farthest " << farthest << " coarse cells";
  EXPECT_EQ(emptyCells, 0) << "input samples whose coarse cell holds no output sample";
}

// A volume of a linear field without normals: the coarse samples are the box filter of their
// voxels, at the voxels' centroid; with the converter's gradient normals, the same cells.
TEST(CoarsenOBuffer, VolumeOfALinearFieldIsItsBoxFilter)
{
  auto fine = LinearVolume();
  ASSERT_EQ(fine->GetNumberOfSamples(), 32 * 32 * 32);
  ASSERT_EQ(fine->GetBitsPerAxis(), 8);
  ASSERT_NE(fine->GetPointData()->GetNormals(), nullptr);
  ExpectBoxFilterOfTheLinearField(fine, false);
  vtkNew<vtkOBuffer> withoutNormals;
  withoutNormals->DeepCopy(fine);
  withoutNormals->GetPointData()->RemoveArray(vtkImageDataToOBuffer::NormalsArrayName());
  ASSERT_EQ(withoutNormals->GetPointData()->GetNormals(), nullptr);
  ExpectBoxFilterOfTheLinearField(withoutNormals, true);
}

// vtkImageDataToOBuffer gives every volume sample its gradient as active "Normals" and a
// finite GradientMagnitude: the volume is still averaged (not placed on the voxels' parallel
// tangent planes, which are up to half a coarse cell apart), so its samples sit at the centroids.
TEST(CoarsenOBuffer, VolumeWithGradientNormalsIsItsBoxFilter)
{
  auto fine = LinearVolume();
  ASSERT_NE(fine->GetPointData()->GetNormals(), nullptr);
  ExpectBoxFilterOfTheLinearField(fine, true);
}

// Sources and attributes, a tiny case by hand: in one coarse cell three samples of source 0
// and three of source 1, in another one sample of source 1. One coarse sample per (cell,
// source) at the mean position, SourceId exact, the int array the rounded mean, the float
// array the mean.
TEST(CoarsenOBuffer, SourcesStayApartAndAttributesAreMeans)
{
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.1, 0.1, 0.1 };
  const int dims[3] = { 8, 8, 8 };
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
  struct Input
  {
    Point X;
    int Source;
    int Count;
    float Value;
  };
  // Coarse cell (1, 1, 1) is [0.1, 0.3)^3; coarse cell (3, 3, 3) is [0.5, 0.7)^3.
  const std::vector<Input> inputs{
    { { { 0.12, 0.20, 0.20 } }, 0, -1, 1.0f },
    { { { 0.20, 0.25, 0.15 } }, 0, -2, 2.0f },
    { { { 0.27, 0.13, 0.22 } }, 0, -4, 4.5f }, // mean -7/3: -2; 2.5
    { { { 0.18, 0.18, 0.18 } }, 1, 10, 0.25f },
    { { { 0.22, 0.26, 0.14 } }, 1, 11, 0.75f },
    { { { 0.29, 0.11, 0.28 } }, 1, 13, 2.0f }, // mean 34/3: 11; 1.0
    { { { 0.61, 0.58, 0.60 } }, 1, 7, 3.25f },
  };
  vtkNew<vtkIntArray> sourceId;
  sourceId->SetName("SourceId");
  vtkNew<vtkIntArray> count;
  count->SetName("Count");
  vtkNew<vtkFloatArray> value;
  value->SetName("Value");
  for (const Input& in : inputs)
  {
    ASSERT_GE(builder->InsertNextSample(in.X.data()), 0);
    sourceId->InsertNextValue(in.Source);
    count->InsertNextValue(in.Count);
    value->InsertNextValue(in.Value);
  }
  builder->GetSampleData()->AddArray(sourceId);
  builder->GetSampleData()->AddArray(count);
  builder->GetSampleData()->AddArray(value);
  vtkNew<vtkOBuffer> fine;
  ASSERT_TRUE(builder->Finalize(fine));
  ASSERT_EQ(fine->GetNumberOfSamples(), 7);

  const Coarsened c = Coarsen(fine, 1);
  ASSERT_EQ(c.Errors, 0) << c.AllErrors;
  EXPECT_EQ(c.Warnings, 0) << c.LastWarning;
  vtkOBuffer* out = c.Output;
  ASSERT_EQ(out->GetNumberOfSamples(), 3);
  vtkPointData* pd = out->GetPointData();
  ASSERT_NE(pd->GetArray("SourceId"), nullptr);
  ASSERT_NE(pd->GetArray("Count"), nullptr);
  ASSERT_NE(pd->GetArray("Value"), nullptr);
  EXPECT_EQ(pd->GetArray("SourceId")->GetDataType(), VTK_INT);
  EXPECT_EQ(pd->GetArray("Count")->GetDataType(), VTK_INT);
  EXPECT_EQ(pd->GetArray("Value")->GetDataType(), VTK_FLOAT);

  // The expected samples, by (coarse cell, source): count, value, mean of decoded positions.
  struct Expected
  {
    double Count;
    double Value;
    Point X;
  };
  std::map<std::tuple<Cell, int>, Expected> expected;
  auto meanOf = [&](int source, double lo, double hi)
  {
    Point mean{ { 0.0, 0.0, 0.0 } };
    int k = 0;
    for (vtkIdType s = 0; s < fine->GetNumberOfSamples(); ++s)
    {
      const Point x = PositionOf(fine, s);
      if (fine->GetPointData()->GetArray("SourceId")->GetComponent(s, 0) == source && x[0] >= lo &&
        x[0] < hi)
      {
        for (int a = 0; a < 3; ++a)
        {
          mean[a] += x[a];
        }
        ++k;
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      mean[a] /= k;
    }
    return mean;
  };
  expected[{ { { 1, 1, 1 } }, 0 }] = { -2.0, 2.5, meanOf(0, 0.1, 0.3) };
  expected[{ { { 1, 1, 1 } }, 1 }] = { 11.0, 1.0, meanOf(1, 0.1, 0.3) };
  expected[{ { { 3, 3, 3 } }, 1 }] = { 7.0, 3.25, meanOf(1, 0.5, 0.7) };
  // Placed at the mean (no normals), quantized with 8 bits on the coarse grid.
  const double tolerance = obuffer::QuantizationErrorPerAxis(8) * out->GetSpacing()[0] + 1e-12;
  std::set<std::tuple<Cell, int>> seen;
  for (vtkIdType s = 0; s < 3; ++s)
  {
    const double source = pd->GetArray("SourceId")->GetComponent(s, 0);
    ASSERT_TRUE(source == 0.0 || source == 1.0) << source;
    const auto key = std::make_tuple(GridPointOf(out, s), static_cast<int>(source));
    ASSERT_TRUE(seen.insert(key).second) << "two samples of one cell and source";
    const auto found = expected.find(key);
    ASSERT_NE(found, expected.end()) << "a sample in an unexpected cell";
    EXPECT_EQ(pd->GetArray("Count")->GetComponent(s, 0), found->second.Count) << s;
    EXPECT_EQ(pd->GetArray("Value")->GetComponent(s, 0), found->second.Value) << s;
    const Point x = PositionOf(out, s);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_NEAR(x[a], found->second.X[a], tolerance) << "sample " << s << " axis " << a;
    }
  }
}

// Sources and attributes at scale: two random clouds, each with its SourceId, in one
// O-buffer; the output is compared with groups by (coarse cell, source) computed here.
TEST(CoarsenOBuffer, SourcesAndMeansMatchABruteForceGrouping)
{
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.05, 0.05, 0.05 };
  const int dims[3] = { 20, 20, 20 };
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
  builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL);
  vtkNew<vtkIntArray> sourceId;
  sourceId->SetName("SourceId");
  vtkNew<vtkIntArray> count;
  count->SetName("Count");
  vtkNew<vtkFloatArray> value;
  value->SetName("Value");
  std::mt19937_64 random(11);
  for (int i = 0; i < 6000; ++i)
  {
    double x[3];
    for (double& v : x)
    {
      v = std::uniform_real_distribution<double>(-0.02, 0.97)(random);
    }
    ASSERT_EQ(builder->InsertNextSample(x), i);
    sourceId->InsertNextValue(i % 2);
    count->InsertNextValue(static_cast<int>(random() % 201) - 100);
    value->InsertNextValue(static_cast<float>(x[0] - 2 * x[1] + 0.5 * x[2]));
  }
  builder->GetSampleData()->AddArray(sourceId);
  builder->GetSampleData()->AddArray(count);
  builder->GetSampleData()->AddArray(value);
  vtkNew<vtkOBuffer> fine;
  ASSERT_TRUE(builder->Finalize(fine));

  const Coarsened c = Coarsen(fine, 1, true);
  ASSERT_EQ(c.Errors, 0) << c.AllErrors;
  vtkOBuffer* out = c.Output;
  // The map sends every input sample to the output sample of its cell and source.
  ASSERT_EQ(c.Map->GetNumberOfValues(), fine->GetNumberOfSamples());
  for (vtkIdType s = 0; s < fine->GetNumberOfSamples(); ++s)
  {
    const vtkIdType t = c.Map->GetValue(s);
    ASSERT_GE(t, 0);
    ASSERT_LT(t, out->GetNumberOfSamples());
    ASSERT_EQ(GridPointOf(out, t), NearestGridPoint(PositionOf(fine, s), out->GetOrigin(),
                                     out->GetSpacing(), out->GetDimensions()))
      << s;
    ASSERT_EQ(out->GetPointData()->GetArray("SourceId")->GetComponent(t, 0),
      fine->GetPointData()->GetArray("SourceId")->GetComponent(s, 0))
      << s;
  }
  struct Group
  {
    Point Sum{ { 0.0, 0.0, 0.0 } };
    double Count = 0.0;
    double Value = 0.0;
    int N = 0;
  };
  std::map<std::tuple<Cell, int>, Group> groups;
  vtkPointData* in = fine->GetPointData();
  for (vtkIdType s = 0; s < fine->GetNumberOfSamples(); ++s)
  {
    const Point x = PositionOf(fine, s);
    Group& g = groups[std::make_tuple(
      NearestGridPoint(x, out->GetOrigin(), out->GetSpacing(), out->GetDimensions()),
      static_cast<int>(in->GetArray("SourceId")->GetComponent(s, 0)))];
    for (int a = 0; a < 3; ++a)
    {
      g.Sum[a] += x[a];
    }
    g.Count += in->GetArray("Count")->GetComponent(s, 0);
    g.Value += in->GetArray("Value")->GetComponent(s, 0);
    ++g.N;
  }
  ASSERT_EQ(out->GetNumberOfSamples(), static_cast<vtkIdType>(groups.size()));
  // Several samples per group on average, so that the means are means.
  ASSERT_LT(2 * groups.size(), static_cast<size_t>(fine->GetNumberOfSamples()));
  vtkPointData* pd = out->GetPointData();
  const double tolerance = obuffer::QuantizationErrorPerAxis(8) * out->GetSpacing()[0] + 1e-12;
  std::set<std::tuple<Cell, int>> seen;
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    const double source = pd->GetArray("SourceId")->GetComponent(s, 0);
    ASSERT_TRUE(source == 0.0 || source == 1.0) << source;
    const auto key = std::make_tuple(GridPointOf(out, s), static_cast<int>(source));
    ASSERT_TRUE(seen.insert(key).second) << "two samples of one cell and source";
    const auto found = groups.find(key);
    ASSERT_NE(found, groups.end());
    const Group& g = found->second;
    // Integers: the sum is exact in double, so the rounded mean is too.
    ASSERT_EQ(pd->GetArray("Count")->GetComponent(s, 0), std::round(g.Count / g.N)) << s;
    // Floats: the mean rounded to float (half an ulp, 2^-24 relative).
    const double mean = g.Value / g.N;
    ASSERT_NEAR(pd->GetArray("Value")->GetComponent(s, 0), mean, 1e-7 * std::fabs(mean) + 1e-12)
      << s;
    const Point x = PositionOf(out, s);
    for (int a = 0; a < 3; ++a)
    {
      ASSERT_NEAR(x[a], g.Sum[a] / g.N, tolerance) << "sample " << s << " axis " << a;
    }
  }
}

// A thin slab: two parallel tilted planes half a coarse cell apart, normals facing away from
// each other. Each coarse cell keeps one sample per plane it holds, on that plane: the two
// sheets never collapse into one point between them.
TEST(CoarsenOBuffer, BothSheetsOfAThinSlabAreKept)
{
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.05, 0.05, 0.05 };
  const int dims[3] = { 20, 20, 20 };
  const double coarse = 0.1;
  double n[3] = { 0.15, -0.1, 1.0 };
  vtkMath::Normalize(n);
  const double planes[2] = { 0.4, 0.4 + 0.5 * coarse }; // n . x = planes[p]
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
  vtkNew<vtkFloatArray> normals;
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  // Four points per fine cell along x and y on each plane; the lower plane faces -n.
  for (int p = 0; p < 2; ++p)
  {
    const double sign = p == 0 ? -1.0 : 1.0;
    for (double y = 0.1; y < 0.8; y += 0.0125)
    {
      for (double x = 0.1; x < 0.8; x += 0.0125)
      {
        const double z = (planes[p] - n[0] * x - n[1] * y) / n[2];
        const double point[3] = { x, y, z };
        ASSERT_GE(builder->InsertNextSample(point), 0);
        normals->InsertNextTuple3(sign * n[0], sign * n[1], sign * n[2]);
      }
    }
  }
  builder->GetSampleData()->SetNormals(normals);
  vtkNew<vtkOBuffer> fine;
  ASSERT_TRUE(builder->Finalize(fine));
  ASSERT_NE(fine->GetPointData()->GetNormals(), nullptr);

  const Coarsened c = Coarsen(fine, 1, true);
  ASSERT_EQ(c.Errors, 0) << c.AllErrors;
  vtkOBuffer* out = c.Output;
  ASSERT_EQ(out->GetSpacing()[0], coarse);
  // The map sends every input sample to the output sample of its cell and its own sheet.
  for (vtkIdType s = 0; s < fine->GetNumberOfSamples(); ++s)
  {
    const vtkIdType t = c.Map->GetValue(s);
    ASSERT_EQ(GridPointOf(out, t), NearestGridPoint(PositionOf(fine, s), out->GetOrigin(),
                                     out->GetSpacing(), out->GetDimensions()))
      << s;
    ASSERT_GT(vtkMath::Dot(out->GetPointData()->GetNormals()->GetTuple3(t),
                fine->GetPointData()->GetNormals()->GetTuple3(s)),
      0.999)
      << s;
  }
  // Expected: the (coarse cell, plane) pairs of the input samples.
  vtkDataArray* inNormals = fine->GetPointData()->GetNormals();
  std::set<std::tuple<Cell, int>> expected;
  std::map<Cell, int> planesPerCell;
  for (vtkIdType s = 0; s < fine->GetNumberOfSamples(); ++s)
  {
    const int plane = vtkMath::Dot(inNormals->GetTuple3(s), n) > 0.0 ? 1 : 0;
    const Cell cell = NearestGridPoint(
      PositionOf(fine, s), out->GetOrigin(), out->GetSpacing(), out->GetDimensions());
    if (expected.insert(std::make_tuple(cell, plane)).second)
    {
      ++planesPerCell[cell];
    }
  }
  const auto both = std::count_if(planesPerCell.begin(), planesPerCell.end(),
    [](const std::pair<const Cell, int>& e) { return e.second == 2; });
  ASSERT_GE(both, 20) << "the slab should share many coarse cells";

  vtkDataArray* outNormals = out->GetPointData()->GetNormals();
  ASSERT_NE(outNormals, nullptr);
  std::set<std::tuple<Cell, int>> got;
  double worst = 0.0;
  for (vtkIdType s = 0; s < out->GetNumberOfSamples(); ++s)
  {
    const double facing = vtkMath::Dot(outNormals->GetTuple3(s), n);
    ASSERT_GT(std::fabs(facing), 0.999) << "sample " << s << ": a normal between the sheets";
    const int plane = facing > 0.0 ? 1 : 0;
    EXPECT_TRUE(got.insert(std::make_tuple(GridPointOf(out, s), plane)).second)
      << "two samples of one sheet in a cell";
    const Point x = PositionOf(out, s);
    const double distance = std::fabs(vtkMath::Dot(x.data(), n) - planes[plane]) / coarse;
    const double nearest = std::min(std::fabs(vtkMath::Dot(x.data(), n) - planes[0]),
                             std::fabs(vtkMath::Dot(x.data(), n) - planes[1])) /
      coarse;
    EXPECT_LE(nearest, 0.1) << "sample " << s << " between the sheets";
    worst = std::max(worst, distance);
  }
  EXPECT_LE(worst, 0.1) << "largest distance of a sample to its own sheet, coarse cells";
  EXPECT_TRUE(got == expected) << got.size() << " (cell, sheet) pairs out, " << expected.size()
                               << " in";
}

// The output is bit for bit the same on one and on two threads (a surface with normals, a
// volume, two levels).
TEST(CoarsenOBuffer, SameResultOnOneAndTwoThreads)
{
  auto sphere = SphereOBuffer(128);
  auto volume = LinearVolume();
  for (vtkOBuffer* input : { sphere.Get(), volume.Get() })
  {
    for (int levels : { 1, 2 })
    {
      Coarsened one, two;
      int threads = 0;
      vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1 }, [&]() { one = Coarsen(input, levels); });
      vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2 },
        [&]()
        {
          threads = vtkSMPTools::GetEstimatedNumberOfThreads();
          two = Coarsen(input, levels);
        });
      EXPECT_EQ(threads, 2) << "the two-thread run was not threaded (backend "
                            << vtkSMPTools::GetBackend() << ")";
      ASSERT_EQ(one.Errors + two.Errors, 0) << one.AllErrors << two.AllErrors;
      ASSERT_GT(one.Output->GetNumberOfSamples(), 500); // the volume, two levels up: 9^3
      obuffer_test::ExpectIdentical(one.Output, two.Output);
    }
  }
}

// Bad input: a clear error and no output; an empty O-buffer is no error; a coarse spacing
// that overflows is an error; a source array of two components is a warning, and is ignored.
TEST(CoarsenOBuffer, BadInput)
{
  {
    // Not an O-buffer.
    vtkNew<vtkPoints> points;
    for (int i = 0; i < 10; ++i)
    {
      points->InsertNextPoint(0.1 * i, 0.2, 0.3);
    }
    vtkNew<vtkPolyData> plain;
    plain->SetPoints(points);
    const Coarsened c = Coarsen(plain);
    EXPECT_GE(c.Errors, 1);
    EXPECT_NE(c.AllErrors.find("not an O-buffer"), std::string::npos) << c.AllErrors;
    EXPECT_EQ(c.Output->GetNumberOfSamples(), 0);
  }
  {
    // An empty O-buffer: an empty coarse level.
    const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.1, 0.1, 0.1 };
    const int dims[3] = { 10, 10, 10 };
    vtkNew<vtkOBufferBuilder> builder;
    ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
    vtkNew<vtkOBuffer> empty;
    ASSERT_TRUE(builder->Finalize(empty));
    ASSERT_EQ(empty->GetNumberOfSamples(), 0);
    const Coarsened c = Coarsen(empty);
    EXPECT_EQ(c.Errors, 0) << c.AllErrors;
    EXPECT_EQ(c.Output->GetNumberOfSamples(), 0);
  }
  {
    // Huge spacing: 1e300 * 2^10 is still finite and invertible, a valid coarse grid; 1e306 *
    // 2^10 overflows to infinity, a clear error.
    for (double h : { 1e300, 1e306 })
    {
      const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { h, h, h };
      const int dims[3] = { 4, 4, 4 };
      vtkNew<vtkOBufferBuilder> builder;
      ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
      const int ijk[3] = { 1, 2, 3 };
      const double offset[3] = { 0.1, -0.2, 0.3 };
      ASSERT_GE(builder->InsertNextSample(ijk, offset), 0);
      vtkNew<vtkOBuffer> huge;
      ASSERT_TRUE(builder->Finalize(huge));
      const Coarsened c = Coarsen(huge, 10);
      if (h == 1e300)
      {
        EXPECT_EQ(c.Errors, 0) << c.AllErrors;
        EXPECT_EQ(c.Output->GetNumberOfSamples(), 1);
        EXPECT_EQ(c.Output->GetSpacing()[0], 1024.0 * h);
      }
      else
      {
        EXPECT_GE(c.Errors, 1);
        EXPECT_NE(c.AllErrors.find("coarse grid"), std::string::npos) << c.AllErrors;
        EXPECT_NE(c.AllErrors.find("spacing"), std::string::npos) << c.AllErrors;
        EXPECT_EQ(c.Output->GetNumberOfSamples(), 0);
      }
    }
  }
  {
    // A source array of two components: a warning, and the samples of "sources" (0, 0) and
    // (1, 1) of one coarse cell merge; with one component they stay apart.
    for (int components : { 1, 2 })
    {
      const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.1, 0.1, 0.1 };
      const int dims[3] = { 8, 8, 8 };
      vtkNew<vtkOBufferBuilder> builder;
      ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
      const double a[3] = { 0.12, 0.2, 0.2 }, b[3] = { 0.27, 0.22, 0.14 }; // coarse (1, 1, 1)
      ASSERT_EQ(builder->InsertNextSample(a), 0);
      ASSERT_EQ(builder->InsertNextSample(b), 1);
      vtkNew<vtkIntArray> sourceId;
      sourceId->SetName("SourceId");
      sourceId->SetNumberOfComponents(components);
      sourceId->SetNumberOfTuples(2);
      for (int k = 0; k < components; ++k)
      {
        sourceId->SetComponent(0, k, 0);
        sourceId->SetComponent(1, k, 1);
      }
      builder->GetSampleData()->AddArray(sourceId);
      vtkNew<vtkOBuffer> fine;
      ASSERT_TRUE(builder->Finalize(fine));
      const Coarsened c = Coarsen(fine);
      EXPECT_EQ(c.Errors, 0) << c.AllErrors;
      if (components == 1)
      {
        EXPECT_EQ(c.Warnings, 0) << c.LastWarning;
        EXPECT_EQ(c.Output->GetNumberOfSamples(), 2);
      }
      else
      {
        EXPECT_GE(c.Warnings, 1);
        EXPECT_NE(c.LastWarning.find("SourceId"), std::string::npos) << c.LastWarning;
        EXPECT_EQ(c.Output->GetNumberOfSamples(), 1);
      }
    }
  }
}

// Field data that describes the samples (source names, a calibration) is passed on, while the
// grid's own field arrays describe the coarse grid; also when the input is a plain vtkPolyData
// carrying the O-buffer arrays (what ParaView delivers).
TEST(CoarsenOBuffer, FieldDataIsPassedOn)
{
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 0.1, 0.1, 0.1 };
  const int dims[3] = { 8, 8, 8 };
  vtkNew<vtkOBufferBuilder> builder;
  ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
  const double x[3] = { 0.33, 0.41, 0.52 };
  ASSERT_EQ(builder->InsertNextSample(x), 0);
  vtkNew<vtkOBuffer> fine;
  ASSERT_TRUE(builder->Finalize(fine));
  vtkNew<vtkStringArray> names;
  names->SetName("SourceNames");
  names->InsertNextValue("scan A");
  names->InsertNextValue("scan B");
  fine->GetFieldData()->AddArray(names);
  vtkNew<vtkDoubleArray> calibration;
  calibration->SetName("Calibration");
  calibration->InsertNextValue(1.25);
  fine->GetFieldData()->AddArray(calibration);
  vtkNew<vtkPolyData> plain;
  plain->ShallowCopy(fine);
  for (vtkPolyData* input : { static_cast<vtkPolyData*>(fine.Get()), plain.Get() })
  {
    const Coarsened c = Coarsen(input);
    ASSERT_EQ(c.Errors, 0) << c.AllErrors;
    vtkFieldData* fd = c.Output->GetFieldData();
    auto* outNames = vtkStringArray::SafeDownCast(fd->GetAbstractArray("SourceNames"));
    ASSERT_NE(outNames, nullptr);
    ASSERT_EQ(outNames->GetNumberOfValues(), 2);
    EXPECT_EQ(outNames->GetValue(0), "scan A");
    EXPECT_EQ(outNames->GetValue(1), "scan B");
    ASSERT_NE(fd->GetArray("Calibration"), nullptr);
    EXPECT_EQ(fd->GetArray("Calibration")->GetComponent(0, 0), 1.25);
    vtkDataArray* outSpacing = fd->GetArray(vtkOBuffer::SpacingArrayName());
    ASSERT_NE(outSpacing, nullptr);
    EXPECT_EQ(outSpacing->GetComponent(0, 0), 0.2) << "the coarse grid's, not the input's";
    EXPECT_EQ(c.Output->GetNumberOfSamples(), 1);
  }
}
