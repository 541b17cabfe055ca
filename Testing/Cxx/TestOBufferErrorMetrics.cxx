// SPDX-License-Identifier: BSD-3-Clause
// vtkOBufferErrorMetrics against independent computations: analytic distances to planes and
// spheres, a brute-force point-triangle distance (Ericson, Real-Time Collision Detection
// 5.1.5), a brute-force re-implementation of the documented mesh sampling, and the
// quantization bound of OBufferGrid.h.
#include "OBufferGrid.h"
#include "OBufferTestUtilities.h"
#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferErrorMetrics.h"
#include "vtkPlaneSource.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkStripper.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace
{
using P3 = std::array<double, 3>;

/// Decode error bound (grid units of the smallest spacing) of b bits per axis: sqrt of the sum
/// over axes of (spacing_a / 2^(b+1))^2, over the smallest spacing. b = 0: float offsets.
double QuantizationBound(int bits, const double spacing[3])
{
  const double perAxis = bits ? obuffer::QuantizationErrorPerAxis(bits) : 1e-7;
  const double unit = std::min({ spacing[0], spacing[1], spacing[2] });
  double s = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    s += (perAxis * spacing[a]) * (perAxis * spacing[a]);
  }
  return std::sqrt(s) / unit;
}

/// An O-buffer holding exactly these positions (nonuniform: every one is kept), on a grid of
/// this spacing covering [lo, hi], with a per-sample attribute "Tag".
vtkSmartPointer<vtkOBuffer> BuildOBuffer(const std::vector<P3>& x, const std::vector<double>& tag,
  const double spacing[3], const P3& lo, const P3& hi, int bits)
{
  double origin[3];
  int dims[3];
  for (int a = 0; a < 3; ++a)
  {
    origin[a] = lo[a] + 0.5 * spacing[a];
    dims[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / spacing[a])));
  }
  vtkNew<vtkOBufferBuilder> builder;
  EXPECT_TRUE(builder->SetGrid(origin, spacing, dims, 3, bits));
  vtkNew<vtkDoubleArray> tags;
  tags->SetName("Tag");
  for (size_t i = 0; i < x.size(); ++i)
  {
    EXPECT_EQ(builder->InsertNextSample(x[i].data()), static_cast<vtkIdType>(i));
    tags->InsertNextValue(tag[i]);
  }
  builder->GetSampleData()->AddArray(tags);
  auto ob = vtkSmartPointer<vtkOBuffer>::New();
  EXPECT_TRUE(builder->Finalize(ob));
  EXPECT_EQ(ob->GetNumberOfSamples(), static_cast<vtkIdType>(x.size()));
  return ob;
}

struct Metrics
{
  double S2M[3] = { 0, 0, 0 }; // mean, rms, max
  double M2S[3] = { 0, 0, 0 };
  vtkIdType MeshSamples = 0;
  double Unit = 0;
  bool HasHole = false;
  int Errors = 0;
  std::string LastError;
  vtkSmartPointer<vtkPolyData> Output;
};

Metrics Measure(vtkPolyData* ob, vtkPolyData* mesh, double density = 16.0)
{
  vtkNew<vtkOBufferErrorMetrics> filter;
  vtkNew<obuffer_test::ErrorObserver> errors;
  errors->Watch(filter);
  errors->Watch(filter->GetExecutive());
  filter->SetInputData(ob);
  if (mesh)
  {
    filter->SetMeshData(mesh);
  }
  filter->SetMeshSamplesPerCellArea(density);
  filter->Update();
  Metrics m;
  m.S2M[0] = filter->GetSampleToMeshMean();
  m.S2M[1] = filter->GetSampleToMeshRms();
  m.S2M[2] = filter->GetSampleToMeshMax();
  m.M2S[0] = filter->GetMeshToSampleMean();
  m.M2S[1] = filter->GetMeshToSampleRms();
  m.M2S[2] = filter->GetMeshToSampleMax();
  m.MeshSamples = filter->GetNumberOfMeshSamples();
  m.Unit = filter->GetGridUnit();
  m.HasHole = filter->GetHasHole();
  m.Errors = errors->Errors;
  m.LastError = errors->AllErrors;
  m.Output = filter->GetOutput();
  if (m.Errors == 0)
  {
    // The field arrays say the same as the getters.
    for (const char* name : { vtkOBufferErrorMetrics::SampleToMeshErrorArrayName(),
           vtkOBufferErrorMetrics::MeshToSampleErrorArrayName() })
    {
      vtkDataArray* a = m.Output->GetFieldData()->GetArray(name);
      EXPECT_NE(a, nullptr) << name;
      if (a)
      {
        const double* expected = name[0] == 'S' ? m.S2M : m.M2S;
        EXPECT_EQ(a->GetNumberOfTuples(), 1);
        EXPECT_EQ(a->GetNumberOfComponents(), 3);
        for (int c = 0; c < 3 && a->GetNumberOfComponents() == 3; ++c)
        {
          EXPECT_EQ(a->GetComponent(0, c), expected[c]) << name << " component " << c;
        }
      }
    }
  }
  return m;
}

double Mean(const std::vector<double>& v)
{
  double s = 0;
  for (double d : v)
  {
    s += d;
  }
  return s / static_cast<double>(v.size());
}
double Rms(const std::vector<double>& v)
{
  double s = 0;
  for (double d : v)
  {
    s += d * d;
  }
  return std::sqrt(s / static_cast<double>(v.size()));
}
double Max(const std::vector<double>& v)
{
  return *std::max_element(v.begin(), v.end());
}

P3 Sub(const P3& a, const P3& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
double Dot(const P3& a, const P3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double Dist(const P3& a, const P3& b)
{
  const P3 d = Sub(a, b);
  return std::sqrt(Dot(d, d));
}

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
P3 ClosestPointOnTriangle(const P3& p, const P3& a, const P3& b, const P3& c)
{
  auto at = [&](double v, double w)
  {
    return P3{ a[0] + v * (b[0] - a[0]) + w * (c[0] - a[0]),
      a[1] + v * (b[1] - a[1]) + w * (c[1] - a[1]), a[2] + v * (b[2] - a[2]) + w * (c[2] - a[2]) };
  };
  const P3 ab = Sub(b, a), ac = Sub(c, a), ap = Sub(p, a);
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
  {
    return a;
  }
  const P3 bp = Sub(p, b);
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
  {
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
  {
    return at(d1 / (d1 - d3), 0);
  }
  const P3 cp = Sub(p, c);
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
  {
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
  {
    return at(0, d2 / (d2 - d6));
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
  {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(1 - w, w);
  }
  const double denom = 1 / (va + vb + vc);
  return at(vb * denom, vc * denom);
}

struct Triangles
{
  std::vector<P3> Points;
  std::vector<std::array<vtkIdType, 3>> Cells;
};

Triangles TrianglesOf(vtkPolyData* pd)
{
  Triangles t;
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i)
  {
    P3 x;
    pd->GetPoint(i, x.data());
    t.Points.push_back(x);
  }
  vtkCellArray* polys = pd->GetPolys();
  vtkIdType n;
  const vtkIdType* ids;
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);)
  {
    EXPECT_EQ(n, 3);
    t.Cells.push_back({ ids[0], ids[1], ids[2] });
  }
  return t;
}

double BruteForceDistanceToMesh(const P3& p, const Triangles& mesh)
{
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : mesh.Cells)
  {
    best = std::min(best,
      Dist(p, ClosestPointOnTriangle(p, mesh.Points[c[0]], mesh.Points[c[1]], mesh.Points[c[2]])));
  }
  return best;
}

/// The mesh samples as the class documentation describes them, written again from that text.
std::vector<P3> DocumentedMeshSamples(const Triangles& mesh, double unit, double density)
{
  std::vector<P3> out;
  std::vector<char> used(mesh.Points.size(), 0);
  for (const auto& c : mesh.Cells)
  {
    used[c[0]] = used[c[1]] = used[c[2]] = 1;
  }
  for (size_t i = 0; i < used.size(); ++i)
  {
    if (used[i])
    {
      out.push_back(mesh.Points[i]);
    }
  }
  for (const auto& c : mesh.Cells)
  {
    const P3 &a = mesh.Points[c[0]], &b = mesh.Points[c[1]], &cc = mesh.Points[c[2]];
    const P3 u = Sub(b, a), v = Sub(cc, a);
    P3 n;
    vtkMath::Cross(u.data(), v.data(), n.data());
    const double area = 0.5 * std::sqrt(Dot(n, n)) / (unit * unit);
    const double longest = std::max({ Dist(a, b), Dist(b, cc), Dist(cc, a) }) / unit;
    int k = 1;
    while (!(k * k >= density * area && k >= longest * std::sqrt(density) / 2))
    {
      ++k;
    }
    auto add = [&](double s, double t) {
      out.push_back(
        { a[0] + s * u[0] + t * v[0], a[1] + s * u[1] + t * v[1], a[2] + s * u[2] + t * v[2] });
    };
    // Upward sub-triangles (i, j) and downward ones, by their centroids.
    for (int i = 0; i < k; ++i)
    {
      for (int j = 0; i + j <= k - 1; ++j)
      {
        add((i + 1.0 / 3) / k, (j + 1.0 / 3) / k);
      }
      for (int j = 0; i + j <= k - 2; ++j)
      {
        add((i + 2.0 / 3) / k, (j + 2.0 / 3) / k);
      }
    }
    if (k % 3 == 0)
    {
      add(1.0 / 3, 1.0 / 3);
    }
  }
  return out;
}

vtkSmartPointer<vtkPolyData> Sphere(double radius, int theta, int phi)
{
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(theta);
  sphere->SetPhiResolution(phi);
  sphere->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  sphere->Update();
  return sphere->GetOutput();
}

vtkSmartPointer<vtkPolyData> ReadBunnyMesh()
{
  vtkNew<vtkOBJReader> reader;
  reader->SetFileName((std::string(OBUFFER_DATA_DIR) + "/meshes/stanford-bunny.obj").c_str());
  reader->Update();
  return reader->GetOutput();
}

/// The distance array of the output, and the "Tag" attribute that came with each sample.
void OutputArrays(vtkPolyData* out, std::vector<double>& distance, std::vector<double>& tag)
{
  vtkDataArray* d =
    out->GetPointData()->GetArray(vtkOBufferErrorMetrics::SampleToMeshDistanceArrayName());
  vtkDataArray* t = out->GetPointData()->GetArray("Tag");
  ASSERT_NE(d, nullptr);
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(d->GetNumberOfTuples(), out->GetNumberOfPoints());
  distance.resize(d->GetNumberOfTuples());
  tag.resize(d->GetNumberOfTuples());
  for (vtkIdType i = 0; i < d->GetNumberOfTuples(); ++i)
  {
    distance[i] = d->GetTuple1(i);
    tag[i] = t->GetTuple1(i);
  }
}

/// An oblique plane: the quads of vtkPlaneSource over [0,10] x [0,8], rotated and moved.
struct ObliquePlane
{
  vtkNew<vtkTransform> T;
  vtkSmartPointer<vtkPolyData> Mesh;
  P3 Normal;

  ObliquePlane()
  {
    this->T->Translate(0.3, -1.2, 2.0);
    this->T->RotateWXYZ(37.0, 1.0, 2.0, 0.5);
    vtkNew<vtkPlaneSource> plane;
    plane->SetOrigin(0, 0, 0);
    plane->SetPoint1(10, 0, 0);
    plane->SetPoint2(0, 8, 0);
    plane->SetResolution(5, 4);
    plane->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
    vtkNew<vtkTransformPolyDataFilter> move;
    move->SetInputConnection(plane->GetOutputPort());
    move->SetTransform(this->T);
    move->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
    move->Update();
    this->Mesh = move->GetOutput();
    const P3 o = this->At(0, 0, 0), ex = this->At(1, 0, 0), ey = this->At(0, 1, 0);
    vtkMath::Cross(Sub(ex, o).data(), Sub(ey, o).data(), this->Normal.data());
    vtkMath::Normalize(this->Normal.data());
  }
  /// World position of plane coordinates (s, t) at height h along the normal.
  P3 At(double s, double t, double h)
  {
    double in[3] = { s, t, 0 }, out[3];
    this->T->TransformPoint(in, out);
    return { out[0] + h * this->Normal[0], out[1] + h * this->Normal[1],
      out[2] + h * this->Normal[2] };
  }
};

} // namespace

// Samples at exactly known heights above an oblique plane mesh: every per-sample distance, and
// mean, RMS and maximum, equal the analytic ones within the quantization bound (a distance
// moves by at most as much as its point does, and so do the mean, the RMS (a norm) and the
// maximum). Also on a grid with different spacings per axis, whose unit is the smallest one.
TEST(OBufferErrorMetrics, SampleToMeshEqualsKnownHeightsAboveAnObliquePlane)
{
  ObliquePlane plane;
  double bounds[6];
  plane.Mesh->GetBounds(bounds);
  const P3 lo{ bounds[0] - 1, bounds[2] - 1, bounds[4] - 1 };
  const P3 hi{ bounds[1] + 1, bounds[3] + 1, bounds[5] + 1 };
  // Heights up to 0.6 world units; plane coordinates at least 1 inside the plane's edges, so
  // the nearest point of the mesh is the foot of the perpendicular.
  std::vector<P3> x;
  std::vector<double> height;
  for (int m = 0; m < 500; ++m)
  {
    const double s = 1 + 8 * std::fmod(m * 0.6180339887, 1.0);
    const double t = 1 + 6 * std::fmod(m * 0.4142135623, 1.0);
    const double h = 1.2 * (std::fmod(m * 0.7548776662, 1.0) - 0.5);
    x.push_back(plane.At(s, t, h));
    height.push_back(std::fabs(h));
  }
  const double cubic[3] = { 0.25, 0.25, 0.25 };
  const double anisotropic[3] = { 0.5, 0.25, 0.4 };
  for (const double* spacing : { cubic, anisotropic })
  {
    for (int bits : { 16, 8, 4, 0 })
    {
      SCOPED_TRACE("bits " + std::to_string(bits) + ", spacing x " + std::to_string(spacing[0]));
      const double unit = 0.25;
      std::vector<double> expected;
      for (double h : height)
      {
        expected.push_back(h / unit);
      }
      auto ob = BuildOBuffer(x, expected, spacing, lo, hi, bits);
      const Metrics m = Measure(ob, plane.Mesh);
      ASSERT_EQ(m.Errors, 0) << m.LastError;
      EXPECT_EQ(m.Unit, unit);
      const double bound = QuantizationBound(bits, spacing) + 1e-9;
      ASSERT_EQ(m.Output->GetNumberOfPoints(), 500);
      EXPECT_EQ(m.Output->GetNumberOfVerts(), 500);
      std::vector<double> distance, tag;
      OutputArrays(m.Output, distance, tag);
      double worst = 0;
      for (size_t i = 0; i < distance.size(); ++i)
      {
        worst = std::max(worst, std::fabs(distance[i] - tag[i]));
      }
      EXPECT_LE(worst, bound);
      EXPECT_NEAR(m.S2M[0], Mean(expected), bound);
      EXPECT_NEAR(m.S2M[1], Rms(expected), bound);
      EXPECT_NEAR(m.S2M[2], Max(expected), bound);
      EXPECT_GT(m.S2M[2], 2.3); // the heights reach 0.6 / 0.25 = 2.4 grid units
      // The O-buffer's own arrays are not in the output; the positions are decoded.
      EXPECT_EQ(m.Output->GetPointData()->GetArray(vtkOBuffer::OffsetsArrayName()), nullptr);
      double p[3], q[3];
      m.Output->GetPoint(17, p);
      ob->GetSamplePosition(17, q);
      EXPECT_EQ(vtkMath::Distance2BetweenPoints(p, q), 0.0);
    }
  }
}

// Samples at random radii around a tessellated sphere: per-sample distances equal a
// brute-force point-triangle distance over every triangle (both exact in double: 1e-9 grid
// units), and lie within the tessellation's sagitta of the analytic |r - R|.
TEST(OBufferErrorMetrics, SampleToMeshEqualsBruteForceOnATessellatedSphere)
{
  const double R = 5.0;
  auto sphere = Sphere(R, 40, 20);
  const Triangles tri = TrianglesOf(sphere);
  // The mesh lies between radius R - sagitta and R: its vertices are on the sphere, and a
  // triangle's points are at least sqrt(R^2 - rho^2) from the centre (rho: circumradius).
  double sagitta = 0;
  for (const auto& c : tri.Cells)
  {
    const double a = Dist(tri.Points[c[1]], tri.Points[c[2]]);
    const double b = Dist(tri.Points[c[0]], tri.Points[c[2]]);
    const double d = Dist(tri.Points[c[0]], tri.Points[c[1]]);
    const double s = (a + b + d) / 2;
    const double area = std::sqrt(std::max(0.0, s * (s - a) * (s - b) * (s - d)));
    const double rho = area > 0 ? a * b * d / (4 * area) : 0;
    sagitta = std::max(sagitta, R - std::sqrt(std::max(0.0, R * R - rho * rho)));
  }
  std::mt19937 rng(12345);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> radius(R - 0.5, R + 0.5);
  std::vector<P3> x;
  std::vector<double> r;
  for (int m = 0; m < 400; ++m)
  {
    P3 d{ gauss(rng), gauss(rng), gauss(rng) };
    const double len = std::sqrt(Dot(d, d));
    r.push_back(radius(rng));
    x.push_back({ d[0] / len * r.back(), d[1] / len * r.back(), d[2] / len * r.back() });
  }
  const double spacing[3] = { 0.1, 0.1, 0.1 };
  auto ob = BuildOBuffer(x, r, spacing, { -6, -6, -6 }, { 6, 6, 6 }, 12);
  const Metrics m = Measure(ob, sphere, 4.0);
  ASSERT_EQ(m.Errors, 0) << m.LastError;
  std::vector<double> distance, tag;
  OutputArrays(m.Output, distance, tag);
  std::vector<double> brute;
  const double eq = QuantizationBound(12, spacing);
  for (vtkIdType i = 0; i < m.Output->GetNumberOfPoints(); ++i)
  {
    P3 p;
    m.Output->GetPoint(i, p.data());
    brute.push_back(BruteForceDistanceToMesh(p, tri) / 0.1);
    EXPECT_NEAR(distance[i], brute.back(), 1e-9) << "sample " << i;
    const double analytic = std::fabs(tag[i] - R) / 0.1;
    EXPECT_LE(distance[i], analytic + (sagitta / 0.1) + eq + 1e-9) << "sample " << i;
    EXPECT_GE(distance[i], analytic - (sagitta / 0.1) - eq - 1e-9) << "sample " << i;
  }
  EXPECT_NEAR(m.S2M[0], Mean(brute), 1e-9);
  EXPECT_NEAR(m.S2M[1], Rms(brute), 1e-9);
  EXPECT_NEAR(m.S2M[2], Max(brute), 1e-9);
  EXPECT_GT(sagitta / 0.1, eq); // the sagitta is what separates mesh and sphere here
}

// Coverage against the documented sampling, computed again by brute force: the same number of
// mesh samples, and the same mean, RMS and maximum of their distance to the nearest sample.
TEST(OBufferErrorMetrics, MeshToSampleFollowsTheDocumentedSampling)
{
  auto sphere = Sphere(5.0, 24, 12);
  const Triangles tri = TrianglesOf(sphere);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.5, 5.5);
  std::vector<P3> x;
  std::vector<double> zero;
  while (x.size() < 300)
  {
    P3 p{ u(rng), u(rng), u(rng) };
    const double len = std::sqrt(Dot(p, p));
    if (len > 0.1)
    {
      x.push_back({ p[0] / len * 5.0, p[1] / len * 5.0, p[2] / len * 5.0 });
      zero.push_back(0);
    }
  }
  const double spacing[3] = { 0.2, 0.2, 0.2 };
  auto ob = BuildOBuffer(x, zero, spacing, { -6, -6, -6 }, { 6, 6, 6 }, 16);
  for (double density : { 16.0, 2.5 })
  {
    SCOPED_TRACE("density " + std::to_string(density));
    const Metrics m = Measure(ob, sphere, density);
    ASSERT_EQ(m.Errors, 0) << m.LastError;
    const std::vector<P3> meshSamples = DocumentedMeshSamples(tri, 0.2, density);
    ASSERT_EQ(m.MeshSamples, static_cast<vtkIdType>(meshSamples.size()));
    std::vector<P3> decoded(m.Output->GetNumberOfPoints());
    for (vtkIdType i = 0; i < m.Output->GetNumberOfPoints(); ++i)
    {
      m.Output->GetPoint(i, decoded[i].data());
    }
    std::vector<double> nearest;
    for (const P3& p : meshSamples)
    {
      double best = std::numeric_limits<double>::infinity();
      for (const P3& q : decoded)
      {
        best = std::min(best, Dist(p, q));
      }
      nearest.push_back(best / 0.2);
    }
    EXPECT_NEAR(m.M2S[0], Mean(nearest), 1e-9);
    EXPECT_NEAR(m.M2S[1], Rms(nearest), 1e-9);
    EXPECT_NEAR(m.M2S[2], Max(nearest), 1e-9);
  }
}

// The sample count of one triangle (legs 3 and 4 grid units): D = 16 gives k = 10 (area rule
// sqrt(96) -> 10, edge rule 5 * 4 / 2 = 10): 100 centroids + 3 vertices; D = 1 gives k = 3
// (sqrt(6) -> 3, 2.5 -> 3): 9 centroids, the triangle's centroid, 3 vertices.
TEST(OBufferErrorMetrics, MeshSampleCountOfOneTriangle)
{
  vtkNew<vtkPolyData> mesh;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(3, 0, 0);
  points->InsertNextPoint(0, 4, 0);
  mesh->SetPoints(points);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[3] = { 0, 1, 2 };
  polys->InsertNextCell(3, ids);
  mesh->SetPolys(polys);
  const double spacing[3] = { 1, 1, 1 };
  auto ob = BuildOBuffer({ { 1, 1, 0 } }, { 0 }, spacing, { -1, -1, -1 }, { 5, 5, 1 }, 16);
  EXPECT_EQ(Measure(ob, mesh, 16).MeshSamples, 103);
  EXPECT_EQ(Measure(ob, mesh, 1).MeshSamples, 13);
  // Strips and polygons mean the same surface as triangles.
  vtkNew<vtkPolyData> quad;
  vtkNew<vtkPoints> qp;
  qp->InsertNextPoint(0, 0, 0);
  qp->InsertNextPoint(3, 0, 0);
  qp->InsertNextPoint(3, 4, 0);
  qp->InsertNextPoint(0, 4, 0);
  quad->SetPoints(qp);
  vtkNew<vtkCellArray> qc;
  const vtkIdType q[4] = { 0, 1, 2, 3 };
  qc->InsertNextCell(4, q);
  quad->SetPolys(qc);
  const Metrics mq = Measure(ob, quad, 16);
  ASSERT_EQ(mq.Errors, 0) << mq.LastError;
  EXPECT_EQ(mq.MeshSamples, 4 + 2 * 100);
}

// One sample per grid cell of a plane, then a hole cut into them. Without the hole the
// coverage maximum is the lattice's sqrt(1/2) (reached at the mesh's vertices, which are
// lattice corners), mean and RMS those of the distance from a random point of a unit square to
// its centre, (sqrt(2) + asinh(1)) / 6 and sqrt(1/6) (quadrature by the mesh samples: stated
// tolerance 0.005). With every sample within 3 grid units of a mesh vertex removed, that
// vertex's nearest sample is sqrt(12.5) = 3.54 away: the maximum jumps above the hole's
// radius and sqrt(3), and stays below the supremum of the distance found by brute force on a
// fine grid (plus that grid's half diagonal).
TEST(OBufferErrorMetrics, CoverageFindsAHoleOfKnownSize)
{
  const double h = 0.1; // world size of a grid cell; the plane is 20 x 20 cells
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(0, 0, 0);
  plane->SetPoint1(20 * h, 0, 0);
  plane->SetPoint2(0, 20 * h, 0);
  plane->SetResolution(2, 2); // a vertex at the centre (10, 10)
  plane->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  plane->Update();
  const double spacing[3] = { h, h, h };
  const double eq = QuantizationBound(16, spacing) + 1e-9;
  std::vector<P3> all, holed;
  std::vector<double> tagAll, tagHoled;
  const double radius = 3.0;
  for (int i = 0; i < 20; ++i)
  {
    for (int j = 0; j < 20; ++j)
    {
      const P3 p{ (i + 0.5) * h, (j + 0.5) * h, 0 };
      all.push_back(p);
      tagAll.push_back(0);
      if (std::hypot(i + 0.5 - 10, j + 0.5 - 10) >= radius)
      {
        holed.push_back(p);
        tagHoled.push_back(0);
      }
    }
  }
  const P3 lo{ 0, 0, -0.5 * h }, hi{ 20 * h, 20 * h, 0.5 * h };

  auto full = BuildOBuffer(all, tagAll, spacing, lo, hi, 16);
  const Metrics m = Measure(full, plane->GetOutput());
  ASSERT_EQ(m.Errors, 0) << m.LastError;
  EXPECT_LE(m.S2M[2], eq); // the samples lie on the plane
  EXPECT_NEAR(m.M2S[2], std::sqrt(0.5), eq);
  EXPECT_NEAR(m.M2S[0], (std::sqrt(2.0) + std::asinh(1.0)) / 6, 0.005);
  EXPECT_NEAR(m.M2S[1], std::sqrt(1.0 / 6), 0.005);
  EXPECT_FALSE(m.HasHole);

  auto withHole = BuildOBuffer(holed, tagHoled, spacing, lo, hi, 16);
  ASSERT_LT(holed.size(), all.size() - 20);
  const Metrics mh = Measure(withHole, plane->GetOutput());
  ASSERT_EQ(mh.Errors, 0) << mh.LastError;
  // Brute force: the nearest remaining sample of the centre vertex, and the supremum over a
  // fine grid (step 0.05 cells) of the plane.
  double centre = std::numeric_limits<double>::infinity();
  for (const P3& p : holed)
  {
    centre = std::min(centre, Dist(p, { 10 * h, 10 * h, 0 }) / h);
  }
  EXPECT_NEAR(centre, std::sqrt(12.5), 1e-12);
  double supremum = 0;
  for (int i = 0; i <= 400; ++i)
  {
    for (int j = 0; j <= 400; ++j)
    {
      const P3 q{ i * 0.05 * h, j * 0.05 * h, 0 };
      double best = std::numeric_limits<double>::infinity();
      for (const P3& p : holed)
      {
        best = std::min(best, Dist(p, q) / h);
      }
      supremum = std::max(supremum, best);
    }
  }
  EXPECT_GT(mh.M2S[2], radius);
  EXPECT_GE(mh.M2S[2], centre - eq);
  EXPECT_LE(mh.M2S[2], supremum + 0.05 * std::sqrt(0.5) + eq);
  EXPECT_TRUE(mh.HasHole);
  EXPECT_GT(mh.M2S[0], m.M2S[0]);
  EXPECT_GT(mh.M2S[1], m.M2S[1]);
  EXPECT_LE(mh.S2M[2], eq);
}

// The point path of vtkPolyDataToOBuffer: every sample is a quantized mesh vertex, so the
// sample -> mesh maximum is at most the quantization bound, and it is nearly reached.
TEST(OBufferErrorMetrics, PointsOfAMeshAreWithinTheQuantizationBound)
{
  auto bunny = ReadBunnyMesh();
  ASSERT_EQ(bunny->GetNumberOfPolys(), 69451);
  const Triangles tri = TrianglesOf(bunny);
  std::vector<char> isUsed(tri.Points.size(), 0);
  for (const auto& c : tri.Cells)
  {
    isUsed[c[0]] = isUsed[c[1]] = isUsed[c[2]] = 1;
  }
  vtkNew<vtkPoints> used;
  for (size_t i = 0; i < isUsed.size(); ++i)
  {
    if (isUsed[i])
    {
      used->InsertNextPoint(tri.Points[i].data());
    }
  }
  double longest = 0;
  for (const auto& c : tri.Cells)
  {
    longest = std::max({ longest, Dist(tri.Points[c[0]], tri.Points[c[1]]),
      Dist(tri.Points[c[1]], tri.Points[c[2]]), Dist(tri.Points[c[2]], tri.Points[c[0]]) });
  }
  for (int bits : { 4, 8 })
  {
    vtkNew<vtkPolyDataToOBuffer> convert;
    convert->SetModeToNonuniform();
    convert->SetResolution(200);
    convert->SetBitsPerAxis(bits);
    // The vertices only (the surface path is not what is tested), and only those the triangles
    // use: the bunny has 1113 unreferenced vertices, up to 1.5 cells off its surface.
    vtkNew<vtkPolyData> points;
    points->SetPoints(used);
    convert->SetInputData(points);
    convert->Update();
    ASSERT_EQ(convert->GetOutput()->GetNumberOfPoints(), 34834);
    const Metrics m = Measure(convert->GetOutput(), bunny);
    ASSERT_EQ(m.Errors, 0) << m.LastError;
    const double bound = std::sqrt(3.0) / 2 * std::ldexp(1.0, -bits);
    EXPECT_LE(m.S2M[2], bound + 1e-9) << bits << " bits";
    EXPECT_GT(m.S2M[2], 0.1 * bound) << bits << " bits";
    EXPECT_LE(m.S2M[0], m.S2M[1]);
    EXPECT_LE(m.S2M[1], m.S2M[2]);
    // Every point of a triangle is within (its longest edge) / sqrt(3) of one of its vertices
    // (the circumradius of an acute triangle, at most half the longest edge otherwise), and
    // every vertex is within the quantization bound of a sample.
    EXPECT_LE(
      m.M2S[2], longest / convert->GetOBufferOutput()->GetSpacing()[0] / std::sqrt(3.0) + bound);
    EXPECT_GT(m.M2S[2], 0.25);
  }
}

// Identical numbers, and an identical distance array, on one and on two threads.
TEST(OBufferErrorMetrics, SameResultsOnOneAndTwoThreads)
{
  auto bunny = ReadBunnyMesh();
  vtkNew<vtkPolyData> points;
  points->SetPoints(bunny->GetPoints());
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputData(points);
  convert->SetResolution(128);
  convert->Update();
  Metrics one, two;
  int threads = 0;
  vtkSMPTools::LocalScope(
    vtkSMPTools::Config{ 1 }, [&]() { one = Measure(convert->GetOutput(), bunny); });
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2 }, [&]() {
    threads = vtkSMPTools::GetEstimatedNumberOfThreads();
    two = Measure(convert->GetOutput(), bunny);
  });
  EXPECT_EQ(threads, 2) << "the two-thread run was not threaded (backend "
                        << vtkSMPTools::GetBackend() << ")";
  ASSERT_EQ(one.Errors, 0) << one.LastError;
  ASSERT_EQ(two.Errors, 0) << two.LastError;
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_EQ(one.S2M[c], two.S2M[c]) << c;
    EXPECT_EQ(one.M2S[c], two.M2S[c]) << c;
  }
  EXPECT_EQ(one.MeshSamples, two.MeshSamples);
  EXPECT_GT(one.MeshSamples, bunny->GetNumberOfPoints() + bunny->GetNumberOfPolys());
  vtkDataArray* a = one.Output->GetPointData()->GetArray("SampleToMeshDistance");
  vtkDataArray* b = two.Output->GetPointData()->GetArray("SampleToMeshDistance");
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples());
  vtkIdType differ = 0;
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    differ += a->GetTuple1(i) != b->GetTuple1(i);
  }
  EXPECT_EQ(differ, 0);
}

// Bad input: a clear error, an empty output and the numbers reset to 0.
TEST(OBufferErrorMetrics, BadInputIsAClearErrorWithNoOutput)
{
  auto sphere = Sphere(1.0, 8, 8);
  const double spacing[3] = { 0.1, 0.1, 0.1 };
  auto ob =
    BuildOBuffer({ { 1, 0, 0 }, { 0, 1, 0 } }, { 0, 0 }, spacing, { -2, -2, -2 }, { 2, 2, 2 }, 8);
  auto expectError =
    [&](vtkPolyData* input, vtkPolyData* mesh, const char* words, double density = 16)
  {
    const Metrics m = Measure(input, mesh, density);
    EXPECT_GT(m.Errors, 0) << words;
    EXPECT_NE(m.LastError.find(words), std::string::npos) << m.LastError;
    EXPECT_EQ(m.Output->GetNumberOfPoints(), 0) << words;
    EXPECT_EQ(m.S2M[2], 0.0) << words;
    EXPECT_EQ(m.M2S[2], 0.0) << words;
    EXPECT_EQ(m.MeshSamples, 0) << words;
  };
  // The good case first, so that the errors below are not the only thing this test sees.
  const Metrics good = Measure(ob, sphere);
  ASSERT_EQ(good.Errors, 0) << good.LastError;
  EXPECT_GT(good.MeshSamples, 0);

  vtkNew<vtkPolyData> cloud; // points without the O-buffer arrays
  cloud->SetPoints(sphere->GetPoints());
  expectError(cloud, sphere, "not an O-buffer");

  vtkNew<vtkOBuffer> empty;
  {
    vtkNew<vtkOBufferBuilder> builder;
    const double origin[3] = { 0, 0, 0 };
    const int dims[3] = { 4, 4, 4 };
    ASSERT_TRUE(builder->SetGrid(origin, spacing, dims, 3, 8));
    ASSERT_TRUE(builder->Finalize(empty));
  }
  {
    const Metrics m = Measure(empty, sphere);
    EXPECT_GT(m.Errors, 0);
    EXPECT_NE(m.LastError.find("no samples"), std::string::npos) << m.LastError;
    EXPECT_EQ(m.Output->GetNumberOfPoints(), 0);
  }

  expectError(ob, nullptr, "port 1"); // no mesh connected: the executive says so

  vtkNew<vtkPolyData> nothing;
  expectError(ob, nothing, "empty");

  vtkNew<vtkPolyData> lines;
  lines->SetPoints(sphere->GetPoints());
  vtkNew<vtkCellArray> lineCells;
  const vtkIdType line[2] = { 0, 1 };
  lineCells->InsertNextCell(2, line);
  lines->SetLines(lineCells);
  expectError(ob, lines, "no polygons");

  vtkNew<vtkPolyData> nan;
  nan->DeepCopy(sphere);
  nan->GetPoints()->SetPoint(3, std::nan(""), 0, 0);
  expectError(ob, nan, "NaN");

  vtkNew<vtkPolyData> flat;
  vtkNew<vtkPoints> flatPoints;
  flatPoints->InsertNextPoint(0, 0, 0);
  flatPoints->InsertNextPoint(1, 1, 1);
  flatPoints->InsertNextPoint(2, 2, 2);
  flat->SetPoints(flatPoints);
  vtkNew<vtkCellArray> flatCells;
  const vtkIdType tri[3] = { 0, 1, 2 };
  flatCells->InsertNextCell(3, tri);
  flat->SetPolys(flatCells);
  expectError(ob, flat, "zero area");

  // One triangle of 5e7 cell areas at 10000 samples per cell area: refused, not attempted.
  vtkNew<vtkPolyData> huge;
  vtkNew<vtkPoints> hugePoints;
  hugePoints->InsertNextPoint(0, 0, 0);
  hugePoints->InsertNextPoint(1000, 0, 0);
  hugePoints->InsertNextPoint(0, 1000, 0);
  huge->SetPoints(hugePoints);
  huge->SetPolys(flatCells);
  expectError(ob, huge, "lower MeshSamplesPerCellArea", 10000);
}
