// SPDX-License-Identifier: BSD-3-Clause
// Triangle meshes to O-buffers (paper §3.1), checked against exact geometry: analytic
// surfaces, and the exact point-triangle distance of VTK's cell locator.
#include "OBufferMeshSampler.h"
#include "OBufferTestUtilities.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCubeSource.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkGenericCell.h"
#include "vtkIdTypeArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkPlaneSource.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkStaticCellLocator.h"
#include "vtkStaticPointLocator.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"
#include "vtkTriangle.h"
#include "vtkTriangleFilter.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace
{
struct Errors
{
  double SampleMean = 0, SampleMax = 0;     // sample -> mesh, grid units
  double CoverageMean = 0, CoverageMax = 0; // mesh -> nearest sample, grid units
};

vtkSmartPointer<vtkPolyData> Triangulate(vtkAlgorithm* source)
{
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(source->GetOutputPort());
  triangles->Update();
  return triangles->GetOutput();
}

vtkSmartPointer<vtkPolyData> Transformed(vtkPolyData* mesh, vtkTransform* transform)
{
  vtkNew<vtkTransformPolyDataFilter> filter;
  filter->SetInputData(mesh);
  filter->SetTransform(transform);
  filter->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  filter->Update();
  return filter->GetOutput();
}

vtkSmartPointer<vtkOBuffer> Convert(vtkPolyData* mesh, int mode, int resolution, int bits,
  double spacing = 0.0, double maximumError = 0.05)
{
  vtkNew<vtkPolyDataToOBuffer> filter;
  filter->SetInputData(mesh);
  filter->SetMode(mode);
  filter->SetResolution(resolution);
  filter->SetBitsPerAxis(bits);
  filter->SetMaximumError(maximumError);
  if (spacing > 0)
  {
    filter->SetSpacing(spacing, spacing, spacing);
  }
  filter->Update();
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  ob->ShallowCopy(filter->GetOutput());
  return ob;
}

/// Independent error measure: exact point-triangle distances (vtkStaticCellLocator) and a dense
/// barycentric sampling of every triangle for coverage (vtkStaticPointLocator on the samples).
Errors Measure(vtkOBuffer* ob, vtkPolyData* mesh, int perEdge = 6)
{
  Errors e;
  const double h = ob->GetSpacing()[0];
  vtkNew<vtkStaticCellLocator> cells;
  cells->SetDataSet(mesh);
  cells->BuildLocator();
  vtkNew<vtkGenericCell> cell;
  const vtkIdType n = ob->GetNumberOfSamples();
  for (vtkIdType i = 0; i < n; ++i)
  {
    double x[3], closest[3], d2;
    vtkIdType cellId;
    int subId;
    ob->GetSamplePosition(i, x);
    cells->FindClosestPoint(x, closest, cell, cellId, subId, d2);
    const double d = std::sqrt(d2) / h;
    e.SampleMean += d / n;
    e.SampleMax = std::max(e.SampleMax, d);
  }
  vtkNew<vtkPolyData> samples;
  samples->SetPoints(ob->GetPoints());
  vtkNew<vtkStaticPointLocator> points;
  points->SetDataSet(samples);
  points->BuildLocator();
  vtkIdType count = 0;
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    double p[3][3];
    vtkIdType npts;
    const vtkIdType* ids;
    mesh->GetCellPoints(c, npts, ids);
    if (npts != 3)
    {
      continue;
    }
    for (int k = 0; k < 3; ++k)
    {
      mesh->GetPoint(ids[k], p[k]);
    }
    // Enough points per edge that they are much closer than a cell.
    const double longest = std::sqrt(std::max({ vtkMath::Distance2BetweenPoints(p[0], p[1]),
      vtkMath::Distance2BetweenPoints(p[1], p[2]), vtkMath::Distance2BetweenPoints(p[2], p[0]) }));
    const int m = std::max(perEdge, static_cast<int>(std::ceil(4 * longest / h)));
    for (int a = 0; a <= m; ++a)
    {
      for (int b = 0; a + b <= m; ++b)
      {
        const double u = double(a) / m, v = double(b) / m, w = 1 - u - v;
        double x[3];
        for (int k = 0; k < 3; ++k)
        {
          x[k] = w * p[0][k] + u * p[1][k] + v * p[2][k];
        }
        const vtkIdType nearest = points->FindClosestPoint(x);
        const double d =
          std::sqrt(vtkMath::Distance2BetweenPoints(x, samples->GetPoint(nearest))) / h;
        e.CoverageMean += d;
        e.CoverageMax = std::max(e.CoverageMax, d);
        ++count;
      }
    }
  }
  e.CoverageMean /= std::max<vtkIdType>(count, 1);
  return e;
}

const double Diagonal = std::sqrt(3.0);

/// A thin box: two large faces 'thickness' apart (in world units), centred at the origin.
vtkSmartPointer<vtkPolyData> Slab(double thickness)
{
  vtkNew<vtkCubeSource> cube;
  cube->SetXLength(1.0);
  cube->SetYLength(1.0);
  cube->SetZLength(thickness);
  return Triangulate(cube);
}
} // namespace

// An oblique plane: every sample within the quantization bound of the plane, no holes.
TEST(MeshToOBuffer, ObliquePlane)
{
  vtkNew<vtkPlaneSource> plane;
  plane->SetResolution(37, 23);
  auto mesh = Triangulate(plane);
  vtkNew<vtkTransform> t;
  t->RotateX(23.0);
  t->RotateY(-37.0);
  t->RotateZ(11.0);
  mesh = Transformed(mesh, t);
  double normal[3] = { 0, 0, 1 };
  t->TransformNormal(normal, normal);
  for (int bits : { 4, 8 })
  {
    auto ob = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 64, bits);
    ASSERT_GT(ob->GetNumberOfSamples(), 1000);
    const double h = ob->GetSpacing()[0];
    const double bound = std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -bits);
    double worst = 0.0;
    vtkDataArray* normals = ob->GetPointData()->GetNormals();
    ASSERT_NE(normals, nullptr);
    for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
    {
      double x[3];
      ob->GetSamplePosition(i, x);
      worst = std::max(worst, std::fabs(vtkMath::Dot(x, normal)) / h); // the plane is n.x = 0
      double* n = normals->GetTuple3(i);
      ASSERT_NEAR(vtkMath::Dot(n, normal), 1.0, 1e-6); // oriented like the mesh
    }
    EXPECT_LE(worst, bound) << bits << " bits";
    const Errors e = Measure(ob, mesh);
    EXPECT_LT(e.CoverageMax, Diagonal) << "a hole at " << bits << " bits";
    EXPECT_LE(e.CoverageMean, 0.45) << bits << " bits";
  }
}

// A plane far larger than the grid (explicit bounds): exactly the cells it crosses inside the
// grid get a sample, each one, as an independent test of the cells' corners against the plane
// says; nothing outside the grid.
TEST(MeshToOBuffer, SurfaceLargerThanTheGridIsCutToIt)
{
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(-6, -6, 0);
  plane->SetPoint1(6, -6, 0);
  plane->SetPoint2(-6, 6, 0);
  plane->SetResolution(7, 5); // triangles far larger than a cell, crossing every grid face
  auto mesh = Triangulate(plane);
  vtkNew<vtkTransform> t;
  t->Translate(0.0123, -0.0071, 0.0037);
  t->RotateX(31.0);
  t->RotateY(-17.0);
  t->RotateZ(7.0);
  mesh = Transformed(mesh, t);
  double normal[3] = { 0, 0, 1 }, point[3] = { 0, 0, 0 };
  t->TransformNormal(normal, normal);
  t->TransformPoint(point, point);
  const double d = vtkMath::Dot(normal, point);

  vtkNew<vtkPolyDataToOBuffer> filter;
  filter->SetInputData(mesh);
  filter->SetBounds(-1, 1, -1, 1, -1, 1);
  filter->SetSpacing(0.1, 0.1, 0.1);
  filter->SetBitsPerAxis(8);
  filter->Update();
  vtkOBuffer* ob = filter->GetOutput();
  const int* dims = ob->GetDimensions();
  const double* origin = ob->GetOrigin();
  const double h = ob->GetSpacing()[0];
  ASSERT_GE(dims[0], 20);

  std::set<std::tuple<int, int, int>> expected, got;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i)
      {
        double lo = std::numeric_limits<double>::max(), hi = -lo;
        for (int c = 0; c < 8; ++c)
        {
          const double x[3] = { origin[0] + (i + ((c & 1) ? 0.5 : -0.5)) * h,
            origin[1] + (j + ((c & 2) ? 0.5 : -0.5)) * h,
            origin[2] + (k + ((c & 4) ? 0.5 : -0.5)) * h };
          const double s = vtkMath::Dot(normal, x) - d;
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
        if (lo < 0 && hi > 0)
        {
          expected.emplace(i, j, k);
        }
      }
    }
  }
  const double bound = std::sqrt(3.0) / 2.0 * std::ldexp(1.0, -8);
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    int ijk[3];
    ob->GetSampleGridPoint(s, ijk);
    EXPECT_TRUE(got.emplace(ijk[0], ijk[1], ijk[2]).second) << "two samples in one cell";
    double x[3];
    ob->GetSamplePosition(s, x);
    EXPECT_LE(std::fabs(vtkMath::Dot(normal, x) - d) / h, bound);
  }
  EXPECT_GT(expected.size(), 400u);
  EXPECT_TRUE(got == expected) << got.size() << " cells sampled, " << expected.size()
                               << " crossed by the plane";
}

// A sphere: samples within the bound of the tessellation, and near the true sphere.
TEST(MeshToOBuffer, Sphere)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(96);
  sphere->SetPhiResolution(96);
  auto mesh = Triangulate(sphere);
  auto ob = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 64, 8);
  const double h = ob->GetSpacing()[0];
  const Errors e = Measure(ob, mesh);
  EXPECT_LE(e.SampleMean, 0.01);
  EXPECT_LE(e.SampleMax, 0.05);
  EXPECT_LT(e.CoverageMax, Diagonal);
  EXPECT_LE(e.CoverageMean, 0.45);
  // The tessellation is within 1 - cos(pi/96) of the unit sphere.
  const double chord = (1.0 - std::cos(vtkMath::Pi() / 96)) / h;
  double worst = 0.0;
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    double x[3];
    ob->GetSamplePosition(i, x);
    worst = std::max(worst, std::fabs(vtkMath::Norm(x) - 1.0) / h);
  }
  EXPECT_LE(worst, chord + 0.05);
}

// A cell holding one mesh vertex samples the vertex itself: every plane of its quadric passes
// through it (Lindstrom), so its sample is the vertex, quantized (within one level per axis:
// the level chosen is the vertex's or its neighbour on the vertex's side).
TEST(MeshToOBuffer, CellsHoldingOneVertexSampleTheVertex)
{
  vtkNew<vtkSphereSource> source;
  source->SetRadius(10.0);
  source->SetThetaResolution(16);
  source->SetPhiResolution(16);
  auto sphere = Triangulate(source);
  // Cells of 0.25: two vertices farther apart than a cell's diagonal cannot share a cell.
  double closest = std::numeric_limits<double>::max();
  for (vtkIdType c = 0; c < sphere->GetNumberOfCells(); ++c)
  {
    vtkIdType npts;
    const vtkIdType* ids;
    sphere->GetCellPoints(c, npts, ids);
    for (vtkIdType k = 0; k < npts; ++k)
    {
      double a[3], b[3];
      sphere->GetPoint(ids[k], a);
      sphere->GetPoint(ids[(k + 1) % npts], b);
      closest = std::min(closest, std::sqrt(vtkMath::Distance2BetweenPoints(a, b)));
    }
  }
  for (int bits : { 4, 8, 16 })
  {
    auto ob = Convert(sphere, vtkPolyDataToOBuffer::UNIFORM, 80, bits);
    const double h = ob->GetSpacing()[0];
    ASSERT_GT(closest / h, std::sqrt(3.0)) << "each vertex alone in its cell";
    // The sample of each vertex's cell (that of its nearest grid point), not the vertex's
    // nearest sample: a neighbour cell's may be nearer to a vertex close to their common face.
    std::map<std::tuple<int, int, int>, vtkIdType> cellSample;
    for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
    {
      int ijk[3];
      ob->GetSampleGridPoint(i, ijk);
      ASSERT_TRUE(cellSample.emplace(std::make_tuple(ijk[0], ijk[1], ijk[2]), i).second)
        << "uniform: one sample per cell";
    }
    const double level = h / static_cast<double>(1 << bits) * (1.0 + 1e-9);
    const double* origin = ob->GetOrigin();
    const int* dimensions = ob->GetDimensions();
    for (vtkIdType v = 0; v < sphere->GetNumberOfPoints(); ++v)
    {
      double p[3], s[3];
      sphere->GetPoint(v, p);
      int ijk[3];
      for (int a = 0; a < 3; ++a)
      {
        // The poles lie on the grid's bounds, the outer faces of its first and last cells.
        const long nearest = std::lround((p[a] - origin[a]) / h);
        ijk[a] = static_cast<int>(std::max(0L, std::min<long>(dimensions[a] - 1, nearest)));
      }
      const auto it = cellSample.find(std::make_tuple(ijk[0], ijk[1], ijk[2]));
      ASSERT_NE(it, cellSample.end()) << "vertex " << v << "'s cell has no sample";
      ob->GetSamplePosition(it->second, s);
      for (int a = 0; a < 3; ++a)
      {
        EXPECT_LE(std::fabs(s[a] - p[a]), level)
          << "vertex " << v << ", axis " << a << ", " << bits << " bits";
      }
    }
  }
}

// A cube, axis-aligned on the grid's faces and rotated: corners and edges kept within 0.05.
TEST(MeshToOBuffer, CubeKeepsSharpEdgesAndCorners)
{
  vtkNew<vtkCubeSource> cube;
  auto aligned = Triangulate(cube);
  vtkNew<vtkTransform> t;
  t->RotateX(31.0);
  t->RotateY(17.0);
  auto rotated = Transformed(aligned, t);
  for (vtkPolyData* mesh : { aligned.Get(), rotated.Get() })
  {
    auto ob = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 32, 8);
    const double h = ob->GetSpacing()[0];
    const Errors e = Measure(ob, mesh);
    EXPECT_LE(e.SampleMax, 0.05);
    EXPECT_LT(e.CoverageMax, Diagonal);
    // Every corner has a sample within 0.05 grid units.
    double corners[8][3];
    for (int c = 0; c < 8; ++c)
    {
      double p[3] = { c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5 };
      if (mesh == rotated.Get())
      {
        t->TransformPoint(p, p);
      }
      std::copy(p, p + 3, corners[c]);
      double best = VTK_DOUBLE_MAX;
      for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
      {
        double x[3];
        ob->GetSamplePosition(i, x);
        best = std::min(best, std::sqrt(vtkMath::Distance2BetweenPoints(x, p)) / h);
      }
      EXPECT_LE(best, 0.05) << "corner " << c;
    }
    // Along every edge, within one cell of every point of it, a sample within 0.05 of the edge
    // line (the edges pass through cells holding no vertex: the crease quadric puts them there).
    const int edges[12][2] = { { 0, 1 }, { 2, 3 }, { 4, 5 }, { 6, 7 }, { 0, 2 }, { 1, 3 },
      { 4, 6 }, { 5, 7 }, { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 } };
    int missing = 0, tested = 0;
    for (const auto& edge : edges)
    {
      const double* a = corners[edge[0]];
      const double* b = corners[edge[1]];
      for (double s = 1.5 * h; s < 1.0 - 1.5 * h; s += h)
      {
        double p[3];
        for (int k = 0; k < 3; ++k)
        {
          p[k] = a[k] + s * (b[k] - a[k]);
        }
        // Of the samples within one cell of this point of the edge, the nearest to the edge line.
        double lineDistance = VTK_DOUBLE_MAX;
        for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
        {
          double x[3];
          ob->GetSamplePosition(i, x);
          if (vtkMath::Distance2BetweenPoints(x, p) <= h * h)
          {
            double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
            double w[3] = { x[0] - a[0], x[1] - a[1], x[2] - a[2] };
            double c[3];
            vtkMath::Cross(u, w, c);
            lineDistance = std::min(lineDistance, vtkMath::Norm(c) / vtkMath::Norm(u) / h);
          }
        }
        ++tested;
        missing += lineDistance <= 0.05 ? 0 : 1;
      }
    }
    EXPECT_GT(tested, 200);
    EXPECT_EQ(missing, 0) << "edge points whose nearest sample is off the edge";
  }
}

// A slab thinner than a cell: nonuniform mode keeps a sample on each side, uniform one.
TEST(MeshToOBuffer, SlabThinnerThanACell)
{
  auto mesh = Slab(0.01); // a cell is 1/32 = 0.031
  auto uniform = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 32, 8);
  auto nonuniform = Convert(mesh, vtkPolyDataToOBuffer::NONUNIFORM, 32, 8, 0.0, 0.05);
  EXPECT_GT(nonuniform->GetNumberOfSamples(), uniform->GetNumberOfSamples() * 3 / 2);
  for (vtkOBuffer* ob : { uniform.Get(), nonuniform.Get() })
  {
    const Errors e = Measure(ob, mesh);
    EXPECT_LE(e.SampleMax, 0.05);
  }
  // Inside the slab's interior, every cell holding both faces has one sample per face in the
  // nonuniform O-buffer, with opposite normals.
  vtkDataArray* normals = nonuniform->GetPointData()->GetNormals();
  int cellsWithBoth = 0;
  const int* dims = nonuniform->GetDimensions();
  for (int j = 2; j < dims[1] - 2; ++j)
  {
    for (int i = 2; i < dims[0] - 2; ++i)
    {
      for (int k = 0; k < dims[2]; ++k)
      {
        const int ijk[3] = { i, j, k };
        vtkIdType range[2];
        if (!nonuniform->FindCellSamples(ijk, range))
        {
          continue;
        }
        double up = 0, down = 0;
        for (vtkIdType s = range[0]; s < range[1]; ++s)
        {
          const double nz = normals->GetComponent(s, 2);
          up += nz > 0.99 ? 1 : 0;
          down += nz < -0.99 ? 1 : 0;
        }
        if (up > 0 && down > 0)
        {
          ++cellsWithBoth;
        }
      }
    }
  }
  EXPECT_GT(cellsWithBoth, 0.9 * (dims[0] - 4) * (dims[1] - 4));
}

// One triangle; a mesh smaller than one cell; duplicate vertices; degenerate triangles.
TEST(MeshToOBuffer, SmallAndDegenerateMeshes)
{
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0.0, 0.0, 0.0);
  points->InsertNextPoint(1.0, 0.1, 0.2);
  points->InsertNextPoint(0.3, 0.9, -0.4);
  vtkNew<vtkCellArray> one;
  const vtkIdType tri[3] = { 0, 1, 2 };
  one->InsertNextCell(3, tri);
  vtkNew<vtkPolyData> triangle;
  triangle->SetPoints(points);
  triangle->SetPolys(one);
  auto ob = Convert(triangle, vtkPolyDataToOBuffer::UNIFORM, 40, 8);
  ASSERT_GT(ob->GetNumberOfSamples(), 100);
  Errors e = Measure(ob, triangle, 40);
  EXPECT_LE(e.SampleMax, 0.05);
  EXPECT_LT(e.CoverageMax, Diagonal);

  // Smaller than one cell: a cell of 10 units holds the whole triangle: one sample on it.
  auto tiny = Convert(triangle, vtkPolyDataToOBuffer::UNIFORM, 40, 8, 10.0);
  ASSERT_GE(tiny->GetNumberOfSamples(), 1);
  EXPECT_LE(tiny->GetNumberOfSamples(), 2);
  e = Measure(tiny, triangle, 40);
  EXPECT_LE(e.SampleMax, 0.05);

  // Duplicate vertices: the same triangles with every vertex repeated give the same samples.
  vtkNew<vtkSphereSource> sphere;
  auto shared = Triangulate(sphere);
  vtkNew<vtkPolyData> split;
  vtkNew<vtkPoints> splitPoints;
  vtkNew<vtkCellArray> splitTriangles;
  for (vtkIdType c = 0; c < shared->GetNumberOfCells(); ++c)
  {
    vtkIdType npts;
    const vtkIdType* ids;
    shared->GetCellPoints(c, npts, ids);
    vtkIdType copy[3];
    for (int k = 0; k < 3; ++k)
    {
      copy[k] = splitPoints->InsertNextPoint(shared->GetPoint(ids[k]));
    }
    splitTriangles->InsertNextCell(3, copy);
  }
  split->SetPoints(splitPoints);
  split->SetPolys(splitTriangles);
  auto a = Convert(shared, vtkPolyDataToOBuffer::UNIFORM, 48, 8);
  auto b = Convert(split, vtkPolyDataToOBuffer::UNIFORM, 48, 8);
  ASSERT_EQ(a->GetNumberOfSamples(), b->GetNumberOfSamples());
  for (vtkIdType i = 0; i < a->GetNumberOfSamples(); ++i)
  {
    double x[3], y[3];
    a->GetSamplePosition(i, x);
    b->GetSamplePosition(i, y);
    ASSERT_EQ(x[0], y[0]);
    ASSERT_EQ(x[1], y[1]);
    ASSERT_EQ(x[2], y[2]);
  }

  // Zero-area triangles (a repeated vertex, three collinear points) add nothing; needles
  // (very thin) are sampled like any triangle.
  vtkNew<vtkPolyData> degenerate;
  degenerate->DeepCopy(shared);
  vtkPoints* dp = degenerate->GetPoints();
  const vtkIdType p0 = dp->InsertNextPoint(0.0, 0.0, 0.0);
  const vtkIdType p1 = dp->InsertNextPoint(0.2, 0.2, 0.2);
  const vtkIdType p2 = dp->InsertNextPoint(0.4, 0.4, 0.4);
  const vtkIdType zero1[3] = { p0, p0, p1 };
  const vtkIdType zero2[3] = { p0, p1, p2 };
  degenerate->GetPolys()->InsertNextCell(3, zero1);
  degenerate->GetPolys()->InsertNextCell(3, zero2);
  auto c = Convert(degenerate, vtkPolyDataToOBuffer::UNIFORM, 48, 8);
  EXPECT_EQ(c->GetNumberOfSamples(), a->GetNumberOfSamples());

  // A quad and a two-point polygon: six point ids in two cells, as many as two triangles
  // have, but no triangle list. The quad's two triangles are sampled, the rest adds nothing.
  vtkNew<vtkPolyData> quadOnly, quadAndPair;
  vtkNew<vtkPoints> quadPoints;
  quadPoints->InsertNextPoint(0.0, 0.0, 0.1);
  quadPoints->InsertNextPoint(1.0, 0.0, 0.3);
  quadPoints->InsertNextPoint(1.0, 1.0, 0.2);
  quadPoints->InsertNextPoint(0.0, 1.0, 0.0);
  const vtkIdType quadIds[4] = { 0, 1, 2, 3 }, pairIds[2] = { 1, 3 };
  vtkNew<vtkCellArray> quadCells, mixedCells;
  quadCells->InsertNextCell(4, quadIds);
  mixedCells->InsertNextCell(4, quadIds);
  mixedCells->InsertNextCell(2, pairIds);
  quadOnly->SetPoints(quadPoints);
  quadOnly->SetPolys(quadCells);
  quadAndPair->SetPoints(quadPoints);
  quadAndPair->SetPolys(mixedCells);
  auto q = Convert(quadOnly, vtkPolyDataToOBuffer::UNIFORM, 24, 8);
  auto qp = Convert(quadAndPair, vtkPolyDataToOBuffer::UNIFORM, 24, 8);
  ASSERT_GT(q->GetNumberOfSamples(), 24);
  ASSERT_EQ(qp->GetNumberOfSamples(), q->GetNumberOfSamples());
  e = Measure(qp, quadOnly, 200);
  EXPECT_LT(e.CoverageMax, Diagonal);

  vtkNew<vtkPolyData> needle;
  vtkNew<vtkPoints> needlePoints;
  needlePoints->InsertNextPoint(0.0, 0.0, 0.0);
  needlePoints->InsertNextPoint(1.0, 0.0, 0.0);
  needlePoints->InsertNextPoint(0.5, 1e-7, 1e-7);
  needle->SetPoints(needlePoints);
  needle->SetPolys(one);
  auto d = Convert(needle, vtkPolyDataToOBuffer::UNIFORM, 50, 8);
  EXPECT_GE(d->GetNumberOfSamples(), 50);
  e = Measure(d, needle, 200);
  EXPECT_LE(e.SampleMax, 0.05);
  EXPECT_LT(e.CoverageMax, Diagonal);
}

// The same mesh offset by 1e9 or scaled by 1e-9 gives the same result in grid units.
TEST(MeshToOBuffer, HugeAndTinyCoordinates)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION); // 1e9 + 0.5 needs doubles
  sphere->SetThetaResolution(40);
  sphere->SetPhiResolution(40);
  auto mesh = Triangulate(sphere);
  auto reference = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 40, 8);
  for (int variant = 0; variant < 2; ++variant)
  {
    vtkNew<vtkTransform> t;
    if (variant == 0)
    {
      t->Translate(1e9, -1e9, 1e9);
    }
    else
    {
      t->Scale(1e-9, 1e-9, 1e-9);
    }
    auto moved = Transformed(mesh, t);
    auto ob = Convert(moved, vtkPolyDataToOBuffer::UNIFORM, 40, 8);
    // Offsetting by 1e9 leaves about 2^-23 of relative precision in the input itself, i.e.
    // 1e-7 world units = 5e-6 cells: a handful of samples near a cell face may move across.
    ASSERT_NEAR(ob->GetNumberOfSamples(), reference->GetNumberOfSamples(),
      variant == 0 ? 0.002 * reference->GetNumberOfSamples() : 0);
    const Errors e = Measure(ob, moved);
    EXPECT_LE(e.SampleMax, 0.05) << "variant " << variant;
    EXPECT_LT(e.CoverageMax, Diagonal) << "variant " << variant;
    if (variant == 1)
    {
      for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
      {
        int p[3], q[3];
        ob->GetSampleGridPoint(i, p);
        reference->GetSampleGridPoint(i, q);
        ASSERT_EQ(p[0], q[0]);
        ASSERT_EQ(p[1], q[1]);
        ASSERT_EQ(p[2], q[2]);
      }
    }
  }
}

TEST(MeshToOBuffer, SameResultOnOneAndTwoThreads)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(60);
  sphere->SetPhiResolution(60);
  auto mesh = Triangulate(sphere);
  for (int mode : { vtkPolyDataToOBuffer::UNIFORM, vtkPolyDataToOBuffer::NONUNIFORM })
  {
    vtkSmartPointer<vtkOBuffer> one, two;
    vtkSMPTools::LocalScope(
      vtkSMPTools::Config{ 1 }, [&]() { one = Convert(mesh, mode, 64, 8, 0.0, 0.01); });
    vtkSMPTools::LocalScope(
      vtkSMPTools::Config{ 2 }, [&]() { two = Convert(mesh, mode, 64, 8, 0.0, 0.01); });
    ASSERT_EQ(one->GetNumberOfSamples(), two->GetNumberOfSamples());
    for (const char* name : { vtkOBuffer::OffsetsArrayName(), vtkOBuffer::LocalIndexArrayName(),
           "Normals" })
    {
      vtkDataArray* a = one->GetPointData()->GetArray(name);
      vtkDataArray* b = two->GetPointData()->GetArray(name);
      ASSERT_NE(a, nullptr) << name;
      for (vtkIdType v = 0; v < a->GetNumberOfValues(); ++v)
      {
        const int nc = a->GetNumberOfComponents();
        ASSERT_EQ(a->GetComponent(v / nc, v % nc), b->GetComponent(v / nc, v % nc)) << name;
      }
    }
  }
}

// Point arrays are interpolated on the triangle each sample lies on and cell arrays copied from
// it, on a mesh whose points and triangles are in random order (the sampler renumbers both by
// cell and must map its triangle ids back to the input's). A linear point field f = x + 2y + 3z
// must match f at the sample within |grad f| times the sample's distance from its triangle,
// and that distance (exact, vtkTriangle) stays within the quantization bound.
TEST(MeshToOBuffer, PointAndCellArraysComeFromTheSamplesTriangle)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(48);
  sphere->SetPhiResolution(48);
  auto ordered = Triangulate(sphere);
  const vtkIdType np = ordered->GetNumberOfPoints(), nt = ordered->GetNumberOfCells();
  std::mt19937 random(7);
  std::vector<vtkIdType> pointOf(static_cast<size_t>(np)), triangleOf(static_cast<size_t>(nt));
  for (vtkIdType i = 0; i < np; ++i)
  {
    pointOf[static_cast<size_t>(i)] = i;
  }
  for (vtkIdType t = 0; t < nt; ++t)
  {
    triangleOf[static_cast<size_t>(t)] = t;
  }
  std::shuffle(pointOf.begin(), pointOf.end(), random);
  std::shuffle(triangleOf.begin(), triangleOf.end(), random);
  std::vector<vtkIdType> newPoint(static_cast<size_t>(np));
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkDoubleArray> f;
  f->SetName("f");
  // An integral array with components: interpolated, then rounded, in its own type.
  vtkNew<vtkUnsignedCharArray> colour;
  colour->SetName("colour");
  colour->SetNumberOfComponents(3);
  for (vtkIdType i = 0; i < np; ++i)
  {
    const vtkIdType old = pointOf[static_cast<size_t>(i)];
    newPoint[static_cast<size_t>(old)] = i;
    double x[3];
    ordered->GetPoint(old, x);
    points->InsertNextPoint(x);
    f->InsertNextValue(x[0] + 2 * x[1] + 3 * x[2]);
    for (int a = 0; a < 3; ++a)
    {
      colour->InsertNextValue(static_cast<unsigned char>(std::lround(100.0 + 100.0 * x[a])));
    }
  }
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkIdTypeArray> cellId;
  cellId->SetName("cellId");
  for (vtkIdType t = 0; t < nt; ++t)
  {
    vtkIdType npts;
    const vtkIdType* ids;
    ordered->GetCellPoints(triangleOf[static_cast<size_t>(t)], npts, ids);
    ASSERT_EQ(npts, 3);
    const vtkIdType renumbered[3] = { newPoint[static_cast<size_t>(ids[0])],
      newPoint[static_cast<size_t>(ids[1])], newPoint[static_cast<size_t>(ids[2])] };
    polys->InsertNextCell(3, renumbered);
    cellId->InsertNextValue(t);
  }
  vtkNew<vtkPolyData> mesh;
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  mesh->GetPointData()->AddArray(f);
  mesh->GetPointData()->AddArray(colour);
  mesh->GetCellData()->AddArray(cellId);

  auto ob = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 64, 8);
  auto* sampleColour =
    vtkUnsignedCharArray::SafeDownCast(ob->GetPointData()->GetArray("colour"));
  ASSERT_NE(sampleColour, nullptr) << "the colours keep their type";
  ASSERT_EQ(sampleColour->GetNumberOfComponents(), 3);
  ASSERT_GT(ob->GetNumberOfSamples(), 1000);
  vtkDataArray* sampleF = ob->GetPointData()->GetArray("f");
  vtkDataArray* sampleCell = ob->GetPointData()->GetArray("cellId");
  ASSERT_NE(sampleF, nullptr);
  ASSERT_NE(sampleCell, nullptr);
  const double h = ob->GetSpacing()[0];
  // A quantized position is one of the 8 levels around the point on the surface: at most one
  // step (1/256 cell) from it along each axis.
  const double bound = 1.01 * std::sqrt(3.0) * h / 256.0;
  const double gradient = std::sqrt(14.0);
  double worstDistance = 0.0, worstF = 0.0;
  vtkNew<vtkTriangle> triangle;
  for (vtkIdType s = 0; s < ob->GetNumberOfSamples(); ++s)
  {
    double x[3];
    ob->GetSamplePosition(s, x);
    const vtkIdType t = static_cast<vtkIdType>(sampleCell->GetComponent(s, 0));
    ASSERT_GE(t, 0);
    ASSERT_LT(t, nt);
    vtkIdType npts;
    const vtkIdType* ids;
    mesh->GetCellPoints(t, npts, ids);
    for (int k = 0; k < 3; ++k)
    {
      triangle->GetPoints()->SetPoint(k, mesh->GetPoint(ids[k]));
    }
    double closest[3], pcoords[3], d2, weights[3];
    int subId;
    triangle->EvaluatePosition(x, closest, subId, pcoords, d2, weights);
    const double distance = std::sqrt(d2);
    worstDistance = std::max(worstDistance, distance);
    ASSERT_LE(distance, bound) << "sample " << s << " is not on its triangle " << t;
    const double expected = x[0] + 2 * x[1] + 3 * x[2];
    const double error = std::fabs(sampleF->GetComponent(s, 0) - expected);
    worstF = std::max(worstF, error);
    ASSERT_LE(error, gradient * bound + 1e-12) << "sample " << s;
    // The colour, linear in the position but rounded at the vertices and at the sample: within
    // one unit of the line at the sample (plus the quantization's move).
    for (int a = 0; a < 3; ++a)
    {
      const double line = 100.0 + 100.0 * x[a];
      ASSERT_LE(std::fabs(sampleColour->GetValue(3 * s + a) - line), 1.0 + 100.0 * bound)
        << "sample " << s << ", component " << a;
    }
  }
  // The bounds are not vacuous: the quantization moves samples by a fair part of them.
  EXPECT_GT(worstDistance, 0.1 * bound);
  EXPECT_GT(worstF, 0.01 * gradient * bound);
}

// Nonuniform mode subdivides where the surface bends, until the splat error is below the bound.
TEST(MeshToOBuffer, NonuniformMeetsTheMaximumError)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(80);
  sphere->SetPhiResolution(80);
  auto mesh = Triangulate(sphere);
  auto uniform = Convert(mesh, vtkPolyDataToOBuffer::UNIFORM, 16, 8);
  vtkNew<vtkPolyDataToOBuffer> filter;
  filter->SetInputData(mesh);
  filter->SetModeToNonuniform();
  filter->SetResolution(16);
  filter->SetBitsPerAxis(12);
  filter->SetMaximumError(0.02);
  filter->SetMaximumLevel(4);
  filter->Update();
  vtkOBuffer* ob = filter->GetOBufferOutput();
  EXPECT_GT(ob->GetNumberOfSamples(), uniform->GetNumberOfSamples());
  vtkDataArray* error = ob->GetPointData()->GetArray("SplatError");
  ASSERT_NE(error, nullptr);
  double worst = 0.0;
  for (vtkIdType i = 0; i < ob->GetNumberOfSamples(); ++i)
  {
    worst = std::max(worst, error->GetTuple1(i));
  }
  EXPECT_LE(worst, 0.02);
  const Errors e = Measure(ob, mesh);
  EXPECT_LE(e.SampleMax, 0.05);
  EXPECT_LT(e.CoverageMax, Diagonal);
}

TEST(MeshToOBuffer, BadMeshesAreClearErrors)
{
  vtkNew<vtkSphereSource> sphere;
  for (double bad : { NAN, INFINITY })
  {
    auto mesh = Triangulate(sphere);
    mesh->GetPoints()->SetPoint(5, 0.1, bad, 0.0);
    vtkNew<vtkPolyDataToOBuffer> filter;
    vtkNew<obuffer_test::ErrorObserver> errors;
    errors->Watch(filter);
    errors->Watch(filter->GetExecutive());
    filter->SetInputData(mesh);
    filter->Update();
    EXPECT_GT(errors->Errors, 0);
    EXPECT_NE(errors->AllErrors.find("NaN or infinite"), std::string::npos);
    EXPECT_EQ(filter->GetOutput()->GetNumberOfPoints(), 0);
  }
  // Only degenerate triangles: no surface to sample.
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(1, 1, 1);
  points->InsertNextPoint(2, 2, 2);
  vtkNew<vtkCellArray> polys;
  const vtkIdType tri[3] = { 0, 1, 2 };
  polys->InsertNextCell(3, tri);
  vtkNew<vtkPolyData> flat;
  flat->SetPoints(points);
  flat->SetPolys(polys);
  vtkNew<vtkPolyDataToOBuffer> filter;
  vtkNew<obuffer_test::ErrorObserver> errors;
  errors->Watch(filter);
  errors->Watch(filter->GetExecutive());
  filter->SetInputData(flat);
  filter->Update();
  EXPECT_NE(errors->AllErrors.find("no area"), std::string::npos) << errors->AllErrors;
  EXPECT_EQ(filter->GetOutput()->GetNumberOfPoints(), 0);
  // A polygon that refers to a point that does not exist: a triangle (copied with the
  // triangle list) and quads (triangulated one cell at a time), above and below the range.
  const std::vector<std::vector<vtkIdType>> wrongCells = { { 0, 1, 7 }, { 0, 1, 2, 9 },
    { 0, 1, 2, -1 } };
  for (const std::vector<vtkIdType>& ids : wrongCells)
  {
    vtkNew<vtkCellArray> broken;
    broken->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    flat->SetPolys(broken);
    errors->Clear();
    filter->Modified();
    filter->Update();
    EXPECT_NE(errors->AllErrors.find("point id outside"), std::string::npos) << errors->AllErrors;
    EXPECT_EQ(filter->GetOutput()->GetNumberOfPoints(), 0);
  }
}

// An incidence keeps a 32-bit triangle index: a mesh of 2^32 triangles is refused before any
// of its arrays is read (none are given here) or any memory is taken for it.
TEST(MeshToOBuffer, MoreThan32BitTriangleIndicesAreAClearError)
{
  obuffer::MeshSamplerOptions options;
  obuffer::Grid& g = options.BaseGrid;
  g.Dimension = 3;
  g.BitsPerAxis = 8;
  for (int a = 0; a < 3; ++a)
  {
    g.Origin[a] = 0.0;
    g.Spacing[a] = 1.0;
    g.Dimensions[a] = 64;
  }
  for (const std::int64_t triangles : { std::int64_t(1) << 32, std::int64_t(1) << 40 })
  {
    obuffer::MeshSamplerInput input;
    input.NumberOfPoints = 3;
    input.NumberOfTriangles = triangles;
    obuffer::MeshSampleVector samples(1);
    const std::string error = obuffer::SampleMesh(input, options, samples);
    EXPECT_NE(error.find("2^32 - 1 triangles"), std::string::npos) << error;
    EXPECT_TRUE(samples.empty());
  }
}
