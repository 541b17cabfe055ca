// SPDX-License-Identifier: BSD-3-Clause
#include "OBufferMeshSampler.h"

#include "OBufferGeometry.h"
#include "OBufferPrefetch.h"
#include "OBufferRadixSort.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

namespace obuffer
{
namespace
{
using namespace geometry;

/// A triangle's part of a cell, found when the mesh is cut into cells: its area and centroid
/// are all a cell's representative needs of it in most cells, so the polygon itself is cut
/// again only where it is needed. 24 bytes: there are about 5 per cell, and they are sorted.
struct Incidence
{
  std::uint64_t Key;
  std::uint32_t Triangle;
  float Area;
  /// Bit k: the triangle's corner k belongs to the cell (so the cells' pass does not look up
  /// the corners' cells, three random reads a piece).
  std::uint8_t Corners;
  /// Relative to the cell's grid point, in steps of 1/CentroidScale grid units (1.5e-5: the
  /// centroid only starts the search for the nearest point on the surface, or fixes the
  /// position along a crease or flat patch, where such a shift keeps the sample on it).
  std::int16_t Centroid[3];
};
constexpr double CentroidScale = 65534.0;
static_assert(sizeof(Incidence) == 24, "an incidence is sorted and stored about 5 times a cell");

/// Cells are processed in blocks of a fixed size, so the output order is thread-independent.
constexpr std::int64_t CellBlock = 2048;
/// Triangles whose normals differ by more than this angle (cos) make a crease.
constexpr double FlatCosine = 0.9998; // about 1.1 degrees
/// Triangles facing away from the cell's main orientation by more than 120 degrees form a
/// second sheet (the other side of a thin slab, a fold).
constexpr double SheetCosine = -0.5;
/// Eigenvalues below this fraction of the largest are treated as zero in quadric minimization.
constexpr double QuadricRankTolerance = 1e-6;
/// Poisson-disk radius for flat cells: start, shrink factor, and the smallest one tried.
constexpr double PoissonStart = 0.5;
constexpr double PoissonShrink = 0.7;
constexpr double PoissonSmallest = 0.05;

/// A triangle's plane n.x = d, read together wherever a cell reads one (32 bytes: one cache
/// line holds two, so a cell's random reads of its triangles' planes cost one miss each).
struct Plane
{
  Vec3 Normal; // unit (zero when degenerate)
  double Offset;
};

struct Mesh
{
  BulkVector<Vec3> P;                  // grid coordinates
  const std::int64_t* T = nullptr;     // triangles
  BulkVector<Plane> Planes;            // per triangle
  BulkVector<double> Area;             // full area per triangle
  BulkVector<std::uint64_t> VertexKey; // sort key of each point's cell (InvalidKey outside)
  const Grid* G = nullptr;
  Vec3 Corner(std::int64_t t, int k) const { return P[static_cast<size_t>(T[3 * t + k])]; }
};

/// The cell of a grid point; the last cell along an axis keeps its far face, so that a
/// surface lying on the grid's boundary (a cube fitted to its bounds) stays in the grid.
Box CellBox(const Grid& g, const std::int64_t ijk[3])
{
  Box b;
  for (int a = 0; a < 3; ++a)
  {
    b.Lo[a] = static_cast<double>(ijk[a]) - 0.5;
    b.Hi[a] = static_cast<double>(ijk[a]) + 0.5;
    b.ClosedHi[a] = ijk[a] == g.Dimensions[a] - 1;
  }
  return b;
}

/// One triangle's part of a cell (or subcell): its measures, and the clipped polygon.
struct Piece
{
  std::int64_t Triangle;
  double Area;
  Vec3 Centroid; // of the clipped polygon
  std::uint8_t Corners; // a base cell's piece: its Incidence::Corners
  // The polygon of a base cell's piece is clipped on first use (Sampler::PolygonOf); a
  // subcell's piece is made from its polygon.
  mutable Polygon Poly;
  mutable bool Clipped;
};

/// A cell whose first sample (a flat patch) waits for the Poisson pass to decide its position.
struct WaitingCell
{
  std::int64_t Sample;
  std::int64_t Cell;
};

/// What a block of cells produces: its samples in cell order, which of them are flat patches
/// whose position the Poisson pass decides, and (when gathered) its waiting cells.
struct BlockOutput
{
  BulkVector<MeshSample> Samples;
  std::vector<std::int64_t> Deferred; // indices into Samples
  std::vector<WaitingCell> Waiting;
  MeshSamplerStatistics Stats;
};

class Sampler
{
public:
  Sampler(const Mesh& mesh, const MeshSamplerOptions& options)
    : M(mesh)
    , O(options)
    , G(options.BaseGrid)
  {
  }

  /// A position the Poisson pass may move a flat cell's sample to.
  struct Candidate
  {
    Vec3 X;
    std::int64_t Triangle;
    double Clearance2; // squared distance to the nearest neighbour's sample
  };

  /// Buffers reused from cell to cell (one per range of cells), so cells allocate nothing.
  struct Scratch
  {
    std::vector<Piece> Pieces;
    std::vector<const Piece*> Sheet[2];
    std::vector<Candidate> Candidates; // the Poisson pass's
  };

  /// The pieces of a base cell, from its incidences (polygons not clipped yet): the first
  /// `end - begin` of `pieces`, which only grows (resizing it from cell to cell value-initialized
  /// each piece it gained, 352 bytes with its polygon: M1 at 512^3 1.0 % faster).
  static size_t CellPieces(const std::int64_t ijk[3], const Incidence* begin,
    const Incidence* end, std::vector<Piece>& pieces)
  {
    const size_t count = static_cast<size_t>(end - begin);
    if (pieces.size() < count)
    {
      pieces.resize(count);
    }
    for (const Incidence* it = begin; it != end; ++it)
    {
      Piece& piece = pieces[static_cast<size_t>(it - begin)];
      piece.Triangle = static_cast<std::int64_t>(it->Triangle);
      piece.Area = it->Area;
      piece.Corners = it->Corners;
      for (int a = 0; a < 3; ++a)
      {
        piece.Centroid[a] = static_cast<double>(ijk[a]) + it->Centroid[a] * (1.0 / CentroidScale);
      }
      piece.Clipped = false;
    }
    return count;
  }

  /// The polygon of a piece of the patch in `box`.
  const Polygon& PolygonOf(const Piece& piece, const Box& box) const
  {
    if (!piece.Clipped)
    {
      ClipTriangle(box, this->M.Corner(piece.Triangle, 0), this->M.Corner(piece.Triangle, 1),
        this->M.Corner(piece.Triangle, 2), piece.Poly);
      piece.Clipped = true;
    }
    return piece.Poly;
  }

  /// Samples of one base cell, appended to `out`.
  void ProcessCell(const std::int64_t ijk[3], const Incidence* begin,
    const Incidence* end, Scratch& scratch, BlockOutput& out) const
  {
    const Box box = CellBox(this->G, ijk);
    std::vector<Piece>& pieces = scratch.Pieces;
    const size_t count = CellPieces(ijk, begin, end, pieces);
    ++out.Stats.MarkedCells;

    // Sheets: the orientation of the largest piece, and everything facing away from it.
    size_t largest = 0;
    for (size_t i = 1; i < count; ++i)
    {
      largest = pieces[i].Area > pieces[largest].Area ? i : largest;
    }
    const Vec3 reference = this->M.Planes[pieces[largest].Triangle].Normal;
    double sheetArea[2] = { 0.0, 0.0 };
    scratch.Sheet[0].clear();
    scratch.Sheet[1].clear();
    for (size_t i = 0; i < count; ++i)
    {
      const int s =
        Dot(this->M.Planes[pieces[i].Triangle].Normal, reference) < SheetCosine ? 1 : 0;
      scratch.Sheet[s].push_back(&pieces[i]);
      sheetArea[s] += pieces[i].Area;
    }
    if (this->O.Mode == 0)
    {
      const int keep = sheetArea[1] > sheetArea[0] ? 1 : 0;
      this->ProcessPatch(ijk, box, 0, scratch.Sheet[keep], out);
      return;
    }
    for (int s = 0; s < 2; ++s)
    {
      if (!scratch.Sheet[s].empty())
      {
        this->ProcessPatch(ijk, box, 0, scratch.Sheet[s], out);
      }
    }
  }

  /**
   * One sample for a patch (pieces inside `box`, one sheet), or its subdivision. A mesh vertex
   * belongs to the base cell of its nearest grid point, and to a subcell by the half-open box.
   */
  void ProcessPatch(const std::int64_t ijk[3], const Box& box, int level,
    const std::vector<const Piece*>& pieces, BlockOutput& out) const
  {
    const double size = box.Hi[0] - box.Lo[0];
    double area = 0.0;
    Vec3 centroid = Vec3::Zero(), normalSum = Vec3::Zero(), vertexSum = Vec3::Zero();
    // Corner k of piece p's triangle, and whether it is a vertex of this (sub)cell.
    auto cornerOf = [&](const Piece* p, int k) -> const Vec3& {
      return this->M.P[static_cast<size_t>(this->M.T[3 * p->Triangle + k])];
    };
    auto vertexOf = [&](const Piece* p, int k) {
      return level == 0 ? ((p->Corners >> k) & 1) != 0 : box.Contains(cornerOf(p, k));
    };
    int vertexCount = 0; // corners inside: a vertex counts once per triangle of its fan here
    Vec3 vertex = Vec3::Zero();
    bool oneVertex = true; // all at one position (duplicate points are one vertex)
    const Piece* vertexPiece = nullptr; // the first piece with a vertex
    for (const Piece* p : pieces)
    {
      const Vec3& n = this->M.Planes[p->Triangle].Normal;
      area += p->Area;
      centroid += p->Centroid * p->Area;
      normalSum += n * p->Area;
      for (int k = 0; k < 3 && (level > 0 || p->Corners != 0); ++k)
      {
        if (vertexOf(p, k))
        {
          const Vec3& corner = cornerOf(p, k);
          vertexSum += corner;
          oneVertex = oneVertex &&
            (vertexCount == 0 ||
              (corner[0] == vertex[0] && corner[1] == vertex[1] && corner[2] == vertex[2]));
          vertex = corner;
          ++vertexCount;
          vertexPiece = vertexPiece ? vertexPiece : p;
        }
      }
    }
    centroid = centroid * (1.0 / area);
    const double normalLength = Norm(normalSum);
    const Vec3 normal = normalLength > 0 ? normalSum * (1.0 / normalLength)
                                         : this->M.Planes[pieces.front()->Triangle].Normal;
    double minCosine = 1.0;
    for (const Piece* p : pieces)
    {
      minCosine = std::min(minCosine, Dot(this->M.Planes[p->Triangle].Normal, normal));
    }
    const bool refine = this->O.Mode != 0 && level < this->O.MaximumLevel;
    // Brodsky-Watson: the normal variation alone shows the patch cannot be one flat splat.
    if (refine && minCosine < 1.0)
    {
      const double sine = std::sqrt(std::max(0.0, 1.0 - minCosine * minCosine));
      if (0.25 * size * sine > this->O.MaximumError)
      {
        this->Subdivide(ijk, box, level, pieces, out);
        return;
      }
    }

    Vec3 x;
    bool deferred = false;
    // Most vertex cells hold one vertex: their sample is the vertex, without Finish's search.
    const bool oneVertexCell = vertexCount > 0 && oneVertex;
    if (vertexCount > 0 && !oneVertex)
    {
      // Lindstrom's quadric of the triangles around the cell's vertices.
      Quadric lindstrom;
      for (const Piece* p : pieces)
      {
        if (vertexOf(p, 0) || vertexOf(p, 1) || vertexOf(p, 2))
        {
          const Plane& plane = this->M.Planes[p->Triangle];
          lindstrom.AddPlane(plane.Normal, plane.Offset, this->M.Area[p->Triangle]);
        }
      }
      lindstrom.Minimize(vertexSum * (1.0 / vertexCount), QuadricRankTolerance, x);
    }
    else if (oneVertexCell)
    {
      // Every plane of that quadric passes through the one vertex, so the vertex is its
      // minimizer (of full rank or not), and the nearest point of the surface to itself.
      x = vertex;
    }
    else if (minCosine < FlatCosine)
    {
      // The paper's "minimise the distance to the triangles crossing the cell": the quadric of
      // their planes, weighted by the area each has inside the cell.
      Quadric local;
      for (const Piece* p : pieces)
      {
        const Plane& plane = this->M.Planes[p->Triangle];
        local.AddPlane(plane.Normal, plane.Offset, p->Area);
      }
      local.Minimize(centroid, QuadricRankTolerance, x);
      if (level == 0)
      {
        ++out.Stats.CreaseCells;
      }
    }
    else
    {
      x = centroid; // on the flat patch already; the Poisson pass may move it
      deferred = level == 0 && pieces.size() > 0;
      if (level == 0)
      {
        ++out.Stats.FlatCells;
      }
    }
    out.Stats.VertexCells += level == 0 && vertexCount > 0;
    MeshSample sample;
    if (oneVertexCell)
    {
      this->Fill(ijk, box, level, pieces, x, vertexPiece->Triangle, normal, sample);
    }
    else
    {
      this->Finish(ijk, box, level, pieces, x, normal, sample);
    }
    if (refine && sample.Error > this->O.MaximumError)
    {
      this->Subdivide(ijk, box, level, pieces, out);
      return;
    }
    if (deferred)
    {
      out.Deferred.push_back(static_cast<std::int64_t>(out.Samples.size()));
    }
    out.Samples.push_back(sample);
  }

  /// Snap x onto the patch, quantize it, and fill the sample.
  void Finish(const std::int64_t ijk[3], const Box& box, int level,
    const std::vector<const Piece*>& pieces, Vec3 x, const Vec3& normal, MeshSample& sample) const
  {
    // Inside the (sub)cell, then onto the nearest point of its surface.
    for (int a = 0; a < 3; ++a)
    {
      x[a] = std::max(box.Lo[a], std::min(box.Hi[a], x[a]));
    }
    // A triangle's plane is no farther than the triangle, which bounds what a piece can offer:
    // the piece of the nearest plane first (its triangle mostly holds the nearest point), then
    // only the pieces whose plane is nearer than the point found by more than about 1e-10
    // cells (coplanar pieces, whose plane distances differ by rounding alone, offer nothing).
    auto planeDistance2 = [&](const Piece* p) {
      const Plane& plane = this->M.Planes[p->Triangle];
      const double distance = Dot(plane.Normal, x) - plane.Offset;
      return distance * distance;
    };
    size_t first = 0;
    double firstD2 = std::numeric_limits<double>::max();
    for (size_t i = 0; i < pieces.size(); ++i)
    {
      const double d2 = planeDistance2(pieces[i]);
      if (d2 < firstD2)
      {
        firstD2 = d2;
        first = i;
      }
    }
    double bestD2 = std::numeric_limits<double>::max();
    Vec3 best = x;
    std::int64_t bestTriangle = pieces[first]->Triangle;
    for (size_t k = 0; k < pieces.size(); ++k)
    {
      const Piece* p = pieces[k == 0 ? first : (k <= first ? k - 1 : k)];
      if (k > 0 && !(planeDistance2(p) + 1e-20 < bestD2))
      {
        continue;
      }
      double bary[3];
      Vec3 q = ClosestPointOnTriangle(x, this->M.Corner(p->Triangle, 0),
        this->M.Corner(p->Triangle, 1), this->M.Corner(p->Triangle, 2), bary);
      double d2 = Dot(q - x, q - x);
      if (!(d2 < bestD2))
      {
        continue; // the piece is no nearer than its whole triangle
      }
      if (!box.ContainsClosed(q, 1e-12))
      {
        q = ClosestPointOnPolygon(x, this->PolygonOf(*p, box));
        d2 = Dot(q - x, q - x);
      }
      if (d2 < bestD2)
      {
        bestD2 = d2;
        best = q;
        bestTriangle = p->Triangle;
      }
    }
    this->Fill(ijk, box, level, pieces, best, bestTriangle, normal, sample);
  }

  /// Quantize a position on triangle `triangle` and fill the sample record.
  void Fill(const std::int64_t ijk[3], const Box& box, int level,
    const std::vector<const Piece*>& pieces, const Vec3& onSurface, std::int64_t triangle,
    const Vec3& normal, MeshSample& sample) const
  {
    double bary[3];
    Barycentric(onSurface, this->M.Corner(triangle, 0), this->M.Corner(triangle, 1),
      this->M.Corner(triangle, 2), bary);
    const Vec3& plane = this->M.Planes[triangle].Normal;
    // Adaptive O-buffers keep BitsPerAxis bits inside the sample's subcell.
    const int bits =
      this->O.Mode == 2 ? SampleBits(this->G.BitsPerAxis, level) : this->G.BitsPerAxis;
    double offset[3];
    for (int a = 0; a < 3; ++a)
    {
      offset[a] = std::max(-0.5, std::min(0.5, onSurface[a] - static_cast<double>(ijk[a])));
    }
    if (bits > 0)
    {
      // Among the 8 quantized positions around the point (per axis: its level and the
      // neighbouring level on its side), the one nearest its triangle's plane, ties to the
      // nearest to the point; kept inside the (sub)cell.
      const std::int64_t top = (std::int64_t(1) << bits) - 1;
      double level[3][2]; // NaN: not allowed
      for (int a = 0; a < 3; ++a)
      {
        const std::int64_t q0 = QuantizeOffset(offset[a], bits);
        const double c0 = DequantizeOffset(static_cast<std::uint32_t>(q0), bits);
        const std::int64_t q1 = q0 + (offset[a] >= c0 ? 1 : -1);
        for (int k = 0; k < 2; ++k)
        {
          const std::int64_t q = k == 0 ? q0 : q1;
          double c = std::numeric_limits<double>::quiet_NaN();
          if (q >= 0 && q <= top)
          {
            c = DequantizeOffset(static_cast<std::uint32_t>(q), bits);
            const double w = static_cast<double>(ijk[a]) + c;
            c = (w >= box.Lo[a] && w <= box.Hi[a]) ? c : std::numeric_limits<double>::quiet_NaN();
          }
          level[a][k] = c;
        }
      }
      double bestScore = std::numeric_limits<double>::max();
      double chosen[3] = { level[0][0], level[1][0], level[2][0] };
      for (int kz = 0; kz < 2; ++kz)
      {
        const double cz = level[2][kz] - offset[2];
        for (int ky = 0; ky < 2; ++ky)
        {
          const double cy = level[1][ky] - offset[1];
          for (int kx = 0; kx < 2; ++kx)
          {
            const double cx = level[0][kx] - offset[0];
            const double planeDistance = std::fabs(plane[0] * cx + plane[1] * cy + plane[2] * cz);
            const double score = planeDistance + 1e-3 * (cx * cx + cy * cy + cz * cz);
            if (score < bestScore) // false for the NaN (disallowed) candidates
            {
              bestScore = score;
              chosen[0] = level[0][kx];
              chosen[1] = level[1][ky];
              chosen[2] = level[2][kz];
            }
          }
        }
      }
      if (std::isnan(chosen[0]) || std::isnan(chosen[1]) || std::isnan(chosen[2]))
      {
        for (int a = 0; a < 3; ++a)
        {
          chosen[a] = DequantizeOffset(QuantizeOffset(offset[a], bits), bits);
        }
      }
      std::copy(chosen, chosen + 3, offset);
    }
    else
    {
      for (double& o : offset)
      {
        o = ClampFloatOffset(o);
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      sample.GridPoint[a] = static_cast<std::int32_t>(ijk[a]);
      sample.Offset[a] = static_cast<float>(offset[a]);
      sample.Normal[a] = static_cast<float>(normal[a]);
      sample.Weights[a] = static_cast<float>(bary[a]);
    }
    sample.Triangle = static_cast<std::uint32_t>(triangle);
    sample.Level = static_cast<std::uint8_t>(level);
    // Deviation of the patch from the sample's tangent plane: what one flat splat misses
    // (what the refining modes bound; uniform mode does not need it).
    double error = 0.0;
    for (size_t i = 0; this->O.Mode != 0 && i < pieces.size(); ++i)
    {
      const Polygon& poly = this->PolygonOf(*pieces[i], box);
      for (int v = 0; v < poly.N; ++v)
      {
        error = std::max(error, std::fabs(Dot(normal, poly.V[v] - onSurface)));
      }
    }
    sample.Error = static_cast<float>(error);
  }

  void Subdivide(const std::int64_t ijk[3], const Box& box, int level,
    const std::vector<const Piece*>& pieces, BlockOutput& out) const
  {
    if (level == 0)
    {
      ++out.Stats.SubdividedCells;
    }
    const Vec3 mid = box.Center();
    for (int child = 0; child < 8; ++child)
    {
      Box sub;
      for (int a = 0; a < 3; ++a)
      {
        const bool upper = (child >> a) & 1;
        sub.Lo[a] = upper ? mid[a] : box.Lo[a];
        sub.Hi[a] = upper ? box.Hi[a] : mid[a];
        sub.ClosedHi[a] = upper && box.ClosedHi[a];
      }
      std::vector<Piece> inside;
      inside.reserve(pieces.size());
      for (const Piece* p : pieces)
      {
        Piece q;
        q.Triangle = p->Triangle;
        q.Corners = 0; // a subcell's corners are found by its box
        q.Clipped = true;
        ClipPolygon(sub, this->PolygonOf(*p, box), q.Poly);
        Vec3 centroidArea;
        PolygonMoments(q.Poly, this->M.Planes[p->Triangle].Normal, centroidArea, q.Area);
        if (q.Area > 1e-14)
        {
          q.Centroid = centroidArea * (1.0 / q.Area);
          inside.push_back(q);
        }
      }
      std::vector<const Piece*> pointers;
      for (const Piece& q : inside)
      {
        pointers.push_back(&q);
      }
      if (!pointers.empty())
      {
        this->ProcessPatch(ijk, sub, level + 1, pointers, out);
      }
    }
  }

  /**
   * Poisson pass for a deferred flat cell: candidates on its patch (centroid, vertices, and
   * halfway points), the one nearest the centroid outside the disks of the neighbours'
   * samples, the radius shrinking until one qualifies.
   */
  void PlaceFlatSample(const std::int64_t ijk[3], const Incidence* begin, const Incidence* end,
    const std::vector<Vec3>& neighbours, Scratch& scratch, MeshSample& sample) const
  {
    const Vec3 current(static_cast<double>(ijk[0]) + sample.Offset[0],
      static_cast<double>(ijk[1]) + sample.Offset[1],
      static_cast<double>(ijk[2]) + sample.Offset[2]);
    // Squared, compared with squared radii: no square root for each of about 50 candidates.
    auto clearance2 = [&](const Vec3& p) {
      double d2 = std::numeric_limits<double>::max();
      for (const Vec3& n : neighbours)
      {
        d2 = std::min(d2, Dot(p - n, p - n));
      }
      return d2;
    };
    if (neighbours.empty() || clearance2(current) >= PoissonStart * PoissonStart)
    {
      return; // the centroid already keeps its distance
    }
    // The patch (its sheet) and its candidates, only for the cells that need them.
    const Box box = CellBox(this->G, ijk);
    const size_t count = CellPieces(ijk, begin, end, scratch.Pieces);
    std::vector<const Piece*>& sheet = scratch.Sheet[0];
    sheet.clear();
    const Vec3& facing = this->M.Planes[sample.Triangle].Normal;
    for (size_t i = 0; i < count; ++i)
    {
      const Piece& p = scratch.Pieces[i];
      if (Dot(this->M.Planes[p.Triangle].Normal, facing) >= SheetCosine)
      {
        sheet.push_back(&p);
      }
    }
    // Written in place (room for the most a sheet's polygons can have; the buffer only grows),
    // not pushed back one at a time, whose calls cost more than the writes (the pass took 75 ms
    // instead of 72 for M1 at 512^3, timed in turns in one process).
    auto& buffer = scratch.Candidates;
    buffer.resize(std::max(buffer.size(), 1 + 2 * Polygon::Capacity * sheet.size()));
    Candidate* const first = buffer.data();
    Candidate* next = first;
    double widest2 = 0.0;
    auto add = [&](const Vec3& x, std::int64_t triangle) {
      const double c2 = clearance2(x);
      *next++ = { x, triangle, c2 };
      widest2 = std::max(widest2, c2);
    };
    add(current, sample.Triangle);
    for (const Piece* p : sheet)
    {
      const Polygon& poly = this->PolygonOf(*p, box);
      for (int v = 0; v < poly.N; ++v)
      {
        add((poly.V[v] + current) * 0.5, p->Triangle);
        add(poly.V[v], p->Triangle);
      }
    }
    // The radius shrinks until a candidate keeps it: the first radius of the sequence not above
    // the widest clearance. Then the candidate nearest the centroid among those keeping it.
    double r = PoissonStart;
    while (r >= PoissonSmallest && widest2 < r * r)
    {
      r *= PoissonShrink;
    }
    if (r < PoissonSmallest)
    {
      return;
    }
    const Candidate* best = nullptr;
    double bestD2 = std::numeric_limits<double>::max();
    for (const Candidate* c = first; c != next; ++c)
    {
      const double d2 = Dot(c->X - current, c->X - current);
      if (d2 < bestD2 && c->Clearance2 >= r * r)
      {
        bestD2 = d2;
        best = c;
      }
    }
    if (best == first)
    {
      return; // the sample keeps its place (where Finish put it)
    }
    // The halfway points lie on the patch only if it is convex; snap them back on it.
    const Vec3 normal(sample.Normal[0], sample.Normal[1], sample.Normal[2]);
    this->Finish(ijk, box, 0, sheet, best->X, normal, sample);
  }

private:
  const Mesh& M;
  const MeshSamplerOptions& O;
  const Grid& G;
};

/**
 * The cells a triangle passes through, with its part of each: the triangle is cut into slabs
 * along x, each slab's piece along y, and each of those along z, so that a triangle costs the
 * pieces it makes, not its bounding box; a cell is marked where its part has positive area.
 * Written by hand: VTK clips by implicit functions one plane at a time, not into grid cells.
 */
class TriangleCutter
{
public:
  TriangleCutter(const Mesh& mesh, BulkVector<Incidence>& out)
    : M(mesh)
    , G(*mesh.G)
    , Out(out)
  {
  }

  void Cut(std::int64_t t)
  {
    this->T = t;
    Polygon triangle;
    for (int k = 0; k < 3; ++k)
    {
      triangle.Push(this->M.Corner(t, k));
      this->CornerKey[k] = this->M.VertexKey[static_cast<size_t>(this->M.T[3 * t + k])];
    }
    this->Slabs<0>(triangle);
  }

private:
  /// Cut `poly` into the slabs of `Axis`, each piece on to the next axis or out as a cell's.
  /// The axis is a constant of each level, so that the polygons' coordinates are indexed by
  /// constants.
  template <int Axis>
  void Slabs(const Polygon& poly)
  {
    double mn = poly.V[0][Axis], mx = mn;
    for (int v = 1; v < poly.N; ++v)
    {
      mn = std::min(mn, poly.V[v][Axis]);
      mx = std::max(mx, poly.V[v][Axis]);
    }
    const std::int64_t last = this->G.Dimensions[Axis] - 1;
    if (mx < -0.5 || mn > static_cast<double>(last) + 0.5)
    {
      return; // outside the grid (its far faces are inside: the last cells keep them)
    }
    // The slabs of mn and mx (x + 1/2 may round up to the next integer: corrected).
    std::int64_t lo = static_cast<std::int64_t>(std::floor(mn + 0.5));
    lo -= static_cast<double>(lo) - 0.5 > mn ? 1 : 0;
    std::int64_t hi = static_cast<std::int64_t>(std::floor(mx + 0.5));
    hi -= static_cast<double>(hi) - 0.5 > mx ? 1 : 0;
    lo = std::max<std::int64_t>(0, std::min(last, lo)); // mn may lie on the far face
    hi = std::min(last, hi);
    // All of the polygon lies below hi + 1/2 unless hi was clamped to the grid.
    const bool clamped = static_cast<double>(hi) + 0.5 <= mx;
    if (lo == hi && mn >= -0.5 && !clamped)
    {
      this->Piece<Axis>(poly, lo); // within one slab: no cut
      return;
    }
    Polygon below, buffers[2];
    const Polygon* rest = &poly;
    int next = 0;
    if (mn < -0.5)
    {
      SplitPolygon<false>(*rest, Axis, -0.5, below, buffers[next]);
      rest = &buffers[next];
      next = 1 - next;
    }
    for (std::int64_t i = lo; i <= hi && rest->N >= 3; ++i)
    {
      if (i == hi && !clamped)
      {
        this->Piece<Axis>(*rest, i);
        return;
      }
      const double bound = static_cast<double>(i) + 0.5;
      if (i == last)
      {
        SplitPolygon<true>(*rest, Axis, bound, below, buffers[next]);
      }
      else
      {
        SplitPolygon<false>(*rest, Axis, bound, below, buffers[next]);
      }
      if (below.N >= 3)
      {
        this->Piece<Axis>(below, i);
      }
      rest = &buffers[next];
      next = 1 - next;
    }
  }

  template <int Axis>
  void Piece(const Polygon& poly, std::int64_t i)
  {
    this->IJK[Axis] = i;
    if constexpr (Axis < 2)
    {
      this->Slabs<Axis + 1>(poly);
    }
    else
    {
      this->Emit(poly);
    }
  }

  /// The incidence of cell IJK and the triangle, whose part there is `poly`.
  void Emit(const Polygon& poly)
  {
    Vec3 centroidArea;
    double area;
    PolygonMoments(poly, this->M.Planes[this->T].Normal, centroidArea, area);
    if (!(area > 1e-14))
    {
      return; // the triangle only touches the cell
    }
    Incidence incidence;
    incidence.Key = this->G.SortKey(this->IJK);
    incidence.Triangle = static_cast<std::uint32_t>(this->T);
    incidence.Area = static_cast<float>(area);
    incidence.Corners = 0;
    for (int k = 0; k < 3; ++k)
    {
      incidence.Corners |= static_cast<std::uint8_t>(this->CornerKey[k] == incidence.Key) << k;
    }
    const double inverseArea = 1.0 / area;
    for (int a = 0; a < 3; ++a)
    {
      const double c = centroidArea[a] * inverseArea - static_cast<double>(this->IJK[a]);
      const double steps = std::max(-0.5, std::min(0.5, c)) * CentroidScale;
      incidence.Centroid[a] = static_cast<std::int16_t>(steps + (steps >= 0 ? 0.5 : -0.5));
    }
    this->Out.push_back(incidence);
  }

  const Mesh& M;
  const Grid& G;
  BulkVector<Incidence>& Out;
  std::int64_t T = 0;
  std::uint64_t CornerKey[3] = { 0, 0, 0 };
  std::int64_t IJK[3] = { 0, 0, 0 };
};

void GridPointOfKey(const Grid& g, std::uint64_t key, std::int64_t ijk[3])
{
  g.GridPoint(static_cast<std::int64_t>(key >> LocalIndexBits),
    static_cast<std::uint32_t>(key & LocalIndexMask), ijk);
}
} // namespace

std::string SampleMesh(const MeshSamplerInput& input, const MeshSamplerOptions& options,
  MeshSampleVector& samples, MeshSamplerStatistics* statistics,
  void (*progress)(void*, double), void* progressData)
{
  samples.clear();
  const Grid& g = options.BaseGrid;
  if (const char* bad = g.Validate(); *bad)
  {
    return std::string("invalid base grid: ") + bad;
  }
  if (g.Dimension != 3)
  {
    return "triangle meshes need a 3D grid";
  }
  if (input.NumberOfTriangles > std::int64_t(std::numeric_limits<std::uint32_t>::max()))
  {
    return "more than 2^32 - 1 triangles (split the mesh)"; // a cell part keeps 32 bits of it
  }
  static_assert(MaximumDimension <= std::numeric_limits<std::int32_t>::max(),
    "a sample keeps 32 bits of each grid coordinate (Validate bounds them)");
  auto report = [&](double value) {
    if (progress)
    {
      progress(progressData, value);
    }
  };

  // Points in grid coordinates, vertex cells, triangles and their planes, renumbered in the
  // order of the cells (points by their own cell, triangles by their first corner's). The
  // passes after the cut visit cells in that order and read each cell's triangles and corners;
  // in the input's order those reads miss the cache wherever the input is not ordered in space
  // (M1 given sorted so converted 8 % faster, and shuffled 40 % slower). With the renumbering
  // (two radix sorts and two gathers) M1 converts 3 % faster and a shuffled M1 within 4 % of
  // it. The samples' triangle ids are mapped back at the end.
  Mesh mesh;
  mesh.G = &g;
  const std::int64_t np = input.NumberOfPoints;
  const std::int64_t nt = input.NumberOfTriangles;
  // Keys of points outside the grid (and of triangles with such a first corner) sort last.
  const std::uint64_t outsideKey = static_cast<std::uint64_t>(g.NumberOfBricks())
    << LocalIndexBits;
  const int keyBits = BitWidth(outsideKey);
  struct KeyedId
  {
    std::uint64_t Key;
    std::int64_t Id;
  };
  auto keyOf = [](const KeyedId& r) { return r.Key; };
  BulkArray<KeyedId> order = MakeBulkArray<KeyedId>(static_cast<size_t>(std::max(np, nt)));
  BulkArray<KeyedId> spare = MakeBulkArray<KeyedId>(static_cast<size_t>(std::max(np, nt)));
  vtkSMPTools::For(0, np, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i)
    {
      // The vertex's cell: its nearest grid point, as OBufferGrid locates samples.
      const double x[3] = { input.Points[3 * i], input.Points[3 * i + 1],
        input.Points[3 * i + 2] };
      std::int64_t ijk[3];
      double offset[3];
      order[i] = { g.Locate(x, ijk, offset) ? g.SortKey(ijk) : outsideKey, i };
    }
  });
  const KeyedId* pointOrder = RadixSort(order.get(), spare.get(), np, keyBits, keyOf);
  BulkVector<std::int64_t> newPoint(static_cast<size_t>(np));
  mesh.P.resize(static_cast<size_t>(np));
  mesh.VertexKey.resize(static_cast<size_t>(np));
  vtkSMPTools::For(0, np, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t j = begin; j < end; ++j)
    {
      const KeyedId& r = pointOrder[j];
      newPoint[static_cast<size_t>(r.Id)] = j;
      Vec3 p;
      for (int a = 0; a < 3; ++a)
      {
        p[a] = g.GridCoordinate(a, input.Points[3 * r.Id + a]);
      }
      mesh.P[static_cast<size_t>(j)] = p;
      mesh.VertexKey[static_cast<size_t>(j)] = r.Key == outsideKey ? InvalidKey : r.Key;
    }
  });
  KeyedId* triangleKeys = pointOrder == order.get() ? spare.get() : order.get();
  KeyedId* triangleSpare = pointOrder == order.get() ? order.get() : spare.get();
  vtkSMPTools::For(0, nt, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t t = begin; t < end; ++t)
    {
      const std::int64_t first = newPoint[static_cast<size_t>(input.Triangles[3 * t])];
      const std::uint64_t key = mesh.VertexKey[static_cast<size_t>(first)];
      triangleKeys[t] = { key == InvalidKey ? outsideKey : key, t };
    }
  });
  const KeyedId* triangleOrder = RadixSort(triangleKeys, triangleSpare, nt, keyBits, keyOf);
  BulkVector<std::int64_t> originalTriangle(static_cast<size_t>(nt));
  BulkVector<std::int64_t> triangles(static_cast<size_t>(3 * nt));
  mesh.T = triangles.data();
  mesh.Planes.resize(static_cast<size_t>(nt));
  mesh.Area.resize(static_cast<size_t>(nt));
  // Each triangle takes three dependent reads at random places: its point ids, their new ids,
  // the new points. Each is asked for ahead, 24, 16 and 8 triangles before its use, so that
  // the misses overlap: this takes 19.0 ms instead of 24.3 for M1 at 512^3 (medians, timed in
  // turns in one process), about 1 % of the conversion.
  auto cornerIds = [&](std::int64_t t) { return input.Triangles + 3 * triangleOrder[t].Id; };
  auto prefetchAhead = [&](std::int64_t t, std::int64_t end) {
    if (t + 24 < end)
    {
      Prefetch(cornerIds(t + 24));
    }
    if (t + 16 < end)
    {
      const std::int64_t* ids = cornerIds(t + 16);
      for (int k = 0; k < 3; ++k)
      {
        Prefetch(newPoint.data() + ids[k]);
      }
    }
    if (t + 8 < end)
    {
      const std::int64_t* ids = cornerIds(t + 8);
      for (int k = 0; k < 3; ++k)
      {
        Prefetch(mesh.P.data() + newPoint[static_cast<size_t>(ids[k])]);
      }
    }
  };
  // Triangle t in the new order: its new point ids, plane and area.
  auto gatherTriangle = [&](std::int64_t t, std::int64_t end) {
    prefetchAhead(t, end);
    const std::int64_t old = triangleOrder[t].Id;
    originalTriangle[static_cast<size_t>(t)] = old;
    for (int k = 0; k < 3; ++k)
    {
      triangles[static_cast<size_t>(3 * t + k)] =
        newPoint[static_cast<size_t>(input.Triangles[3 * old + k])];
    }
    const Vec3 a = mesh.Corner(t, 0), b = mesh.Corner(t, 1), c = mesh.Corner(t, 2);
    const Vec3 cr = Cross(b - a, c - a);
    const double len = Norm(cr);
    const Vec3 n = len > 0 ? cr * (1.0 / len) : Vec3::Zero();
    mesh.Planes[static_cast<size_t>(t)] = { n, Dot(n, a) };
    mesh.Area[static_cast<size_t>(t)] = 0.5 * len;
  };
  report(0.1);

  // 1. Mark cells: (cell, triangle) incidences, in fixed chunks of triangles (so the order
  // does not depend on the threads), gathered, then sorted by cell with a stable radix sort
  // (triangles stay in increasing order within a cell). Each triangle is gathered right before
  // it is cut, so that the cut finds its ids and plane in the cache (as a pass of its own over
  // all triangles, the gather left them to be read back from memory).
  // 16384 triangles reserve 4 MiB of incidences (about 10 a triangle; a chunk that makes more
  // grows): a huge-page bulk block, reused from run to run.
  constexpr std::int64_t TriangleChunk = 16384;
  const std::int64_t chunks = (nt + TriangleChunk - 1) / TriangleChunk;
  std::vector<BulkVector<Incidence>> chunkIncidences(static_cast<size_t>(chunks));
  for (BulkVector<Incidence>& v : chunkIncidences)
  {
    // Reserved here, not by the threads: glibc unmaps a thread's arena when it empties, so
    // memory reserved there is faulted in afresh on every run.
    // BulkBytes or more, to be a huge-page block (BulkBytes / 24 records fall 16 bytes short).
    v.reserve((BulkBytes + sizeof(Incidence) - 1) / sizeof(Incidence));
  }
  vtkSMPTools::For(0, chunks, 1, [&](std::int64_t c0, std::int64_t c1) {
    for (std::int64_t c = c0; c < c1; ++c)
    {
      BulkVector<Incidence>& out = chunkIncidences[static_cast<size_t>(c)];
      TriangleCutter cutter(mesh, out);
      const std::int64_t end = std::min(nt, (c + 1) * TriangleChunk);
      for (std::int64_t t = c * TriangleChunk; t < end; ++t)
      {
        gatherTriangle(t, end);
        if (mesh.Area[static_cast<size_t>(t)] > 0.0)
        {
          cutter.Cut(t);
        }
      }
    }
  });
  order.reset();
  spare.reset();
  BulkVector<std::int64_t>().swap(newPoint);
  std::vector<std::int64_t> chunkStart(static_cast<size_t>(chunks + 1), 0);
  for (std::int64_t c = 0; c < chunks; ++c)
  {
    chunkStart[static_cast<size_t>(c + 1)] =
      chunkStart[static_cast<size_t>(c)] + static_cast<std::int64_t>(chunkIncidences[c].size());
  }
  const std::int64_t ni = chunkStart.back();
  const size_t incidenceRoom = static_cast<size_t>(std::max<std::int64_t>(ni, 1));
  BulkArray<Incidence> incidences = MakeBulkArray<Incidence>(incidenceRoom);
  {
    BulkArray<Incidence> scratch = MakeBulkArray<Incidence>(incidenceRoom);
    vtkSMPTools::For(0, chunks, 1, [&](std::int64_t c0, std::int64_t c1) {
      for (std::int64_t c = c0; c < c1; ++c)
      {
        BulkVector<Incidence>& v = chunkIncidences[static_cast<size_t>(c)];
        std::copy(v.begin(), v.end(), scratch.get() + chunkStart[static_cast<size_t>(c)]);
        BulkVector<Incidence>().swap(v);
      }
    });
    std::swap(incidences, scratch);
    if (RadixSort(incidences.get(), scratch.get(), ni, keyBits,
          [](const Incidence& i) { return i.Key; }) != incidences.get())
    {
      std::swap(incidences, scratch);
    }
  }
  report(0.4);

  // Cell runs, and the sorted keys of the cells (for the neighbour lookups of the Poisson pass):
  // the runs of each part found in one pass over the incidences and kept by the part, then
  // copied, so that the arrays have their exact sizes. Two passes over the 4.9 M incidences of
  // M1 at 512^3 (one to count, one to write) took 65-72 ms, this one 20-28; with the parts'
  // 256 KiB buffers in bulk blocks (kept from run to run) instead of std::vector's (which glibc
  // maps afresh each time, about 4,800 page faults a conversion) it takes 6.
  struct Run
  {
    std::int64_t Start;
    std::uint64_t Key;
  };
  const std::int64_t parts = std::max<std::int64_t>(1, std::min<std::int64_t>(ni / 65536, 256));
  auto partBegin = [&](std::int64_t p) { return ni * p / parts; };
  std::vector<BulkVector<Run>> partRuns(static_cast<size_t>(parts));
  for (std::int64_t p = 0; p < parts; ++p)
  {
    // Reserved here, not by the threads (as the incidences above).
    partRuns[static_cast<size_t>(p)].reserve(
      static_cast<size_t>((partBegin(p + 1) - partBegin(p)) / 4 + 16));
  }
  vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      BulkVector<Run>& runs = partRuns[static_cast<size_t>(p)];
      const std::int64_t begin = partBegin(p), end = partBegin(p + 1);
      std::uint64_t previous = begin > 0 ? incidences[begin - 1].Key : 0;
      for (std::int64_t i = begin; i < end; ++i)
      {
        const std::uint64_t key = incidences[i].Key;
        if (i == 0 || key != previous)
        {
          runs.push_back(Run{ i, key });
        }
        previous = key;
      }
    }
  });
  std::vector<std::int64_t> partCells(static_cast<size_t>(parts + 1), 0);
  for (std::int64_t p = 0; p < parts; ++p)
  {
    const size_t runs = partRuns[static_cast<size_t>(p)].size();
    partCells[static_cast<size_t>(p + 1)] =
      partCells[static_cast<size_t>(p)] + static_cast<std::int64_t>(runs);
  }
  const std::int64_t numberOfCells = partCells.back();
  BulkVector<std::int64_t> cellStart(static_cast<size_t>(numberOfCells + 1));
  BulkVector<std::uint64_t> cellKeys(static_cast<size_t>(numberOfCells));
  vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      std::int64_t c = partCells[static_cast<size_t>(p)];
      for (const Run& run : partRuns[static_cast<size_t>(p)])
      {
        cellStart[static_cast<size_t>(c)] = run.Start;
        cellKeys[static_cast<size_t>(c++)] = run.Key;
      }
      BulkVector<Run>().swap(partRuns[static_cast<size_t>(p)]);
    }
  });
  cellStart[static_cast<size_t>(numberOfCells)] = ni;

  // 2. One representative per cell (or several), in blocks of cells. Each cell remembers its
  // first sample and whether that one waits for the Poisson pass.
  Sampler sampler(mesh, options);
  const std::int64_t blocks = (numberOfCells + CellBlock - 1) / CellBlock;
  std::vector<BlockOutput> blockOutput(static_cast<size_t>(blocks));
  for (BlockOutput& out : blockOutput)
  {
    out.Samples.reserve(static_cast<size_t>(CellBlock + CellBlock / 4)); // here, as above
  }
  // A cell reads the planes and corner ids of its triangles, which are in cell order but
  // not next to each other: asked for two cells ahead, so that the misses overlap (the pass
  // takes 158 ms instead of 162 for M1 at 512^3, timed in turns in one process).
  auto prefetchTriangles = [&](std::int64_t c) {
    const Incidence* end = incidences.get() + cellStart[static_cast<size_t>(c + 1)];
    for (const Incidence* it = incidences.get() + cellStart[static_cast<size_t>(c)]; it != end;
         ++it)
    {
      Prefetch(mesh.Planes.data() + it->Triangle);
      Prefetch(mesh.T + 3 * it->Triangle);
    }
  };
  BulkVector<std::int64_t> cellFirst; // block-local
  AssignInParallel(cellFirst, static_cast<size_t>(numberOfCells), std::int64_t(-1));
  vtkSMPTools::For(0, blocks, 1, [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b)
    {
      BlockOutput& out = blockOutput[static_cast<size_t>(b)];
      Sampler::Scratch scratch;
      const std::int64_t c1 = std::min(numberOfCells, (b + 1) * CellBlock);
      for (std::int64_t c = b * CellBlock; c < c1; ++c)
      {
        if (c + 2 < c1)
        {
          prefetchTriangles(c + 2);
        }
        const Incidence* begin = incidences.get() + cellStart[static_cast<size_t>(c)];
        const Incidence* end = incidences.get() + cellStart[static_cast<size_t>(c + 1)];
        std::int64_t ijk[3];
        GridPointOfKey(g, begin->Key, ijk);
        const size_t before = out.Samples.size();
        sampler.ProcessCell(ijk, begin, end, scratch, out);
        if (out.Samples.size() > before)
        {
          cellFirst[static_cast<size_t>(c)] = static_cast<std::int64_t>(before);
        }
      }
    }
  });
  report(0.8);

  // Gather the blocks; cellFirst becomes global, deferred samples are flagged, and the cells
  // whose first sample is deferred are listed for the Poisson pass.
  std::vector<std::int64_t> blockStart(static_cast<size_t>(blocks + 1), 0);
  MeshSamplerStatistics stats;
  for (std::int64_t b = 0; b < blocks; ++b)
  {
    const BlockOutput& out = blockOutput[static_cast<size_t>(b)];
    blockStart[static_cast<size_t>(b + 1)] =
      blockStart[static_cast<size_t>(b)] + static_cast<std::int64_t>(out.Samples.size());
    stats.MarkedCells += out.Stats.MarkedCells;
    stats.VertexCells += out.Stats.VertexCells;
    stats.CreaseCells += out.Stats.CreaseCells;
    stats.FlatCells += out.Stats.FlatCells;
    stats.SubdividedCells += out.Stats.SubdividedCells;
  }
  stats.CellTrianglePairs = ni;
  samples.resize(static_cast<size_t>(blockStart.back()));
  BulkVector<char> isDeferred;
  AssignInParallel(isDeferred, samples.size(), char(0));
  vtkSMPTools::For(0, blocks, 1, [&](std::int64_t b0, std::int64_t b1) {
    for (std::int64_t b = b0; b < b1; ++b)
    {
      BlockOutput& out = blockOutput[static_cast<size_t>(b)];
      const std::int64_t base = blockStart[static_cast<size_t>(b)];
      std::copy(out.Samples.begin(), out.Samples.end(), samples.begin() + base);
      for (std::int64_t local : out.Deferred)
      {
        isDeferred[static_cast<size_t>(base + local)] = 1;
      }
      const std::int64_t c1 = std::min(numberOfCells, (b + 1) * CellBlock);
      for (std::int64_t c = b * CellBlock; c < c1; ++c)
      {
        std::int64_t& first = cellFirst[static_cast<size_t>(c)];
        if (first >= 0)
        {
          first += base;
          if (isDeferred[static_cast<size_t>(first)])
          {
            out.Waiting.push_back({ first, c });
          }
        }
      }
      BlockOutput().Samples.swap(out.Samples);
    }
  });
  std::vector<WaitingCell> waiting;
  for (BlockOutput& out : blockOutput)
  {
    waiting.insert(waiting.end(), out.Waiting.begin(), out.Waiting.end());
    std::vector<WaitingCell>().swap(out.Waiting);
  }

  // Poisson pass: flat cells keep away from the samples the other cells placed. A neighbour in
  // the same brick is looked up in a table of the brick's samples (built when the pass enters
  // the brick: a deferred cell has 6 such lookups on average, a binary search each cost a
  // third of the pass); one in another brick by binary search in the sorted cell keys.
  const int shift = g.BrickShift();
  const std::int64_t edgeMask = g.BrickEdge() - 1;
  auto placedSample = [&](std::int64_t n) -> std::int64_t {
    const std::int64_t j = n >= 0 ? cellFirst[static_cast<size_t>(n)] : -1;
    return j >= 0 && !isDeferred[static_cast<size_t>(j)] ? j : -1;
  };
  auto findCell = [&](std::uint64_t key) -> std::int64_t {
    const auto it = std::lower_bound(cellKeys.begin(), cellKeys.end(), key);
    return (it != cellKeys.end() && *it == key) ? static_cast<std::int64_t>(it - cellKeys.begin())
                                                : -1;
  };
  // Parts of 2048 waiting cells (a few bricks' worth): each part builds its tables afresh.
  vtkSMPTools::For(0, static_cast<std::int64_t>(waiting.size()), 2048,
    [&](std::int64_t begin, std::int64_t end) {
      std::vector<Vec3> neighbours;
      Sampler::Scratch scratch;
      std::vector<std::int64_t> brickSample(static_cast<size_t>(LocalIndexMask + 1), -1);
      std::uint64_t tableBrick = std::numeric_limits<std::uint64_t>::max();
      // The table's cells (a range of cellKeys), to clear just their entries on leaving it: a
      // surface fills a small part of its bricks, and clearing all 4096 entries cost more.
      auto tableFirst = cellKeys.begin(), tableEnd = cellKeys.begin();
      // What the cells four and two ahead will read is asked for now: their incidences, then
      // (those having arrived) their triangles' planes and corner ids. A cell whose centroid
      // is too near a neighbour's sample reads them, at places the hardware prefetcher cannot
      // guess; the pass takes 73 ms instead of 81 for M1 at 512^3 (timed in turns in one
      // process).
      for (std::int64_t k = begin; k < end; ++k)
      {
        if (k + 4 < end)
        {
          const std::int64_t ahead = waiting[static_cast<size_t>(k + 4)].Cell;
          const Incidence* first = incidences.get() + cellStart[static_cast<size_t>(ahead)];
          const Incidence* last = incidences.get() + cellStart[static_cast<size_t>(ahead + 1)] - 1;
          Prefetch(first);
          Prefetch(reinterpret_cast<const char*>(first) + 64);
          Prefetch(last);
        }
        if (k + 2 < end)
        {
          prefetchTriangles(waiting[static_cast<size_t>(k + 2)].Cell);
        }
        const std::int64_t i = waiting[static_cast<size_t>(k)].Sample;
        const std::int64_t c = waiting[static_cast<size_t>(k)].Cell;
        const std::uint64_t brick = cellKeys[static_cast<size_t>(c)] >> LocalIndexBits;
        if (brick != tableBrick)
        {
          for (auto it = tableFirst; it != tableEnd; ++it)
          {
            brickSample[static_cast<size_t>(*it & LocalIndexMask)] = -1;
          }
          tableFirst = std::lower_bound(cellKeys.begin(), cellKeys.end(), brick << LocalIndexBits);
          for (tableEnd = tableFirst;
               tableEnd != cellKeys.end() && (*tableEnd >> LocalIndexBits) == brick; ++tableEnd)
          {
            brickSample[static_cast<size_t>(*tableEnd & LocalIndexMask)] =
              placedSample(tableEnd - cellKeys.begin());
          }
          tableBrick = brick;
        }
        MeshSample& sample = samples[static_cast<size_t>(i)];
        const std::int64_t ijk[3] = { sample.GridPoint[0], sample.GridPoint[1],
          sample.GridPoint[2] };
        neighbours.clear();
        // A disk of radius PoissonStart around the sample reaches a neighbour cell only on the
        // side of each axis its offset points to, and only if the gaps on the axes the
        // neighbour differs in sum to less than the radius: at most 7 of the 26 neighbours
        // (the loop over all 26 cost a tenth of the pass). The other side is at least half a
        // cell away:
        static_assert(PoissonStart <= 0.5, "a disk reaches one side of each axis at most");
        int side[3];
        double gap2[3];
        for (int a = 0; a < 3; ++a)
        {
          const double o = sample.Offset[a];
          side[a] = o > 0.0 ? 1 : (o < 0.0 ? -1 : 0);
          const std::int64_t n = ijk[a] + side[a];
          side[a] = n >= 0 && n < g.Dimensions[a] ? side[a] : 0;
          const double gap = 0.5 - std::fabs(o);
          gap2[a] = gap * gap;
        }
        for (int axes = 1; axes < 8; ++axes)
        {
          double reach2 = 0.0;
          std::int64_t p[3];
          bool possible = true;
          for (int a = 0; a < 3; ++a)
          {
            const bool moves = ((axes >> a) & 1) != 0;
            possible = possible && (!moves || side[a] != 0);
            reach2 += moves ? gap2[a] : 0.0;
            p[a] = ijk[a] + (moves ? side[a] : 0);
          }
          if (!possible || reach2 >= PoissonStart * PoissonStart)
          {
            continue;
          }
          const bool sameBrick =
            ((p[0] ^ ijk[0]) | (p[1] ^ ijk[1]) | (p[2] ^ ijk[2])) >> shift == 0;
          const std::int64_t j = sameBrick
            ? brickSample[static_cast<size_t>((p[0] & edgeMask) | (p[1] & edgeMask) << shift |
                (p[2] & edgeMask) << (2 * shift))]
            : placedSample(findCell(g.SortKey(p)));
          if (j >= 0)
          {
            const MeshSample& s = samples[static_cast<size_t>(j)];
            neighbours.emplace_back(static_cast<double>(s.GridPoint[0]) + s.Offset[0],
              static_cast<double>(s.GridPoint[1]) + s.Offset[1],
              static_cast<double>(s.GridPoint[2]) + s.Offset[2]);
          }
        }
        const Incidence* cb = incidences.get() + cellStart[static_cast<size_t>(c)];
        const Incidence* ce = incidences.get() + cellStart[static_cast<size_t>(c + 1)];
        sampler.PlaceFlatSample(ijk, cb, ce, neighbours, scratch, sample);
      }
    });

  // The input's triangle ids.
  vtkSMPTools::For(0, static_cast<std::int64_t>(samples.size()),
    [&](std::int64_t begin, std::int64_t end) {
      for (std::int64_t i = begin; i < end; ++i)
      {
        MeshSample& sample = samples[static_cast<size_t>(i)];
        sample.Triangle =
          static_cast<std::uint32_t>(originalTriangle[static_cast<size_t>(sample.Triangle)]);
      }
    });
  if (statistics)
  {
    *statistics = stats;
  }
  report(1.0);
  return "";
}

} // namespace obuffer
