// SPDX-License-Identifier: BSD-3-Clause
#include "MeshOptimization.h"

#include "LineEnergy.h"
#include "TriangleBlock.h"
#include "TriangleSizeEnergy.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace tissuemesh
{
namespace
{
// Sums of per-vertex or per-triangle values: partial sums over fixed blocks, in parallel, then
// the blocks in order; the blocks do not depend on the threads, so neither does the result.
constexpr int64_t SumBlock = 8192;

template <typename Term>
double BlockedSum(int64_t n, const ParallelFor& parallelFor, const Term& term)
{
  const int64_t blocks = (n + SumBlock - 1) / SumBlock;
  std::vector<double> partial(blocks, 0.0);
  parallelFor(blocks, [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b)
    {
      double s = 0.0;
      for (int64_t i = b * SumBlock; i < std::min(n, (b + 1) * SumBlock); ++i)
      {
        s += term(i);
      }
      partial[b] = s;
    }
  });
  double s = 0.0;
  for (double p : partial)
  {
    s += p;
  }
  return s;
}

// Vertices whose field cells are prefetched together before any is sampled (SampleField).
constexpr int FieldBlock = 32;

// Triangles are taken in fixed chunks of this many (a multiple of TriangleBlock::Size), each
// with its own partial sums, added in chunk order: the sums do not depend on the threads.
constexpr int64_t TriangleChunk = 2048;

// The number of chunks of `nt` triangles, and the end of chunk c.
inline int64_t TriangleChunks(int64_t nt)
{
  return (nt + TriangleChunk - 1) / TriangleChunk;
}
inline int64_t ChunkEnd(int64_t c, int64_t nt)
{
  return std::min(nt, (c + 1) * TriangleChunk);
}

inline Vec3 Point(const double* points, int32_t v)
{
  return Vec3::From(points + 3 * static_cast<int64_t>(v));
}
} // namespace

double MeanEdgeLength(const TissueTopology& topology, const double* points, size_t count)
{
  if (topology.Edges.empty() || count != 3 * static_cast<size_t>(topology.NumberOfPoints))
  {
    return 0.0;
  }
  double sum = 0.0;
  for (const auto& e : topology.Edges)
  {
    sum += Norm(Point(points, e[0]) - Point(points, e[1]));
  }
  return sum / static_cast<double>(topology.Edges.size());
}

bool MeshOptimizer::Setup(const TissueTopology& topology, const double* points, size_t count,
  const LabelGradientField* field, const OptimizerSettings& settings,
  const std::vector<double>& cellVolumeTargets, std::string& error)
{
  this->TrianglesAtPoints = false;
  this->AreasAtPoints = false;
  this->ChunkSumsBuilt = false;
  if (count != 3 * static_cast<size_t>(topology.NumberOfPoints))
  {
    error = "the point array does not match the topology";
    return false;
  }
  for (size_t i = 0; i < count; ++i)
  {
    if (!std::isfinite(points[i]))
    {
      error = "point " + std::to_string(i / 3) + " has a non-finite coordinate";
      return false;
    }
  }
  this->Topology = &topology;
  this->Field = (field != nullptr && field->IsSet()) ? field : nullptr;
  this->Settings = settings;
  // Documented clamping of the settings: no negative weight, step or iteration count.
  for (double* w : { &this->Settings.GradientWeight, &this->Settings.PlanarityWeight,
         &this->Settings.LineWeight, &this->Settings.QualityWeight, &this->Settings.SizeWeight,
         &this->Settings.MaximumStep })
  {
    if (!(*w >= 0.0)) // also NaN
    {
      *w = 0.0;
    }
  }
  this->Settings.Iterations = std::max(0, this->Settings.Iterations);
  const double fraction = this->Settings.VolumeConstraint;
  this->Settings.VolumeConstraint = fraction > 0.0 ? std::min(1.0, fraction) : 0.0; // NaN: 0
  this->Points.assign(points, points + count);
  this->NewPoints.assign(points, points + count);

  const size_t nt = topology.NumberOfTriangles;
  const size_t nv = topology.NumberOfPoints;
  this->TriNormal.assign(3 * nt, 0.0);
  this->TriArea.assign(nt, 0.0);
  this->TriVolume.assign(nt, 0.0);
  this->CellVolume.assign(topology.Labels.size(), 0.0);
  this->FailedVolumeCorrections = 0;
  this->VolumeSteps = 0;
  for (int a = 0; a < 3; ++a)
  {
    // Tetrahedra against a point of the mesh keep the round-off of the volumes small.
    this->VolumeOrigin[a] = nv > 0 ? points[a] : 0.0;
  }
  this->CornerIndex.assign(nv, -1);
  this->SlideEnds.assign(nv, { { -1, -1 } });
  this->CornerTargets.clear();
  this->NumberOfMatched = 0;
  // Border vertices (KeepImageBorder): exterior vertices on or beyond a face of the image box.
  // The face is told apart by axis only: a box face low and high on the same axis would need an
  // image at most 1.2 voxels thick.
  this->BorderAxes.assign(nv, 0);
  if (this->Field != nullptr && this->Settings.KeepImageBorder)
  {
    for (int a = 0; a < 3; ++a)
    {
      const double u0 = this->Field->Coordinate(-0.5, a);
      const double u1 = this->Field->Coordinate(this->Field->Dimension(a) - 0.5, a);
      this->BoxLow[a] = std::min(u0, u1);
      this->BoxHigh[a] = std::max(u0, u1);
    }
    for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
    {
      if (!topology.TouchesExterior(v))
      {
        continue;
      }
      const Vec3 p = Point(points, v);
      uint8_t axes = ClampToBox;
      for (int a = 0; a < 3; ++a)
      {
        const double u = this->Field->IndexCoordinate(p, a);
        const double hi = this->Field->Dimension(a) - 1;
        if (u <= BorderTolerance || u >= hi - BorderTolerance)
        {
          axes |= static_cast<uint8_t>(1u << a);
        }
      }
      this->BorderAxes[v] = axes;
    }
  }
  else if (this->Settings.KeepImageBorder && nv > 0)
  {
    // Without an image, its box is unknown: the exterior vertices stay within the input mesh's
    // bounding box, which the mesher took from the image.
    for (int a = 0; a < 3; ++a)
    {
      this->BoxLow[a] = this->BoxHigh[a] = points[a];
    }
    for (size_t v = 0; v < nv; ++v)
    {
      for (int a = 0; a < 3; ++a)
      {
        this->BoxLow[a] = std::min(this->BoxLow[a], points[3 * v + a]);
        this->BoxHigh[a] = std::max(this->BoxHigh[a], points[3 * v + a]);
      }
    }
    for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
    {
      this->BorderAxes[v] = topology.TouchesExterior(v) ? ClampToBox : 0;
    }
  }
  this->ListClampedVertices();
  // Three independent parts: the input triangles and the planes; the work arrays and each
  // vertex's other adjacency; the volume constraint.
  this->Tasks({ [this] {
                 this->BuildCornerRows();
                 // The input triangles are the reference of the safeguard, of the defect
                 // counts and of the outer-surface patches (BuildPlaneGroups).
                 this->InitialMeanArea = this->TriangleTerms(this->Points.data(), true);
                 this->TrianglesAtPoints = true; // the first evaluation uses them
                 this->InitialNormal = this->TriNormal;
                 this->InitialArea = this->TriArea;
                 this->BuildSurfaceCorners();
                 this->BuildPlaneAdjacency();
                 this->BuildPlaneSums();
               },
    [this, nt, nv] {
      this->TriBad.assign(nt, 0);
      this->Grad.assign(3 * nv, 0.0);
      this->VertexEnergyG.assign(nv, 0.0);
      this->VertexEnergyP.assign(nv, 0.0);
      this->VertexEnergyL.assign(nv, 0.0);
      this->Rejected.assign(nv, 0);
      this->Windows.Reset(this->Field != nullptr ? static_cast<int64_t>(nv) : 0);
      this->StepLength.assign(nv, this->Settings.MaximumStep);
      this->PreviousGradient.assign(3 * nv, 0.0);
      this->BuildVertexAdjacency();
    },
    [this, &topology, &cellVolumeTargets] {
      this->Volumes.SetTargets(topology, cellVolumeTargets, this->For);
    } });
  this->ChunkSumsBuilt = true;
  return true;
}

// Plane groups: each wall between two cells is one group; the outer surface of a cell (its
// interface with the exterior), and a closed wall (around a cell that another encloses), is
// split where it folds, into patches grown across edges from a
// seed triangle, each taking the neighbours whose normal lies within CreaseAngle of the patch's
// mean normal so far. Against the mean, not the neighbour: the mesher rounds a fold with
// triangles that turn a little at each edge, and a test between neighbours joined the two sides
// through them. A cell cut flat by the end of the segmentation has a dome face and a base face at
// about 90 degrees: one plane through both lay between them and pulled the vertices of both off
// the tissue (fins along the rim, 5-9 voxels out on the bundled sample). The planes are then
// numbered in the order of their first triangle, so the grouping does not depend on threads, and
// the planes come in the order of the triangles and vertices, which is spatial (MortonOrder):
// each thread of the triangle pass fits, and each of the vertex pass reads, planes of its own
// part of the array (see ChunkGroupSums.h for why that matters).
void MeshOptimizer::BuildPlaneGroups()
{
  const TissueTopology& topo = *this->Topology;
  const int32_t nt = topo.NumberOfTriangles;
  auto normal = [this](int32_t t) {
    return Vec3::From(this->InitialNormal.data() + 3 * static_cast<int64_t>(t));
  };
  // From the interface's own cells, read in order, rather than from one of its triangles.
  auto exterior = [&](int32_t i) {
    const auto& cells = topo.Interfaces[i];
    return cells[0] == topo.Exterior || cells[1] == topo.Exterior;
  };
  const int32_t ni = static_cast<int32_t>(topo.Interfaces.size());
  // The triangles of each interface, in triangle order.
  IndexPairs pairs;
  pairs.reserve(nt);
  for (int32_t t = 0; t < nt; ++t)
  {
    pairs.emplace_back(topo.TriangleInterface[t], t);
  }
  CSR byInterface;
  FillCSR(byInterface, ni, pairs);
  // A wall with no junction line on it is closed: the whole surface of a cell that another
  // encloses. Its normals point every way, so one plane through it would be a plane through
  // the enclosed cell, and would flatten it; it is split at creases like an outer surface.
  auto closedWall = [&](int32_t i) {
    for (const int32_t* t = byInterface.Begin(i); t != byInterface.End(i); ++t)
    {
      for (int32_t e : topo.TriangleEdges[*t])
      {
        if (topo.IsJunctionEdge(e))
        {
          return false;
        }
      }
    }
    return true;
  };
  this->TrianglePlane.assign(nt, -1);
  this->PlaneInterface.clear();
  const double cosine = std::cos(CreaseAngle * 3.14159265358979323846 / 180.0);
  std::vector<int32_t> queue;
  for (int32_t i = 0; i < ni; ++i)
  {
    if (byInterface.Size(i) == 0)
    {
      continue;
    }
    if (!exterior(i) && !closedWall(i))
    {
      // A wall between two cells: one plane.
      for (const int32_t* t = byInterface.Begin(i); t != byInterface.End(i); ++t)
      {
        this->TrianglePlane[*t] = static_cast<int32_t>(this->PlaneInterface.size());
      }
      this->PlaneInterface.push_back(i);
      continue;
    }
    // An outer surface: patches grown from their first triangle across edges, taking a
    // neighbour whose normal is within CreaseAngle of the patch's mean normal so far.
    for (const int32_t* it = byInterface.Begin(i); it != byInterface.End(i); ++it)
    {
      const int32_t seed = *it;
      if (this->TrianglePlane[seed] >= 0)
      {
        continue;
      }
      const int32_t plane = static_cast<int32_t>(this->PlaneInterface.size());
      this->PlaneInterface.push_back(i);
      this->TrianglePlane[seed] = plane;
      Vec3 sum = normal(seed);
      double length = Norm(sum); // of sum, updated with it
      queue.assign(1, seed);
      for (size_t q = 0; q < queue.size(); ++q)
      {
        for (int32_t e : topo.TriangleEdges[queue[q]])
        {
          for (const int32_t* t = topo.EdgeTriangles.Begin(e); t != topo.EdgeTriangles.End(e); ++t)
          {
            if (this->TrianglePlane[*t] < 0 && topo.TriangleInterface[*t] == i && length > 0.0 &&
              Dot(normal(*t), sum) >= cosine * length)
            {
              this->TrianglePlane[*t] = plane;
              sum += normal(*t);
              length = Norm(sum);
              queue.push_back(*t);
            }
          }
        }
      }
    }
  }
  // Renumbered in the order of their first triangle.
  const int32_t planes = static_cast<int32_t>(this->PlaneInterface.size());
  std::vector<int32_t> renumbered(planes, -1);
  std::vector<int32_t> planeInterface(planes);
  int32_t next = 0;
  for (int32_t& p : this->TrianglePlane)
  {
    if (renumbered[p] < 0)
    {
      planeInterface[next] = this->PlaneInterface[p];
      renumbered[p] = next++;
    }
    p = renumbered[p];
  }
  this->PlaneInterface.swap(planeInterface);
}

// The planes' fitted triangles (PlaneSide) and each vertex's planes.
void MeshOptimizer::BuildPlaneAdjacency()
{
  const TissueTopology& topo = *this->Topology;
  const int32_t nv = topo.NumberOfPoints;

  // Triangles of each plane's fit: those off its contour (no vertex on a junction
  // line). Near a junction the mesh rounds the corner between walls, and the barycentres and
  // normals of the many small triangles there tilt and shift the plane: fitted to all triangles,
  // the planes of the flat walls of a Voronoi tissue lay 0.36 voxel from the true walls on average
  // after planarity alone, against 0.16 fitted off the contour. An interface without such
  // triangles (narrow, or all contour) keeps all of them.
  this->BuildPlaneGroups();
  const int32_t ni = static_cast<int32_t>(this->PlaneInterface.size());
  std::vector<uint8_t> hasInner(ni, 0);
  std::vector<uint8_t> inner(topo.NumberOfTriangles, 0);
  std::vector<uint8_t> onBox(topo.NumberOfTriangles, 0);
  for (int32_t t = 0; t < topo.NumberOfTriangles; ++t)
  {
    // Triangles on the image box are not part of the tissue surface: not in its mean plane.
    const auto& tri = topo.Triangles[t];
    const uint8_t common =
      this->BorderAxes[tri[0]] & this->BorderAxes[tri[1]] & this->BorderAxes[tri[2]] & 7u;
    const auto& cells = topo.TriangleCells[t];
    onBox[t] = common != 0 && (cells[0] == topo.Exterior || cells[1] == topo.Exterior);
    inner[t] = topo.CellCount(tri[0]) <= 2 && topo.CellCount(tri[1]) <= 2 &&
      topo.CellCount(tri[2]) <= 2;
    if (inner[t] && !onBox[t])
    {
      hasInner[this->TrianglePlane[t]] = 1;
    }
  }
  // Each triangle's side of its plane (PlaneSums): fitted to it or not, and which way round its
  // cells are.
  static_assert(PlaneSideFitted == 1 && PlaneSideFlipped == 2,
    "AddToPlaneSums reads the side's bits as weights");
  this->PlaneSide.resize(topo.NumberOfTriangles);
  this->PlaneFitCount.assign(ni, 0);
  for (int32_t t = 0; t < topo.NumberOfTriangles; ++t)
  {
    const int32_t i = this->TrianglePlane[t];
    const bool fitted = !onBox[t] && (inner[t] || !hasInner[i]);
    const bool flipped = topo.TriangleCells[t][0] != topo.Interfaces[this->PlaneInterface[i]][0];
    this->PlaneSide[t] =
      static_cast<uint8_t>((fitted ? PlaneSideFitted : 0) | (flipped ? PlaneSideFlipped : 0));
    this->PlaneFitCount[i] += fitted ? 1 : 0;
  }

  // Planes of each vertex: those of its triangles, sorted and unique. A vertex held on a box
  // face (KeepImageBorder) lies on the box's closure, not on the cell's outer surface: the plane
  // of that surface would pull it along the face towards where the plane cuts it, tens of voxels
  // away, so it feels the planes of its walls only.
  // A vertex has a few planes (2-4 mostly).
  FillDistinctRows(this->VertexInterfaces, nv, ni, topo.VertexTriangles.Items.size(),
    [&](int32_t v, const auto& add) {
      const bool onBoxFace = (this->BorderAxes[v] & 7u) != 0;
      for (const int32_t* t = topo.VertexTriangles.Begin(v); t != topo.VertexTriangles.End(v);
           ++t)
      {
        const auto& cells = topo.TriangleCells[*t];
        if (!onBoxFace || (cells[0] != topo.Exterior && cells[1] != topo.Exterior))
        {
          add(this->TrianglePlane[*t]);
        }
      }
    });
}

// The planes' sums per chunk of triangles (PlaneSums) and each cell's planes.
void MeshOptimizer::BuildPlaneSums()
{
  const TissueTopology& topo = *this->Topology;
  const int32_t planes = static_cast<int32_t>(this->PlaneInterface.size());
  this->PlaneSums.Build(topo.NumberOfTriangles, TriangleChunk, planes,
    [this](int64_t t) { return this->TrianglePlane[t]; });
  this->PlaneVolume.assign(planes, 0.0);
  IndexPairs pairs;
  pairs.reserve(2 * static_cast<size_t>(planes));
  for (int32_t p = 0; p < planes; ++p)
  {
    const auto& cells = topo.Interfaces[this->PlaneInterface[p]];
    pairs.emplace_back(cells[0], p + 1);
    pairs.emplace_back(cells[1], -(p + 1));
  }
  FillCSR(this->CellPlanes, static_cast<int32_t>(topo.Labels.size()), pairs);
}

// Each vertex's junction neighbours and its place in each of its triangles.
void MeshOptimizer::BuildVertexAdjacency()
{
  const TissueTopology& topo = *this->Topology;
  const int32_t nv = topo.NumberOfPoints;
  // Junction neighbours: the other end of each junction edge, sorted by vertex id.
  IndexPairs pairs;
  for (size_t e = 0; e < topo.Edges.size(); ++e)
  {
    // An edge on the image box (both ends held on a common box face) borders the box's
    // artificial exterior: the trace of a cut wall, not a junction line of the tissue.
    const bool onBox =
      (this->BorderAxes[topo.Edges[e][0]] & this->BorderAxes[topo.Edges[e][1]] & 7u) != 0;
    if (topo.IsJunctionEdge(static_cast<int32_t>(e)) && !onBox)
    {
      pairs.emplace_back(topo.Edges[e][0], topo.Edges[e][1]);
      pairs.emplace_back(topo.Edges[e][1], topo.Edges[e][0]);
    }
  }
  // Rows come out sorted: edges are sorted by (min, max) end point and FillCSR keeps the order.
  FillCSR(this->JunctionNeighbors, nv, pairs);
}

// The row of TriangleForce that each triangle corner adds its regularity gradient to: its
// vertex's own row when all the vertex's triangles lie in one chunk (TriangleChunk), else a row
// per chunk of its triangles, summed into the vertex's row in chunk order after the pass. Each row
// is then written by the one chunk, on one thread, and every vertex sums its triangles in the
// same order whatever the threads. Filled in triangle order: from each vertex's triangles, every
// triangle was read three times at scattered places to find the vertex's corner. A vertex has
// rows only for the chunks that hold its triangles: when the triangles are not sorted by vertex
// (the filter sorts them, a caller of MeshOptimizer may not), they can span many chunks.
void MeshOptimizer::BuildCornerRows()
{
  const TissueTopology& topo = *this->Topology;
  const int32_t nv = topo.NumberOfPoints;
  const int32_t nt = topo.NumberOfTriangles;
  const CSR& vt = topo.VertexTriangles;
  // Per vertex, the number of chunks its triangles (ascending) lie in: a vertex in several gets
  // a row for each, after the vertices' own rows.
  this->SplitVertex.clear();
  this->SplitRows.assign(1, nv);
  // Per vertex, its row to come: its own row v, or the first of its rows; it moves on by one at
  // each chunk of its triangles (below), so the current row is one before it.
  std::vector<int32_t> nextRow(nv);
  int32_t rows = nv;
  for (int32_t v = 0; v < nv; ++v)
  {
    int32_t chunks = 0;
    int64_t chunk = -1;
    for (const int32_t* t = vt.Begin(v); t != vt.End(v); ++t)
    {
      chunks += *t / TriangleChunk != chunk ? 1 : 0;
      chunk = *t / TriangleChunk;
    }
    nextRow[v] = v;
    if (chunks > 1)
    {
      nextRow[v] = rows;
      rows += chunks;
      this->SplitVertex.push_back(v);
      this->SplitRows.push_back(rows);
    }
  }
  // Each corner's row, in triangle order, without branches: a vertex with its own row moves on
  // once, at its only chunk.
  this->CornerRow.resize(3 * static_cast<size_t>(nt));
  std::vector<int32_t> lastChunk(nv, -1);
  for (int32_t t = 0; t < nt; ++t)
  {
    const int32_t c = static_cast<int32_t>(t / TriangleChunk);
    for (int k = 0; k < 3; ++k)
    {
      const int32_t v = topo.Triangles[t][k];
      nextRow[v] += lastChunk[v] != c ? 1 : 0;
      lastChunk[v] = c;
      this->CornerRow[3 * static_cast<int64_t>(t) + k] = nextRow[v] - 1;
    }
  }
  this->TriangleForce.assign(3 * static_cast<size_t>(rows), 0.0);
}

int64_t MeshOptimizer::SetCellVolumeTargets(const std::vector<double>& volumes)
{
  return this->Volumes.SetTargets(*this->Topology, volumes);
}

void MeshOptimizer::SetCornerTargets(const std::vector<CornerMatch>& matches)
{
  std::fill(this->CornerIndex.begin(), this->CornerIndex.end(), -1);
  this->VolumeSteps = 0; // the volume correction's holds change: a fresh J at the next step
  this->CornerTargets.clear();
  this->NumberOfMatched = 0;
  for (const CornerMatch& m : matches)
  {
    if (m.Vertex < 0 || m.Vertex >= this->Topology->NumberOfPoints ||
      this->CornerIndex[m.Vertex] >= 0 || !std::isfinite(m.Target[0]) ||
      !std::isfinite(m.Target[1]) || !std::isfinite(m.Target[2]))
    {
      continue;
    }
    this->CornerIndex[m.Vertex] = static_cast<int32_t>(this->CornerTargets.size() / 3);
    this->CornerTargets.insert(this->CornerTargets.end(), m.Target, m.Target + 3);
    ++this->NumberOfMatched;
  }
  this->ListClampedVertices();
}

void MeshOptimizer::SetSlidingVertices(const std::vector<int32_t>& vertices)
{
  this->VolumeSteps = 0; // the volume correction's holds change
  for (int32_t v : vertices)
  {
    if (v < 0 || v >= this->Topology->NumberOfPoints || this->CornerIndex[v] >= 0 ||
      this->JunctionNeighbors.Size(v) != 2)
    {
      continue;
    }
    this->SlideEnds[v] = { { this->JunctionNeighbors.Begin(v)[0], this->JunctionNeighbors.Begin(v)[1] } };
  }
}

namespace
{
// The corners of triangles [t0, t0 + count) into `block`; lanes past the end repeat the first
// triangle (finite, their output unused).
void LoadTriangleBlock(const TissueTopology& topo, int64_t t0, int count, const double* points,
  TriangleBlock& block)
{
  for (int l = 0; l < TriangleBlock::Size; ++l)
  {
    const auto& tri = topo.Triangles[t0 + (l < count ? l : 0)];
    for (int k = 0; k < 3; ++k)
    {
      const double* p = points + 3 * static_cast<int64_t>(tri[k]);
      block.Corner[3 * k][l] = p[0];
      block.Corner[3 * k + 1][l] = p[1];
      block.Corner[3 * k + 2][l] = p[2];
    }
  }
}

// body(chunk, t0, count, block) for the triangles in blocks of TriangleBlock::Size, each
// block's corners loaded from `points` (LoadTriangleBlock); the chunks of TriangleChunk
// triangles in parallel, the blocks of a chunk in order.
template <typename Body>
void ForEachTriangleBlock(const TissueTopology& topo, const double* points,
  const ParallelFor& parallelFor, const Body& body)
{
  constexpr int64_t n = TriangleBlock::Size;
  const int64_t nt = topo.NumberOfTriangles;
  parallelFor(TriangleChunks(nt), [&](int64_t begin, int64_t end) {
    TriangleBlock block;
    for (int64_t c = begin; c < end; ++c)
    {
      for (int64_t t0 = c * TriangleChunk; t0 < ChunkEnd(c, nt); t0 += n)
      {
        const int count = static_cast<int>(std::min<int64_t>(n, nt - t0));
        LoadTriangleBlock(topo, t0, count, points, block);
        body(c, t0, count, block);
      }
    }
  });
}

// Adds a triangle (lane l of `block`, whose corners it reads) into its plane's sums of its chunk
// (`sums`, MeshOptimizer::PlaneSums): when it is fitted to the plane, its unit normal and its
// barycentre (else zeros); and its volume, negated when its first cell is its interface's
// second (`side`, MeshOptimizer::PlaneSide).
inline void AddToPlaneSums(double* sums, uint8_t side, const TriangleBlock& block, int l,
  const double normal[3], double volume)
{
  constexpr double third = 1.0 / 3.0;
  // Weights instead of selects: the module is built with trapping math, under which a select
  // of a computed value compiles to a branch, and whether a triangle is fitted is not
  // predictable. Times 1 is exact, times 0 adds a zero.
  const double fitted = static_cast<double>(side & 1u);
  const double sign = 1.0 - static_cast<double>(side & 2u);
  const double add[8] = { normal[0] * fitted, normal[1] * fitted, normal[2] * fitted,
    volume * sign, (block.Corner[0][l] + block.Corner[3][l] + block.Corner[6][l]) * third * fitted,
    (block.Corner[1][l] + block.Corner[4][l] + block.Corner[7][l]) * third * fitted,
    (block.Corner[2][l] + block.Corner[5][l] + block.Corner[8][l]) * third * fitted, 0.0 };
  for (int k = 0; k < 8; ++k)
  {
    sums[k] += add[k];
  }
}
} // namespace

// The area of every triangle at `points` into TriArea, and their sums per chunk into ChunkAreas;
// with `testFoldOvers`, also the fold-over guard's test of each triangle (IsBad's test of the
// triangle itself, the same operations; its surface corners CancelFoldOvers tests next) into
// TriBad and ChunkBad. The guard runs on the positions that the next evaluation
// starts from, so this is also that evaluation's area pass: its corner loads, which bound both
// passes, are shared (CancelFoldOvers).
void MeshOptimizer::TriangleAreas(const double* points, bool testFoldOvers)
{
  const TissueTopology& topo = *this->Topology;
  const int64_t chunks = TriangleChunks(topo.NumberOfTriangles);
  this->ChunkAreas.assign(chunks, 0.0);
  if (testFoldOvers)
  {
    this->ChunkBad.assign(chunks, 0);
  }
  ForEachTriangleBlock(topo, points, this->For,
    [&](int64_t c, int64_t t0, int count, TriangleBlock& block) {
      ComputeTriangleBlockAreas(block);
      std::copy(block.Area, block.Area + count, this->TriArea.data() + t0);
      double sum = this->ChunkAreas[c];
      for (int l = 0; l < count; ++l)
      {
        sum += block.Area[l];
      }
      this->ChunkAreas[c] = sum;
      if (testFoldOvers)
      {
        uint8_t any = 0;
        for (int l = 0; l < count; ++l)
        {
          const double* n0 = this->InitialNormal.data() + 3 * (t0 + l);
          const double dot =
            block.Normal[0][l] * n0[0] + block.Normal[1][l] * n0[1] + block.Normal[2][l] * n0[2];
          const uint8_t bad = !(0.5 * dot >= 0.01 * this->InitialArea[t0 + l]) ? 1 : 0;
          this->TriBad[t0 + l] = bad;
          any |= bad;
        }
        // Written only when set: the chunks' flags share a cache line, and a store into it from
        // every block made the two threads' caches pass that line to and fro.
        if (any)
        {
          this->ChunkBad[c] = 1;
        }
      }
    });
}

// Per triangle: unit normal, area, volume, in blocks for the vectorised kernel (TriangleBlock.h);
// per vertex, the sum of its triangles' regularity gradients, 1/3 (wQ dE_qual + wS 2 (A - mean A)
// dA), added into TriangleForce as each block is computed (BuildCornerRows); and the sums of the
// quality and size energies. The mean area comes first, from the areas alone (TriangleAreas,
// which the fold-over guard of the step before ran already), so that each triangle's gradient is
// whole when it is added. Adding it at once, instead of storing 9 doubles per triangle for the
// vertices to gather, saves both the stores and the gather's scattered reads. The energies are
// summed per chunk (TriangleChunk) rather than stored per triangle: the pass is limited by what
// it writes.
double MeshOptimizer::TriangleTerms(const double* points, bool store)
{
  const TissueTopology& topo = *this->Topology;
  const double wq3 = this->Settings.QualityWeight / 3.0;
  const double ws3 = this->Settings.SizeWeight / 3.0;
  const int64_t nt = topo.NumberOfTriangles;
  const int64_t chunks = TriangleChunks(nt);
  if (!this->AreasAtPoints)
  {
    this->TriangleAreas(points, false);
  }
  double totalArea = 0.0;
  for (int64_t c = 0; c < chunks; ++c)
  {
    totalArea += this->ChunkAreas[c];
  }
  const double meanArea = nt > 0 ? totalArea / nt : 0.0;
  this->ChunkSums.assign(2 * chunks, 0.0);
  double* qualitySums = this->ChunkSums.data();
  double* sizeSums = qualitySums + chunks;
  // Zeroed in parallel: each thread then finds the rows of its own vertices in its own cache.
  double* force = this->TriangleForce.data();
  this->For(static_cast<int64_t>(this->TriangleForce.size()), [force](int64_t begin, int64_t end) {
    std::fill(force + begin, force + end, 0.0);
  });
  // The planes' sums (normals, barycentres, volumes) are taken here, from the results in hand,
  // once the set-up has built them; before that (the set-up's own pass) the volumes and normals
  // are stored for SumStoredTriangles. The normals are stored otherwise only when asked for (the
  // volume constraint's Jacobian reads them at its refreshes): fewer stores, and the pass is
  // bound by its stores.
  const bool sums = this->ChunkSumsBuilt;
  const bool normals = store || !sums;
  ForEachTriangleBlock(topo, points, this->For,
    [&](int64_t c, int64_t t0, int count, TriangleBlock& block) {
      if (sums && t0 == c * TriangleChunk)
      {
        this->PlaneSums.ClearChunk(c);
      }
      for (int l = 0; l < TriangleBlock::Size; ++l)
      {
        block.Area[l] = this->TriArea[t0 + (l < count ? l : 0)]; // as the corners' lanes
      }
      ComputeTriangleBlock(block, wq3, ws3, meanArea, this->VolumeOrigin);
      double quality = qualitySums[c], size = sizeSums[c];
      for (int l = 0; l < count; ++l)
      {
        const int64_t t = t0 + l;
        double unused;
        quality += block.EnergyQ[l];
        size += TriangleSizeEnergy(block.Area[l], meanArea, unused);
        if (!sums)
        {
          this->TriVolume[t] = block.Volume[l];
        }
        if (normals)
        {
          for (int j = 0; j < 3; ++j)
          {
            this->TriNormal[3 * t + j] = block.Normal[j][l];
          }
        }
        if (sums)
        {
          const double normal[3] = { block.Normal[0][l], block.Normal[1][l], block.Normal[2][l] };
          AddToPlaneSums(this->PlaneSums.ItemValues(t), this->PlaneSide[t], block, l, normal,
            block.Volume[l]);
        }
        for (int k = 0; k < 3; ++k)
        {
          double* f =
            this->TriangleForce.data() + 3 * static_cast<int64_t>(this->CornerRow[3 * t + k]);
          f[0] += block.Regularity[3 * k][l];
          f[1] += block.Regularity[3 * k + 1][l];
          f[2] += block.Regularity[3 * k + 2][l];
        }
      }
      qualitySums[c] = quality;
      sizeSums[c] = size;
    });
  // The vertices whose triangles lie in several chunks: their rows, in chunk order.
  const int32_t split = static_cast<int32_t>(this->SplitVertex.size());
  this->For(split, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i)
    {
      double* f = this->TriangleForce.data() + 3 * static_cast<int64_t>(this->SplitVertex[i]);
      for (int32_t r = this->SplitRows[i]; r < this->SplitRows[i + 1]; ++r)
      {
        const double* g = this->TriangleForce.data() + 3 * static_cast<int64_t>(r);
        f[0] += g[0];
        f[1] += g[1];
        f[2] += g[2];
      }
    }
  });
  this->QualitySum = 0.0;
  this->SizeSum = 0.0;
  for (int64_t c = 0; c < chunks; ++c)
  {
    this->QualitySum += qualitySums[c];
    this->SizeSum += sizeSums[c];
  }
  return meanArea;
}

// The image term of every vertex: its energy in VertexEnergyG, its weighted gradient in Grad.
// A loop of its own: the field is far larger than the caches, and a short loop body lets the
// processor keep many of its scattered reads in flight (with the sampling inside the vertex
// gather, the image term took two thirds of the gather).
void MeshOptimizer::SampleField(const double* points)
{
  const TissueTopology& topo = *this->Topology;
  if (this->Field == nullptr)
  {
    std::fill(this->Grad.begin(), this->Grad.end(), 0.0);
    std::fill(this->VertexEnergyG.begin(), this->VertexEnergyG.end(), 0.0);
    return;
  }
  const LabelGradientField& field = *this->Field;
  const double w = this->Settings.GradientWeight;
  this->For(topo.NumberOfPoints, [&](int64_t begin, int64_t end) {
    LabelGradientField::Location where[FieldBlock];
    for (int64_t b0 = begin; b0 < end; b0 += FieldBlock)
    {
      const int n = static_cast<int>(std::min<int64_t>(FieldBlock, end - b0));
      for (int j = 0; j < n; ++j)
      {
        where[j] = field.Locate(Point(points, static_cast<int32_t>(b0 + j)));
        field.Prefetch(where[j], this->Windows, b0 + j);
      }
      for (int j = 0; j < n; ++j)
      {
        const int64_t vi = b0 + j;
        Vec3 g;
        double e = 0.0;
        if (topo.VertexTriangles.Size(static_cast<int32_t>(vi)) > 0)
        {
          e = GradientEnergy(field, where[j], g, this->Windows, vi);
          g *= w;
        }
        g.To(this->Grad.data() + 3 * vi);
        this->VertexEnergyG[vi] = e;
      }
    }
  });
}

// The chunks' sums from the triangles the set-up computed (TriNormal, TriVolume), for the first
// evaluation, which does not redo them: the same values added in the same order as
// TriangleTerms adds them.
void MeshOptimizer::SumStoredTriangles(const double* points)
{
  ForEachTriangleBlock(*this->Topology, points, this->For,
    [&](int64_t c, int64_t t0, int count, TriangleBlock& block) {
      if (t0 == c * TriangleChunk)
      {
        this->PlaneSums.ClearChunk(c);
      }
      for (int l = 0; l < count; ++l)
      {
        const int64_t t = t0 + l;
        AddToPlaneSums(this->PlaneSums.ItemValues(t), this->PlaneSide[t], block, l,
          this->TriNormal.data() + 3 * t, this->TriVolume[t]);
      }
    });
}

// The planes of this evaluation and the cells' volumes, from the chunks' sums (each plane's and
// cell's chunks added in order: the same bits for any number of threads).
double MeshOptimizer::FitPlanesAndSumVolumes()
{
  const int32_t planes = static_cast<int32_t>(this->PlaneInterface.size());
  this->Planes.resize(planes);
  this->For(planes, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p)
    {
      double sum[8];
      this->PlaneSums.SumGroup(static_cast<int32_t>(p), sum);
      this->Planes[p] = PlaneFromSums(
        Vec3(sum[0], sum[1], sum[2]), Vec3(sum[4], sum[5], sum[6]), this->PlaneFitCount[p]);
      this->PlaneVolume[p] = sum[3];
    }
  });
  if (this->Volumes.NumberOfConstrainedCells() == 0)
  {
    return 0.0;
  }
  this->For(static_cast<int64_t>(this->CellVolume.size()), [&](int64_t begin, int64_t end) {
    for (int64_t c = begin; c < end; ++c)
    {
      double volume = 0.0;
      const int32_t cell = static_cast<int32_t>(c);
      for (const int32_t* p = this->CellPlanes.Begin(cell); p != this->CellPlanes.End(cell); ++p)
      {
        volume += *p > 0 ? this->PlaneVolume[*p - 1] : -this->PlaneVolume[-*p - 1];
      }
      this->CellVolume[c] = volume;
    }
  });
  return this->Volumes.MeanRelativeError(this->CellVolume);
}

// Per vertex of [begin, end): every term but the image's (already in Grad, SampleField) from its
// own adjacency, and its triangles' sum (TriangleTerms), into Grad and the energies' arrays.
void MeshOptimizer::VertexTerms(int64_t begin, int64_t end, const double* points)
{
  const OptimizerSettings& s = this->Settings;
  for (int64_t vi = begin; vi < end; ++vi)
  {
    const int32_t v = static_cast<int32_t>(vi);
    const Vec3 p = Point(points, v);
    // The image term is in Grad already (SampleField).
    Vec3 g = Vec3::From(this->Grad.data() + 3 * vi), gt;
    double ep = 0.0;
    for (const int32_t* i = this->VertexInterfaces.Begin(v); i != this->VertexInterfaces.End(v);
         ++i)
    {
      ep += PlaneEnergy(p, this->Planes[*i], gt);
      g += gt * s.PlanarityWeight;
    }
    const double el = LineEnergy(
      points, v, this->JunctionNeighbors.Begin(v), this->JunctionNeighbors.End(v), gt);
    // A border vertex ends lines that the image border cuts: their Laplacian there is one-sided
    // (the line goes on beyond the image), so no line force on it (KeepImageBorder).
    if ((this->BorderAxes[v] & 7u) == 0)
    {
      g += gt * s.LineWeight;
    }
    // The triangles' parts, summed by TriangleTerms.
    g += Vec3::From(this->TriangleForce.data() + 3 * vi);
    g.To(this->Grad.data() + 3 * vi);
    this->VertexEnergyP[v] = ep;
    this->VertexEnergyL[v] = el;
  }
}

EnergyValues MeshOptimizer::Evaluate(std::vector<double>* gradient)
{
  return this->EvaluateTerms(gradient, true, nullptr);
}

EnergyValues MeshOptimizer::EvaluateTerms(
  std::vector<double>* gradient, bool storeNormals, const StepPlan* plan)
{
  const TissueTopology& topo = *this->Topology;
  const OptimizerSettings& s = this->Settings;
  const double* points = this->Points.data();

  // The image first: its reads evict the triangles' results from the caches.
  this->SampleField(points);
  // The triangles' terms of the current positions, unless the set-up just computed them, and
  // the chunks' sums of the planes and cells.
  if (this->TrianglesAtPoints)
  {
    this->SumStoredTriangles(points);
  }
  else
  {
    this->TriangleTerms(points, storeNormals);
  }
  this->TrianglesAtPoints = false;
  const double volumeError = this->FitPlanesAndSumVolumes();
  if (plan == nullptr)
  {
    this->For(topo.NumberOfPoints,
      [&](int64_t begin, int64_t end) { this->VertexTerms(begin, end, points); });
  }
  else
  {
    // Block by block, each block's step (and its part of the volume correction's J (Q - P))
    // right after its terms, while its positions and gradients are in the caches: short loops
    // in turn, each reading few arrays (one loop doing it all vertex by vertex reads too many
    // at once, and is slower).
    double* next = this->NewPoints.data();
    const int64_t nv = topo.NumberOfPoints;
    const int64_t size = plan->SumMoves ? this->Volumes.VertexBlockSize() : 1024;
    const int64_t blocks =
      plan->SumMoves ? this->Volumes.NumberOfVertexBlocks() : (nv + size - 1) / size;
    this->For(blocks, [&](int64_t firstBlock, int64_t lastBlock) {
      for (int64_t b = firstBlock; b < lastBlock; ++b)
      {
        const int64_t begin = std::min(nv, b * size), end = std::min(nv, begin + size);
        this->VertexTerms(begin, end, points);
        this->StepVertices(begin, end, plan->Remaining, points, next);
        this->ClampIntoBox(begin, end, points, next);
        if (plan->SumMoves)
        {
          this->Volumes.SumMoves(b, points, next);
        }
      }
    });
  }

  // Sums over fixed blocks (BlockedSum): the same bits whatever the threads.
  EnergyValues e;
  const int64_t nv = topo.NumberOfPoints;
  e.Gradient = BlockedSum(nv, this->For, [this](int64_t v) { return this->VertexEnergyG[v]; });
  e.Planarity = BlockedSum(nv, this->For, [this](int64_t v) { return this->VertexEnergyP[v]; });
  e.Line = BlockedSum(nv, this->For, [this](int64_t v) { return this->VertexEnergyL[v]; });
  e.Quality = this->QualitySum / 3.0;
  e.Size = this->SizeSum / 3.0;
  e.VolumeError = volumeError;
  e.Total = s.GradientWeight * e.Gradient + s.PlanarityWeight * e.Planarity +
    s.LineWeight * e.Line + s.QualityWeight * e.Quality + s.SizeWeight * e.Size;
  if (gradient != nullptr)
  {
    gradient->assign(this->Grad.begin(), this->Grad.end());
  }
  return e;
}

bool MeshOptimizer::IsBad(int32_t t, const double* points) const
{
  const auto& tri = this->Topology->Triangles[t];
  const Vec3 a = Point(points, tri[0]), b = Point(points, tri[1]), c = Point(points, tri[2]);
  const Vec3 n = Cross(b - a, c - a); // twice the area, along the normal
  const Vec3 n0 = Vec3::From(this->InitialNormal.data() + 3 * static_cast<int64_t>(t));
  // Projected area on the input normal at least 1 % of the input area (NaN is bad too), and no
  // surface corner folded.
  return !(0.5 * Dot(n, n0) >= 0.01 * this->InitialArea[t]) || this->FoldsACorner(t, points);
}

namespace
{
// The outward unit normal (towards the exterior) of a signed corner triangle entry.
Vec3 OutwardNormal(const TissueTopology& topo, int32_t entry, const double* points)
{
  const int32_t t = std::abs(entry) - 1;
  const auto& tri = topo.Triangles[static_cast<size_t>(t)];
  const Vec3 a = Point(points, tri[0]), b = Point(points, tri[1]), c = Point(points, tri[2]);
  const Vec3 n = Cross(b - a, c - a);
  const double length = std::sqrt(Dot(n, n));
  // A degenerate triangle has no direction (zero): it counts in no corner's plane, as in the
  // criterion, and is never the right way up.
  return length > 0.0 ? n * ((entry > 0 ? 1.0 : -1.0) / length) : Vec3(0.0, 0.0, 0.0);
}

// The corner's tangent normal: the sum of its exterior triangles' outward unit normals (not
// normalised: only its direction is used).
Vec3 CornerNormal(const TissueTopology& topo, const int32_t* begin, const int32_t* end,
  const double* points)
{
  Vec3 sum(0.0, 0.0, 0.0);
  for (const int32_t* e = begin; e != end; ++e)
  {
    sum += OutwardNormal(topo, *e, points);
  }
  return sum;
}
} // namespace

// A surface corner is folded when one of its exterior triangles turns over on the corner's
// tangent plane, the plane of the mean outward normal of those triangles (the reading of the
// surface arrangement criterion). The guard holds each exterior triangle that starts the right way
// up on that plane so, with the plane of the moved mesh; a corner folded in the input is left to
// the other test.
void MeshOptimizer::BuildSurfaceCorners()
{
  const TissueTopology& topo = *this->Topology;
  this->TriangleSurfaceCorners.assign(
    static_cast<size_t>(topo.NumberOfTriangles), std::array<int32_t, 3>{ { -1, -1, -1 } });
  std::vector<int32_t> starts{ 0 }, entries;
  if (topo.Exterior >= 0 && this->Settings.PreventFoldOvers)
  {
    for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
    {
      if (topo.CellCount(v) != 4 || !topo.TouchesExterior(v))
      {
        continue;
      }
      const size_t first = entries.size();
      for (const int32_t* t = topo.VertexTriangles.Begin(v); t != topo.VertexTriangles.End(v); ++t)
      {
        const auto& cells = topo.TriangleCells[static_cast<size_t>(*t)];
        if (cells[0] == topo.Exterior || cells[1] == topo.Exterior)
        {
          entries.push_back(cells[1] == topo.Exterior ? *t + 1 : -(*t + 1));
        }
      }
      const Vec3 normal =
        CornerNormal(topo, entries.data() + first, entries.data() + entries.size(), this->Points.data());
      const int32_t corner = static_cast<int32_t>(starts.size()) - 1;
      for (size_t k = first; k < entries.size(); ++k)
      {
        auto& slots = this->TriangleSurfaceCorners[static_cast<size_t>(std::abs(entries[k]) - 1)];
        if (Dot(OutwardNormal(topo, entries[k], this->Points.data()), normal) > 0.0)
        {
          *std::find(slots.begin(), slots.end(), -1) = corner; // a triangle has three vertices
        }
      }
      starts.push_back(static_cast<int32_t>(entries.size()));
    }
  }
  this->SurfaceCornerTriangles.Offsets = std::move(starts);
  this->SurfaceCornerTriangles.Items = std::move(entries);
}

bool MeshOptimizer::FoldsACorner(int32_t t, const double* points) const
{
  const TissueTopology& topo = *this->Topology;
  for (const int32_t corner : this->TriangleSurfaceCorners[static_cast<size_t>(t)])
  {
    if (corner < 0)
    {
      break;
    }
    const int32_t* begin = this->SurfaceCornerTriangles.Begin(corner);
    const int32_t* end = this->SurfaceCornerTriangles.End(corner);
    const Vec3 normal = CornerNormal(topo, begin, end, points);
    const int32_t entry = *std::find_if(begin, end, [t](int32_t e) { return std::abs(e) - 1 == t; });
    if (!(Dot(OutwardNormal(topo, entry, points), normal) > 0.0))
    {
      return true;
    }
  }
  return false;
}

// Never beyond the voxel box (nor back if the input already was, the mesher's few hundredths of
// a voxel): an exterior vertex reaching a face stops on it. Matched corners are not clamped. Only
// the vertices listed in ClampedVertices are visited.
void MeshOptimizer::ClampIntoBox(const double* cur, double* next)
{
  const int64_t n = static_cast<int64_t>(this->ClampedVertices.size());
  this->For(n, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i)
    {
      this->ClampVertex(this->ClampedVertices[i], cur, next);
    }
  });
}

void MeshOptimizer::ClampIntoBox(int64_t begin, int64_t end, const double* cur, double* next)
{
  const auto first =
    std::lower_bound(this->ClampedVertices.begin(), this->ClampedVertices.end(), begin);
  const auto last = std::lower_bound(first, this->ClampedVertices.end(), end);
  for (auto v = first; v != last; ++v)
  {
    this->ClampVertex(*v, cur, next);
  }
}

void MeshOptimizer::ClampVertex(int64_t v, const double* cur, double* next) const
{
  for (int a = 0; a < 3; ++a)
  {
    const double o = cur[3 * v + a];
    const double lo = std::min(this->BoxLow[a], o), hi = std::max(this->BoxHigh[a], o);
    next[3 * v + a] = std::min(hi, std::max(lo, next[3 * v + a]));
  }
}

// The vertices that ClampIntoBox keeps in the box (when it is known, KeepImageBorder): all but
// the matched corners. Not only the exterior ones: a large step can push a wall vertex of few
// triangles straight through the tissue's surface without folding any of its own triangles.
void MeshOptimizer::ListClampedVertices()
{
  this->ClampedVertices.clear();
  if (!this->Settings.KeepImageBorder)
  {
    return;
  }
  for (int32_t v = 0; v < this->Topology->NumberOfPoints; ++v)
  {
    if (this->CornerIndex[v] < 0)
    {
      this->ClampedVertices.push_back(v);
    }
  }
}

// Cancels the moves (back to `cur`) around bad triangles of `next` until none is left (see the
// header); returns the number of vertices cancelled, and flags them in Rejected. First a parallel
// pass over every triangle, then the vertices of the bad ones; then only the triangles around the
// vertices just cancelled can change, and they are few: a sequential work list, processed wave by
// wave in sorted order, so the outcome is the same for any number of threads.
int64_t MeshOptimizer::CancelFoldOvers(const double* cur, double* next)
{
  const TissueTopology& topo = *this->Topology;
  int64_t rejectedCount = 0;
  std::vector<uint8_t>& rejected = this->Rejected;
  const int64_t nt = topo.NumberOfTriangles;
  const int64_t chunks = TriangleChunks(nt);
  this->TriangleAreas(next, true);
  // The vertices of the bad triangles, in triangle order, from the chunks that have any: bad
  // triangles are few, so this scan costs far less than a pass over every vertex's triangles.
  // Which vertices are cancelled, and hence the outcome, does not depend on the order.
  std::vector<int32_t>& wave = this->Wave;
  std::vector<int32_t>& candidates = this->Candidates;
  std::vector<int32_t>& touched = this->Touched;
  touched.clear();
  // Puts a vertex that moved and was not cancelled yet back to `cur`, into the next wave.
  auto cancel = [&](int32_t v) {
    double* q = next + 3 * static_cast<int64_t>(v);
    const double* p = cur + 3 * static_cast<int64_t>(v);
    if (!rejected[v] && (q[0] != p[0] || q[1] != p[1] || q[2] != p[2]))
    {
      q[0] = p[0];
      q[1] = p[1];
      q[2] = p[2];
      rejected[v] = 1;
      wave.push_back(v);
    }
  };
  wave.clear();
  for (int64_t c = 0; c < chunks; ++c)
  {
    const int64_t end = this->ChunkBad[c] ? ChunkEnd(c, nt) : 0;
    for (int64_t t = c * TriangleChunk; t < end; ++t)
    {
      if (this->TriBad[t])
      {
        for (const int32_t v : topo.Triangles[t])
        {
          cancel(v);
        }
      }
    }
  }
  // A folded surface corner needs its whole fan: its plane turns with any of the fan's vertices,
  // so a fold cancels the moves of all of them. Every corner is tested once the triangles are
  // good, and again until no corner folds.
  const int32_t corners = this->SurfaceCornerTriangles.Rows();
  auto cancelFoldedCorners = [&]() {
    for (int32_t c = 0; c < corners; ++c)
    {
      const int32_t* begin = this->SurfaceCornerTriangles.Begin(c);
      const int32_t* end = this->SurfaceCornerTriangles.End(c);
      const Vec3 normal = CornerNormal(topo, begin, end, next);
      const bool folded = std::any_of(begin, end, [&](int32_t e) {
        const auto& slots = this->TriangleSurfaceCorners[static_cast<size_t>(std::abs(e) - 1)];
        return std::find(slots.begin(), slots.end(), c) != slots.end() &&
          !(Dot(OutwardNormal(topo, e, next), normal) > 0.0);
      });
      for (const int32_t* e = folded ? begin : end; e != end; ++e)
      {
        for (const int32_t v : topo.Triangles[static_cast<size_t>(std::abs(*e) - 1)])
        {
          cancel(v);
        }
      }
    }
  };
  cancelFoldedCorners();
  while (!wave.empty())
  {
    rejectedCount += static_cast<int64_t>(wave.size());
    candidates.clear();
    for (int32_t v : wave)
    {
      for (const int32_t* t = topo.VertexTriangles.Begin(v); t != topo.VertexTriangles.End(v); ++t)
      {
        touched.push_back(*t);
        this->TriBad[*t] = this->IsBad(*t, next) ? 1 : 0;
        if (this->TriBad[*t])
        {
          const auto& tri = topo.Triangles[*t];
          candidates.insert(candidates.end(), tri.begin(), tri.end());
        }
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    wave.clear();
    for (int32_t v : candidates)
    {
      cancel(v);
    }
    if (wave.empty())
    {
      cancelFoldedCorners();
    }
  }
  // The areas of the triangles whose corners went back, and the sums of their chunks, as
  // TriangleAreas gives them at the final positions (the same operations, in the same order).
  if (!touched.empty())
  {
    for (const int32_t t : touched)
    {
      const auto& tri = topo.Triangles[t];
      const Vec3 a = Point(next, tri[0]), b = Point(next, tri[1]), c = Point(next, tri[2]);
      this->TriArea[t] = 0.5 * Norm(Cross(b - a, c - a));
      this->ChunkBad[t / TriangleChunk] = 2; // its sum to redo
    }
    for (int64_t c = 0; c < chunks; ++c)
    {
      if (this->ChunkBad[c] == 2)
      {
        double sum = 0.0;
        for (int64_t t = c * TriangleChunk; t < ChunkEnd(c, nt); ++t)
        {
          sum += this->TriArea[t];
        }
        this->ChunkAreas[c] = sum;
      }
    }
  }
  return rejectedCount;
}

// The step (equation 5, AdaptiveStep, corner travel, box faces) of the vertices of [begin, end)
// from `cur` into `next`, with the gradient in Grad; `remaining` = iterations left, this one
// included.
void MeshOptimizer::StepVertices(
  int64_t begin, int64_t end, int remaining, const double* cur, double* next)
{
  const OptimizerSettings& s = this->Settings;
  for (int64_t v = begin; v < end; ++v)
  {
    const Vec3 p = Vec3::From(cur + 3 * v);
    Vec3 q = p;
    const int32_t corner = this->CornerIndex[v];
    if (corner >= 0)
    {
      // Linear travel: the remaining distance split over the remaining iterations.
      const Vec3 target = Vec3::From(this->CornerTargets.data() + 3 * static_cast<int64_t>(corner));
      q = p + (target - p) * (1.0 / remaining);
    }
    else if (this->Topology->VertexTriangles.Size(static_cast<int32_t>(v)) > 0)
    {
      const Vec3 g = Vec3::From(this->Grad.data() + 3 * v);
      const double len = Norm(g);
      double step = s.MaximumStep;
      if (s.AdaptiveStep)
      {
        // The gradient turned back: the vertex stepped over its minimum, halve its step;
        // otherwise let it grow again, up to MaximumStep.
        const double turn = Dot(g, Vec3::From(this->PreviousGradient.data() + 3 * v));
        double& own = this->StepLength[v];
        own = turn < 0.0 ? 0.5 * own : (turn > 0.0 ? std::min(s.MaximumStep, 1.2 * own) : own);
        step = own;
        g.To(this->PreviousGradient.data() + 3 * v);
      }
      if (len > 0.0 && std::isfinite(len))
      {
        q = p - g * std::min(1.0, step / len);
      }

      // Border vertices slide within their box face(s): no move along those axes.
      const uint8_t axes = this->BorderAxes[v];
      if (axes & 1u)
      {
        q.X = p.X;
      }
      if (axes & 2u)
      {
        q.Y = p.Y;
      }
      if (axes & 4u)
      {
        q.Z = p.Z;
      }
      // A line vertex keeps to its line: only the move along the chord of its neighbours.
      const auto& ends = this->SlideEnds[v];
      if (ends[0] >= 0)
      {
        const Vec3 chord = Vec3::From(cur + 3 * static_cast<int64_t>(ends[1])) -
          Vec3::From(cur + 3 * static_cast<int64_t>(ends[0]));
        const double c2 = Dot(chord, chord);
        q = c2 > 0.0 ? p + chord * (Dot(q - p, chord) / c2) : p;
      }
    }
    q.To(next + 3 * v);
    this->Rejected[v] = 0;
  }
}

int64_t MeshOptimizer::Step(int iteration)
{
  const TissueTopology& topo = *this->Topology;
  const OptimizerSettings& s = this->Settings;
  const bool constrained =
    s.VolumeConstraint > 0.0 && this->Volumes.NumberOfConstrainedCells() > 0;
  bool prepared = false; // the volume correction's J and factor, from this step's positions
  // The step is taken in the evaluation's vertex pass, block by block, with each block's part of
  // the volume correction's J (Q - P) when a J is held and is not to be refreshed.
  const bool refreshDue = constrained && this->VolumeSteps % VolumeJacobianInterval == 0;
  StepPlan plan;
  plan.Remaining = std::max(1, s.Iterations - iteration);
  plan.SumMoves = constrained && !refreshDue && this->Volumes.HasJacobian();
  if (constrained && this->VolumeSteps == 0)
  {
    // Matched corners travel on their own and border vertices keep to their box faces: the
    // volume correction holds them (the same at every step).
    this->HeldAxes.resize(topo.NumberOfPoints);
    this->For(topo.NumberOfPoints, [&](int64_t begin, int64_t end) {
      for (int64_t v = begin; v < end; ++v)
      {
        this->HeldAxes[v] =
          this->CornerIndex[v] >= 0 || this->SlideEnds[v][0] >= 0
          ? 7u
          : static_cast<uint8_t>(this->BorderAxes[v] & 7u);
      }
    });
  }
  if (constrained && this->VolumeSteps == 0 && this->TrianglesAtPoints)
  {
    // The first correction's J and its factorisation need only the triangles of the current
    // positions, which the set-up computed and the evaluation does not change: beside it.
    // The step needs no J (a refresh is due): the evaluation's step does not sum the moves.
    this->Tasks({ [this, &plan] { this->LastEnergy = this->EvaluateTerms(nullptr, true, &plan); },
      [this, &prepared] {
        prepared = this->Volumes.PrepareJacobian(
          this->TriNormal.data(), this->TriArea.data(), this->HeldAxes.data(), this->For);
      } });
  }
  else
  {
    // The triangles' normals are needed only where the correction refreshes its Jacobian.
    this->LastEnergy = this->EvaluateTerms(nullptr, refreshDue, &plan);
  }
  const double* cur = this->Points.data();
  double* next = this->NewPoints.data();
  // The evaluation made the step's moves, kept in the box (StepVertices, ClampIntoBox).
  if (constrained)
  {
    // The smallest move that puts the volumes back (VolumeConstraint.h). Evaluate left the
    // triangles and the cells' volumes of the current positions.
    const bool refresh = refreshDue && !prepared;
    ++this->VolumeSteps;
    if (!this->Volumes.Project(cur, next, this->TriNormal.data(), this->TriArea.data(),
          this->CellVolume, this->HeldAxes.data(), s.VolumeConstraint, s.MaximumStep, refresh,
          this->For, plan.SumMoves))
    {
      ++this->FailedVolumeCorrections;
    }
    // The correction may push an exterior vertex out of the box.
    this->ClampIntoBox(cur, next);
  }
  // One guard for the whole move, energy step and volume correction: a vertex of a bad triangle
  // goes back to where it was.
  const int64_t rejectedCount = s.PreventFoldOvers ? this->CancelFoldOvers(cur, next) : 0;
  std::swap(this->Points, this->NewPoints);
  this->TrianglesAtPoints = false;
  this->AreasAtPoints = s.PreventFoldOvers; // the guard's areas are those of the new positions
  return rejectedCount;
}

bool MeshOptimizer::Run(std::vector<EnergyValues>& history, std::vector<int64_t>& rejected,
  const StageCallbacks& callbacks)
{
  history.clear();
  rejected.clear();
  const int iterations = this->Settings.Iterations;
  for (int i = 0; i < iterations; ++i)
  {
    // Step evaluates the energy at the current positions first; record it from there.
    rejected.push_back(this->Step(i));
    history.push_back(this->LastEnergy);
    callbacks.Report(static_cast<double>(i + 1) / iterations, "Optimising");
    if (callbacks.Aborted())
    {
      return false;
    }
  }
  history.push_back(this->Evaluate(nullptr));
  return true;
}

TriangleDefects MeshOptimizer::CountDefects() const
{
  TriangleDefects d;
  const TissueTopology& topo = *this->Topology;
  const double* points = this->Points.data();
  for (int32_t t = 0; t < topo.NumberOfTriangles; ++t)
  {
    const auto& tri = topo.Triangles[t];
    const Vec3 a = Point(points, tri[0]), b = Point(points, tri[1]), c = Point(points, tri[2]);
    const Vec3 n = Cross(b - a, c - a);
    const Vec3 n0 = Vec3::From(this->InitialNormal.data() + 3 * static_cast<int64_t>(t));
    const double area = 0.5 * Norm(n);
    if (!(area > 1e-6 * this->InitialMeanArea))
    {
      ++d.Degenerate;
    }
    else if (Dot(n, n0) < 0.0)
    {
      ++d.Inverted;
    }
  }
  return d;
}
} // namespace tissuemesh
