// SPDX-License-Identifier: BSD-3-Clause
#include "SurfaceCoarsening.h"

#include "TissueTopology.h"

#include <boost/container/small_vector.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>

namespace tissuemesh
{
namespace
{
using Vec = std::array<double, 3>;
// Rings, fans and edge stars are short: kept off the heap, as the passes build millions of them.
using IdList = boost::container::small_vector<int32_t, 16>;

Vec Sub(const Vec& a, const Vec& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
Vec Cross(const Vec& a, const Vec& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}
double Dot(const Vec& a, const Vec& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double Length(const Vec& a)
{
  return std::sqrt(Dot(a, a));
}

// Cosine of a triangle's smallest angle's opposite: the largest cosine of its three angles (the
// smallest angle has the largest cosine); 1 when degenerate. Compared instead of angles, so no
// acos is needed.
double SharpestCosine(const Vec& a, const Vec& b, const Vec& c)
{
  const Vec p[3] = { a, b, c };
  double sharpest = -1.0;
  for (int k = 0; k < 3; ++k)
  {
    const Vec u = Sub(p[(k + 1) % 3], p[k]), w = Sub(p[(k + 2) % 3], p[k]);
    const double lu = Dot(u, u), lw = Dot(w, w);
    if (!(lu > 0.0 && lw > 0.0))
    {
      return 1.0;
    }
    sharpest = std::max(sharpest, Dot(u, w) / std::sqrt(lu * lw));
  }
  return sharpest;
}

// The repairs call a triangle degenerate when an angle is under about 2.5 degrees.
constexpr double DegenerateCosine = 0.999;

// Whether a triangle's two labels include cell c.
bool HasCell(const std::array<int64_t, 2>& labels, int64_t c)
{
  return labels[0] == c || labels[1] == c;
}

// Whether a triangle moved from `before` to `after` keeps its side and does not degenerate: the
// test of the repairs, which move vertices by an edge.
bool StaysUpright(const Vec before[3], const Vec after[3])
{
  const Vec n0 = Cross(Sub(before[1], before[0]), Sub(before[2], before[0]));
  const Vec n1 = Cross(Sub(after[1], after[0]), Sub(after[2], after[0]));
  return Dot(n0, n1) > 0.0 && SharpestCosine(after[0], after[1], after[2]) <= DegenerateCosine;
}

double SegmentDistance(const Vec& p, const Vec& a, const Vec& b)
{
  const Vec ab = Sub(b, a), ap = Sub(p, a);
  const double l2 = Dot(ab, ab);
  const double t = l2 > 0.0 ? std::max(0.0, std::min(1.0, Dot(ap, ab) / l2)) : 0.0;
  return Length(Sub(ap, { ab[0] * t, ab[1] * t, ab[2] * t }));
}

double TriangleDistance(const Vec& p, const Vec& a, const Vec& b, const Vec& c)
{
  const Vec n = Cross(Sub(b, a), Sub(c, a));
  const double nn = Dot(n, n);
  if (nn > 0.0)
  {
    // Inside the prism over the triangle: the distance to the plane.
    const Vec ap = Sub(p, a), bp = Sub(p, b), cp = Sub(p, c);
    const bool inside = Dot(Cross(Sub(b, a), ap), n) >= 0.0 &&
      Dot(Cross(Sub(c, b), bp), n) >= 0.0 && Dot(Cross(Sub(a, c), cp), n) >= 0.0;
    if (inside)
    {
      return std::fabs(Dot(ap, n)) / std::sqrt(nn);
    }
  }
  return std::min({ SegmentDistance(p, a, b), SegmentDistance(p, b, c), SegmentDistance(p, c, a) });
}

std::array<int64_t, 2> Wall(const std::array<int64_t, 2>& labels)
{
  return { std::min(labels[0], labels[1]), std::max(labels[0], labels[1]) };
}

// A repair of a false corner changes no cell's volume by more than this share of it.
constexpr double MaximumRepairVolumeChange = 0.01;

enum Kind : uint8_t
{
  WallVertex, // inside one wall: may merge into any neighbour
  LineVertex, // on a protected junction line: merges along it only
  FixedVertex // a corner, an unprotected junction, or a wall's rim: never removed
};

class Coarsener
{
public:
  Coarsener(const std::vector<double>& points, const std::vector<std::array<int64_t, 3>>& triangles,
    const std::vector<std::array<int64_t, 2>>& labels, const std::vector<uint8_t>& cellCount,
    const std::vector<int32_t>& junction, const std::vector<uint8_t>& creases,
    const SurfaceCoarseningParameters& parameters, const std::set<int64_t>& frozen)
    : Labels(labels)
    , CellCount(cellCount)
    , Junction(junction)
    , Creases(creases)
    , Parameters(parameters)
  {
    const size_t n = points.size() / 3;
    this->P.resize(n);
    for (size_t v = 0; v < n; ++v)
    {
      this->P[v] = { points[3 * v], points[3 * v + 1], points[3 * v + 2] };
    }
    this->T.resize(triangles.size());
    this->VT.resize(n);
    for (size_t t = 0; t < triangles.size(); ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        this->T[t][k] = static_cast<int32_t>(triangles[t][k]);
        this->VT[static_cast<size_t>(triangles[t][k])].push_back(static_cast<int32_t>(t));
      }
    }
    this->TriangleDead.assign(triangles.size(), 0);
    this->Dead.assign(n, 0);
    this->MinimumLength = 0.8 * parameters.TargetEdgeLength;
    this->MaximumLength = 4.0 / 3.0 * parameters.TargetEdgeLength;
    this->SharpestCosineBound = std::cos(parameters.MinimumAngle * M_PI / 180.0);
    this->NormalBound = std::cos(parameters.MaximumNormalChange * M_PI / 180.0);
    this->Removed.resize(n);
    this->OnExterior.resize(n);
    for (size_t v = 0; v < n; ++v)
    {
      this->OnExterior[v] = this->TouchesExterior(static_cast<int32_t>(v)) ? 1 : 0;
    }
    this->Classify();
    // The vertices of frozen cells stay, so that those cells keep Mesh_3's closed surface.
    if (!frozen.empty())
    {
      this->Frozen.assign(n, 0);
    }
    for (size_t t = 0; t < this->T.size() && !frozen.empty(); ++t)
    {
      if (frozen.count(this->Labels[t][0]) || frozen.count(this->Labels[t][1]))
      {
        for (int32_t v : this->T[t])
        {
          this->K[static_cast<size_t>(v)] = FixedVertex;
          this->Frozen[static_cast<size_t>(v)] = 1;
        }
      }
    }
  }

  // Signed volume a triangle adds to its first label (and takes from its second).
  static double Signed(const std::array<Vec, 3>& c)
  {
    return Dot(c[0], Cross(c[1], c[2])) / 6.0;
  }

  void CollapseShortEdges(SurfaceCoarseningStatistics& statistics);
  void RepairFalseCorners(SurfaceCoarseningStatistics& statistics);
  void FlipEdges(SurfaceCoarseningStatistics& statistics);
  void Write(std::vector<double>& points, std::vector<std::array<int64_t, 3>>& triangles,
    std::vector<std::array<int64_t, 2>>& labels, std::vector<uint8_t>& cellCount,
    std::vector<int32_t>& junction) const;

private:
  int32_t JunctionOf(int32_t v) const
  {
    return this->Junction.empty() ? -1 : this->Junction[static_cast<size_t>(v)];
  }
  bool IsCrease(int32_t line) const
  {
    return line >= 0 && static_cast<size_t>(line) < this->Creases.size() &&
      this->Creases[static_cast<size_t>(line)];
  }
  // Whether an edge ab would join two points of one line (or a line and a corner): only the
  // edges along the line may, or a wall edge would be taken for a piece of the line.
  bool JoinsLine(int32_t a, int32_t b) const
  {
    const int32_t ja = this->JunctionOf(a), jb = this->JunctionOf(b);
    return (ja >= 0 && (jb == ja || jb == -2)) || (jb >= 0 && ja == -2);
  }
  // v's neighbours, through the triangles of `cell` only unless AnyCell.
  static constexpr int64_t AnyCell = INT64_MIN;
  IdList Neighbours(int32_t v, int64_t cell = AnyCell) const;
  IdList SharedTriangles(int32_t a, int32_t b) const;
  bool SharesLinkEdge(int32_t u, int32_t v) const;
  IdList LineNeighbours(int32_t v) const;
  bool TouchesExterior(int32_t v) const;
  // The distance bound at a vertex of the input: smaller on the outer surface.
  double Bound(int32_t v) const
  {
    return this->OnExterior[static_cast<size_t>(v)] ? this->Parameters.MaximumExteriorDistance
                                                     : this->Parameters.MaximumDistance;
  }
  void Classify();
  // Within RepairBoxMargin of the image box, where the box, not the tissue, cuts the cells.
  bool NearBox(int32_t v) const
  {
    const Vec& p = this->P[static_cast<size_t>(v)];
    const auto& box = this->Parameters.ImageBox;
    const auto& m = this->Parameters.RepairBoxMargin;
    bool near = false;
    for (int k = 0; k < 3; ++k)
    {
      near = near || p[k] < box[2 * k] + m[k] || p[k] > box[2 * k + 1] - m[k];
    }
    return near;
  }
  bool CanCollapse(int32_t u, int32_t v) const;
  bool KeepsLinks(int32_t u, int32_t v, int32_t lineNeighbour) const;
  std::vector<int64_t> CellsAt(int32_t v, bool exteriorSides) const;
  bool CanMergeCorner(int32_t u, int32_t v, const Vec& at) const;
  // Whether a cell that reaches both u and v without a triangle on uv refuses the change (a
  // merge) or is left to the whole surface's link condition (a collapse along a line).
  enum class CellsOffTheEdge
  {
    Refuse,
    Pass
  };
  bool KeepsCellLinks(int32_t u, int32_t v, CellsOffTheEdge offTheEdge = CellsOffTheEdge::Refuse) const;
  bool SplitPinchedWall(int32_t u, int64_t inner);
  bool SplitPinchedWallAt(int32_t u, const std::vector<std::pair<int32_t, int32_t>>& innerEdges,
    const std::vector<int32_t>& moved, const Vec& at);
  bool SplitPinchedEdge(int32_t u, int64_t inner);
  // The splits' pieces: a's neighbours x on its inner line ABC (three triangles, two with
  // `inner`, one AB wall), each with that AB triangle; whether triangle t runs a -> b; the outer
  // line at a other than `innerLine`; a point of a's side moved into `cell`; the moved triangles
  // reattached from one vertex to another; a new triangle.
  std::vector<std::pair<int32_t, int32_t>> InnerLineEdges(int32_t a, int64_t inner) const;
  bool Runs(int32_t t, int32_t a, int32_t b) const;
  int32_t OuterLineAt(int32_t a, int32_t innerLine) const;
  Vec IntoCell(int32_t a, int64_t cell, int32_t n1, int32_t n2, double share = 1.0 / 8.0) const;
  void Reattach(const std::vector<int32_t>& moved, int32_t from, int32_t to);
  void AddTriangle(const std::array<int32_t, 3>& tri, std::array<int64_t, 2> labels);
  // remember: keep u among the vertices whose distance to the surface later collapses bound.
  void Collapse(int32_t u, int32_t v, bool remember = true);
  bool TryFlip(int32_t x, int32_t y);
  void RemoveTriangle(int32_t v, int32_t t)
  {
    auto& list = this->VT[static_cast<size_t>(v)];
    list.erase(std::remove(list.begin(), list.end(), t), list.end());
  }
  double EdgeLength(int32_t a, int32_t b) const
  {
    return Length(Sub(this->P[static_cast<size_t>(a)], this->P[static_cast<size_t>(b)]));
  }

  std::vector<Vec> P;
  std::vector<std::array<int32_t, 3>> T;
  std::vector<std::array<int64_t, 2>> Labels;
  std::vector<uint8_t> CellCount; // copies: a split corner adds a vertex
  std::vector<int32_t> Junction;
  const std::vector<uint8_t>& Creases;
  const SurfaceCoarseningParameters& Parameters;
  std::vector<std::vector<int32_t>> VT; // live triangles of each vertex
  std::vector<uint8_t> TriangleDead, Dead;
  std::vector<uint8_t> K; // Kind of each vertex
  std::vector<uint8_t> OnExterior; // per input vertex: it touches the exterior
  std::vector<std::vector<int32_t>> Removed; // per vertex: the vertices collapsed into it
  std::vector<uint8_t> Frozen; // per vertex: on a frozen cell (empty: none)
  std::map<int64_t, double> Volumes; // per cell, for the repairs (kept by RepairFalseCorners)
  // The volume change of the last repair KeepsVolumes accepted, added to Volumes when that repair
  // is made (its volume check is the last one before it): each repair is measured against the
  // volumes the earlier ones left.
  mutable std::map<int64_t, double> AcceptedVolumeChange;
  void CommitVolumeChange()
  {
    for (const auto& c : this->AcceptedVolumeChange)
    {
      this->Volumes[c.first] += c.second;
    }
    this->AcceptedVolumeChange.clear();
  }
  // Whether replacing the triangles `before` by `after` (corner positions, and their labels)
  // changes no cell's volume by more than MaximumRepairVolumeChange of it.
  struct Piece
  {
    std::array<Vec, 3> Corners;
    std::array<int64_t, 2> Labels;
  };
  bool KeepsVolumes(const std::vector<Piece>& before, const std::vector<Piece>& after) const;
  // The triangles `moved` before and after their vertices go to where(vertex, position) puts them
  // (it returns false for a vertex that stays); false when one turns over or degenerates.
  template <typename Where>
  bool MovedPieces(const std::vector<int32_t>& moved, const Where& where, std::vector<Piece>& before,
    std::vector<Piece>& after) const;
  // A vertex a split adds: fixed, on the inner line, of three cells.
  int32_t AddSplitVertex(const Vec& at, int32_t innerLine);
  double MinimumLength = 0, MaximumLength = 0, SharpestCosineBound = 0, NormalBound = 0;
};

IdList Coarsener::Neighbours(int32_t v, int64_t cell) const
{
  IdList out;
  for (int32_t t : this->VT[static_cast<size_t>(v)])
  {
    const auto& l = this->Labels[static_cast<size_t>(t)];
    if (cell != AnyCell && l[0] != cell && l[1] != cell)
    {
      continue;
    }
    for (int32_t w : this->T[static_cast<size_t>(t)])
    {
      if (w != v)
      {
        out.push_back(w);
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

IdList Coarsener::SharedTriangles(int32_t a, int32_t b) const
{
  IdList out;
  for (int32_t t : this->VT[static_cast<size_t>(a)])
  {
    const auto& tri = this->T[static_cast<size_t>(t)];
    if (tri[0] == b || tri[1] == b || tri[2] == b)
    {
      out.push_back(t);
    }
  }
  return out;
}

// Whether some edge ab lies in the links of both u and v (triangles uab and vab): merging u
// into v would then make two triangles of the same three vertices. The common neighbours can
// still be exactly the apices of uv, as when u, v, a and b bound a closed tetrahedron of one
// cell (a fragment that Mesh_3 may leave).
bool Coarsener::SharesLinkEdge(int32_t u, int32_t v) const
{
  for (int32_t t : this->VT[static_cast<size_t>(u)])
  {
    const auto& tri = this->T[static_cast<size_t>(t)];
    if (tri[0] == v || tri[1] == v || tri[2] == v)
    {
      continue;
    }
    const int k = tri[0] == u ? 0 : (tri[1] == u ? 1 : 2);
    const int32_t a = tri[(k + 1) % 3], b = tri[(k + 2) % 3];
    for (int32_t s : this->VT[static_cast<size_t>(v)])
    {
      const auto& other = this->T[static_cast<size_t>(s)];
      if (std::find(other.begin(), other.end(), a) != other.end() &&
        std::find(other.begin(), other.end(), b) != other.end())
      {
        return true;
      }
    }
  }
  return false;
}

// The neighbours along v's line: where three cells meet, the edges shared by three triangles;
// on a box crease (one wall on both sides) the neighbours on the same line or a corner.
IdList Coarsener::LineNeighbours(int32_t v) const
{
  IdList out;
  const int32_t line = this->JunctionOf(v);
  const bool crease = this->IsCrease(line);
  for (int32_t w : this->Neighbours(v))
  {
    const int32_t j = this->JunctionOf(w);
    if (crease ? (j == line || j == -2) : this->SharedTriangles(v, w).size() >= 3)
    {
      out.push_back(w);
    }
  }
  return out;
}

bool Coarsener::TouchesExterior(int32_t v) const
{
  for (int32_t t : this->VT[static_cast<size_t>(v)])
  {
    const auto& l = this->Labels[static_cast<size_t>(t)];
    if (l[0] == this->Parameters.ExteriorLabel || l[1] == this->Parameters.ExteriorLabel)
    {
      return true;
    }
  }
  return false;
}

void Coarsener::Classify()
{
  this->K.assign(this->P.size(), FixedVertex);
  for (size_t i = 0; i < this->P.size(); ++i)
  {
    const int32_t v = static_cast<int32_t>(i);
    const auto& fan = this->VT[i];
    const int32_t j = this->JunctionOf(v);
    if (fan.empty() || j == -2 || this->CellCount[i] >= 4)
    {
      continue;
    }
    if (j >= 0)
    {
      if (this->LineNeighbours(v).size() == 2)
      {
        this->K[i] = LineVertex;
      }
      continue;
    }
    // A wall vertex: one wall, and a closed fan (each neighbour in exactly two triangles).
    bool oneWall = true;
    for (int32_t t : fan)
    {
      oneWall = oneWall &&
        Wall(this->Labels[static_cast<size_t>(t)]) == Wall(this->Labels[static_cast<size_t>(fan[0])]);
    }
    const IdList ring = this->Neighbours(v);
    bool closed = oneWall && ring.size() == fan.size() && fan.size() >= 3;
    for (size_t k = 0; closed && k < ring.size(); ++k)
    {
      closed = this->SharedTriangles(v, ring[k]).size() == 2;
    }
    if (closed)
    {
      this->K[i] = WallVertex;
    }
  }
  // A wall without a junction line (a cell enclosed in another) has no structure to keep, and
  // nothing ties its size to the target length, which comes from the mean cell: it stays.
  std::map<std::array<int64_t, 2>, bool> structured;
  for (size_t t = 0; t < this->T.size(); ++t)
  {
    bool& s = structured[Wall(this->Labels[t])];
    for (int32_t v : this->T[t])
    {
      s = s || this->K[static_cast<size_t>(v)] != WallVertex;
    }
  }
  for (size_t t = 0; t < this->T.size(); ++t)
  {
    if (!structured[Wall(this->Labels[t])])
    {
      for (int32_t v : this->T[t])
      {
        this->K[static_cast<size_t>(v)] = FixedVertex;
      }
    }
  }
}

bool Coarsener::CanCollapse(int32_t u, int32_t v) const
{
  const size_t su = static_cast<size_t>(u);
  if (this->K[su] == FixedVertex)
  {
    return false;
  }
  const bool line = this->K[su] == LineVertex;
  if (line &&
    (this->IsCrease(this->JunctionOf(u))
        ? (this->JunctionOf(v) != this->JunctionOf(u) && this->JunctionOf(v) != -2)
        : this->SharedTriangles(u, v).size() < 3))
  {
    return false; // not along u's line
  }
  // The fan of u, re-attached to v: no long edge, no flip or fold, no angle sharper than the
  // fan had and than the bound, and close to the removed vertex. Cheap tests first.
  const Vec& pu = this->P[su];
  const Vec& pv = this->P[static_cast<size_t>(v)];
  double fanCosine = -1.0;
  for (int32_t t : this->VT[su])
  {
    const auto& tri = this->T[static_cast<size_t>(t)];
    for (int k = 0; k < 3; ++k)
    {
      if (tri[k] != u && tri[k] != v && this->EdgeLength(v, tri[k]) > this->MaximumLength)
      {
        return false;
      }
    }
    fanCosine = std::max(fanCosine, SharpestCosine(this->P[static_cast<size_t>(tri[0])],
                                      this->P[static_cast<size_t>(tri[1])], this->P[static_cast<size_t>(tri[2])]));
  }
  const double cosineBound = std::max(fanCosine, this->SharpestCosineBound);
  double nearest = HUGE_VAL;
  for (int32_t t : this->VT[su])
  {
    const auto& tri = this->T[static_cast<size_t>(t)];
    if (tri[0] == v || tri[1] == v || tri[2] == v)
    {
      continue;
    }
    Vec before[3], after[3];
    for (int k = 0; k < 3; ++k)
    {
      before[k] = this->P[static_cast<size_t>(tri[k])];
      after[k] = tri[k] == u ? pv : before[k];
    }
    const Vec n0 = Cross(Sub(before[1], before[0]), Sub(before[2], before[0]));
    const Vec n1 = Cross(Sub(after[1], after[0]), Sub(after[2], after[0]));
    const double l0 = Length(n0), l1 = Length(n1);
    if (!(l0 > 0.0 && l1 > 0.0) || Dot(n0, n1) < this->NormalBound * l0 * l1)
    {
      return false;
    }
    if (SharpestCosine(after[0], after[1], after[2]) > cosineBound)
    {
      return false;
    }
    nearest = std::min(nearest, TriangleDistance(pu, after[0], after[1], after[2]));
  }
  if (!(nearest <= this->Bound(u)))
  {
    return false;
  }
  const IdList ringV = this->Neighbours(v);
  int32_t w = -1; // u's other neighbour on its line
  if (line)
  {
    // The line, without u, stays within the bound of u.
    const IdList along = this->LineNeighbours(u);
    if (along.size() != 2 || (along[0] != v && along[1] != v))
    {
      return false;
    }
    w = along[0] == v ? along[1] : along[0];
    if (std::binary_search(ringV.begin(), ringV.end(), w) ||
      SegmentDistance(pu, pv, this->P[static_cast<size_t>(w)]) > this->Parameters.MaximumDistance)
    {
      return false;
    }
    if (this->EdgeLength(v, w) > this->MaximumLength)
    {
      return false;
    }
  }
  if (!this->KeepsLinks(u, v, w))
  {
    return false;
  }
  // Along a line the whole surface's link holds the apices of every cell on uv, so it does not
  // see a neighbour that u and v share on one cell through another cell's triangle (where the
  // line runs around a triangle of its other two cells): each cell's link is checked too (the
  // edge rule is in KeepsLinks).
  if (line && !this->KeepsCellLinks(u, v, CellsOffTheEdge::Pass))
  {
    return false;
  }
  // Every vertex removed so far into u or v stays within the bound of v's new fan, so that the
  // distances do not add up over successive collapses.
  std::vector<std::array<Vec, 3>> fan;
  for (int32_t x : { u, v })
  {
    for (int32_t t : this->VT[static_cast<size_t>(x)])
    {
      const auto& tri = this->T[static_cast<size_t>(t)];
      const bool hasU = tri[0] == u || tri[1] == u || tri[2] == u;
      const bool hasV = tri[0] == v || tri[1] == v || tri[2] == v;
      if ((x == u && !hasV) || (x == v && !hasU))
      {
        std::array<Vec, 3> corners;
        for (int k = 0; k < 3; ++k)
        {
          corners[k] = tri[k] == u ? pv : this->P[static_cast<size_t>(tri[k])];
        }
        fan.push_back(corners);
      }
    }
  }
  for (int32_t x : { u, v })
  {
    for (int32_t r : this->Removed[static_cast<size_t>(x)])
    {
      const Vec& q = this->P[static_cast<size_t>(r)];
      double d = HUGE_VAL;
      for (const auto& f : fan)
      {
        d = std::min(d, TriangleDistance(q, f[0], f[1], f[2]));
      }
      if (!(d <= this->Bound(r)))
      {
        return false;
      }
    }
  }
  return true;
}

bool Coarsener::KeepsVolumes(const std::vector<Piece>& before, const std::vector<Piece>& after) const
{
  std::map<int64_t, double> change;
  for (const auto* side : { &before, &after })
  {
    const double sign = side == &before ? -1.0 : 1.0;
    for (const Piece& piece : *side)
    {
      const double v = sign * Signed(piece.Corners);
      change[piece.Labels[0]] += v;
      change[piece.Labels[1]] -= v;
    }
  }
  for (const auto& c : change)
  {
    const auto it = this->Volumes.find(c.first);
    if (c.first != this->Parameters.ExteriorLabel && it != this->Volumes.end() &&
      std::fabs(c.second) > MaximumRepairVolumeChange * std::fabs(it->second))
    {
      return false;
    }
  }
  this->AcceptedVolumeChange = std::move(change);
  return true;
}

// Link condition: the common neighbours of u and v are exactly the apices of the edge uv, no edge
// lies in both links, and no neighbour of u but v and u's other neighbour on its line
// (`lineNeighbour`) gets a wall edge to v that would be taken for a piece of a line.
bool Coarsener::KeepsLinks(int32_t u, int32_t v, int32_t lineNeighbour) const
{
  const IdList shared = this->SharedTriangles(u, v);
  IdList apices;
  for (int32_t t : shared)
  {
    for (int32_t w : this->T[static_cast<size_t>(t)])
    {
      if (w != u && w != v)
      {
        apices.push_back(w);
      }
    }
  }
  std::sort(apices.begin(), apices.end());
  if (shared.size() < 2 || std::adjacent_find(apices.begin(), apices.end()) != apices.end())
  {
    return false;
  }
  const IdList ringU = this->Neighbours(u);
  const IdList ringV = this->Neighbours(v);
  for (int32_t x : ringU)
  {
    if (x != v && x != lineNeighbour && this->JoinsLine(v, x) &&
      !std::binary_search(ringV.begin(), ringV.end(), x))
    {
      return false;
    }
  }
  IdList common;
  std::set_intersection(
    ringU.begin(), ringU.end(), ringV.begin(), ringV.end(), std::back_inserter(common));
  return common == apices && !this->SharesLinkEdge(u, v);
}

// The cells whose triangles reach v (the exterior included); with exteriorSides, only the cells
// that have a triangle with the exterior at v.
std::vector<int64_t> Coarsener::CellsAt(int32_t v, bool exteriorSides) const
{
  const int64_t ext = this->Parameters.ExteriorLabel;
  std::vector<int64_t> cells;
  for (int32_t t : this->VT[static_cast<size_t>(v)])
  {
    const auto& l = this->Labels[static_cast<size_t>(t)];
    if (!exteriorSides)
    {
      cells.insert(cells.end(), l.begin(), l.end());
    }
    else if (l[0] == ext || l[1] == ext)
    {
      cells.push_back(l[0] == ext ? l[1] : l[0]);
    }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

// Merging the false corner u into its neighbour v, which then lies at `at`: no triangle of the
// two fans turns over or degenerates, u stays within MaximumDistance of the new fan (the outer
// surface's tighter bound would refuse most: u is an artefact of Mesh_3, a cell reaching the
// outer surface only through its walls), and the links stay.
bool Coarsener::CanMergeCorner(int32_t u, int32_t v, const Vec& at) const
{
  const Vec pu = this->P[static_cast<size_t>(u)];
  double nearest = HUGE_VAL;
  std::vector<Piece> piecesBefore, piecesAfter;
  for (int32_t x : { u, v })
  {
    for (int32_t t : this->VT[static_cast<size_t>(x)])
    {
      const auto& tri = this->T[static_cast<size_t>(t)];
      const bool hasU = tri[0] == u || tri[1] == u || tri[2] == u;
      const bool hasV = tri[0] == v || tri[1] == v || tri[2] == v;
      Vec before[3], after[3];
      for (int k = 0; k < 3; ++k)
      {
        before[k] = this->P[static_cast<size_t>(tri[k])];
        after[k] = tri[k] == u || tri[k] == v ? at : before[k];
      }
      const std::array<int64_t, 2>& labels = this->Labels[static_cast<size_t>(t)];
      if (x == u || !hasU) // each triangle of the two fans once
      {
        piecesBefore.push_back({ { before[0], before[1], before[2] }, labels });
      }
      if (hasU && hasV)
      {
        continue; // removed by the merge
      }
      piecesAfter.push_back({ { after[0], after[1], after[2] }, labels });
      if (!StaysUpright(before, after))
      {
        return false;
      }
      nearest = std::min(nearest, TriangleDistance(pu, after[0], after[1], after[2]));
    }
  }
  if (!(nearest <= this->Parameters.MaximumDistance) || !this->KeepsVolumes(piecesBefore, piecesAfter))
  {
    return false;
  }
  // A box crease is told by its points' junction index, not by its triangles: no new edge from
  // v to one of its points. The other junctions are edges of three triangles, which the merge
  // keeps as they are; each cell's link is checked on its own, as two cells may share a
  // neighbour of u and v at a junction without a triangle on uv.
  const IdList ringV = this->Neighbours(v);
  for (int32_t x : this->Neighbours(u))
  {
    if (x != v && this->IsCrease(this->JunctionOf(x)) && this->JoinsLine(v, x) &&
      !std::binary_search(ringV.begin(), ringV.end(), x))
    {
      return false;
    }
  }
  return this->KeepsCellLinks(u, v) && !this->SharesLinkEdge(u, v);
}

// The link condition on each cell's own surface (with the edge rule, SharesLinkEdge, a merge
// that passes it keeps every cell a closed manifold). Where u and v both lie on a cell, the edge
// uv must be on that cell too (unless offTheEdge is Pass), in two of its triangles, and their
// apices must be the only neighbours u and v share on it.
bool Coarsener::KeepsCellLinks(int32_t u, int32_t v, CellsOffTheEdge offTheEdge) const
{
  const IdList edgeStar = this->SharedTriangles(u, v);
  if (edgeStar.empty())
  {
    return false;
  }
  const std::vector<int64_t> cells = this->CellsAt(u, false);
  for (int64_t c : cells)
  {
    const IdList ringU = this->Neighbours(u, c), ringV = this->Neighbours(v, c);
    if (ringV.empty())
    {
      continue; // c does not reach v: its fan at u moves over whole
    }
    IdList apices;
    for (int32_t t : edgeStar)
    {
      const auto& l = this->Labels[static_cast<size_t>(t)];
      if (l[0] == c || l[1] == c)
      {
        for (int32_t w : this->T[static_cast<size_t>(t)])
        {
          if (w != u && w != v)
          {
            apices.push_back(w);
          }
        }
      }
    }
    std::sort(apices.begin(), apices.end());
    if (apices.empty() && offTheEdge == CellsOffTheEdge::Pass)
    {
      continue;
    }
    if (apices.size() != 2 || apices[0] == apices[1])
    {
      return false;
    }
    IdList common;
    std::set_intersection(
      ringU.begin(), ringU.end(), ringV.begin(), ringV.end(), std::back_inserter(common));
    common.erase(std::remove(common.begin(), common.end(), u), common.end());
    common.erase(std::remove(common.begin(), common.end(), v), common.end());
    if (common != apices)
    {
      return false;
    }
  }
  return true;
}

template <typename Where>
bool Coarsener::MovedPieces(const std::vector<int32_t>& moved, const Where& where,
  std::vector<Piece>& before, std::vector<Piece>& after) const
{
  for (int32_t t : moved)
  {
    const auto& tri = this->T[static_cast<size_t>(t)];
    Vec b[3], a[3];
    for (int k = 0; k < 3; ++k)
    {
      b[k] = this->P[static_cast<size_t>(tri[k])];
      a[k] = b[k];
      where(tri[k], a[k]);
    }
    if (!StaysUpright(b, a))
    {
      return false;
    }
    const std::array<int64_t, 2>& labels = this->Labels[static_cast<size_t>(t)];
    before.push_back({ { b[0], b[1], b[2] }, labels });
    after.push_back({ { a[0], a[1], a[2] }, labels });
  }
  return true;
}

int32_t Coarsener::AddSplitVertex(const Vec& at, int32_t innerLine)
{
  const int32_t w = static_cast<int32_t>(this->P.size());
  this->P.push_back(at);
  this->VT.emplace_back();
  this->Dead.push_back(0);
  this->K.push_back(FixedVertex);
  this->OnExterior.push_back(0);
  this->Removed.emplace_back();
  this->CellCount.push_back(3);
  if (!this->Junction.empty())
  {
    this->Junction.push_back(innerLine);
  }
  return w;
}

Vec Coarsener::IntoCell(int32_t a, int64_t cell, int32_t n1, int32_t n2, double share) const
{
  // `share` of the way towards the mean of the vertices of a's triangles with `cell`, other than
  // a, n1 and n2 (its neighbours on the line). An eighth by default: the largest share that keeps
  // the splits of the crop within the repairs' volume bound and its Dice (Meshing README).
  Vec mean{ { 0.0, 0.0, 0.0 } };
  int count = 0;
  for (int32_t t : this->VT[static_cast<size_t>(a)])
  {
    if (!HasCell(this->Labels[static_cast<size_t>(t)], cell))
    {
      continue;
    }
    for (int32_t i : this->T[static_cast<size_t>(t)])
    {
      if (i != a && i != n1 && i != n2)
      {
        const Vec& q = this->P[static_cast<size_t>(i)];
        mean = { { mean[0] + q[0], mean[1] + q[1], mean[2] + q[2] } };
        ++count;
      }
    }
  }
  const Vec& pa = this->P[static_cast<size_t>(a)];
  if (count == 0)
  {
    return pa;
  }
  Vec at;
  for (int k = 0; k < 3; ++k)
  {
    at[k] = pa[k] + (mean[k] / count - pa[k]) * share;
  }
  return at;
}

std::vector<std::pair<int32_t, int32_t>> Coarsener::InnerLineEdges(int32_t a, int64_t inner) const
{
  const int64_t ext = this->Parameters.ExteriorLabel;
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int32_t x : this->Neighbours(a))
  {
    const IdList around = this->SharedTriangles(a, x);
    int32_t wallAB = -1, withC = 0;
    for (int32_t t : around)
    {
      const auto& l = this->Labels[static_cast<size_t>(t)];
      withC += HasCell(l, inner);
      wallAB = !HasCell(l, inner) && !HasCell(l, ext) ? t : wallAB;
    }
    if (withC == 2 && around.size() == 3 && wallAB >= 0)
    {
      edges.push_back({ x, wallAB });
    }
  }
  return edges;
}

bool Coarsener::Runs(int32_t t, int32_t a, int32_t b) const
{
  const auto& tri = this->T[static_cast<size_t>(t)];
  for (int k = 0; k < 3; ++k)
  {
    if (tri[k] == a && tri[(k + 1) % 3] == b)
    {
      return true;
    }
  }
  return false;
}

int32_t Coarsener::OuterLineAt(int32_t a, int32_t innerLine) const
{
  int32_t line = -1;
  for (int32_t x : this->Neighbours(a))
  {
    const int32_t j = this->JunctionOf(x);
    if (j >= 0 && j != innerLine && this->SharedTriangles(a, x).size() == 3)
    {
      line = std::max(line, j);
    }
  }
  return line;
}

void Coarsener::Reattach(const std::vector<int32_t>& moved, int32_t from, int32_t to)
{
  for (int32_t t : moved)
  {
    for (int32_t& i : this->T[static_cast<size_t>(t)])
    {
      if (i == from)
      {
        this->RemoveTriangle(from, t);
        i = to;
        this->VT[static_cast<size_t>(to)].push_back(t);
      }
    }
  }
}

void Coarsener::AddTriangle(const std::array<int32_t, 3>& tri, std::array<int64_t, 2> labels)
{
  const int32_t t = static_cast<int32_t>(this->T.size());
  this->T.push_back(tri);
  this->Labels.push_back(labels);
  this->TriangleDead.push_back(0);
  for (int32_t i : tri)
  {
    this->VT[static_cast<size_t>(i)].push_back(t);
  }
}

// The other way a cell C reaches an outer line only through its walls: its inner line ABC
// crosses the outer line ABE at u, pinching the wall AB to a point. Splitting u in two gives
// the wall its strip back: u keeps the outer side (AE, BE and AB), a new vertex on the C side
// takes AC and BC, and two new AB triangles join them next to the two edges of line ABC.
bool Coarsener::SplitPinchedWall(int32_t u, int64_t inner)
{
  // The ABC edges: u's neighbours on three triangles, one of them AB (neither C nor E).
  const std::vector<std::pair<int32_t, int32_t>> innerEdges = this->InnerLineEdges(u, inner);
  if (innerEdges.size() != 2)
  {
    return false;
  }
  // The new vertex: half-way from u to the middle of the inner line's two neighbours; where the
  // line runs straight through u that point is on it and the new AB triangles would be flat, so
  // then an eighth of the way into C (as the edge split places its vertices).
  const Vec& pu = this->P[static_cast<size_t>(u)];
  const Vec& c1 = this->P[static_cast<size_t>(innerEdges[0].first)];
  const Vec& c2 = this->P[static_cast<size_t>(innerEdges[1].first)];
  const Vec half = { 0.5 * pu[0] + 0.25 * (c1[0] + c2[0]), 0.5 * pu[1] + 0.25 * (c1[1] + c2[1]),
    0.5 * pu[2] + 0.25 * (c1[2] + c2[2]) };
  const Vec intoC = this->IntoCell(u, inner, innerEdges[0].first, innerEdges[1].first);
  std::vector<int32_t> moved;
  for (int32_t t : this->VT[static_cast<size_t>(u)])
  {
    if (HasCell(this->Labels[static_cast<size_t>(t)], inner))
    {
      moved.push_back(t);
    }
  }
  for (const Vec& at : { half, intoC })
  {
    if (this->SplitPinchedWallAt(u, innerEdges, moved, at))
    {
      return true;
    }
  }
  return false;
}

bool Coarsener::SplitPinchedWallAt(int32_t u,
  const std::vector<std::pair<int32_t, int32_t>>& innerEdges, const std::vector<int32_t>& moved,
  const Vec& at)
{
  const size_t su = static_cast<size_t>(u);
  const Vec& pu = this->P[su];
  const int32_t w = static_cast<int32_t>(this->P.size());
  // No moved triangle turns over or degenerates; the new ones are not degenerate either.
  std::vector<Piece> piecesBefore, piecesAfter;
  if (!this->MovedPieces(moved, [&](int32_t i, Vec& p) { return i == u ? (p = at, true) : false; },
        piecesBefore, piecesAfter))
  {
    return false;
  }
  std::vector<std::array<int32_t, 3>> added;
  for (const auto& edge : innerEdges)
  {
    // The AB triangle runs u -> x or x -> u; the new one, of the same label order, the other way.
    const int32_t x = edge.first;
    const bool forward = this->Runs(edge.second, u, x);
    added.push_back(forward ? std::array<int32_t, 3>{ x, u, w } : std::array<int32_t, 3>{ u, x, w });
    const Vec& px = this->P[static_cast<size_t>(x)];
    if (SharpestCosine(pu, px, at) > DegenerateCosine)
    {
      return false;
    }
    const Piece piece{ { forward ? px : pu, forward ? pu : px, at },
      this->Labels[static_cast<size_t>(edge.second)] };
    piecesAfter.push_back(piece);
  }
  if (!this->KeepsVolumes(piecesBefore, piecesAfter))
  {
    return false;
  }
  this->CommitVolumeChange();
  // The inner line's junction index goes to the new vertex; u keeps the outer line's.
  int32_t innerLine = -1;
  for (const auto& edge : innerEdges)
  {
    innerLine = std::max(innerLine, this->JunctionOf(edge.first));
  }
  const int32_t outerLine = this->OuterLineAt(u, innerLine);
  this->AddSplitVertex(at, innerLine);
  this->CellCount[su] = 3;
  if (!this->Junction.empty() && this->Junction[su] != -2)
  {
    this->Junction[su] = outerLine;
  }
  this->Reattach(moved, u, w);
  for (size_t k = 0; k < added.size(); ++k)
  {
    this->AddTriangle(added[k], this->Labels[static_cast<size_t>(innerEdges[k].second)]);
  }
  return true;
}

// The same pinch along an edge: the inner line ABC and the outer line ABE share the edge uv, around
// which the four triangles AC, CB, BE and EA leave no AB wall, so that C and the exterior meet
// along it. Both ends are split: u and v keep the outer side, new vertices u' and v' take the C
// side, and AB triangles fill the strip u v v' u' and the wedges next to the inner line's other
// edges at u (to x) and at v (to y).
bool Coarsener::SplitPinchedEdge(int32_t u, int64_t inner)
{
  const int64_t ext = this->Parameters.ExteriorLabel;
  // The pinched edge: four triangles, two with C, two with the exterior, none AB.
  int32_t v = -1;
  for (int32_t x : this->Neighbours(u))
  {
    const IdList around = this->SharedTriangles(u, x);
    int withC = 0, withE = 0;
    for (int32_t t : around)
    {
      const auto& l = this->Labels[static_cast<size_t>(t)];
      withC += HasCell(l, inner) && !HasCell(l, ext);
      withE += HasCell(l, ext) && !HasCell(l, inner);
    }
    if (around.size() == 4 && withC == 2 && withE == 2)
    {
      if (v >= 0)
      {
        return false; // more than one: not this configuration
      }
      v = x;
    }
  }
  if (v < 0)
  {
    return false;
  }
  // The inner line's other edge at each end (uv itself has four triangles, so it is none). At a
  // corner v (where both lines begin) only u splits: the strip is one triangle u v u'. The
  // corner is the protected one, or a vertex where all three cells have their outer fans (Mesh_3
  // may leave the protected corner without one of its cells and their meeting a few voxels away).
  const auto edgesU = this->InnerLineEdges(u, inner), edgesV = this->InnerLineEdges(v, inner);
  const bool oneSided = edgesV.size() != 1 &&
    (this->JunctionOf(v) == -2 ||
      (this->CellsAt(v, true).size() == 3 && this->CellsAt(v, false).size() == 4));
  if (edgesU.size() != 1 || (edgesV.size() != 1 && !oneSided) ||
    (!oneSided && this->Labels[static_cast<size_t>(edgesU[0].second)] != this->Labels[static_cast<size_t>(edgesV[0].second)]))
  {
    return false;
  }
  const std::array<int64_t, 2> wallLabels = this->Labels[static_cast<size_t>(edgesU[0].second)];
  const bool fu = this->Runs(edgesU[0].second, u, edgesU[0].first);
  if (!oneSided && fu == this->Runs(edgesV[0].second, v, edgesV[0].first))
  {
    return false; // the two AB walls would not be one oriented wall
  }
  const int32_t x = edgesU[0].first, y = oneSided ? v : edgesV[0].first;
  const Vec pv = this->P[static_cast<size_t>(v)];
  const int32_t nu = static_cast<int32_t>(this->P.size()), nv = oneSided ? v : nu + 1;
  // The C side moves: every triangle with C at u (and at v when it splits too).
  std::vector<int32_t> moved;
  for (int32_t a : oneSided ? std::vector<int32_t>{ u } : std::vector<int32_t>{ u, v })
  {
    for (int32_t t : this->VT[static_cast<size_t>(a)])
    {
      if (HasCell(this->Labels[static_cast<size_t>(t)], inner) &&
        std::find(moved.begin(), moved.end(), t) == moved.end())
      {
        moved.push_back(t);
      }
    }
  }
  // The new AB triangles, wound as the AB wall at u (fu: it runs u -> x).
  std::vector<std::array<int32_t, 3>> added;
  if (fu)
  {
    added = { { x, u, nu }, { nu, u, v } };
    if (!oneSided)
    {
      added.insert(added.end(), { { nu, v, nv }, { v, y, nv } });
    }
  }
  else
  {
    added = { { u, x, nu }, { u, nu, v } };
    if (!oneSided)
    {
      added.insert(added.end(), { { nu, nv, v }, { y, v, nv } });
    }
  }
  // Each new vertex a share of the way into the C side (IntoCell): on the line itself the strip
  // would have no width. An eighth first; where that does not fit (a strip triangle flat, as where
  // the line runs straight through u and v, a moved triangle turned over, or the volume bound), a
  // quarter, then a half.
  Vec atu, atv;
  bool fits = false;
  for (double share : { 1.0 / 8.0, 1.0 / 4.0, 1.0 / 2.0 })
  {
    atu = this->IntoCell(u, inner, x, v, share);
    atv = oneSided ? pv : this->IntoCell(v, inner, y, u, share);
    std::vector<Piece> piecesBefore, piecesAfter;
    auto where = [&](int32_t i, Vec& p) {
      if (i == u || (i == v && !oneSided))
      {
        p = i == u ? atu : atv;
        return true;
      }
      return false;
    };
    if (!this->MovedPieces(moved, where, piecesBefore, piecesAfter))
    {
      continue;
    }
    auto position = [&](int32_t i) {
      return i == nu ? atu : (i == nv && !oneSided) ? atv : this->P[static_cast<size_t>(i)];
    };
    bool flat = false;
    for (const auto& tri : added)
    {
      const Vec a = position(tri[0]), b = position(tri[1]), c = position(tri[2]);
      flat = flat || SharpestCosine(a, b, c) > DegenerateCosine;
      piecesAfter.push_back({ { a, b, c }, wallLabels });
    }
    if (!flat && this->KeepsVolumes(piecesBefore, piecesAfter))
    {
      fits = true;
      break;
    }
  }
  if (!fits)
  {
    return false;
  }
  this->CommitVolumeChange();
  // Junction indices: the new vertices are on the inner line, u and v keep the outer one's (a
  // corner keeps its -2, and so does a v that ends both lines without being protected keep its
  // own index: it is not split).
  const int32_t innerLine = oneSided ? this->JunctionOf(x) : std::max(this->JunctionOf(x), this->JunctionOf(y));
  const int32_t outerU = this->OuterLineAt(u, innerLine), outerV = this->OuterLineAt(v, innerLine);
  this->AddSplitVertex(atu, innerLine);
  if (!oneSided)
  {
    this->AddSplitVertex(atv, innerLine);
  }
  if (!this->Junction.empty())
  {
    for (const auto& end : { std::make_pair(u, outerU), std::make_pair(v, outerV) })
    {
      if (this->Junction[static_cast<size_t>(end.first)] != -2 && !(oneSided && end.first == v))
      {
        this->Junction[static_cast<size_t>(end.first)] = end.second;
      }
    }
  }
  this->Reattach(moved, u, nu);
  if (!oneSided)
  {
    this->Reattach(moved, v, nv);
  }
  for (const auto& tri : added)
  {
    this->AddTriangle(tri, wallLabels);
  }
  for (int32_t a : { u, v })
  {
    this->CellCount[static_cast<size_t>(a)] = static_cast<uint8_t>(this->CellsAt(a, false).size());
  }
  return true;
}

// A surface corner where one of its three cells meets the exterior only through its walls is
// not a corner of the tissue: Mesh_3 ended an inner junction line on an outer one, an edge away
// from the true corner of the same four cells. Merging it into that corner (a neighbour with all
// its cells) leaves one corner with the three outer fans.
void Coarsener::RepairFalseCorners(SurfaceCoarseningStatistics& statistics)
{
  this->Volumes.clear();
  for (size_t t = 0; t < this->T.size(); ++t)
  {
    if (!this->TriangleDead[t])
    {
      const auto& tri = this->T[t];
      const double v = Signed({ this->P[static_cast<size_t>(tri[0])], this->P[static_cast<size_t>(tri[1])],
        this->P[static_cast<size_t>(tri[2])] });
      this->Volumes[this->Labels[t][0]] += v;
      this->Volumes[this->Labels[t][1]] -= v;
    }
  }
  const size_t n = this->P.size(); // not the vertices a split adds
  for (size_t i = 0; i < n; ++i)
  {
    const int32_t u = static_cast<int32_t>(i);
    if (this->Dead[i] || this->CellCount[i] != 4 || !this->TouchesExterior(u) || this->NearBox(u) ||
      (i < this->Frozen.size() && this->Frozen[i]))
    {
      continue;
    }
    const std::vector<int64_t> cells = this->CellsAt(u, false);
    const std::vector<int64_t> outer = this->CellsAt(u, true);
    if (cells.size() != 4 || outer.size() == 3)
    {
      continue; // not a surface corner, or a true one
    }
    std::vector<std::pair<double, int32_t>> targets;
    for (int32_t v : this->Neighbours(u))
    {
      const std::vector<int64_t> around = this->CellsAt(v, false);
      if (std::includes(around.begin(), around.end(), cells.begin(), cells.end()) &&
        !(this->JunctionOf(u) == -2 && this->JunctionOf(v) != -2))
      {
        targets.push_back({ this->EdgeLength(u, v), v });
      }
    }
    std::sort(targets.begin(), targets.end());
    // At v, else half-way, else at u (v's junction and identity stay).
    bool merged = false;
    for (size_t k = 0; k < targets.size() && !merged; ++k)
    {
      const int32_t v = targets[k].second;
      const Vec pu = this->P[i], pv = this->P[static_cast<size_t>(v)];
      const Vec half = { 0.5 * (pu[0] + pv[0]), 0.5 * (pu[1] + pv[1]), 0.5 * (pu[2] + pv[2]) };
      for (const Vec& at : { pv, half, pu })
      {
        if (this->CanMergeCorner(u, v, at))
        {
          this->CommitVolumeChange();
          this->Collapse(u, v, false);
          this->P[static_cast<size_t>(v)] = at;
          ++statistics.MergedCorners;
          merged = true;
          break;
        }
      }
    }
    if (!merged)
    {
      // The cell without an outer fan at u.
      int64_t inner = 0;
      for (int64_t c : cells)
      {
        if (c != this->Parameters.ExteriorLabel && !std::binary_search(outer.begin(), outer.end(), c))
        {
          inner = c;
        }
      }
      if (this->SplitPinchedWall(u, inner) || this->SplitPinchedEdge(u, inner))
      {
        ++statistics.SplitCorners;
      }
    }
  }
}

void Coarsener::Collapse(int32_t u, int32_t v, bool remember)
{
  const std::vector<int32_t> fan = this->VT[static_cast<size_t>(u)];
  for (int32_t t : fan)
  {
    auto& tri = this->T[static_cast<size_t>(t)];
    if (tri[0] == v || tri[1] == v || tri[2] == v)
    {
      this->TriangleDead[static_cast<size_t>(t)] = 1;
      for (int32_t w : tri)
      {
        if (w != u)
        {
          this->RemoveTriangle(w, t);
        }
      }
      continue;
    }
    for (int32_t& w : tri)
    {
      if (w == u)
      {
        w = v;
      }
    }
    this->VT[static_cast<size_t>(v)].push_back(t);
  }
  this->VT[static_cast<size_t>(u)].clear();
  this->Dead[static_cast<size_t>(u)] = 1;
  auto& into = this->Removed[static_cast<size_t>(v)];
  auto& from = this->Removed[static_cast<size_t>(u)];
  if (remember)
  {
    into.push_back(u);
  }
  into.insert(into.end(), from.begin(), from.end());
  from.clear();
  from.shrink_to_fit();
}

void Coarsener::CollapseShortEdges(SurfaceCoarseningStatistics& statistics)
{
  using Entry = std::pair<double, std::pair<int32_t, int32_t>>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  auto push = [&](int32_t a, int32_t b) {
    const double l = this->EdgeLength(a, b);
    if (l < this->MinimumLength)
    {
      queue.push({ l, { std::min(a, b), std::max(a, b) } });
    }
  };
  for (size_t t = 0; t < this->T.size(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int32_t a = this->T[t][k], b = this->T[t][(k + 1) % 3];
      if (a < b)
      {
        push(a, b);
      }
    }
  }
  while (!queue.empty())
  {
    const auto [a, b] = queue.top().second;
    queue.pop();
    if (this->Dead[static_cast<size_t>(a)] || this->Dead[static_cast<size_t>(b)] ||
      this->SharedTriangles(a, b).empty())
    {
      continue;
    }
    // Remove the freer vertex: a wall vertex before a line vertex.
    int32_t u = a, v = b;
    if (this->K[static_cast<size_t>(b)] < this->K[static_cast<size_t>(a)])
    {
      std::swap(u, v);
    }
    if (!this->CanCollapse(u, v))
    {
      std::swap(u, v);
      if (!this->CanCollapse(u, v))
      {
        continue;
      }
    }
    this->Collapse(u, v);
    ++statistics.Collapses;
    for (int32_t w : this->Neighbours(v))
    {
      push(v, w);
    }
  }
}

// Flips edge xy inside a wall when that raises the smaller of the two triangles' smallest angle.
bool Coarsener::TryFlip(int32_t x, int32_t y)
{
  const IdList pair = this->SharedTriangles(x, y);
  if (pair.size() != 2)
  {
    return false;
  }
  const int32_t jx = this->JunctionOf(x), jy = this->JunctionOf(y);
  if ((jx >= 0 && jx == jy) || (this->IsCrease(jx) && jy == -2) || (this->IsCrease(jy) && jx == -2))
  {
    return false; // along a box crease
  }
  int32_t t1 = pair[0], t2 = pair[1];
  const auto& l1 = this->Labels[static_cast<size_t>(t1)];
  const auto& l2 = this->Labels[static_cast<size_t>(t2)];
  if (Wall(l1) != Wall(l2))
  {
    return false; // a junction edge
  }
  // Orient: t1 runs x -> y; t2 runs y -> x when its labels are in the same order.
  auto runs = [&](int32_t t, int32_t a, int32_t b) {
    const auto& tri = this->T[static_cast<size_t>(t)];
    for (int k = 0; k < 3; ++k)
    {
      if (tri[k] == a && tri[(k + 1) % 3] == b)
      {
        return true;
      }
    }
    return false;
  };
  if (!runs(t1, x, y))
  {
    std::swap(t1, t2);
  }
  const bool sameOrder = this->Labels[static_cast<size_t>(t1)] == this->Labels[static_cast<size_t>(t2)];
  if (!runs(t1, x, y) || runs(t2, x, y) == sameOrder)
  {
    return false;
  }
  auto apex = [&](int32_t t) {
    for (int32_t w : this->T[static_cast<size_t>(t)])
    {
      if (w != x && w != y)
      {
        return w;
      }
    }
    return -1;
  };
  const int32_t a = apex(t1), b = apex(t2);
  if (a < 0 || b < 0 || a == b || this->JoinsLine(a, b) || !this->SharedTriangles(a, b).empty())
  {
    return false;
  }
  for (int32_t w : { x, y, a, b })
  {
    if (static_cast<size_t>(w) < this->Frozen.size() && this->Frozen[static_cast<size_t>(w)])
    {
      return false; // a frozen cell's triangle
    }
  }
  // A wall vertex keeps at least three triangles.
  for (int32_t w : { x, y })
  {
    if (this->K[static_cast<size_t>(w)] == WallVertex && this->VT[static_cast<size_t>(w)].size() <= 3)
    {
      return false;
    }
  }
  const Vec &px = this->P[static_cast<size_t>(x)], &py = this->P[static_cast<size_t>(y)];
  const Vec &pa = this->P[static_cast<size_t>(a)], &pb = this->P[static_cast<size_t>(b)];
  const double before = std::max(SharpestCosine(px, py, pa), SharpestCosine(py, px, pb));
  const double after = std::max(SharpestCosine(pa, px, pb), SharpestCosine(pb, py, pa));
  if (!(after < before - 1e-3))
  {
    return false;
  }
  const Vec n1 = Cross(Sub(py, px), Sub(pa, px)), n2 = Cross(Sub(px, py), Sub(pb, py));
  const Vec m1 = Cross(Sub(px, pa), Sub(pb, pa)), m2 = Cross(Sub(py, pb), Sub(pa, pb));
  for (const Vec* n : { &n1, &n2 })
  {
    for (const Vec* m : { &m1, &m2 })
    {
      if (Dot(*n, *m) < this->NormalBound * Length(*n) * Length(*m))
      {
        return false;
      }
    }
  }
  const Vec mid = { 0.5 * (px[0] + py[0]), 0.5 * (px[1] + py[1]), 0.5 * (px[2] + py[2]) };
  if (SegmentDistance(mid, pa, pb) > std::min(this->Bound(x), this->Bound(y)))
  {
    return false;
  }
  this->T[static_cast<size_t>(t1)] = { a, x, b };
  this->T[static_cast<size_t>(t2)] = { b, y, a };
  this->Labels[static_cast<size_t>(t2)] = this->Labels[static_cast<size_t>(t1)];
  this->RemoveTriangle(x, t2);
  this->RemoveTriangle(y, t1);
  this->VT[static_cast<size_t>(a)].push_back(t2);
  this->VT[static_cast<size_t>(b)].push_back(t1);
  return true;
}

void Coarsener::FlipEdges(SurfaceCoarseningStatistics& statistics)
{
  for (int sweep = 0; sweep < 3; ++sweep)
  {
    int64_t flips = 0;
    for (size_t t = 0; t < this->T.size(); ++t)
    {
      if (this->TriangleDead[t])
      {
        continue;
      }
      for (int k = 0; k < 3; ++k)
      {
        const int32_t x = this->T[t][k], y = this->T[t][(k + 1) % 3];
        if (x < y && this->TryFlip(x, y))
        {
          ++flips;
          break; // this triangle changed
        }
      }
    }
    statistics.Flips += flips;
    if (flips == 0)
    {
      break;
    }
  }
}

void Coarsener::Write(std::vector<double>& points, std::vector<std::array<int64_t, 3>>& triangles,
  std::vector<std::array<int64_t, 2>>& labels, std::vector<uint8_t>& cellCount,
  std::vector<int32_t>& junction) const
{
  std::vector<int64_t> index(this->P.size(), -1);
  points.clear();
  triangles.clear();
  labels.clear();
  std::vector<uint8_t> counts;
  std::vector<int32_t> lines;
  for (size_t t = 0; t < this->T.size(); ++t)
  {
    if (this->TriangleDead[t])
    {
      continue;
    }
    std::array<int64_t, 3> tri;
    for (int k = 0; k < 3; ++k)
    {
      const size_t v = static_cast<size_t>(this->T[t][k]);
      if (index[v] < 0)
      {
        index[v] = static_cast<int64_t>(points.size() / 3);
        points.insert(points.end(), this->P[v].begin(), this->P[v].end());
        counts.push_back(this->CellCount[v]);
        if (!this->Junction.empty())
        {
          lines.push_back(this->Junction[v]);
        }
      }
      tri[k] = index[v];
    }
    triangles.push_back(tri);
    labels.push_back(this->Labels[t]);
  }
  cellCount = std::move(counts);
  junction = std::move(lines);
}

// Labels of the closed cells (the exterior left out).
std::set<int64_t> ClosedLabels(int64_t numberOfPoints, const std::vector<std::array<int64_t, 3>>& triangles,
  const std::vector<std::array<int64_t, 2>>& labels, int64_t exterior, bool& valid)
{
  TissueTopology topology;
  std::string error;
  std::set<int64_t> closed;
  valid = topology.Build(numberOfPoints, triangles, labels, exterior, error);
  if (!valid)
  {
    return closed;
  }
  for (size_t c = 0; c < topology.Labels.size(); ++c)
  {
    if (static_cast<int32_t>(c) != topology.Exterior && topology.ClosedCells()[c])
    {
      closed.insert(topology.Labels[c]);
    }
  }
  return closed;
}
} // namespace

bool CoarsenTissueSurface(std::vector<double>& points, std::vector<std::array<int64_t, 3>>& triangles,
  std::vector<std::array<int64_t, 2>>& triangleLabels, std::vector<uint8_t>& pointCellCount,
  std::vector<int32_t>& pointJunction, const std::vector<uint8_t>& creaseLines,
  const SurfaceCoarseningParameters& parameters, SurfaceCoarseningStatistics& statistics,
  std::string& error)
{
  statistics = SurfaceCoarseningStatistics();
  statistics.TrianglesBefore = static_cast<int64_t>(triangles.size());
  statistics.TrianglesAfter = statistics.TrianglesBefore;
  if (!(parameters.TargetEdgeLength > 0.0) || triangles.empty())
  {
    return true;
  }
  if (points.size() / 3 > static_cast<size_t>(INT32_MAX) || triangles.size() > static_cast<size_t>(INT32_MAX) ||
    pointCellCount.size() != points.size() / 3 ||
    (!pointJunction.empty() && pointJunction.size() != points.size() / 3))
  {
    error = "the surface to coarsen is inconsistent";
    return false;
  }
  bool valid = false;
  const std::set<int64_t> closedBefore = ClosedLabels(static_cast<int64_t>(points.size() / 3),
    triangles, triangleLabels, parameters.ExteriorLabel, valid);
  if (!valid)
  {
    error = "the surface to coarsen is not a tissue mesh";
    return false;
  }
  // Should a cell not come out closed, the surface is coarsened again with the cells that
  // opened frozen (they keep Mesh_3's surface), and at last without the repair of false corners,
  // which changes the junction structure.
  std::vector<double> outPoints;
  std::vector<std::array<int64_t, 3>> outTriangles;
  std::vector<std::array<int64_t, 2>> outLabels;
  std::vector<uint8_t> outCounts;
  std::vector<int32_t> outJunction;
  std::set<int64_t> frozen;
  bool closed = false;
  for (int attempt = 0; attempt < 3 && !closed; ++attempt)
  {
    const bool repair = attempt < 2;
    statistics = SurfaceCoarseningStatistics();
    statistics.TrianglesBefore = static_cast<int64_t>(triangles.size());
    Coarsener coarsener(points, triangles, triangleLabels, pointCellCount, pointJunction,
      creaseLines, parameters, frozen);
    for (int round = 0; round < 2; ++round)
    {
      coarsener.CollapseShortEdges(statistics);
      coarsener.FlipEdges(statistics);
    }
    if (repair)
    {
      coarsener.RepairFalseCorners(statistics);
    }
    coarsener.Write(outPoints, outTriangles, outLabels, outCounts, outJunction);
    const std::set<int64_t> closedAfter = ClosedLabels(static_cast<int64_t>(outPoints.size() / 3),
      outTriangles, outLabels, parameters.ExteriorLabel, valid);
    closed = valid && closedAfter == closedBefore;
    for (int64_t c : closedBefore)
    {
      if (valid && !closedAfter.count(c))
      {
        frozen.insert(c);
      }
    }
    statistics.FrozenCells = static_cast<int64_t>(frozen.size());
  }
  if (!closed)
  {
    error = "coarsening would have left a cell open";
    return false;
  }
  points = std::move(outPoints);
  triangles = std::move(outTriangles);
  triangleLabels = std::move(outLabels);
  pointCellCount = std::move(outCounts);
  pointJunction = std::move(outJunction);
  statistics.TrianglesAfter = static_cast<int64_t>(triangles.size());
  return true;
}

} // namespace tissuemesh
