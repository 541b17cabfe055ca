// SPDX-License-Identifier: BSD-3-Clause
// The geometry kernels of OBufferGeometry.h, each against an independent computation: the
// eigen-decomposition against vtkMath::Jacobi, quadric minimizers against projections onto the
// planes' intersection, clipped areas against hand-computed ones and against the tiling of
// space by half-open boxes, closest points against a brute-force search. Tolerances are
// relative to the data's scale; each is explained where it is used.
#include "OBufferGeometry.h"
#include "vtkMath.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <string>

namespace
{
using namespace obuffer::geometry;

struct Random
{
  std::mt19937_64 Engine;
  explicit Random(unsigned seed)
    : Engine(seed)
  {
  }
  double Uniform(double lo, double hi)
  {
    return std::uniform_real_distribution<double>(lo, hi)(this->Engine);
  }
  Vec3 Point(double lo, double hi)
  {
    const double x = this->Uniform(lo, hi), y = this->Uniform(lo, hi);
    return { x, y, this->Uniform(lo, hi) };
  }
  Vec3 Unit()
  {
    Vec3 v = this->Point(-1, 1);
    return Norm(v) > 0.1 ? v * (1.0 / Norm(v)) : this->Unit();
  }
};

std::string Str(const Vec3& v)
{
  std::ostringstream s;
  s << std::setprecision(17) << '(' << v[0] << ", " << v[1] << ", " << v[2] << ')';
  return s.str();
}

bool Finite(const Vec3& v)
{
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

/// |area| of a planar polygon from the vector sum of its fan (orientation free).
double FanArea(const Polygon& p)
{
  Vec3 sum = Vec3::Zero();
  for (int i = 1; i + 1 < p.N; ++i)
  {
    sum += Cross(p.V[i] - p.V[0], p.V[i + 1] - p.V[0]);
  }
  return 0.5 * Norm(sum);
}

Polygon Triangle(const Vec3& a, const Vec3& b, const Vec3& c)
{
  Polygon t;
  t.V[0] = a, t.V[1] = b, t.V[2] = c;
  t.N = 3;
  return t;
}

/// m = R diag(l) R^T, R the rotation of a random unit quaternion.
void Rotated(Random& random, const double l[3], double m[9])
{
  double q[4], r[3][3], norm = 0;
  for (double& c : q)
  {
    c = random.Uniform(-1, 1), norm += c * c;
  }
  std::transform(q, q + 4, q, [&](double c) { return c / std::sqrt(norm); });
  vtkMath::QuaternionToMatrix3x3(q, r);
  for (int i = 0; i < 9; ++i)
  {
    const int u = i / 3, v = i % 3;
    m[i] = r[u][0] * l[0] * r[v][0] + r[u][1] * l[1] * r[v][1] + r[u][2] * l[2] * r[v][2];
  }
}

/// SymmetricEigen3 against vtkMath::Jacobi, which is backward stable: its eigenvalues and
/// residuals are within a few ulps of ||m||, so 1e-9 of the largest |eigenvalue| (~1e7 ulps)
/// only flags real errors. `valueTolerance` is looser for repeated eigenvalues (see below).
void CheckEigen(const double m[9], const std::string& label, double valueTolerance = 1e-9)
{
  std::ostringstream trace;
  trace << label << ", m =" << std::setprecision(17);
  for (int i = 0; i < 9; ++i)
  {
    trace << ' ' << m[i];
  }
  SCOPED_TRACE(trace.str());
  double values[3], rows[3][3], columns[3][3], w[3];
  Vec3 vectors[3];
  SymmetricEigen3(m, values, vectors);
  double* a[3] = { rows[0], rows[1], rows[2] };
  double* v[3] = { columns[0], columns[1], columns[2] };
  for (int i = 0; i < 9; ++i)
  {
    rows[i / 3][i % 3] = m[i];
  }
  vtkMath::Jacobi(a, w, v); // decreasing order, eigenvectors in columns; modifies a
  const double scale = std::max({ std::fabs(w[0]), std::fabs(w[1]), std::fabs(w[2]) });
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(values[k], w[k], valueTolerance * scale) << "eigenvalue " << k;
    ASSERT_TRUE(Finite(vectors[k]));
    EXPECT_NEAR(Norm(vectors[k]), 1.0, 1e-9) << "eigenvector " << k;
    EXPECT_LT(std::fabs(Dot(vectors[k], vectors[(k + 1) % 3])), 1e-9) << "eigenvectors " << k;
    // ||M v - lambda v|| with Jacobi's lambda: zero for any v in the eigenspace of lambda (of
    // any multiplicity), else at least the least eigenvalue gap times the angle to it.
    Vec3 residual = vectors[k] * -w[k];
    for (int i = 0; i < 9; ++i)
    {
      residual[i / 3] += m[i] * vectors[k][i % 3];
    }
    EXPECT_LE(Norm(residual), 1e-9 * scale) << "eigenvector " << k;
  }
  // The documented order: descending (equal eigenvalues may swap by their rounding).
  EXPECT_GE(values[0], values[1] - valueTolerance * scale);
  EXPECT_GE(values[1], values[2] - valueTolerance * scale);
}

void CheckSpectra(Random& random, const double (*spectra)[3], int count, double valueTolerance)
{
  for (int s = 0; s < count; ++s)
  {
    for (int trial = 0; trial < 20; ++trial)
    {
      double m[9];
      Rotated(random, spectra[s], m);
      std::ostringstream label;
      label << std::setprecision(12) << "R diag(" << spectra[s][0] << ", " << spectra[s][1] << ", "
            << spectra[s][2] << ") R^T, trial " << trial;
      CheckEigen(m, label.str(), valueTolerance);
    }
  }
}
} // namespace

TEST(OBufferGeometry, SymmetricEigen3MatchesJacobi)
{
  Random random(20240611);
  for (int trial = 0; trial < 200; ++trial)
  {
    double m[9], scaled[9];
    for (int i = 0; i < 9; ++i)
    {
      m[i] = i % 3 < i / 3 ? m[3 * (i % 3) + i / 3] : random.Uniform(-10, 10);
    }
    for (const char* factor : { "1", "1e-12", "1e12" })
    {
      std::transform(m, m + 9, scaled, [&](double x) { return x * std::stod(factor); });
      CheckEigen(scaled, "random " + std::to_string(trial) + " * " + factor);
    }
  }
  const double zero[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
  CheckEigen(zero, "zero"); // tolerance 0: exactly 0, and the identity frame
  const double identity[9] = { 3, 0, 0, 0, 3, 0, 0, 0, 3 };
  CheckEigen(identity, "3 I");
  const double diagonal[9] = { 3, 0, 0, 0, -1, 0, 0, 0, 7 };
  CheckEigen(diagonal, "diag(3, -1, 7)");
  // Nearly singular, eigenvalues 1e-4 apart (still separated for the cross products), and
  // nearly a multiple of the identity (not quite: no shortcut).
  const double spectra[][3] = { { 1, 0.5, 1e-13 }, { 1, -1, 1e-13 }, { 1, 1 + 1e-4, 0.25 },
    { 1, 1 + 1e-6, 1 - 1e-6 } };
  CheckSpectra(random, spectra, 4, 1e-9);
}

// Repeated eigenvalues: Smith's formula alone takes acos(det(B) / 2) at +-1, where acos has
// an infinite slope (one ulp there moves the pair by ~5e-9 of ||m||), and cross products alone
// leave the pair's eigenvectors orthogonal only to ~1e-6. SymmetricEigen3 solves the pair in
// the plane orthogonal to the separated eigenvector, so values and vectors are held to 1e-9.
TEST(OBufferGeometry, SymmetricEigen3RepeatedEigenvalues)
{
  Random random(17);
  const Vec3 n = random.Unit() * 2.0;
  double rank1[9];
  for (int i = 0; i < 9; ++i)
  {
    rank1[i] = n[i / 3] * n[i % 3];
  }
  CheckEigen(rank1, "n n^T", 1e-9);
  const double crease[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 0 }; // the quadric of a box edge
  CheckEigen(crease, "diag(1, 1, 0)", 1e-9);
  const double spectra[][3] = { { 5, 2, 2 }, { 2, 2, -1 }, { 4, 4, 4 }, { 1, 1 + 1e-10, -3 } };
  CheckSpectra(random, spectra, 4, 1e-9);
}

// Minimize against projections onto the planes' intersection. The normals are >= 17 degrees
// apart and |det| >= 0.1, so cond(A) <= ~100 and 1e-9 of the coordinates is a wide margin.
TEST(OBufferGeometry, QuadricMinimizers)
{
  Random random(3);
  for (int done = 0; done < 200;)
  {
    const Vec3 n[3] = { random.Unit(), random.Unit(), random.Unit() };
    const Vec3 d = Cross(n[0], n[1]) * (1.0 / Norm(Cross(n[0], n[1])));
    if (Norm(Cross(n[0], n[1])) < 0.3 || std::fabs(Dot(Cross(n[0], n[1]), n[2])) < 0.1)
    {
      continue;
    }
    ++done;
    const Vec3 p = random.Point(-10, 10), about = random.Point(-10, 10);
    const double tolerance = 1e-9 * (Norm(p) + Norm(about));
    Quadric q;
    Vec3 x;
    EXPECT_EQ(q.Minimize(about, 1e-6, x), 0);
    EXPECT_EQ(Norm(x - about), 0.0) << "no plane: nothing moves";
    q.AddPlane(n[0], Dot(n[0], p), random.Uniform(0.5, 2));
    EXPECT_EQ(q.Minimize(about, 1e-6, x), 1);
    EXPECT_LE(Norm(x - (about - n[0] * Dot(n[0], about - p))), tolerance) << "one plane";
    q.AddPlane(n[1], Dot(n[1], p), random.Uniform(0.5, 2));
    EXPECT_EQ(q.Minimize(about, 1e-6, x), 2);
    EXPECT_LE(Norm(x - (p + d * Dot(d, about - p))), tolerance) << "two planes";
    q.AddPlane(n[2], Dot(n[2], p), random.Uniform(0.5, 2));
    EXPECT_EQ(q.Minimize(about, 1e-6, x), 3);
    EXPECT_LE(Norm(x - p), tolerance) << "three planes";
  }
  // The rank tolerance: planes x, y and one 1e-4 rad from x leave A's smallest eigenvalue at
  // sin^2 / 2 = 5e-9, 2.5e-9 of the largest (2). At rank 3 cond(A) = 4e8: x held to 1e-6.
  const Vec3 p(0.3, -0.2, 0.1), about(0.7, 0.7, 0.7);
  const Vec3 n[3] = { { 1, 0, 0 }, { 0, 1, 0 }, { std::cos(1e-4), 0, std::sin(1e-4) } };
  Quadric q;
  for (const Vec3& ni : n)
  {
    q.AddPlane(ni, Dot(ni, p), 1.0);
  }
  Vec3 x;
  EXPECT_EQ(q.Minimize(about, 1e-6, x), 2);
  EXPECT_EQ(q.Minimize(about, 1e-8, x), 2);
  EXPECT_EQ(q.Minimize(about, 1e-10, x), 3);
  EXPECT_LE(Norm(x - p), 1e-6);
}

// Minimize solves a quadric whose invariants bound its eigenvalue ratios well inside a rank
// without an eigen-decomposition. Against the pseudo-inverse by vtkMath::Jacobi, on the
// quadrics the mesh sampler makes: up to 6 planes whose normals spread by 1e-8..0.3 rad about
// one or two directions (flat patches, creases, vertices), skipping the rare ones with an
// eigenvalue ratio within 10x of the tolerance (where the rank is a matter of rounding).
TEST(OBufferGeometry, QuadricMinimizerMatchesThePseudoInverse)
{
  Random random(11);
  int ranks[4] = { 0, 0, 0, 0 };
  for (int done = 0; done < 3000;)
  {
    const Vec3 base[2] = { random.Unit(), random.Unit() };
    const int directions = random.Uniform(0, 1) < 0.5 ? 1 : 2;
    const double spread = std::pow(10.0, random.Uniform(-8, -0.5));
    const int planes = 1 + static_cast<int>(random.Uniform(0, 6));
    const Vec3 p = random.Point(-10, 10), about = p + random.Point(-1, 1);
    Quadric q;
    for (int k = 0; k < planes; ++k)
    {
      Vec3 n = base[k % directions] + random.Unit() * spread;
      n = n * (1.0 / Norm(n));
      q.AddPlane(n, Dot(n, p) + random.Uniform(-1e-3, 1e-3), random.Uniform(0.1, 2));
    }
    double a[3][3], values[3], vectors[3][3];
    double* rows[3] = { a[0], a[1], a[2] };
    double* vectorRows[3] = { vectors[0], vectors[1], vectors[2] };
    for (int i = 0; i < 9; ++i)
    {
      a[i / 3][i % 3] = q.A[i];
    }
    vtkMath::Jacobi(rows, values, vectorRows); // descending; eigenvectors in columns
    const double tolerance = 1e-6;
    bool ambiguous = false;
    int rank = 0;
    Vec3 expected = about;
    const Vec3 residual = q.B -
      Vec3(Dot(Vec3(q.A[0], q.A[1], q.A[2]), about), Dot(Vec3(q.A[3], q.A[4], q.A[5]), about),
        Dot(Vec3(q.A[6], q.A[7], q.A[8]), about));
    for (int k = 0; k < 3; ++k)
    {
      const double ratio = values[k] / values[0];
      ambiguous = ambiguous || (ratio > 0.1 * tolerance && ratio < 10 * tolerance);
      if (ratio > tolerance)
      {
        const Vec3 v(vectors[0][k], vectors[1][k], vectors[2][k]);
        expected += v * (Dot(v, residual) / values[k]);
        ++rank;
      }
    }
    if (ambiguous)
    {
      continue;
    }
    ++done;
    Vec3 x;
    ASSERT_EQ(q.Minimize(about, tolerance, x), rank)
      << planes << " planes about " << directions << " directions, spread " << spread;
    // Tolerances, for coordinates up to 10 and steps up to about 2: at rank 3 both solutions
    // lose about cond(A) (up to 1e6 here) times the rounding of |B| (2.3e-8 seen); at rank 2
    // the null direction is off by up to lambda_3 / lambda_2, held below 1e-6 (4.2e-8 seen);
    // at rank 1, after a power step, 1e-9.
    const double allowed[4] = { 0.0, 1e-9, 1e-7, 1e-7 };
    EXPECT_LE(Norm(x - expected), allowed[rank])
      << planes << " planes about " << directions << " directions, spread " << spread
      << ", rank " << rank;
    ++ranks[rank];
  }
  EXPECT_GT(ranks[1], 100);
  EXPECT_GT(ranks[2], 100);
  EXPECT_GT(ranks[3], 100);
}

// Two perpendicular planes of equal weight (a box edge, common in the mesh sampler): A has a
// repeated eigenvalue. The minimizer must still be the crease point nearest to `about`, to
// 1e-9 of the O(1) coordinates off the crease and along it (before the pair was solved in its
// plane, x was up to 1.7e-6 along the crease from that point).
TEST(OBufferGeometry, QuadricPerpendicularCrease)
{
  auto check = [](const Vec3& n0, const Vec3& n1, const Vec3& p, const Vec3& about)
  {
    Quadric q;
    q.AddPlane(n0, Dot(n0, p), 1.0);
    q.AddPlane(n1, Dot(n1, p), 1.0);
    Vec3 x;
    ASSERT_EQ(q.Minimize(about, 1e-6, x), 2);
    SCOPED_TRACE("planes n0 = " + Str(n0) + ", n1 = " + Str(n1) + " through p = " + Str(p) +
      ", about = " + Str(about) + ", x = " + Str(x));
    const Vec3 d = Cross(n0, n1), error = x - (p + d * Dot(d, about - p));
    EXPECT_LE(Norm(error - d * Dot(error, d)), 1e-9) << "off the crease";
    EXPECT_LE(std::fabs(Dot(error, d)), 1e-9) << "along the crease";
  };
  // Found by the loop below (with another seed): x is 1.7e-6 along the crease from the point.
  check(Vec3(-0.060984220094740076, 0.97576030698373084, 0.21017313866060949),
    Vec3(-0.99734550416618817, -0.051176550678654405, -0.05179677576960668),
    Vec3(-0.75448888958431615, 0.66342550762281949, 0.41658973562572554),
    Vec3(0.088420697176944341, -0.94670852918202308, 0.0058302705773387586));
  Random random(5);
  for (int trial = 0; trial < 2000; ++trial)
  {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Vec3 n0 = random.Unit(), t = Cross(n0, random.Unit());
    const Vec3 p = random.Point(-1, 1);
    check(n0, t * (1.0 / Norm(t)), p, random.Point(-1, 1));
  }
}

// E(x) against the weighted squared distances. x^T A x - 2 b.x + c cancels terms of size
// sum w (|n| |x| + |d|)^2: 1e-12 of that is ~1e4 ulps.
TEST(OBufferGeometry, QuadricEvaluate)
{
  Random random(11);
  for (int trial = 0; trial < 200; ++trial)
  {
    Quadric q;
    const Vec3 x = random.Point(-10, 10);
    double direct = 0, size = 0;
    for (int k = 0; k < 1 + trial % 5; ++k)
    {
      const Vec3 n = random.Unit() * random.Uniform(0.1, 3); // not unit, as vtkCoarsenOBuffer's
      const double d = random.Uniform(-10, 10), w = random.Uniform(0.1, 2);
      q.AddPlane(n, d, w);
      direct += w * (Dot(n, x) - d) * (Dot(n, x) - d);
      size += w * (Norm(n) * Norm(x) + std::fabs(d)) * (Norm(n) * Norm(x) + std::fabs(d));
    }
    EXPECT_NEAR(q.Evaluate(x), direct, 1e-12 * size) << "trial " << trial;
  }
}

// Whole triangles inside or outside, and the half-open faces: a triangle in the plane of an
// upper face belongs to the next box, unless that face is closed. Exact: no arithmetic.
TEST(OBufferGeometry, ClipTriangleInsideOutsideHalfOpen)
{
  Random random(13);
  Box box;
  box.Lo = Vec3(0, 0, 0), box.Hi = Vec3(1, 1, 1);
  Polygon out[2];
  for (int trial = 0; trial < 50; ++trial)
  {
    const Vec3 v[3] = { random.Point(0, 0.99), random.Point(0, 0.99), random.Point(0, 0.99) };
    ClipTriangle(box, v[0], v[1], v[2], out[0]);
    ClipPolygon(box, Triangle(v[0], v[1], v[2]), out[1]);
    for (const Polygon& o : out)
    {
      ASSERT_EQ(o.N, 3);
      for (int k = 0; k < 9; ++k)
      {
        EXPECT_EQ(o.V[k / 3][k % 3], v[k / 3][k % 3]);
      }
    }
    const Vec3 shift(2 + random.Uniform(0, 1), 0, 0);
    ClipTriangle(box, v[0] + shift, v[1] + shift, v[2] + shift, out[0]);
    EXPECT_EQ(out[0].N, 0);
  }
  // Its bounding box holds the box, but x + y + z = 3.5 misses it (at most 3 there).
  ClipTriangle(box, Vec3(3.5, 0, 0), Vec3(0, 3.5, 0), Vec3(0, 0, 3.5), out[0]);
  EXPECT_EQ(out[0].N, 0);
  const Vec3 a(0.1, 0.1, 1), b(0.9, 0.2, 1), c(0.3, 0.8, 1);
  ClipTriangle(box, a, b, c, out[0]);
  EXPECT_EQ(out[0].N, 0) << "on the open upper face";
  Box above = box;
  above.Lo[2] = 1, above.Hi[2] = 2;
  ClipTriangle(above, a, b, c, out[0]);
  EXPECT_EQ(out[0].N, 3) << "on the lower face of the next box";
  box.ClosedHi[2] = true;
  ClipTriangle(box, a, b, c, out[0]);
  EXPECT_EQ(out[0].N, 3) << "on a closed upper face";
}

// By hand: the triangle (0,0) (1.5,0) (0,1.5) on the plane z = 0.5 + x / 4, in x in [1/4, 1],
// y in [-1, 1]: a 1/4 x 1 rectangle and a trapezoid under y = 1.5 - x, of area 5/8 and
// centroid (7/12, 13/30) in projection; the area on the plane is |(-1/4, 0, 1)| times that.
// Clipping rounds a few intersections of O(1) coordinates: 1e-14.
TEST(OBufferGeometry, ClipTriangleExactArea)
{
  Box box;
  box.Lo = Vec3(0.25, -1, 0), box.Hi = Vec3(1, 1, 1);
  Polygon out;
  ClipTriangle(box, Vec3(0, 0, 0.5), Vec3(1.5, 0, 0.875), Vec3(0, 1.5, 0.5), out);
  const double tilt = std::sqrt(1.0 + 1.0 / 16.0);
  Vec3 moment;
  double area;
  PolygonMoments(out, Vec3(-0.25, 0, 1) * (1.0 / tilt), moment, area);
  EXPECT_NEAR(area, 0.625 * tilt, 1e-14);
  EXPECT_NEAR(FanArea(out), 0.625 * tilt, 1e-14);
  EXPECT_NEAR(moment[0] / area, 7.0 / 12.0, 1e-14);
  EXPECT_NEAR(moment[1] / area, 13.0 / 30.0, 1e-14);
  EXPECT_NEAR(moment[2] / area, 0.5 + 0.25 * 7.0 / 12.0, 1e-14);
}

// Half-open unit boxes tile space, so a triangle's clipped areas and moments sum to its own
// but for rounding: 1e-12 of L^2 (L = 4, the coordinates' range) over ~60 pieces. Every
// clipped vertex lies in its closed box to 1e-12 of the coordinates.
TEST(OBufferGeometry, ClipTrianglePartitionsArea)
{
  Random random(19);
  for (int trial = 0; trial < 20; ++trial)
  {
    const Vec3 a = random.Point(-2, 2), b = random.Point(-2, 2), c = random.Point(-2, 2);
    const Vec3 cross = Cross(b - a, c - a), normal = cross * (1.0 / Norm(cross));
    double sum = 0;
    Vec3 moments = Vec3::Zero();
    for (int cell = 0; cell < 216; ++cell)
    {
      Box box;
      box.Lo = Vec3(cell % 6 - 3, cell / 6 % 6 - 3, cell / 36 - 3);
      box.Hi = box.Lo + Vec3(1, 1, 1);
      Polygon out;
      ClipTriangle(box, a, b, c, out);
      for (int v = 0; v < out.N; ++v)
      {
        EXPECT_TRUE(box.ContainsClosed(out.V[v], 4e-12)) << Str(out.V[v]);
      }
      Vec3 moment;
      double area;
      PolygonMoments(out, normal, moment, area);
      EXPECT_NEAR(area, FanArea(out), 16e-12) << "counterclockwise, as documented";
      sum += area, moments += moment;
    }
    EXPECT_NEAR(sum, 0.5 * Norm(cross), 16e-12) << "trial " << trial;
    EXPECT_LE(Norm(moments - (a + b + c) * (Norm(cross) / 6.0)), 64e-12) << "trial " << trial;
  }
}

// SplitPolygon: the parts' areas sum to the whole's (rounding of O(1) coordinates: 1e-12),
// each part lies on its side of the plane exactly (crossings are put on it), and the part
// below is the one ClipPolygon gives with the same closed or open face.
TEST(OBufferGeometry, SplitPolygon)
{
  Random random(29);
  Box unit;
  unit.Lo = Vec3(0, 0, 0), unit.Hi = Vec3(1, 1, 1);
  for (int trial = 0; trial < 200; ++trial)
  {
    Polygon poly, below, above, clipped;
    ClipTriangle(unit, random.Point(-0.5, 1.5), random.Point(-0.5, 1.5), random.Point(-0.5, 1.5),
      poly); // up to 9 vertices
    if (poly.N < 3)
    {
      continue;
    }
    const int axis = trial % 3;
    double lo = poly.V[0][axis], hi = lo;
    for (int k = 1; k < poly.N; ++k)
    {
      lo = std::min(lo, poly.V[k][axis]), hi = std::max(hi, poly.V[k][axis]);
    }
    const double bound = // exactly on a vertex, or inside the range
      trial % 4 == 0 ? poly.V[trial % poly.N][axis] : lo + (hi - lo) * random.Uniform(0, 1);
    const bool closed = trial % 2 == 1;
    closed ? SplitPolygon<true>(poly, axis, bound, below, above)
           : SplitPolygon<false>(poly, axis, bound, below, above);
    EXPECT_NEAR(FanArea(below) + FanArea(above), FanArea(poly), 1e-12) << "trial " << trial;
    for (int k = 0; k < std::max(below.N, above.N); ++k)
    {
      EXPECT_TRUE(k >= below.N || below.V[k][axis] <= bound) << "trial " << trial;
      EXPECT_TRUE(k >= above.N || above.V[k][axis] >= bound) << "trial " << trial;
    }
    Box half;
    half.Lo = Vec3(-10, -10, -10), half.Hi = Vec3(10, 10, 10);
    half.Hi[axis] = bound, half.ClosedHi[axis] = closed;
    ClipPolygon(half, poly, clipped);
    EXPECT_NEAR(FanArea(below), FanArea(clipped), 1e-12) << "trial " << trial;
  }
  // A vertex on the plane: below it when ClosedBelow, else above (the rest below).
  const Polygon t = Triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  Polygon below, above;
  SplitPolygon<true>(t, 0, 1.0, below, above);
  EXPECT_EQ(below.N, 3);
  EXPECT_EQ(above.N, 0);
  SplitPolygon<false>(t, 0, 1.0, below, above);
  EXPECT_EQ(FanArea(below), 0.5);
  EXPECT_GT(above.N, 0);
  for (int k = 0; k < above.N; ++k)
  {
    EXPECT_EQ(above.V[k][0], 1.0); // the vertex, and the crossings next to it
  }
  SplitPolygon<false>(t, 0, -1.0, below, above);
  EXPECT_EQ(below.N, 0);
  EXPECT_EQ(above.N, 3);
}

namespace
{
/// Closest point on the segment [s, t] (a point if s == t), by clamped projection.
Vec3 ClosestOnSegment(const Vec3& p, const Vec3& s, const Vec3& t)
{
  const double length2 = Dot(t - s, t - s);
  const double u = length2 > 0 ? std::max(0.0, std::min(1.0, Dot(p - s, t - s) / length2)) : 0;
  return s + (t - s) * u;
}

/// The barycentric coordinates are a convex combination that gives q (to 1e-12: O(1) data).
void CheckOnTriangle(
  const Vec3& q, const double bary[3], const Vec3& a, const Vec3& b, const Vec3& c)
{
  ASSERT_TRUE(Finite(q));
  for (int k = 0; k < 3; ++k)
  {
    ASSERT_TRUE(std::isfinite(bary[k]));
    EXPECT_GE(bary[k], -1e-12);
    EXPECT_LE(bary[k], 1 + 1e-12);
  }
  EXPECT_NEAR(bary[0] + bary[1] + bary[2], 1.0, 1e-12);
  EXPECT_LE(Norm(a * bary[0] + b * bary[1] + c * bary[2] - q), 1e-12);
}
} // namespace

// Against the nearest of the points of a barycentric grid of step 1/400, for points beyond
// the vertices, beyond the edges, above the face (where the projection is known) and anywhere.
// Every point of the triangle is within h = L / 400 of the grid (L its longest edge), and by
// convexity |q_grid - q|^2 <= |p - q_grid|^2 - |p - q|^2 <= 2 |p - q| h + h^2: both are held,
// plus 1e-12 for rounding.
TEST(OBufferGeometry, ClosestPointOnTriangle)
{
  Random random(31);
  constexpr int n = 400;
  for (int trial = 0; trial < 10; ++trial)
  {
    const Vec3 v[3] = { random.Point(-1, 1), random.Point(-1, 1), random.Point(-1, 1) };
    const Vec3 cross = Cross(v[1] - v[0], v[2] - v[0]), normal = cross * (1.0 / Norm(cross));
    const Vec3 centroid = (v[0] + v[1] + v[2]) * (1.0 / 3.0);
    const double h = std::max({ Norm(v[1] - v[0]), Norm(v[2] - v[1]), Norm(v[0] - v[2]) }) / n;
    for (int query = 0; query < 20; ++query)
    {
      SCOPED_TRACE("trial " + std::to_string(trial) + ", query " + std::to_string(query));
      const Vec3 s = query < 3 ? v[query] : (v[query % 3] + v[(query + 1) % 3]) * 0.5;
      const double u = random.Uniform(0, 1), w = random.Uniform(0, 1 - u);
      const Vec3 onFace = v[0] + (v[1] - v[0]) * u + (v[2] - v[0]) * w;
      const Vec3 p = query >= 12
        ? random.Point(-2, 2) // anywhere
        : (query < 6 ? s + (s - centroid) * random.Uniform(0.1, 2) : onFace) +
          normal * random.Uniform(-1, 1);
      double bary[3];
      const Vec3 q = ClosestPointOnTriangle(p, v[0], v[1], v[2], bary);
      CheckOnTriangle(q, bary, v[0], v[1], v[2]);
      EXPECT_TRUE(query < 6 || query >= 12 || Norm(q - onFace) <= 1e-12)
        << "the projection onto the face";
      double gridD2 = std::numeric_limits<double>::max();
      Vec3 gridQ = v[0];
      for (int i = 0; i <= n; ++i)
      {
        for (int j = 0; i + j <= n; ++j)
        {
          const Vec3 x = v[0] + (v[1] - v[0]) * (double(i) / n) + (v[2] - v[0]) * (double(j) / n);
          if (Dot(p - x, p - x) < gridD2)
          {
            gridD2 = Dot(p - x, p - x), gridQ = x;
          }
        }
      }
      const double d = Norm(p - q);
      EXPECT_LE(d, std::sqrt(gridD2) + 1e-12);
      EXPECT_GE(d, std::sqrt(gridD2) - h);
      EXPECT_LE(Norm(gridQ - q), std::sqrt(2 * d * h + h * h) + 1e-12);
    }
  }
}

// Zero-area triangles (collinear exactly or but for rounding, points) and needles 1e-9 wide:
// the closest point must be finite, on the segment [s, t] the triangle spans (within its width
// plus 1e-12) and no farther than that segment's closest point (within the same).
TEST(OBufferGeometry, ClosestPointOnDegenerateTriangle)
{
  Random random(37);
  auto check = [](const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& s,
                 const Vec3& t, double width)
  {
    double bary[3];
    const Vec3 q = ClosestPointOnTriangle(p, a, b, c, bary);
    SCOPED_TRACE("p = " + Str(p) + ", a = " + Str(a) + ", b = " + Str(b) + ", c = " + Str(c) +
      ", q = " + Str(q));
    CheckOnTriangle(q, bary, a, b, c);
    EXPECT_LE(Norm(q - ClosestOnSegment(q, s, t)), width + 1e-12) << "off the segment";
    EXPECT_LE(Norm(p - q), Norm(p - ClosestOnSegment(p, s, t)) + width + 1e-12) << "not closest";
  };
  check(Vec3(0.5, 0, 0), Vec3(0, 0, 0), Vec3(2, 2, 2), Vec3(1, 1, 1), Vec3(0, 0, 0), Vec3(2, 2, 2),
    0); // exactly collinear
  // c - a = -1.5 (b - a) but for rounding; p is nearest to b. Found by the loop below.
  check(Vec3(0.22966910082635694, 0.79305578774843832, -0.50002352725445531),
    Vec3(-0.49924166907590595, -0.89525288104275369, 0.79143648695380575),
    Vec3(-0.20507525649670866, 0.78411446078322622, -0.74028891497950056),
    Vec3(-0.63833011765734571, -1.6892952604052376, 1.5156704603015565),
    Vec3(-0.20507525649670866, 0.78411446078322622, -0.74028891497950056),
    Vec3(-0.63833011765734571, -1.6892952604052376, 1.5156704603015565), 0);
  for (int trial = 0; trial < 1000; ++trial)
  {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Vec3 s = random.Point(-1, 1), t = random.Point(-1, 1), p = random.Point(-2, 2);
    const Vec3 m = s + (t - s) * random.Uniform(0, 1); // collinear but for rounding
    const Vec3 side = Cross(t - s, random.Unit());
    const double width = 1e-9 * Norm(t - s);
    switch (trial % 4)
    {
      case 0:
        check(p, s, t, m, s, t, 0);
        break;
      case 1:
        check(p, m, s, t, s, t, 0); // the middle vertex first
        break;
      case 2:
        check(p, s, s, s, s, s, 0);
        break;
      default:
        check(p, s, t, m + side * (width / Norm(side)), s, t, width);
    }
  }
}

// Barycentric reconstructs points of the plane, outside the triangle too (a few ulps of O(1)
// coordinates times the conditioning, the least altitude >= 0.1 L here: 1e-12), gives the
// projection of points off it (least squares), and a vertex, not NaN, on zero-area triangles.
TEST(OBufferGeometry, Barycentric)
{
  Random random(41);
  double bary[3];
  for (int done = 0; done < 200;)
  {
    const Vec3 a = random.Point(-1, 1), b = random.Point(-1, 1), c = random.Point(-1, 1);
    const Vec3 cross = Cross(b - a, c - a);
    const double longest = std::max({ Norm(b - a), Norm(c - b), Norm(a - c) });
    if (Norm(cross) < 0.1 * longest * longest)
    {
      continue;
    }
    ++done;
    const double u = random.Uniform(-0.5, 1.5), v = random.Uniform(-0.5, 1.5);
    const Vec3 p = a * (1 - u - v) + b * u + c * v;
    Barycentric(p + cross * random.Uniform(-1, 1), a, b, c, bary);
    EXPECT_NEAR(bary[1], u, 1e-12);
    EXPECT_NEAR(bary[2], v, 1e-12);
    EXPECT_NEAR(bary[0] + bary[1] + bary[2], 1.0, 1e-15);
    EXPECT_LE(Norm(a * bary[0] + b * bary[1] + c * bary[2] - p), 1e-12);
  }
  for (const Vec3& b : { Vec3(1, 1, 1), Vec3(0, 0, 0) })
  {
    Barycentric(Vec3(0.5, 0.5, 0.5), Vec3(0, 0, 0), b, b * 2.0, bary);
    EXPECT_EQ(bary[0], 1.0);
    EXPECT_EQ(bary[1], 0.0);
    EXPECT_EQ(bary[2], 0.0);
  }
}
