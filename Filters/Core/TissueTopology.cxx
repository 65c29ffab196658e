// SPDX-License-Identifier: BSD-3-Clause
#include "TissueTopology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace tissuemesh
{

namespace
{
// Distinct keys in the order of their first use. Consecutive keys of a triangle list mostly
// repeat, so each caller keeps the last key it gave (Last) and skips the look-up for it; only the
// distinct keys are sorted then (Ranks), instead of one key per triangle. The look-up is an open
// addressing table (linear probing, at most half full): a few thousand keys, looked up tens of
// thousands of times, where a node-based map spends most of its time on its nodes.
struct FirstUse
{
  struct Last
  {
    int64_t Key = 0;
    int32_t Index = -1;
  };
  std::vector<int64_t> Keys;

  int32_t Index(int64_t key, Last& last)
  {
    if (last.Index >= 0 && key == last.Key)
    {
      return last.Index;
    }
    size_t h = this->Slot(key);
    while (this->SlotIndex[h] >= 0 && this->SlotKey[h] != key)
    {
      h = (h + 1) & this->Mask;
    }
    if (this->SlotIndex[h] < 0)
    {
      this->SlotKey[h] = key;
      this->SlotIndex[h] = static_cast<int32_t>(this->Keys.size());
      this->Keys.push_back(key);
      if (2 * this->Keys.size() > this->Mask)
      {
        this->Grow();
        h = this->Find(key);
      }
    }
    last = { key, this->SlotIndex[h] };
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

private:
  size_t Slot(int64_t key) const
  {
    // Fibonacci hashing: the high bits of the product, which depend on all bits of the key.
    return static_cast<size_t>((static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> this->Shift);
  }
  size_t Find(int64_t key) const
  {
    size_t h = this->Slot(key);
    while (this->SlotKey[h] != key || this->SlotIndex[h] < 0)
    {
      h = (h + 1) & this->Mask;
    }
    return h;
  }
  void Grow()
  {
    --this->Shift;
    this->Mask = 2 * this->Mask + 1;
    this->SlotKey.assign(this->Mask + 1, 0);
    this->SlotIndex.assign(this->Mask + 1, -1);
    for (size_t i = 0; i < this->Keys.size(); ++i)
    {
      size_t h = this->Slot(this->Keys[i]);
      while (this->SlotIndex[h] >= 0)
      {
        h = (h + 1) & this->Mask;
      }
      this->SlotKey[h] = this->Keys[i];
      this->SlotIndex[h] = static_cast<int32_t>(i);
    }
  }
  int Shift = 64 - 10; // 2^10 slots to start with
  size_t Mask = (size_t(1) << 10) - 1;
  std::vector<int64_t> SlotKey = std::vector<int64_t>(size_t(1) << 10, 0);
  std::vector<int32_t> SlotIndex = std::vector<int32_t>(size_t(1) << 10, -1);
};

void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
} // namespace

// Sorts a short range in place (a vertex's few cells or planes).
void InsertionSort(int32_t* first, int32_t* last)
{
  for (int32_t* i = first + (first != last ? 1 : 0); i < last; ++i)
  {
    const int32_t x = *i;
    int32_t* j = i;
    for (; j > first && *(j - 1) > x; --j)
    {
      *j = *(j - 1);
    }
    *j = x;
  }
}

void FillCSR(CSR& csr, int32_t rows, const IndexPairs& pairs)
{
  csr.Offsets.assign(static_cast<size_t>(rows) + 1, 0);
  for (const auto& p : pairs)
  {
    ++csr.Offsets[p.first + 1];
  }
  std::partial_sum(csr.Offsets.begin(), csr.Offsets.end(), csr.Offsets.begin());
  csr.Items.resize(pairs.size());
  std::vector<int32_t> cursor(csr.Offsets.begin(), csr.Offsets.end() - 1);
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
  const std::array<int64_t, 2>* labels, size_t count, int64_t exteriorLabel, std::string& error,
  const ParallelTasks& tasks)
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
  std::vector<std::array<int32_t, 2>> provisional(count);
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

  // Triangles around each vertex.
  {
    IndexPairs pairs;
    pairs.reserve(3 * count);
    for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        pairs.emplace_back(this->Triangles[t][k], t);
      }
    }
    FillCSR(this->VertexTriangles, this->NumberOfPoints, pairs);
  }
  // Two triangles on the same three vertices: found among the triangles of the lowest vertex.
  for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
  {
    std::array<int32_t, 3> a = this->Triangles[t];
    std::sort(a.begin(), a.end());
    const int32_t* end = this->VertexTriangles.End(a[0]);
    for (const int32_t* s = this->VertexTriangles.Begin(a[0]); s != end && *s < t; ++s)
    {
      std::array<int32_t, 3> b = this->Triangles[*s];
      std::sort(b.begin(), b.end());
      if (a == b)
      {
        error = "triangles " + std::to_string(*s) + " and " + std::to_string(t) +
          " have the same three points";
        return false;
      }
    }
  }
  // The rest from the triangles and their vertices' triangles, in independent parts.
  tasks({ [this] { this->BuildVertexCells(); }, [this] { this->BuildCellTriangles(); },
    [this] { this->BuildInterfaces(); }, [this] { this->BuildEdges(); } });
  return true;
}

void TissueTopology::BuildVertexCells()
{
  // Cells around each vertex: the distinct cells of its triangles, ascending (2-4 mostly).
  FillDistinctRows(this->VertexCells, this->NumberOfPoints,
    static_cast<int32_t>(this->Labels.size()), 2 * this->VertexTriangles.Items.size(),
    [this](int32_t v, const auto& add) {
      for (const int32_t* t = this->VertexTriangles.Begin(v); t != this->VertexTriangles.End(v);
           ++t)
      {
        add(this->TriangleCells[*t][0]);
        add(this->TriangleCells[*t][1]);
      }
    });
}

void TissueTopology::BuildCellTriangles()
{
  // Triangles bounding each cell, signed by the side they face.
  IndexPairs pairs;
  pairs.reserve(2 * static_cast<size_t>(this->NumberOfTriangles));
  for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
  {
    pairs.emplace_back(this->TriangleCells[t][0], t + 1);
    pairs.emplace_back(this->TriangleCells[t][1], -(t + 1));
  }
  FillCSR(this->CellTriangles, static_cast<int32_t>(this->Labels.size()), pairs);
}

void TissueTopology::BuildInterfaces()
{
  // Interfaces: the distinct cell pairs, sorted (FirstUse).
  const int32_t nc = static_cast<int32_t>(this->Labels.size());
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
}

void TissueTopology::BuildEdges()
{
  // Edges by their lower end: for vertex v, the triangles' edges (v, u) with u > v, sorted by
  // (u, triangle). Taken in vertex order this is the order of the sorted (min, max) end points,
  // with each edge's triangles ascending, as a global sort of all triangle edges would give, in a
  // few small sorts over neighbouring memory instead of one large one. Each triangle edge is one
  // key, u above the triangle and the slot, so that the sort compares single integers.
  constexpr int TriangleShift = 2, OtherShift = 33;
  static_assert(OtherShift - TriangleShift >= 31, "a triangle id needs 31 bits");
  this->TriangleEdges.resize(this->NumberOfTriangles);
  this->Edges.clear();
  this->Edges.reserve(3 * static_cast<size_t>(this->NumberOfTriangles) / 2 + 1);
  this->EdgeTriangles.Offsets.assign(1, 0);
  this->EdgeTriangles.Offsets.reserve(this->Edges.capacity() + 1);
  this->EdgeTriangles.Items.clear();
  this->EdgeTriangles.Items.reserve(3 * static_cast<size_t>(this->NumberOfTriangles));
  this->EdgeCellCount.clear();
  this->EdgeCellCount.reserve(this->Edges.capacity());
  // Closed cells (ClosedCells): on each edge, the cells of its triangles with how often each
  // runs the edge forward and backward as it faces outward. 2 = no edge of the cell seen yet.
  this->Closed.assign(this->Labels.size(), 2);
  std::vector<uint64_t> around;
  std::vector<int32_t> cells;
  std::vector<int32_t> countedFor(this->Labels.size(), -1);
  constexpr uint64_t Forward = 1, Backward = uint64_t(1) << 32;
  std::vector<uint64_t> uses(this->Labels.size(), 0);
  // Each triangle's three edges, as keys in the bucket of their lower end: a counting sort by
  // that end, in two passes over the triangles in order (gathering them from each vertex's
  // triangles would read every triangle three times, at scattered places, for half of it).
  const int32_t nv = this->NumberOfPoints;
  std::vector<int32_t> bucket(static_cast<size_t>(nv) + 1, 0);
  for (const auto& tri : this->Triangles)
  {
    for (int k = 0; k < 3; ++k)
    {
      ++bucket[std::min(tri[k], tri[k == 2 ? 0 : k + 1]) + 1];
    }
  }
  std::partial_sum(bucket.begin(), bucket.end(), bucket.begin());
  std::vector<uint64_t> keys(3 * static_cast<size_t>(this->NumberOfTriangles));
  {
    std::vector<int32_t> cursor(bucket.begin(), bucket.end() - 1);
    for (int32_t t = 0; t < this->NumberOfTriangles; ++t)
    {
      const auto& tri = this->Triangles[t];
      for (int k = 0; k < 3; ++k)
      {
        // The edge from corner k to the next one: slot k of the triangle.
        const int32_t a = tri[k], b = tri[k == 2 ? 0 : k + 1];
        keys[cursor[std::min(a, b)]++] = (static_cast<uint64_t>(std::max(a, b)) << OtherShift) |
          (static_cast<uint64_t>(t) << TriangleShift) | static_cast<uint64_t>(k);
      }
    }
  }
  for (int32_t v = 0; v < nv; ++v)
  {
    const uint64_t* around0 = keys.data() + bucket[v];
    const size_t count = static_cast<size_t>(bucket[v + 1] - bucket[v]);
    // Sorted by rank: a vertex has about 8 such half-edges, whose keys are distinct, and
    // counting the smaller keys of each runs without a comparison sort's mispredicted branches.
    around.resize(count);
    for (size_t i = 0; i < count; ++i)
    {
      const uint64_t key = around0[i];
      size_t rank = 0;
      for (size_t j = 0; j < count; ++j)
      {
        rank += around0[j] < key ? 1 : 0;
      }
      around[rank] = key;
    }
    const auto other = [](uint64_t key) { return static_cast<int32_t>(key >> OtherShift); };
    const auto triangleOf = [](uint64_t key) {
      return static_cast<int32_t>((key >> TriangleShift) & 0x7fffffffu);
    };
    // The edge (v, u), after its triangles.
    const auto endEdge = [&](int32_t u, uint8_t cellCount) {
      this->Edges.push_back({ v, u });
      this->EdgeTriangles.Offsets.push_back(static_cast<int32_t>(this->EdgeTriangles.Items.size()));
      this->EdgeCellCount.push_back(cellCount);
    };
    for (size_t i = 0; i < around.size();)
    {
      const int32_t e = static_cast<int32_t>(this->Edges.size());
      size_t j = i + 1;
      while (j < around.size() && other(around[j]) == other(around[i]))
      {
        ++j;
      }
      if (j - i == 2)
      {
        // Two triangles, as on most edges (inside a wall or an outer surface): their cells are
        // closed there when the second has the first's two cells, in the same roles and running
        // the edge the other way, or in swapped roles and running it the same way.
        const int32_t t0 = triangleOf(around[i]), t1 = triangleOf(around[i + 1]);
        const int slot0 = static_cast<int>(around[i] & 3u);
        const int slot1 = static_cast<int>(around[i + 1] & 3u);
        const std::array<int32_t, 2> c0 = this->TriangleCells[t0], c1 = this->TriangleCells[t1];
        const bool same = c0 == c1, swapped = c0[0] == c1[1] && c0[1] == c1[0];
        if (same || swapped)
        {
          this->TriangleEdges[t0][slot0] = e;
          this->TriangleEdges[t1][slot1] = e;
          this->EdgeTriangles.Items.push_back(t0);
          this->EdgeTriangles.Items.push_back(t1);
          const bool forward0 = this->Triangles[t0][slot0] == v;
          const bool forward1 = this->Triangles[t1][slot1] == v;
          const bool closedHere = same ? forward0 != forward1 : forward0 == forward1;
          for (const int32_t c : c0)
          {
            uint8_t& closed = this->Closed[c];
            closed = !closedHere ? 0 : (closed == 2 ? 1 : closed);
          }
          endEdge(other(around[i]), 2);
          i = j;
          continue;
        }
      }
      // Distinct cells around the edge, with how often each runs the edge forward (the low 32
      // bits of its count) and backward (the high ones): each cell keeps the last edge it was
      // counted for, so no search; written without branches.
      if (cells.size() < 2 * (j - i))
      {
        cells.resize(2 * (j - i));
      }
      size_t distinct = 0;
      for (size_t h = i; h < j; ++h)
      {
        const int32_t t = triangleOf(around[h]);
        const int slot = static_cast<int>(around[h] & 3u);
        this->TriangleEdges[t][slot] = e;
        this->EdgeTriangles.Items.push_back(t);
        // The triangle runs the edge forward (v first) or backward; cell 0 faces outward as
        // wound, cell 1 reversed.
        const bool forward = this->Triangles[t][slot] == v;
        for (int k = 0; k < 2; ++k)
        {
          const int32_t c = this->TriangleCells[t][k];
          const bool fresh = countedFor[c] != e;
          cells[distinct] = c;
          distinct += fresh ? 1 : 0;
          uses[c] = (fresh ? 0 : uses[c]) + ((k == 0) == forward ? Forward : Backward);
          countedFor[c] = e;
        }
      }
      for (size_t u = 0; u < distinct; ++u)
      {
        uint8_t& closed = this->Closed[cells[u]];
        closed = uses[cells[u]] != Forward + Backward ? 0 : (closed == 2 ? 1 : closed);
      }
      // More than 16 cells around one edge does not occur in a tissue; the count saturates there.
      endEdge(other(around[i]), static_cast<uint8_t>(std::min<size_t>(16, distinct)));
      i = j;
    }
  }

  for (uint8_t& closed : this->Closed)
  {
    closed = closed == 1 ? 1 : 0; // a cell without triangles is not closed
  }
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
