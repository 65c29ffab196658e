// SPDX-License-Identifier: BSD-3-Clause
#include "TetrahedraSurface.h"

#include "TissueTopology.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <string>
#include <tuple>

namespace tissuemesh
{
namespace detail
{
namespace
{

// Faces of a positively oriented tetrahedron, wound outward; face f is opposite vertex f.
constexpr int OutwardFace[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };

struct FaceRef
{
  std::array<int64_t, 3> Key; // sorted vertex ids
  int64_t Tet;
  int Face;
};

/// Whether face f of tetrahedron t is a boundary triangle that BoundaryTriangles emits from t,
/// and the label across it.
bool EmitsFace(const std::vector<std::array<int64_t, 4>>& neighbours,
  const std::vector<int32_t>& labels, size_t t, int f, int32_t& across)
{
  const int32_t a = labels[t];
  if (a <= 0)
  {
    return false;
  }
  const int64_t n = neighbours[t][f];
  across = n < 0 ? 0 : labels[static_cast<size_t>(n)];
  return !(across == a || (across > 0 && across < a));
}

/// A boundary edge (A < B, vertex ids) on which a cell lies on more than two boundary
/// triangles: the cell's tetrahedra form two or more fans there.
struct Incidence
{
  int32_t Cell;
  int64_t A, B;
  bool operator<(const Incidence& o) const
  {
    return std::tie(Cell, A, B) < std::tie(o.Cell, o.A, o.B);
  }
};

uint64_t EdgeKey(int64_t u, int64_t v)
{
  const uint64_t a = static_cast<uint64_t>(std::min(u, v));
  const uint64_t b = static_cast<uint64_t>(std::max(u, v));
  return (a << 32) | b;
}

/// Appends an incidence of edge `key` for each cell that `around` (the cells of the edge's
/// boundary triangles, one entry per triangle side, sorted) holds more than twice.
void AppendOverfullCells(const std::vector<int32_t>& around, uint64_t key,
  std::vector<Incidence>& out)
{
  for (size_t x = 0; x < around.size();)
  {
    size_t y = x;
    while (y < around.size() && around[y] == around[x])
    {
      ++y;
    }
    if (y - x > 2)
    {
      out.push_back({ around[x], static_cast<int64_t>(key >> 32),
        static_cast<int64_t>(key & 0xffffffffu) });
    }
    x = y;
  }
}

/// Every incidence of the boundary triangles, sorted. The triangles' edges are sorted so that an
/// edge's triangles are adjacent; only edges of three or more triangles can be non-manifold.
std::vector<Incidence> AllIncidences(const std::vector<std::array<int64_t, 3>>& triangles,
  const std::vector<std::array<int32_t, 2>>& cells)
{
  std::vector<std::pair<uint64_t, uint32_t>> edges;
  edges.reserve(triangles.size() * 3);
  for (size_t t = 0; t < triangles.size(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      edges.push_back({ EdgeKey(triangles[t][k], triangles[t][(k + 1) % 3]),
        static_cast<uint32_t>(t) });
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<Incidence> bad;
  std::vector<int32_t> around;
  for (size_t i = 0; i < edges.size();)
  {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first)
    {
      ++j;
    }
    if (j - i > 2)
    {
      around.clear();
      for (size_t e = i; e < j; ++e)
      {
        for (int32_t cell : cells[edges[e].second])
        {
          if (cell > 0)
          {
            around.push_back(cell);
          }
        }
      }
      std::sort(around.begin(), around.end());
      AppendOverfullCells(around, edges[i].first, bad);
    }
    i = j;
  }
  std::sort(bad.begin(), bad.end());
  return bad;
}

/// The tetrahedra of each vertex.
struct VertexStars
{
  std::vector<int64_t> Offsets, Items;

  explicit VertexStars(const TetrahedralMesh& mesh)
  {
    this->Offsets.assign(mesh.Points.size() / 3 + 1, 0);
    for (const auto& tet : mesh.Tetrahedra)
    {
      for (int64_t v : tet)
      {
        ++this->Offsets[static_cast<size_t>(v) + 1];
      }
    }
    std::partial_sum(this->Offsets.begin(), this->Offsets.end(), this->Offsets.begin());
    this->Items.assign(static_cast<size_t>(this->Offsets.back()), 0);
    std::vector<int64_t> fill(this->Offsets.begin(), this->Offsets.end() - 1);
    for (size_t t = 0; t < mesh.Tetrahedra.size(); ++t)
    {
      for (int64_t v : mesh.Tetrahedra[t])
      {
        this->Items[static_cast<size_t>(fill[static_cast<size_t>(v)]++)] =
          static_cast<int64_t>(t);
      }
    }
  }

  /// Calls f(t) for every tetrahedron t on the edge (a, b).
  template <typename F>
  void ForEachOnEdge(const TetrahedralMesh& mesh, int64_t a, int64_t b, F&& f) const
  {
    for (int64_t o = this->Offsets[static_cast<size_t>(a)];
         o < this->Offsets[static_cast<size_t>(a) + 1]; ++o)
    {
      const int64_t t = this->Items[static_cast<size_t>(o)];
      const auto& tet = mesh.Tetrahedra[static_cast<size_t>(t)];
      if (std::find(tet.begin(), tet.end(), b) != tet.end())
      {
        f(t);
      }
    }
  }
};

/// The incidences of the edge `key` under the current labels, as AllIncidences finds them on the
/// whole surface, from the tetrahedra around the edge alone.
void EdgeIncidences(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, const std::vector<int32_t>& labels,
  const VertexStars& stars, uint64_t key, std::vector<int32_t>& around,
  std::vector<Incidence>& out)
{
  const int64_t a = static_cast<int64_t>(key >> 32);
  const int64_t b = static_cast<int64_t>(key & 0xffffffffu);
  around.clear();
  stars.ForEachOnEdge(mesh, a, b, [&](int64_t t) {
    const auto& tet = mesh.Tetrahedra[static_cast<size_t>(t)];
    for (int f = 0; f < 4; ++f)
    {
      int32_t across = 0;
      if (tet[f] != a && tet[f] != b &&
        EmitsFace(neighbours, labels, static_cast<size_t>(t), f, across))
      {
        around.push_back(labels[static_cast<size_t>(t)]);
        if (across > 0)
        {
          around.push_back(across);
        }
      }
    }
  });
  std::sort(around.begin(), around.end());
  AppendOverfullCells(around, key, out);
}

/// What the repair did to a tetrahedron: nothing, relabelled it in this round, or in an earlier
/// one.
enum Moved : char
{
  NotMoved = 0,
  MovedThisRound = 1,
  MovedBefore = 2
};

/// Gives the smallest fan of `edge.Cell`'s tetrahedra around the edge to a label beside it in
/// the ring of tetrahedra around the edge (0 where the ring leaves the complex), the most frequent
/// around the edge of those, unless a tetrahedron of the cell there was relabelled in this round
/// already. Of the smallest fans, one without a tetrahedron relabelled in an earlier round goes
/// first: giving such a tetrahedron away again would undo the repair of another edge, which
/// would then undo this one, round after round. Appends the tetrahedra relabelled.
void GiveAwaySmallestFan(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, const VertexStars& stars,
  const Incidence& edge, std::vector<int32_t>& labels, std::vector<char>& touched,
  std::vector<int64_t>& relabelled)
{
  std::vector<int64_t> fan;
  std::map<int32_t, int> votes;
  stars.ForEachOnEdge(mesh, edge.A, edge.B, [&](int64_t t) {
    if (labels[static_cast<size_t>(t)] == edge.Cell)
    {
      fan.push_back(t);
    }
    else
    {
      ++votes[labels[static_cast<size_t>(t)]];
    }
  });
  if (fan.size() < 2 ||
    std::any_of(fan.begin(), fan.end(),
      [&](int64_t t) { return touched[static_cast<size_t>(t)] == MovedThisRound; }))
  {
    return;
  }
  // Group by shared faces containing the edge (3 shared vertices).
  std::vector<int> group(fan.size());
  std::iota(group.begin(), group.end(), 0);
  std::function<int(int)> root = [&](int x) {
    return group[static_cast<size_t>(x)] == x
      ? x
      : group[static_cast<size_t>(x)] = root(group[static_cast<size_t>(x)]);
  };
  for (size_t x = 0; x < fan.size(); ++x)
  {
    for (size_t y = x + 1; y < fan.size(); ++y)
    {
      const auto& p = mesh.Tetrahedra[static_cast<size_t>(fan[x])];
      const auto& q = mesh.Tetrahedra[static_cast<size_t>(fan[y])];
      int shared = 0;
      for (int64_t v : p)
      {
        shared += std::find(q.begin(), q.end(), v) != q.end() ? 1 : 0;
      }
      if (shared == 3)
      {
        group[static_cast<size_t>(root(static_cast<int>(x)))] = root(static_cast<int>(y));
      }
    }
  }
  std::map<int, std::vector<int64_t>> groups;
  for (size_t x = 0; x < fan.size(); ++x)
  {
    groups[root(static_cast<int>(x))].push_back(fan[x]);
  }
  if (groups.size() < 2)
  {
    return;
  }
  const std::vector<int64_t>* smallest = nullptr;
  bool smallestMoved = false;
  for (const auto& g : groups)
  {
    const bool moved = std::any_of(g.second.begin(), g.second.end(),
      [&](int64_t t) { return touched[static_cast<size_t>(t)] == MovedBefore; });
    if (smallest == nullptr || std::make_pair(g.second.size(), moved) <
        std::make_pair(smallest->size(), smallestMoved))
    {
      smallest = &g.second;
      smallestMoved = moved;
    }
  }
  // A label beside the fan only extends its own arc of the ring: no label gains a fan, so the
  // repair cannot hand a fan back and forth between two cells whose arcs alternate there (as on
  // a z-coarse image: 1 x 1 x 3 voxels).
  std::vector<int32_t> beside;
  for (int64_t t : *smallest)
  {
    const auto& tet = mesh.Tetrahedra[static_cast<size_t>(t)];
    for (int k = 0; k < 4; ++k)
    {
      const int64_t across = neighbours[static_cast<size_t>(t)][k];
      if (tet[k] == edge.A || tet[k] == edge.B ||
        std::find(smallest->begin(), smallest->end(), across) != smallest->end())
      {
        continue; // not a face on the edge, or inside the fan
      }
      beside.push_back(across < 0 ? 0 : labels[static_cast<size_t>(across)]);
    }
  }
  int32_t target = 0;
  int best = -1;
  for (const auto& vote : votes)
  {
    if (vote.second > best && std::find(beside.begin(), beside.end(), vote.first) != beside.end())
    {
      best = vote.second;
      target = vote.first;
    }
  }
  for (int64_t t : *smallest)
  {
    labels[static_cast<size_t>(t)] = target;
    touched[static_cast<size_t>(t)] = MovedThisRound;
    relabelled.push_back(t);
  }
}

} // namespace

std::vector<std::array<int64_t, 4>> FaceNeighbours(const TetrahedralMesh& mesh)
{
  if (mesh.Neighbours.size() == mesh.Tetrahedra.size())
  {
    return mesh.Neighbours; // from the triangulation itself
  }
  std::vector<FaceRef> faces;
  faces.reserve(mesh.Tetrahedra.size() * 4);
  for (size_t t = 0; t < mesh.Tetrahedra.size(); ++t)
  {
    const auto& tet = mesh.Tetrahedra[t];
    for (int f = 0; f < 4; ++f)
    {
      std::array<int64_t, 3> key = { tet[OutwardFace[f][0]], tet[OutwardFace[f][1]],
        tet[OutwardFace[f][2]] };
      std::sort(key.begin(), key.end());
      faces.push_back({ key, static_cast<int64_t>(t), f });
    }
  }
  std::sort(faces.begin(), faces.end(), [](const FaceRef& x, const FaceRef& y) {
    return x.Key != y.Key ? x.Key < y.Key : x.Tet < y.Tet;
  });
  std::vector<std::array<int64_t, 4>> neighbours(mesh.Tetrahedra.size(), { -1, -1, -1, -1 });
  for (size_t i = 0; i + 1 < faces.size(); ++i)
  {
    if (faces[i + 1].Key == faces[i].Key)
    {
      neighbours[static_cast<size_t>(faces[i].Tet)][faces[i].Face] = faces[i + 1].Tet;
      neighbours[static_cast<size_t>(faces[i + 1].Tet)][faces[i + 1].Face] = faces[i].Tet;
      ++i;
    }
  }
  return neighbours;
}

void BoundaryTriangles(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, const std::vector<int32_t>& labels,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int32_t, 2>>& cells)
{
  triangles.clear();
  cells.clear();
  for (size_t t = 0; t < mesh.Tetrahedra.size(); ++t)
  {
    const auto& tet = mesh.Tetrahedra[t];
    for (int f = 0; f < 4; ++f)
    {
      int32_t across = 0;
      if (EmitsFace(neighbours, labels, t, f, across))
      {
        triangles.push_back(
          { tet[OutwardFace[f][0]], tet[OutwardFace[f][1]], tet[OutwardFace[f][2]] });
        cells.push_back({ labels[t], across });
      }
    }
  }
}

int64_t RepairNonManifoldEdges(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, std::vector<int32_t>& labels,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int32_t, 2>>& cells)
{
  BoundaryTriangles(mesh, neighbours, labels, triangles, cells);
  std::vector<Incidence> bad = AllIncidences(triangles, cells);
  if (bad.empty())
  {
    return 0;
  }
  const VertexStars stars(mesh);
  int64_t changed = 0;
  std::vector<char> touched(mesh.Tetrahedra.size(), NotMoved);
  std::vector<int64_t> relabelled;
  std::vector<uint64_t> keys;
  std::vector<int32_t> around;
  for (int round = 0; round < 8 && !bad.empty(); ++round)
  {
    relabelled.clear();
    for (const Incidence& edge : bad)
    {
      GiveAwaySmallestFan(mesh, neighbours, stars, edge, labels, touched, relabelled);
    }
    changed += static_cast<int64_t>(relabelled.size());
    // Only the edges of relabelled tetrahedra can change: their incidences are found again from
    // the tetrahedra around them, the same as a scan of the whole surface would find.
    keys.clear();
    for (int64_t t : relabelled)
    {
      const auto& tet = mesh.Tetrahedra[static_cast<size_t>(t)];
      for (int i = 0; i < 4; ++i)
      {
        for (int j = i + 1; j < 4; ++j)
        {
          keys.push_back(EdgeKey(tet[i], tet[j]));
        }
      }
      touched[static_cast<size_t>(t)] = MovedBefore;
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    bad.erase(std::remove_if(bad.begin(), bad.end(),
                [&](const Incidence& i) {
                  return std::binary_search(keys.begin(), keys.end(), EdgeKey(i.A, i.B));
                }),
      bad.end());
    for (uint64_t key : keys)
    {
      EdgeIncidences(mesh, neighbours, labels, stars, key, around, bad);
    }
    std::sort(bad.begin(), bad.end());
  }
  BoundaryTriangles(mesh, neighbours, labels, triangles, cells);
  return changed;
}

int64_t RelabelByCentroid(
  const CompactImage& image, const TetrahedralMesh& mesh, std::vector<int32_t>& labels)
{
  int64_t changed = 0;
  const auto& d = image.Dimensions;
  for (size_t t = 0; t < mesh.Tetrahedra.size(); ++t)
  {
    int64_t index[3];
    for (int a = 0; a < 3; ++a)
    {
      double c = 0;
      for (int k = 0; k < 4; ++k)
      {
        c += mesh.Points[static_cast<size_t>(3 * mesh.Tetrahedra[t][k] + a)];
      }
      const double x = (0.25 * c - image.Origin[a]) / image.Spacing[a];
      index[a] = std::min<int64_t>(d[a] - 1, std::max<int64_t>(0, std::llround(x)));
    }
    const int32_t label = image.At((index[2] * d[1] + index[1]) * d[0] + index[0]);
    if (label != labels[t])
    {
      labels[t] = label;
      ++changed;
    }
  }
  return changed;
}

int64_t AbsorbStrayPieces(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, std::vector<int32_t>& labels,
  const std::vector<char>& keepTetrahedra, const std::vector<char>& keepLabels)
{
  const size_t n = labels.size();
  auto label = [&](int64_t t) { return t < 0 ? 0 : std::max(0, labels[static_cast<size_t>(t)]); };
  auto kept = [&](int32_t l) {
    return static_cast<size_t>(l) < keepLabels.size() && keepLabels[static_cast<size_t>(l)];
  };
  auto volume = [&](size_t t) {
    const auto& tet = mesh.Tetrahedra[t];
    double e[3][3];
    for (int k = 0; k < 3; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        e[k][a] = mesh.Points[static_cast<size_t>(3 * tet[k + 1] + a)] -
          mesh.Points[static_cast<size_t>(3 * tet[0] + a)];
      }
    }
    return std::fabs(e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
             e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
             e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])) /
      6.0;
  };
  // The face-connected pieces of each label, grown from each unseen tetrahedron in turn.
  struct Piece
  {
    int32_t Label = 0;
    size_t First = 0, Last = 0; // range in `order`
    double Volume = 0;
    bool Fixed = false; // on the hull (exterior), or holding a tetrahedron to keep
  };
  std::vector<Piece> pieces;
  std::vector<int64_t> order;
  order.reserve(n);
  std::vector<char> seen(n, 0);
  std::map<int32_t, double> cellVolume;
  std::map<int32_t, size_t> largest; // per cell label, its largest piece
  for (size_t start = 0; start < n; ++start)
  {
    if (seen[start])
    {
      continue;
    }
    Piece piece;
    piece.Label = label(static_cast<int64_t>(start));
    piece.First = order.size();
    seen[start] = 1;
    order.push_back(static_cast<int64_t>(start));
    for (size_t k = piece.First; k < order.size(); ++k)
    {
      const size_t t = static_cast<size_t>(order[k]);
      piece.Volume += volume(t);
      piece.Fixed = piece.Fixed || (t < keepTetrahedra.size() && keepTetrahedra[t]);
      for (int f = 0; f < 4; ++f)
      {
        const int64_t m = neighbours[t][f];
        piece.Fixed = piece.Fixed || (m < 0 && piece.Label == 0);
        if (m >= 0 && !seen[static_cast<size_t>(m)] && label(m) == piece.Label)
        {
          seen[static_cast<size_t>(m)] = 1;
          order.push_back(m);
        }
      }
    }
    piece.Last = order.size();
    if (piece.Label > 0)
    {
      cellVolume[piece.Label] += piece.Volume;
      auto it = largest.find(piece.Label);
      if (it == largest.end() || pieces[it->second].Volume < piece.Volume)
      {
        largest[piece.Label] = pieces.size();
      }
    }
    pieces.push_back(piece);
  }
  // The stray pieces, smallest first; until each is relabelled, its tetrahedra are `pending`,
  // so that a piece's new label is read from the settled labels around it, not another's.
  std::vector<size_t> stray;
  std::vector<char> pending(n, 0);
  for (size_t i = 0; i < pieces.size(); ++i)
  {
    const Piece& piece = pieces[i];
    const bool main = piece.Label > 0 && largest[piece.Label] == i;
    if (!main && !piece.Fixed && !kept(piece.Label) &&
      piece.Last - piece.First <= MaximumStrayTetrahedra)
    {
      stray.push_back(i);
      for (size_t k = piece.First; k < piece.Last; ++k)
      {
        pending[static_cast<size_t>(order[k])] = 1;
      }
    }
  }
  std::stable_sort(stray.begin(), stray.end(),
    [&](size_t x, size_t y) { return pieces[x].Volume < pieces[y].Volume; });
  std::map<int32_t, double> spent;
  int64_t changed = 0;
  for (size_t i : stray)
  {
    const Piece& piece = pieces[i];
    // The label across most of its faces; a cell before the exterior on a tie.
    std::map<int32_t, int64_t> across;
    for (size_t k = piece.First; k < piece.Last; ++k)
    {
      const auto& around = neighbours[static_cast<size_t>(order[k])];
      for (int64_t m : around)
      {
        if ((m < 0 || !pending[static_cast<size_t>(m)]) && label(m) != piece.Label)
        {
          ++across[label(m)];
        }
      }
    }
    int32_t to = -1;
    int64_t most = 0;
    for (const auto& entry : across)
    {
      if (!kept(entry.first) && (entry.second > most || (entry.second == most && to == 0)))
      {
        to = entry.first;
        most = entry.second;
      }
    }
    if (to >= 0 && piece.Label > 0)
    {
      double& share = spent[piece.Label];
      if (share + piece.Volume > MaximumStrayShare * cellVolume[piece.Label])
      {
        to = -1;
      }
      else
      {
        share += piece.Volume;
      }
    }
    for (size_t k = piece.First; k < piece.Last; ++k)
    {
      const size_t t = static_cast<size_t>(order[k]);
      pending[t] = 0;
      if (to >= 0)
      {
        labels[t] = to;
      }
    }
    changed += to >= 0 ? static_cast<int64_t>(piece.Last - piece.First) : 0;
  }
  return changed;
}

std::vector<int32_t> FailingCells(int32_t K, const std::vector<double>& points,
  const std::vector<std::array<int64_t, 3>>& triangles,
  const std::vector<std::array<int32_t, 2>>& cells, TissueTopology& topology, bool& built,
  std::string& error)
{
  std::vector<std::array<int64_t, 2>> labels(cells.size());
  for (size_t t = 0; t < cells.size(); ++t)
  {
    labels[t] = { cells[t][0], cells[t][1] };
  }
  built = topology.Build(static_cast<int64_t>(points.size() / 3), triangles, labels, 0, error);
  std::vector<int32_t> failing;
  const std::vector<uint8_t> closed = built ? topology.ClosedCells() : std::vector<uint8_t>();
  for (int32_t c = 1; c <= K; ++c)
  {
    const int32_t index = built ? topology.CellIndex(c) : -1;
    if (index < 0 || !closed[index])
    {
      failing.push_back(c);
    }
  }
  return failing;
}

} // namespace detail
} // namespace tissuemesh
