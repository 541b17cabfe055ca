// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferGeometry.h
 * @brief  Small exact geometry kernels of the mesh conversion, in grid coordinates.
 *
 * Written by hand because they run a few million times per conversion and VTK has no
 * equivalent that is both exact and cheap enough: clipping a triangle to a box, and splitting a
 * polygon by a grid plane, with half-open faces (so that a surface lying exactly on a face
 * between two cells belongs to one of them, as grid points do in OBufferGrid.h), closest points
 * with barycentric coordinates (Ericson, Real-Time Collision Detection, 5.1.5), and a closed-form
 * eigen-decomposition of symmetric 3x3 matrices (vtkMath's Jacobi iteration is exact too but ten
 * times slower, which shows at a million cells).
 */
#ifndef OBufferGeometry_h
#define OBufferGeometry_h

#include <algorithm>
#include <cmath>

namespace obuffer
{
namespace geometry
{
/// A point or vector. Not initialized by default: polygons hold arrays of them in hot loops.
struct Vec3
{
  double V[3];
  Vec3() = default;
  constexpr Vec3(double x, double y, double z)
    : V{ x, y, z }
  {
  }
  explicit Vec3(const double* p)
    : V{ p[0], p[1], p[2] }
  {
  }
  static constexpr Vec3 Zero() { return { 0.0, 0.0, 0.0 }; }
  double operator[](int i) const { return V[i]; }
  double& operator[](int i) { return V[i]; }
  Vec3 operator+(const Vec3& o) const { return { V[0] + o.V[0], V[1] + o.V[1], V[2] + o.V[2] }; }
  Vec3 operator-(const Vec3& o) const { return { V[0] - o.V[0], V[1] - o.V[1], V[2] - o.V[2] }; }
  Vec3 operator*(double s) const { return { V[0] * s, V[1] * s, V[2] * s }; }
  Vec3& operator+=(const Vec3& o)
  {
    V[0] += o.V[0];
    V[1] += o.V[1];
    V[2] += o.V[2];
    return *this;
  }
};
inline double Dot(const Vec3& a, const Vec3& b)
{
  return a.V[0] * b.V[0] + a.V[1] * b.V[1] + a.V[2] * b.V[2];
}
inline Vec3 Cross(const Vec3& a, const Vec3& b)
{
  return { a.V[1] * b.V[2] - a.V[2] * b.V[1], a.V[2] * b.V[0] - a.V[0] * b.V[2],
    a.V[0] * b.V[1] - a.V[1] * b.V[0] };
}
inline double Norm(const Vec3& a)
{
  return std::sqrt(Dot(a, a));
}

/// An axis-aligned box: [Lo, Hi) on every axis (half-open: a point on Hi is outside), except
/// where ClosedHi says the upper face belongs to the box (the grid's far faces).
struct Box
{
  Vec3 Lo, Hi;
  bool ClosedHi[3] = { false, false, false };
  Vec3 Center() const { return (Lo + Hi) * 0.5; }
  bool InsideUpper(double x, int axis) const
  {
    return this->ClosedHi[axis] ? x <= this->Hi[axis] : x < this->Hi[axis];
  }
  bool Contains(const Vec3& p) const
  {
    for (int a = 0; a < 3; ++a)
    {
      if (!(p[a] >= this->Lo[a]) || !this->InsideUpper(p[a], a))
      {
        return false;
      }
    }
    return true;
  }
  /// Contains, with the closed upper faces (for points produced by clipping to this box).
  bool ContainsClosed(const Vec3& p, double tolerance) const
  {
    for (int a = 0; a < 3; ++a)
    {
      if (p[a] < Lo[a] - tolerance || p[a] > Hi[a] + tolerance)
      {
        return false;
      }
    }
    return true;
  }
};

/// A convex polygon: a triangle clipped by six planes has at most 9 vertices.
struct Polygon
{
  static constexpr int Capacity = 12;
  Vec3 V[Capacity];
  int N = 0;
  /// Rounding can make a clipped polygon very slightly non-convex, so that a later plane
  /// crosses it more than twice; vertices beyond the capacity are dropped, not written past it.
  void Push(const Vec3& p)
  {
    if (this->N < Capacity)
    {
      this->V[this->N++] = p;
    }
  }
};

/// Where segment pq crosses the plane x[axis] = bound, exactly on it. Chosen per component,
/// not stored into x[axis] afterwards: copying x right after a store at a variable offset
/// stalled on store forwarding (5 % of the mesh cutter's time).
inline Vec3 FaceCrossing(const Vec3& p, const Vec3& q, int axis, double bound)
{
  const double t = (bound - p[axis]) / (q[axis] - p[axis]);
  Vec3 x;
  for (int k = 0; k < 3; ++k)
  {
    x[k] = k == axis ? bound : p[k] + (q[k] - p[k]) * t;
  }
  return x;
}

/**
 * Clip a convex polygon to the box. Lower faces are inside, upper faces outside (half-open,
 * unless ClosedHi), so a polygon lying exactly in the plane of an upper face belongs to the
 * next box only.
 */
inline void ClipPolygon(const Box& box, const Polygon& polygon, Polygon& out)
{
  Polygon scratch;
  const Polygon* in = &polygon;
  // Ping-pong between `out` and `scratch`, ending in `out`; faces the polygon does not cross
  // cost one pass over its vertices.
  Polygon* buffers[2] = { &scratch, &out };
  int next = 0;
  for (int axis = 0; axis < 3; ++axis)
  {
    for (int side = 0; side < 2; ++side)
    {
      const double bound = side == 0 ? box.Lo[axis] : box.Hi[axis];
      // Inside: >= the lower face, < the upper face (<= where the box says it is closed).
      auto inside = [&](const Vec3& p) {
        return side == 0 ? p[axis] >= bound : box.InsideUpper(p[axis], axis);
      };
      bool anyOutside = false;
      for (int i = 0; i < in->N; ++i)
      {
        anyOutside |= !inside(in->V[i]);
      }
      if (!anyOutside)
      {
        continue;
      }
      Polygon& dst = *buffers[next];
      dst.N = 0;
      for (int i = 0; i < in->N; ++i)
      {
        const Vec3& p = in->V[i];
        const Vec3& q = in->V[i + 1 == in->N ? 0 : i + 1];
        const bool pin = inside(p);
        const bool qin = inside(q);
        if (pin)
        {
          dst.Push(p);
        }
        if (pin != qin)
        {
          dst.Push(FaceCrossing(p, q, axis, bound));
        }
      }
      in = &dst;
      next = 1 - next;
      if (dst.N == 0)
      {
        out.N = 0;
        return;
      }
    }
  }
  if (in != &out)
  {
    out.N = in->N;
    std::copy(in->V, in->V + in->N, out.V);
  }
}

inline void ClipTriangle(const Box& box, const Vec3& a, const Vec3& b, const Vec3& c, Polygon& out)
{
  Polygon triangle;
  triangle.V[0] = a;
  triangle.V[1] = b;
  triangle.V[2] = c;
  triangle.N = 3;
  if (box.Contains(a) && box.Contains(b) && box.Contains(c))
  {
    out.N = 3;
    std::copy(triangle.V, triangle.V + 3, out.V);
    return;
  }
  ClipPolygon(box, triangle, out);
}

/**
 * Split a convex polygon by the plane x[axis] = bound into the part below it (x < bound, or
 * x <= bound when `ClosedBelow`: the grid's far faces) and the rest, by the same half-open rule
 * as ClipPolygon, so cutting a polygon slab by slab gives each box the part clipping gives it.
 */
template <bool ClosedBelow>
inline void SplitPolygon(const Polygon& in, int axis, double bound, Polygon& below, Polygon& above)
{
  bool isBelow[Polygon::Capacity];
  for (int i = 0; i < in.N; ++i)
  {
    isBelow[i] = ClosedBelow ? in.V[i][axis] <= bound : in.V[i][axis] < bound;
  }
  // Counters in registers, not through the polygons (which may alias for the compiler).
  int nb = 0, na = 0;
  constexpr int room = Polygon::Capacity - 1; // a vertex and a crossing per step
  for (int i = 0; i < in.N && nb < room && na < room; ++i)
  {
    const int j = i + 1 == in.N ? 0 : i + 1;
    const Vec3& p = in.V[i];
    if (isBelow[i])
    {
      below.V[nb++] = p;
    }
    else
    {
      above.V[na++] = p;
    }
    if (isBelow[i] != isBelow[j])
    {
      const Vec3 x = FaceCrossing(p, in.V[j], axis, bound);
      below.V[nb++] = x;
      above.V[na++] = x;
    }
  }
  below.N = nb;
  above.N = na;
}

/**
 * Area and area-weighted centroid of a convex polygon in the plane of unit normal `normal`,
 * its vertices ordered counterclockwise about it (as clipping leaves a triangle's): the signed
 * areas of the fan need no square roots.
 */
inline void PolygonMoments(
  const Polygon& p, const Vec3& normal, Vec3& centroidTimesArea, double& area)
{
  centroidTimesArea = Vec3::Zero();
  area = 0.0;
  for (int i = 1; i + 1 < p.N; ++i)
  {
    const double ai = 0.5 * Dot(Cross(p.V[i] - p.V[0], p.V[i + 1] - p.V[0]), normal);
    centroidTimesArea += (p.V[0] + p.V[i] + p.V[i + 1]) * (ai / 3.0);
    area += ai;
  }
}

/**
 * Closest point on triangle abc to p, with its barycentric coordinates (u, v, w) so that
 * closest = u a + v b + w c. Ericson, Real-Time Collision Detection, 5.1.5.
 */
inline Vec3 ClosestPointOnTriangle(
  const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double bary[3])
{
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  // A triangle collinear up to rounding (its sine below 1e-8) is its three edges: the region
  // tests below take their signs from rounding noise there and pick a wrong feature.
  const Vec3 normal = Cross(ab, ac);
  if (!(Dot(normal, normal) > 1e-16 * Dot(ab, ab) * Dot(ac, ac)))
  {
    const Vec3* corner[3] = { &a, &b, &c };
    double best = -1.0;
    Vec3 closest = a;
    for (int e = 0; e < 3; ++e)
    {
      const Vec3& from = *corner[e];
      const Vec3 edge = *corner[(e + 1) % 3] - from;
      const double length2 = Dot(edge, edge);
      const double t =
        length2 > 0 ? std::max(0.0, std::min(1.0, Dot(p - from, edge) / length2)) : 0.0;
      const Vec3 q = from + edge * t;
      const double d2 = Dot(p - q, p - q);
      if (best < 0 || d2 < best)
      {
        best = d2;
        closest = q;
        bary[e] = 1 - t;
        bary[(e + 1) % 3] = t;
        bary[(e + 2) % 3] = 0;
      }
    }
    return closest;
  }
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
  {
    bary[0] = 1, bary[1] = 0, bary[2] = 0;
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
  {
    bary[0] = 0, bary[1] = 1, bary[2] = 0;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
  {
    const double v = d1 / (d1 - d3);
    bary[0] = 1 - v, bary[1] = v, bary[2] = 0;
    return a + ab * v;
  }
  const Vec3 cp = p - c;
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
  {
    bary[0] = 0, bary[1] = 0, bary[2] = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
  {
    const double w = d2 / (d2 - d6);
    bary[0] = 1 - w, bary[1] = 0, bary[2] = w;
    return a + ac * w;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
  {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary[0] = 0, bary[1] = 1 - w, bary[2] = w;
    return b + (c - b) * w;
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  bary[0] = 1 - v - w, bary[1] = v, bary[2] = w;
  return a + ab * v + ac * w;
}

/// Barycentric coordinates of a point in the plane of abc (least squares for points off it).
inline void Barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double bary[3])
{
  const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = Dot(v0, v0), d01 = Dot(v0, v1), d11 = Dot(v1, v1);
  const double d20 = Dot(v2, v0), d21 = Dot(v2, v1);
  const double denom = d00 * d11 - d01 * d01;
  if (!(std::fabs(denom) > 0))
  {
    bary[0] = 1, bary[1] = 0, bary[2] = 0;
    return;
  }
  const double v = (d11 * d20 - d01 * d21) / denom;
  const double w = (d00 * d21 - d01 * d20) / denom;
  bary[0] = 1 - v - w, bary[1] = v, bary[2] = w;
}

/// Closest point on a convex planar polygon (a clipped triangle) to p.
inline Vec3 ClosestPointOnPolygon(const Vec3& p, const Polygon& poly)
{
  Vec3 best = poly.V[0];
  double bestD2 = Dot(p - best, p - best);
  double bary[3];
  for (int i = 1; i + 1 < poly.N; ++i)
  {
    const Vec3 q = ClosestPointOnTriangle(p, poly.V[0], poly.V[i], poly.V[i + 1], bary);
    const double d2 = Dot(p - q, p - q);
    if (d2 < bestD2)
    {
      bestD2 = d2;
      best = q;
    }
  }
  return best;
}

/**
 * Eigen-decomposition of a symmetric 3x3 matrix m (row-major, m[3*i+j]): eigenvalues in
 * descending order and orthonormal eigenvectors (vectors[k] belongs to values[k]).
 * Closed-form eigenvalues (Smith 1961, trigonometric); the eigenvector of the eigenvalue
 * farther from the other two from cross products of the rows of m - lambda I (well
 * conditioned: its gap is at least half the spread), and the other two from the 2x2 problem
 * of m in the plane orthogonal to it, solved by one Jacobi rotation (exact for 2x2). Cross products for
 * all three lose orthogonality (to 1e-6) where two eigenvalues are nearly equal: creases and
 * flat patches, the quadrics' usual case.
 */
inline void SymmetricEigen3(const double m[9], double values[3], Vec3 vectors[3])
{
  const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[2];
  const double p1 = d * d + e * e + f * f;
  const double q = (a + b + c) / 3.0;
  const double scale = std::max({ std::fabs(a), std::fabs(b), std::fabs(c), std::sqrt(p1) });
  if (scale == 0.0)
  {
    values[0] = values[1] = values[2] = 0.0;
    vectors[0] = { 1, 0, 0 };
    vectors[1] = { 0, 1, 0 };
    vectors[2] = { 0, 0, 1 };
    return;
  }
  const double p2 = (a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2.0 * p1;
  const double p = std::sqrt(p2 / 6.0);
  if (p <= 1e-15 * scale)
  {
    values[0] = values[1] = values[2] = q; // a multiple of the identity
    vectors[0] = { 1, 0, 0 };
    vectors[1] = { 0, 1, 0 };
    vectors[2] = { 0, 0, 1 };
    return;
  }
  // B = (A - qI) / p; det(B) / 2 = cos(3 phi).
  const double ba = (a - q) / p, bb = (b - q) / p, bc = (c - q) / p, bd = d / p, be = e / p,
               bf = f / p;
  double r = 0.5 * (ba * (bb * bc - be * be) - bd * (bd * bc - be * bf) + bf * (bd * be - bb * bf));
  r = std::max(-1.0, std::min(1.0, r));
  const double phi = std::acos(r) / 3.0;
  const double largest = q + 2.0 * p * std::cos(phi);
  const double smallest = q + 2.0 * p * std::cos(phi + 2.0943951023931954923);
  const double middle = 3.0 * q - largest - smallest;
  const bool largestSeparated = largest - middle >= middle - smallest;
  const double separated = largestSeparated ? largest : smallest;

  const Vec3 r0(a - separated, d, f), r1(d, b - separated, e), r2(f, e, c - separated);
  const Vec3 c01 = Cross(r0, r1), c02 = Cross(r0, r2), c12 = Cross(r1, r2);
  const double n01 = Dot(c01, c01), n02 = Dot(c02, c02), n12 = Dot(c12, c12);
  Vec3 s = n01 >= n02 && n01 >= n12 ? c01 : (n02 >= n12 ? c02 : c12);
  const double sn = Norm(s);
  s = sn > 0 ? s * (1.0 / sn) : Vec3(1, 0, 0);
  // An orthonormal basis (t, u) of the plane orthogonal to s, and m in it.
  Vec3 t = std::fabs(s[0]) < 0.9 ? Cross(s, Vec3(1, 0, 0)) : Cross(s, Vec3(0, 1, 0));
  t = t * (1.0 / Norm(t));
  const Vec3 u = Cross(s, t);
  auto times = [&](const Vec3& v) {
    return Vec3(a * v[0] + d * v[1] + f * v[2], d * v[0] + b * v[1] + e * v[2],
      f * v[0] + e * v[1] + c * v[2]);
  };
  const Vec3 mt = times(t), mu = times(u);
  const double tt = Dot(t, mt), tu = 0.5 * (Dot(t, mu) + Dot(u, mt)), uu = Dot(u, mu);
  // The Jacobi rotation that diagonalizes [[tt, tu], [tu, uu]], by its tangent (no
  // trigonometry: Golub and Van Loan, 8.5.2).
  double tangent = 0.0;
  if (tu != 0.0)
  {
    const double tau = (uu - tt) / (2.0 * tu);
    tangent = (tau >= 0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1.0 + tau * tau));
  }
  const double cs = 1.0 / std::sqrt(1.0 + tangent * tangent), sine = tangent * cs;
  Vec3 one = t * cs - u * sine, two = t * sine + u * cs;
  double first = tt - tangent * tu, second = uu + tangent * tu;
  if (first < second)
  {
    std::swap(one, two);
    std::swap(first, second);
  }
  if (largestSeparated)
  {
    values[0] = std::max(separated, first), vectors[0] = s;
    values[1] = first, vectors[1] = one;
    values[2] = second, vectors[2] = two;
  }
  else
  {
    values[0] = first, vectors[0] = one;
    values[1] = second, vectors[1] = two;
    values[2] = std::min(separated, second), vectors[2] = s;
  }
}

/// The cofactors of a symmetric 3x3 matrix (00, 01, 02, 11, 12, 22), and its determinant.
inline double SymmetricCofactors(const double m[9], double c[6])
{
  c[0] = m[4] * m[8] - m[5] * m[7];
  c[1] = m[2] * m[7] - m[1] * m[8];
  c[2] = m[1] * m[5] - m[2] * m[4];
  c[3] = m[0] * m[8] - m[2] * m[6];
  c[4] = m[2] * m[3] - m[0] * m[5];
  c[5] = m[0] * m[4] - m[1] * m[3];
  return m[0] * c[0] + m[1] * c[1] + m[2] * c[2];
}

/// The adjugate of a symmetric matrix (its cofactors, as SymmetricCofactors gives them) times b.
inline Vec3 CofactorProduct(const double c[6], const Vec3& b)
{
  return { c[0] * b[0] + c[1] * b[1] + c[2] * b[2], c[1] * b[0] + c[3] * b[1] + c[4] * b[2],
    c[2] * b[0] + c[4] * b[1] + c[5] * b[2] };
}

/**
 * A quadric error function E(x) = x^T A x - 2 b^T x + c (Garland-Heckbert), accumulated from
 * planes n.x = d with weights.
 */
struct Quadric
{
  double A[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
  Vec3 B = Vec3::Zero();
  double C = 0.0;
  void AddPlane(const Vec3& n, double d, double weight)
  {
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        A[3 * i + j] += weight * n[i] * n[j];
      }
    }
    B += n * (weight * d);
    C += weight * d * d;
  }
  /// E(x): the weighted sum of squared distances from x to the planes.
  double Evaluate(const Vec3& x) const
  {
    double e = C - 2.0 * Dot(B, x);
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        e += x[i] * A[3 * i + j] * x[j];
      }
    }
    return std::max(0.0, e);
  }
  /**
   * The minimizer nearest to `about`: x = about + A^+ (b - A about), with eigenvalues below
   * `relativeTolerance` times the largest treated as zero (Lindstrom 2000: flat and creased
   * regions leave A rank-deficient; the pseudo-inverse keeps x at `about` along the free
   * directions). Returns the rank used.
   */
  int Minimize(const Vec3& about, double relativeTolerance, Vec3& x) const
  {
    const Vec3 ax(A[0] * about[0] + A[1] * about[1] + A[2] * about[2],
      A[3] * about[0] + A[4] * about[1] + A[5] * about[2],
      A[6] * about[0] + A[7] * about[1] + A[8] * about[2]);
    const Vec3 residual = B - ax;
    // Where the invariants of A (trace, c2: the sum of its principal 2x2 minors, det) bound its
    // eigenvalue ratios well inside one rank, that rank is solved without the eigenvectors
    // (whose trigonometry took 4 % of a mesh conversion). With lambda_1 >= lambda_2 >=
    // lambda_3 >= 0: trace / 3 <= lambda_1 <= trace, c2 / 3 <= lambda_1 lambda_2 <= c2, and
    // det = lambda_1 lambda_2 lambda_3, whose rounding error is about 1e-16 trace^3.
    double cofactors[6];
    const double det = SymmetricCofactors(A, cofactors);
    const double c2 = cofactors[0] + cofactors[3] + cofactors[5];
    const double trace = A[0] + A[4] + A[8];
    const double trace2 = trace * trace;
    const Vec3 rows[3] = { Vec3(A[0], A[1], A[2]), Vec3(A[3], A[4], A[5]),
      Vec3(A[6], A[7], A[8]) };
    // Full rank: lambda_3 / lambda_1 >= det / (c2 trace), with det far above its rounding.
    if (det > 1e-11 * trace * trace2 && det > relativeTolerance * c2 * trace)
    {
      x = about + CofactorProduct(cofactors, residual) * (1.0 / det);
      return 3;
    }
    if (trace > 0 && c2 > 1e-9 * trace2)
    {
      // Rank two: lambda_3 / lambda_1 <= 9 det / (c2 trace) =: u3 and lambda_2 / lambda_1 >=
      // c2 / trace^2 - 2 u3. The null direction is the largest cross product of two rows (off
      // it by about lambda_3 / lambda_2, required below 1e-6), and A + trace v v^T is
      // invertible, equal to A on the plane normal to v, where the residual lies.
      const double u3 = 9.0 * std::max(det, 0.0) / (c2 * trace);
      const double l2 = c2 / trace2 - 2.0 * u3;
      if (u3 <= relativeTolerance && l2 > relativeTolerance && u3 <= 1e-6 * l2)
      {
        const Vec3 crosses[3] = { Cross(rows[0], rows[1]), Cross(rows[0], rows[2]),
          Cross(rows[1], rows[2]) };
        Vec3 v = crosses[0];
        for (int k = 1; k < 3; ++k)
        {
          v = Dot(crosses[k], crosses[k]) > Dot(v, v) ? crosses[k] : v;
        }
        v = v * (1.0 / Norm(v));
        double filled[9];
        for (int i = 0; i < 9; ++i)
        {
          filled[i] = A[i] + trace * v[i / 3] * v[i % 3];
        }
        const Vec3 inPlane = residual - v * Dot(v, residual);
        const double filledDet = SymmetricCofactors(filled, cofactors);
        Vec3 step = CofactorProduct(cofactors, inPlane) * (1.0 / filledDet);
        x = about + (step - v * Dot(v, step));
        return 2;
      }
    }
    if (trace > 0 && 9.0 * std::max(c2, 0.0) <= relativeTolerance * trace2)
    {
      // Rank one: lambda_2 / lambda_1 <= 9 c2 / trace^2. The row of the largest diagonal is
      // along the eigenvector within that ratio, one power step squares it; the eigenvalue is
      // the Rayleigh quotient.
      auto times = [&](const Vec3& v) {
        return Vec3(Dot(rows[0], v), Dot(rows[1], v), Dot(rows[2], v));
      };
      const Vec3& row = rows[A[0] >= A[4] && A[0] >= A[8] ? 0 : (A[4] >= A[8] ? 1 : 2)];
      Vec3 n = times(row);
      n = n * (1.0 / Norm(n));
      x = about + n * (Dot(n, residual) / Dot(n, times(n)));
      return 1;
    }
    double values[3];
    Vec3 vectors[3];
    SymmetricEigen3(A, values, vectors);
    x = about;
    int rank = 0;
    for (int k = 0; k < 3; ++k)
    {
      if (values[k] > relativeTolerance * values[0] && values[k] > 0)
      {
        x += vectors[k] * (Dot(vectors[k], residual) / values[k]);
        ++rank;
      }
    }
    return rank;
  }
};

} // namespace geometry
} // namespace obuffer

#endif
