// SPDX-License-Identifier: BSD-3-Clause
#include "TissueTopology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace tissuemesh
{

namespace
{
// Distinct keys in the order of their first use. Consecutive keys of a triangle list mostly
// repeat, so each caller keeps the last key it gave (Last) and skips the hash lookup for it;
// only the distinct keys are sorted then (Ranks), instead of one key per triangle.
struct FirstUse
{
  struct Last
  {
    int64_t Key = 0;
    int32_t Index = -1;
  };
  std::unordered_map<int64_t, int32_t> Indices;
  std::vector<int64_t> Keys;

  int32_t Index(int64_t key, Last& last)
  {
    if (last.Index < 0 || key != last.Key)
    {
      const auto it = this->Indices.emplace(key, static_cast<int32_t>(this->Keys.size())).first;
      if (it->second == static_cast<int32_t>(this->Keys.size()))
      {
        this->Keys.push_back(key);
      }
      last = { key, it->second };
    }
    return last.Index;
  }

  /// The keys sorted into `sorted`; the place in it of each key, by first-use index.
  std::vector<int32_t> Ranks(std::vector<int64_t>& sorted) const
  {
    sorted = this->Keys;
    std::sort(sorted.begin(), sorted.end());
    std::vector<int32_t> rank(this->Keys.size());
    for (size_t i = 0; i < this->Keys.size(); ++i)
    {
      rank[i] = static_cast<int32_t>(
        std::lower_bound(sorted.begin(), sorted.end(), this->Keys[i]) - sorted.begin());
    }
    return rank;
  }
};

void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
} // namespace

void FillCSR(CSR& csr, int32_t rows, const IndexPairs& pairs)
{
  csr.Offsets.assign(static_cast<size_t>(rows) + 1, 0);
  for (const auto& p : pairs)
  {
    ++csr.Offsets[p.first + 1];
  }
  std::partial_sum(csr.Offsets.begin(), csr.Offsets.end(), csr.Offsets.begin());
  csr.Items.resize(pairs.size());
  LargeVector<int32_t> cursor(csr.Offsets.begin(), csr.Offsets.end() - 1);
  for (const auto& p : pairs)
  {
    csr.Items[cursor[p.first]++] = p.second;
  }
}

int32_t TissueTopology::CellIndex(int64_t label) const
{
  auto it = std::lower_bound(this->Labels.begin(), this->Labels.end(), label);
  if (it == this->Labels.end() || *it != label)
  {
    return -1;
  }
  return static_cast<int32_t>(it - this->Labels.begin());
}

bool TissueTopology::TouchesExterior(int32_t v) const
{
  return this->Exterior >= 0 &&
    std::binary_search(this->VertexCells.Begin(v), this->VertexCells.End(v), this->Exterior);
}

bool TissueTopology::Build(int64_t numberOfPoints, const std::array<int64_t, 3>* triangles,
  const std::array<int64_t, 2>* labels, size_t count, int64_t exteriorLabel, std::string& error)
{
  *this = TissueTopology();
  if (numberOfPoints < 0 || numberOfPoints > std::numeric_limits<int32_t>::max() ||
    count > static_cast<size_t>(std::numeric_limits<int32_t>::max() / 3))
  {
    error = "the mesh is too large (more than 2^31 points or triangles)";
    return false;
  }
  this->NumberOfPoints = static_cast<int32_t>(numberOfPoints);
  this->NumberOfTriangles = static_cast<int32_t>(count);

  // Compact labels: the distinct labels, sorted (FirstUse).
  FirstUse labelUse;
  LargeVector<std::array<int32_t, 2>> provisional(count);
  {
    FirstUse::Last last[2];
    for (size_t t = 0; t < count; ++t)
    {
      for (int k = 0; k < 2; ++k)
      {
        provisional[t][k] = labelUse.Index(labels[t][k], last[k]);
      }
    }
  }
  const std::vector<int32_t> compact = labelUse.Ranks(this->Labels);
  this->Exterior = this->CellIndex(exteriorLabel);

  this->Triangles.resize(count);
  this->TriangleCells.resize(count);
  for (size_t t = 0; t < count; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int64_t v = triangles[t][k];
      if (v < 0 || v >= numberOfPoints)
      {
        error = "triangle " + std::to_string(t) + " uses point id " + std::to_string(v) +
          ", outside [0, " + std::to_string(numberOfPoints) + ")";
        return false;
      }
      this->Triangles[t][k] = static_cast<int32_t>(v);
    }
    const auto& tri = this->Triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
    {
      error = "triangle " + std::to_string(t) + " repeats a vertex";
      return false;
    }
    if (labels[t][0] == labels[t][1])
    {
      error = "triangle " + std::to_string(t) + " has label " + std::to_string(labels[t][0]) +
        " on both sides";
      return false;
    }
    this->TriangleCells[t] = { compact[provisional[t][0]], compact[provisional[t][1]] };
  }

  const int32_t nc = static_cast<int32_t>(this->Labels.size());
  IndexPairs pairs;
  pairs.reserve(6 * count);

  // Triangles around each vertex.
  for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      pairs.emplace_back(this->Triangles[t][k], t);
    }
  }
  FillCSR(this->VertexTriangles, this->NumberOfPoints, pairs);

  // Cells around each vertex: the distinct cells of its triangles, ascending. A vertex has a
  // few (2-4 mostly): a scan of the row so far finds the repeats.
  CSR& vc = this->VertexCells;
  vc.Offsets.assign(static_cast<size_t>(this->NumberOfPoints) + 1, 0);
  vc.Items.clear();
  vc.Items.reserve(3 * static_cast<size_t>(this->NumberOfPoints));
  for (int32_t v = 0; v < this->NumberOfPoints; ++v)
  {
    const size_t first = vc.Items.size();
    for (const int32_t* t = this->VertexTriangles.Begin(v); t != this->VertexTriangles.End(v); ++t)
    {
      for (const int32_t c : this->TriangleCells[*t])
      {
        if (std::find(vc.Items.begin() + first, vc.Items.end(), c) == vc.Items.end())
        {
          vc.Items.push_back(c);
        }
      }
    }
    std::sort(vc.Items.begin() + first, vc.Items.end());
    vc.Offsets[v + 1] = static_cast<int32_t>(vc.Items.size());
  }

  // Triangles bounding each cell, signed by the side they face.
  pairs.clear();
  for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
  {
    pairs.emplace_back(this->TriangleCells[t][0], t + 1);
    pairs.emplace_back(this->TriangleCells[t][1], -(t + 1));
  }
  FillCSR(this->CellTriangles, nc, pairs);

  // Interfaces: the distinct cell pairs, sorted (FirstUse).
  FirstUse pairUse;
  FirstUse::Last last;
  this->TriangleInterface.resize(this->NumberOfTriangles);
  for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
  {
    const int32_t a = std::min(this->TriangleCells[t][0], this->TriangleCells[t][1]);
    const int32_t b = std::max(this->TriangleCells[t][0], this->TriangleCells[t][1]);
    this->TriangleInterface[t] = pairUse.Index(static_cast<int64_t>(a) * nc + b, last);
  }
  std::vector<int64_t> sortedPairs;
  const std::vector<int32_t> rank = pairUse.Ranks(sortedPairs);
  this->Interfaces.resize(sortedPairs.size());
  for (size_t i = 0; i < sortedPairs.size(); ++i)
  {
    this->Interfaces[i] = { static_cast<int32_t>(sortedPairs[i] / nc),
      static_cast<int32_t>(sortedPairs[i] % nc) };
  }
  for (int32_t& i : this->TriangleInterface)
  {
    i = rank[i]; // from first-use to sorted order
  }
  return this->BuildEdges(error);
}

bool TissueTopology::BuildEdges(std::string& /*error*/)
{
  // Edges from each vertex's triangles: for vertex v, the edges (v, u) with u > v of its
  // triangles, sorted by (u, triangle). Taken in vertex order this is the order of the sorted
  // (min, max) end points, with each edge's triangles ascending, as a global sort of all
  // half-edges would give, in a few small sorts over neighbouring memory instead of one large one.
  struct HalfEdge
  {
    int32_t Other;
    int32_t Triangle;
    int32_t Slot;
  };
  this->TriangleEdges.resize(this->NumberOfTriangles);
  this->Edges.clear();
  this->Edges.reserve(3 * static_cast<size_t>(this->NumberOfTriangles) / 2 + 1);
  this->EdgeTriangles.Offsets.assign(1, 0);
  this->EdgeTriangles.Offsets.reserve(this->Edges.capacity() + 1);
  this->EdgeTriangles.Items.clear();
  this->EdgeTriangles.Items.reserve(3 * static_cast<size_t>(this->NumberOfTriangles));
  this->EdgeCellCount.clear();
  this->EdgeCellCount.reserve(this->Edges.capacity());
  std::vector<HalfEdge> around;
  for (int32_t v = 0; v < this->NumberOfPoints; ++v)
  {
    around.clear();
    for (const int32_t* t = this->VertexTriangles.Begin(v); t != this->VertexTriangles.End(v); ++t)
    {
      const auto& tri = this->Triangles[*t];
      for (int k = 0; k < 3; ++k)
      {
        const int32_t a = tri[k], b = tri[(k + 1) % 3];
        if (std::min(a, b) == v)
        {
          around.push_back({ std::max(a, b), *t, k });
        }
      }
    }
    std::sort(around.begin(), around.end(), [](const HalfEdge& x, const HalfEdge& y) {
      return x.Other < y.Other || (x.Other == y.Other && x.Triangle < y.Triangle);
    });
    for (size_t i = 0; i < around.size();)
    {
      const int32_t e = static_cast<int32_t>(this->Edges.size());
      // Distinct cells around the edge: its few triangles' labels, counted without sorting.
      int32_t cells[16];
      int n = 0;
      size_t j = i;
      for (; j < around.size() && around[j].Other == around[i].Other; ++j)
      {
        this->TriangleEdges[around[j].Triangle][around[j].Slot] = e;
        this->EdgeTriangles.Items.push_back(around[j].Triangle);
        for (const int32_t c : this->TriangleCells[around[j].Triangle])
        {
          if (n < 16 && std::find(cells, cells + n, c) == cells + n)
          {
            cells[n++] = c;
          }
        }
      }
      this->Edges.push_back({ v, around[i].Other });
      this->EdgeTriangles.Offsets.push_back(static_cast<int32_t>(this->EdgeTriangles.Items.size()));
      // More than 16 cells around one edge does not occur in a tissue; the count saturates there.
      this->EdgeCellCount.push_back(static_cast<uint8_t>(n));
      i = j;
    }
  }

  // 1-ring of each vertex.
  IndexPairs pairs;
  pairs.reserve(2 * this->Edges.size());
  for (const auto& edge : this->Edges)
  {
    pairs.emplace_back(edge[0], edge[1]);
    pairs.emplace_back(edge[1], edge[0]);
  }
  // Edges are unique and sorted by (min, max) end point, and FillCSR keeps the order of the
  // pairs: each row is already sorted (smaller neighbours first, from earlier edges).
  FillCSR(this->VertexNeighbors, this->NumberOfPoints, pairs);
  return true;
}

std::vector<uint8_t> TissueTopology::ClosedCells() const
{
  const int32_t nc = this->CellTriangles.Rows();
  std::vector<uint8_t> closed(nc, 0);
  for (int32_t c = 0; c < nc; ++c)
  {
    closed[c] = this->CellTriangles.Size(c) > 0 ? 1 : 0;
  }
  // Per edge: the cells on it, with how often each runs it forward and backward.
  std::vector<std::array<int32_t, 3>> uses; // cell, forward, backward
  for (size_t e = 0; e < this->Edges.size(); ++e)
  {
    const int32_t a = this->Edges[e][0], b = this->Edges[e][1];
    uses.clear();
    for (const int32_t* t = this->EdgeTriangles.Begin(static_cast<int32_t>(e));
         t != this->EdgeTriangles.End(static_cast<int32_t>(e)); ++t)
    {
      const auto& tri = this->Triangles[*t];
      const bool forward = (tri[0] == a && tri[1] == b) || (tri[1] == a && tri[2] == b) ||
        (tri[2] == a && tri[0] == b);
      for (int k = 0; k < 2; ++k)
      {
        // Cell 0 faces outward as wound, cell 1 reversed.
        const bool f = (k == 0) == forward;
        const int32_t cell = this->TriangleCells[*t][k];
        auto it = std::find_if(uses.begin(), uses.end(),
          [cell](const std::array<int32_t, 3>& u) { return u[0] == cell; });
        if (it == uses.end())
        {
          uses.push_back({ cell, 0, 0 });
          it = uses.end() - 1;
        }
        ++(*it)[f ? 1 : 2];
      }
    }
    for (const auto& u : uses)
    {
      if (u[1] != 1 || u[2] != 1)
      {
        closed[u[0]] = 0;
      }
    }
  }
  return closed;
}

bool TissueTopology::IsCellClosed(int32_t cell) const
{
  if (cell < 0 || cell >= this->CellTriangles.Rows() || this->CellTriangles.Size(cell) == 0)
  {
    return false;
  }
  // Directed edges of the cell's triangles, as it faces outward; a closed oriented surface has
  // each directed edge once and its reverse once.
  std::vector<uint64_t> directed;
  directed.reserve(3 * this->CellTriangles.Size(cell));
  for (const int32_t* it = this->CellTriangles.Begin(cell); it != this->CellTriangles.End(cell);
       ++it)
  {
    const bool flip = *it < 0;
    const auto& tri = this->Triangles[std::abs(*it) - 1];
    for (int k = 0; k < 3; ++k)
    {
      uint32_t a = static_cast<uint32_t>(tri[k]);
      uint32_t b = static_cast<uint32_t>(tri[(k + 1) % 3]);
      if (flip)
      {
        std::swap(a, b);
      }
      directed.push_back((static_cast<uint64_t>(a) << 32) | b);
    }
  }
  std::sort(directed.begin(), directed.end());
  for (size_t i = 0; i < directed.size(); ++i)
  {
    if (i + 1 < directed.size() && directed[i + 1] == directed[i])
    {
      return false; // the same directed edge twice: inconsistent orientation or a fold
    }
    const uint64_t reverse = (directed[i] << 32) | (directed[i] >> 32);
    if (!std::binary_search(directed.begin(), directed.end(), reverse))
    {
      return false; // a border edge: the surface is open
    }
  }
  return true;
}

std::vector<double> CellVolumes(const TissueTopology& topology, const double* points)
{
  std::vector<double> volume(topology.Labels.size(), 0.0);
  // Signed tetrahedron volumes against a reference point near the mesh keep round-off small.
  double ref[3] = { 0, 0, 0 };
  if (topology.NumberOfPoints > 0)
  {
    ref[0] = points[0];
    ref[1] = points[1];
    ref[2] = points[2];
  }
  for (int32_t t = 0; t < topology.NumberOfTriangles; ++t)
  {
    const auto& tri = topology.Triangles[t];
    double a[3], b[3], c[3], bc[3];
    for (int i = 0; i < 3; ++i)
    {
      a[i] = points[3 * tri[0] + i] - ref[i];
      b[i] = points[3 * tri[1] + i] - ref[i];
      c[i] = points[3 * tri[2] + i] - ref[i];
    }
    Cross(b, c, bc);
    const double v = (a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]) / 6.0;
    volume[topology.TriangleCells[t][0]] += v;
    volume[topology.TriangleCells[t][1]] -= v;
  }
  return volume;
}

std::vector<double> CellSurfaceAreas(const TissueTopology& topology, const double* points)
{
  std::vector<double> area(topology.Labels.size(), 0.0);
  for (int32_t t = 0; t < topology.NumberOfTriangles; ++t)
  {
    const auto& tri = topology.Triangles[t];
    double u[3], w[3], n[3];
    for (int i = 0; i < 3; ++i)
    {
      u[i] = points[3 * tri[1] + i] - points[3 * tri[0] + i];
      w[i] = points[3 * tri[2] + i] - points[3 * tri[0] + i];
    }
    Cross(u, w, n);
    const double a = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    area[topology.TriangleCells[t][0]] += a;
    area[topology.TriangleCells[t][1]] += a;
  }
  return area;
}

} // namespace tissuemesh
