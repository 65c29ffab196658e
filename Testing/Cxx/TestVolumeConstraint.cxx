// SPDX-License-Identifier: BSD-3-Clause
// The optimiser's volume constraint (VolumeConstraint.h) on hand-built conformal tissues: the
// batch closedness test agrees with the per-cell one, the correction brings every cell to its
// target, it holds the volumes against the full energy, it never moves a vertex along a held
// axis, a Jacobian kept from an earlier step still brings the volumes to their targets, one
// prepared ahead gives the same correction, and open cells stay free.
#include "MeshOptimization.h"
#include "TestMeshOptimizationGrid.h"
#include "TissueTopology.h"
#include "TriangleQualityEnergy.h"
#include "VolumeConstraint.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace tissuemesh;
using tissuemesh::testing::GridTissue;
using tissuemesh::testing::MakeGridTissue;
using tissuemesh::testing::Perturb;

namespace
{
struct Tissue
{
  GridTissue Grid;
  TissueTopology Topology;
};

Tissue Make(int n, double noise, uint32_t seed)
{
  Tissue s;
  s.Grid = MakeGridTissue(n, n, n - 1, 3, 2.0); // cells of 6 units
  Perturb(s.Grid.Points, noise, seed);
  std::string error;
  EXPECT_TRUE(s.Topology.Build(s.Grid.NumberOfPoints(), s.Grid.Triangles, s.Grid.Labels, 1, error))
    << error;
  return s;
}

// Number of entries whose bits differ (all of them when the sizes differ).
int64_t DifferentBits(const std::vector<double>& a, const std::vector<double>& b)
{
  if (a.size() != b.size())
  {
    return static_cast<int64_t>(std::max(a.size(), b.size()));
  }
  int64_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i)
  {
    differ += std::memcmp(&a[i], &b[i], sizeof(double)) != 0;
  }
  return differ;
}

// Mean |V - target| / target over the cells with a positive target.
double MeanError(const TissueTopology& topology, const double* points,
  const std::vector<double>& targets)
{
  const std::vector<double> v = CellVolumes(topology, points);
  double sum = 0;
  int n = 0;
  for (size_t c = 0; c < v.size(); ++c)
  {
    if (targets[c] > 0)
    {
      sum += std::fabs(v[c] - targets[c]) / targets[c];
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

OptimizerSettings NoEnergy()
{
  OptimizerSettings s;
  s.GradientWeight = s.PlanarityWeight = s.LineWeight = s.QualityWeight = s.SizeWeight = 0;
  return s;
}
} // namespace

TEST(VolumeConstraint, ClosedCellsAgreesWithIsCellClosed)
{
  Tissue s = Make(3, 0.3, 3);
  std::vector<uint8_t> closed = s.Topology.ClosedCells();
  ASSERT_EQ(closed.size(), s.Topology.Labels.size());
  for (int32_t c = 0; c < static_cast<int32_t>(closed.size()); ++c)
  {
    EXPECT_EQ(closed[c] != 0, s.Topology.IsCellClosed(c)) << "cell " << c;
    EXPECT_TRUE(closed[c]) << "every cell of the grid tissue is closed, the exterior too";
  }
  // Without one wall triangle, the two cells it separates are open, the others stay closed.
  GridTissue g = s.Grid;
  const std::array<int64_t, 2> removed = g.Labels[40];
  g.Triangles.erase(g.Triangles.begin() + 40);
  g.Labels.erase(g.Labels.begin() + 40);
  TissueTopology open;
  std::string error;
  ASSERT_TRUE(open.Build(g.NumberOfPoints(), g.Triangles, g.Labels, 1, error)) << error;
  closed = open.ClosedCells();
  int64_t openCells = 0;
  for (int32_t c = 0; c < static_cast<int32_t>(closed.size()); ++c)
  {
    EXPECT_EQ(closed[c] != 0, open.IsCellClosed(c)) << "cell " << c;
    const bool cut = open.Labels[c] == removed[0] || open.Labels[c] == removed[1];
    EXPECT_EQ(closed[c] == 0, cut) << "label " << open.Labels[c];
    openCells += closed[c] == 0;
  }
  EXPECT_EQ(openCells, 2);
}

// On an edge of two triangles (most edges), the pair of cells is closed there when the second
// triangle has the first's cells in the same roles and runs the edge the other way, or in swapped
// roles and runs it the same way: one wall triangle turned over, or with its labels swapped,
// opens its two cells; turned over with its labels swapped it faces the same way, and every cell
// stays closed.
TEST(VolumeConstraint, ClosedCellsAtAWallTriangleTurnedOverOrRelabelled)
{
  const Tissue s = Make(3, 0.3, 3);
  size_t wall = 0; // a triangle between two cells, not on the exterior
  while (s.Grid.Labels[wall][0] == 1 || s.Grid.Labels[wall][1] == 1)
  {
    ++wall;
  }
  const std::array<int64_t, 2> cells = s.Grid.Labels[wall];
  for (const bool turn : { false, true })
  {
    for (const bool relabel : { false, true })
    {
      if (!turn && !relabel)
      {
        continue;
      }
      GridTissue g = s.Grid;
      if (turn)
      {
        std::swap(g.Triangles[wall][1], g.Triangles[wall][2]);
      }
      if (relabel)
      {
        std::swap(g.Labels[wall][0], g.Labels[wall][1]);
      }
      TissueTopology t;
      std::string error;
      ASSERT_TRUE(t.Build(g.NumberOfPoints(), g.Triangles, g.Labels, 1, error)) << error;
      const std::vector<uint8_t>& closed = t.ClosedCells();
      for (int32_t c = 0; c < static_cast<int32_t>(closed.size()); ++c)
      {
        EXPECT_EQ(closed[c] != 0, t.IsCellClosed(c)) << "label " << t.Labels[c];
        const bool opened = turn != relabel && (t.Labels[c] == cells[0] || t.Labels[c] == cells[1]);
        EXPECT_EQ(closed[c] == 0, opened)
          << "label " << t.Labels[c] << ", turned " << turn << ", relabelled " << relabel;
      }
    }
  }
}

// More cells around one edge than the edge pass counts at once (16): 18 tetrahedra around the axis
// from point 0 to point 1, each face oriented outward of its first cell. Every cell is closed.
TEST(VolumeConstraint, ClosedCellsAroundAnEdgeOfManyCells)
{
  const int k = 18;
  const double pi = 3.14159265358979323846;
  std::vector<std::array<double, 3>> p = { { 0, 0, 0 }, { 0, 0, 1 } };
  for (int i = 0; i < k; ++i)
  {
    p.push_back({ std::cos(2 * pi * i / k), std::sin(2 * pi * i / k), 0.5 });
  }
  // Cell 2 + i is the tetrahedron (0, 1, 2 + i, 2 + (i + 1) % k); label 1 is the exterior.
  const auto centre = [&](int cell) {
    const int i = cell - 2;
    std::array<double, 3> c{ 0, 0, 0 };
    for (const int v : { 0, 1, 2 + i, 2 + (i + 1) % k })
    {
      for (int a = 0; a < 3; ++a)
      {
        c[a] += p[v][a] / 4;
      }
    }
    return c;
  };
  std::vector<std::array<int64_t, 3>> triangles;
  std::vector<std::array<int64_t, 2>> labels;
  const auto add = [&](int a, int b, int c, int first, int second) {
    const std::array<double, 3> m = centre(first);
    double u[3], w[3], d[3];
    for (int j = 0; j < 3; ++j)
    {
      u[j] = p[b][j] - p[a][j];
      w[j] = p[c][j] - p[a][j];
      d[j] = p[a][j] - m[j];
    }
    const double n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
      u[0] * w[1] - u[1] * w[0] };
    if (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] < 0)
    {
      std::swap(b, c);
    }
    triangles.push_back({ a, b, c });
    labels.push_back({ first, second });
  };
  for (int i = 0; i < k; ++i)
  {
    add(0, 1, 2 + i, 2 + (i + k - 1) % k, 2 + i); // the wall between two neighbours
  }
  for (int i = 0; i < k; ++i)
  {
    add(0, 2 + i, 2 + (i + 1) % k, 2 + i, 1);
    add(1, 2 + i, 2 + (i + 1) % k, 2 + i, 1);
  }
  TissueTopology t;
  std::string error;
  ASSERT_TRUE(t.Build(static_cast<int64_t>(p.size()), triangles, labels, 1, error)) << error;
  const std::vector<uint8_t>& closed = t.ClosedCells();
  ASSERT_EQ(closed.size(), static_cast<size_t>(k + 1));
  for (int32_t c = 0; c < static_cast<int32_t>(closed.size()); ++c)
  {
    EXPECT_EQ(closed[c] != 0, t.IsCellClosed(c)) << "label " << t.Labels[c];
    EXPECT_TRUE(closed[c]) << "label " << t.Labels[c];
  }
}

TEST(VolumeConstraint, BringsEveryCellToItsTarget)
{
  Tissue s = Make(3, 0.4, 5);
  // Targets 6 % above or below the perturbed volumes, alternately.
  std::vector<double> targets = CellVolumes(s.Topology, s.Grid.Points.data());
  for (size_t c = 0; c < targets.size(); ++c)
  {
    targets[c] *= c % 2 ? 1.06 : 0.94;
  }
  targets[s.Topology.Exterior] = 0;
  const double before = MeanError(s.Topology, s.Grid.Points.data(), targets);
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, nullptr, NoEnergy(), error)) << error;
  EXPECT_EQ(opt.SetCellVolumeTargets(targets), static_cast<int64_t>(targets.size()) - 1);
  std::vector<EnergyValues> history;
  std::vector<int64_t> rejected;
  ASSERT_TRUE(opt.Run(history, rejected));
  const double after = MeanError(s.Topology, opt.GetPoints().data(), targets);
  std::printf("mean volume error %.4f -> %.2e; reported %.4f -> %.2e\n", before, after,
    history.front().VolumeError, history.back().VolumeError);
  EXPECT_NEAR(before, 0.5 * (0.06 / 1.06 + 0.06 / 0.94), 0.01); // 9 cells of each parity but one
  EXPECT_NEAR(history.front().VolumeError, before, 1e-12);
  EXPECT_NEAR(history.back().VolumeError, after, 1e-12);
  EXPECT_LT(after, 1e-4);
  EXPECT_EQ(opt.NumberOfFailedVolumeCorrections(), 0);
  const TriangleDefects d = opt.CountDefects();
  EXPECT_EQ(d.Inverted, 0);
  EXPECT_EQ(d.Degenerate, 0);
}

TEST(VolumeConstraint, HoldsTheVolumesAgainstTheFullEnergy)
{
  // The paper's terms on a perturbed tissue change its cells' volumes; with the constraint they
  // stay at their input volumes.
  // As the filter does: lengths in mean edges, a step of a tenth of an edge (1 voxel of a mesh
  // whose edges are 10 voxels long).
  Tissue s = Make(3, 0.6, 9);
  const double edge = MeanEdgeLength(s.Topology, s.Grid.Points);
  for (double& x : s.Grid.Points)
  {
    x /= edge;
  }
  std::vector<double> targets = CellVolumes(s.Topology, s.Grid.Points.data());
  targets[s.Topology.Exterior] = 0;
  double errors[2];
  for (int held = 0; held < 2; ++held)
  {
    OptimizerSettings settings; // the paper's weights
    settings.VolumeConstraint = held;
    settings.MaximumStep = 0.1;
    MeshOptimizer opt;
    std::string error;
    ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, nullptr, settings, error)) << error;
    opt.SetCellVolumeTargets(targets);
    std::vector<EnergyValues> history;
    std::vector<int64_t> rejected;
    ASSERT_TRUE(opt.Run(history, rejected));
    errors[held] = MeanError(s.Topology, opt.GetPoints().data(), targets);
    // The energy still goes down under the constraint.
    EXPECT_LT(history.back().Total, history.front().Total) << "constraint " << held;
    const TriangleDefects d = opt.CountDefects();
    EXPECT_EQ(d.Inverted, 0);
    EXPECT_EQ(d.Degenerate, 0);
  }
  std::printf("mean volume error after the full energy: free %.4f, held %.2e\n", errors[0], errors[1]);
  // These cells are only 3 edges wide and noisy, so the energy moves their walls by a large
  // part of their size (35 % volume change when free); the last step's second-order residue
  // stays (on the real meshes, 0.1-0.3 %).
  EXPECT_GT(errors[0], 0.05);
  EXPECT_LT(errors[1], 0.02);
  EXPECT_LT(errors[1], errors[0] / 10);
}

// A direct call's inputs: targets 5 % above the volumes of a noisy tissue; the triangles' unit
// normals and areas, from the function the optimiser takes them from; every vertex with x below
// 3 held along x.
struct DirectCall
{
  Tissue S;
  std::vector<double> Targets, Normals, Areas;
  std::vector<uint8_t> Held;
  explicit DirectCall(int n = 2)
    : S(Make(n, 0.3, 11))
  {
    const TissueTopology& topo = this->S.Topology;
    const std::vector<double>& p = this->S.Grid.Points;
    this->Targets = CellVolumes(topo, p.data());
    for (double& t : this->Targets)
    {
      t *= 1.05;
    }
    this->Normals.resize(3 * topo.NumberOfTriangles);
    this->Areas.resize(topo.NumberOfTriangles);
    for (int32_t t = 0; t < topo.NumberOfTriangles; ++t)
    {
      const auto& tri = topo.Triangles[t];
      Vec3 ga, gb, gc, n, da, db, dc;
      TriangleQualityEnergy(Vec3::From(&p[3 * tri[0]]), Vec3::From(&p[3 * tri[1]]),
        Vec3::From(&p[3 * tri[2]]), ga, gb, gc, this->Areas[t], n, da, db, dc);
      n.To(&this->Normals[3 * t]);
    }
    this->Held.assign(topo.NumberOfPoints, 0);
    for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
    {
      this->Held[v] = p[3 * v] < 3.0 ? 1u : 0u;
    }
  }
};

TEST(VolumeConstraint, NeverMovesAVertexAlongAHeldAxis)
{
  // Direct call: every vertex with x below 3 is held along x, matched-corner-like vertex 0 on
  // every axis; the correction may move the others only.
  DirectCall call;
  const TissueTopology& topo = call.S.Topology;
  const std::vector<double>& targets = call.Targets;
  CellVolumeConstraint constraint;
  ASSERT_EQ(constraint.SetTargets(topo, targets), static_cast<int64_t>(targets.size()) - 1);
  const std::vector<double>& p = call.S.Grid.Points;
  std::vector<uint8_t>& held = call.Held;
  held[0] = 7u;
  std::vector<double> next = p;
  const std::vector<double> volumes = CellVolumes(topo, p.data());
  ASSERT_TRUE(constraint.Project(p.data(), next.data(), call.Normals.data(), call.Areas.data(),
    volumes, held.data(), 1.0, 1e300, true, SequentialFor));
  int64_t moved = 0;
  for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (held[v] & (1u << a))
      {
        EXPECT_EQ(next[3 * v + a], p[3 * v + a]) << "vertex " << v << " axis " << a;
      }
      else
      {
        moved += next[3 * v + a] != p[3 * v + a];
      }
    }
  }
  EXPECT_GT(moved, topo.NumberOfPoints);
  // One linearised step: the volumes are now within second-order terms of the targets.
  EXPECT_NEAR(constraint.MeanRelativeError(volumes), 0.05 / 1.05, 1e-12);
  EXPECT_LT(constraint.MeanRelativeError(CellVolumes(topo, next.data())), 2e-3);
}

TEST(VolumeConstraint, AJacobianKeptFromAnEarlierStepStillReachesTheTargets)
{
  // The optimiser refreshes J every few steps only: corrections with the J of the first call
  // (no normals or areas given) still converge, since each right side comes from the actual
  // volumes, and still keep the held axes.
  DirectCall call;
  const TissueTopology& topo = call.S.Topology;
  const std::vector<double>& targets = call.Targets;
  const std::vector<uint8_t>& held = call.Held;
  CellVolumeConstraint constraint;
  ASSERT_EQ(constraint.SetTargets(topo, targets), static_cast<int64_t>(targets.size()) - 1);
  std::vector<double> p = call.S.Grid.Points;
  const std::vector<double> start = p;
  std::vector<double> errors{ MeanError(topo, p.data(), targets) };
  for (int step = 0; step < 4; ++step)
  {
    std::vector<double> next = p;
    const bool refresh = step == 0;
    ASSERT_TRUE(constraint.Project(p.data(), next.data(), refresh ? call.Normals.data() : nullptr,
      refresh ? call.Areas.data() : nullptr, CellVolumes(topo, p.data()), held.data(), 1.0, 1e300,
      refresh, SequentialFor));
    p = next;
    errors.push_back(MeanError(topo, p.data(), targets));
  }
  for (const double e : errors)
  {
    std::printf("mean relative volume error %.3g\n", e);
  }
  EXPECT_NEAR(errors[0], 0.05 / 1.05, 1e-12);
  EXPECT_LT(errors[1], 2e-3);
  // Each kept-J step removes most of what the step before left.
  for (size_t k = 2; k < errors.size(); ++k)
  {
    EXPECT_LT(errors[k], errors[k - 1] / 4) << "step " << k;
  }
  for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
  {
    if (held[v])
    {
      EXPECT_EQ(p[3 * v], start[3 * v]) << "vertex " << v;
    }
  }
}

TEST(VolumeConstraint, AJacobianPreparedAheadGivesTheBitsOfTheFirstCorrection)
{
  // The optimiser computes the first J and its factor beside the first evaluation
  // (PrepareJacobian); the correction that follows, without a refresh, must be the one a first
  // call with a refresh gives, bit for bit, and so must the next one with the J kept.
  DirectCall call;
  const TissueTopology& topo = call.S.Topology;
  const std::vector<double>& p = call.S.Grid.Points;
  const std::vector<double> volumes = CellVolumes(topo, p.data());
  std::vector<double> moved = p; // a planned move, as the energy step would give
  Perturb(moved, 0.2, 5);
  std::vector<std::vector<double>> results;
  for (const bool prepare : { false, true })
  {
    CellVolumeConstraint constraint;
    ASSERT_GT(constraint.SetTargets(topo, call.Targets), 0);
    if (prepare)
    {
      ASSERT_TRUE(constraint.PrepareJacobian(
        call.Normals.data(), call.Areas.data(), call.Held.data(), SequentialFor));
    }
    std::vector<double> next = moved;
    ASSERT_TRUE(constraint.Project(p.data(), next.data(), call.Normals.data(), call.Areas.data(),
      volumes, call.Held.data(), 1.0, 1e300, !prepare, SequentialFor));
    std::vector<double> again = next;
    ASSERT_TRUE(constraint.Project(next.data(), again.data(), nullptr, nullptr,
      CellVolumes(topo, next.data()), call.Held.data(), 1.0, 1e300, false, SequentialFor));
    next.insert(next.end(), again.begin(), again.end());
    results.push_back(next);
  }
  EXPECT_EQ(DifferentBits(results[0], results[1]), 0);
  EXPECT_NE(results[0], std::vector<double>(results[0].size(), 0.0));
  EXPECT_LT(MeanError(topo, results[1].data() + p.size(), call.Targets), 2e-3);
}

TEST(VolumeConstraint, MovesSummedBlockByBlockGiveTheBitsOfProject)
{
  // The optimiser sums each block's J (Q - P) as its step reaches the block (SumMoves) and then
  // asks Project not to: the correction must be the one Project gives summing them itself.
  DirectCall call(5); // several blocks of vertices
  const TissueTopology& topo = call.S.Topology;
  const std::vector<double>& p = call.S.Grid.Points;
  std::vector<double> moved = p;
  Perturb(moved, 0.2, 5);
  std::vector<std::vector<double>> results;
  for (const bool byBlocks : { false, true })
  {
    CellVolumeConstraint constraint;
    ASSERT_GT(constraint.SetTargets(topo, call.Targets), 0);
    EXPECT_FALSE(constraint.HasJacobian());
    std::vector<double> first = moved;
    ASSERT_TRUE(constraint.Project(p.data(), first.data(), call.Normals.data(),
      call.Areas.data(), CellVolumes(topo, p.data()), call.Held.data(), 1.0, 1e300, true,
      SequentialFor));
    ASSERT_TRUE(constraint.HasJacobian());
    std::vector<double> next = first;
    Perturb(next, 0.1, 7); // the next step's planned move
    const int64_t size = constraint.VertexBlockSize();
    ASSERT_GT(size, 0);
    const int64_t blocks = constraint.NumberOfVertexBlocks();
    ASSERT_GE(blocks, 2) << "the test must exercise several blocks";
    ASSERT_GE(blocks * size, topo.NumberOfPoints);
    if (byBlocks)
    {
      for (int64_t b = blocks - 1; b >= 0; --b) // any order, as the threads take them
      {
        constraint.SumMoves(b, first.data(), next.data());
      }
    }
    ASSERT_TRUE(constraint.Project(first.data(), next.data(), nullptr, nullptr,
      CellVolumes(topo, first.data()), call.Held.data(), 1.0, 1e300, false, SequentialFor,
      byBlocks));
    results.push_back(next);
  }
  EXPECT_EQ(DifferentBits(results[0], results[1]), 0);
  EXPECT_LT(MeanError(topo, results[1].data(), call.Targets), 2e-3);
}

TEST(VolumeConstraint, OpenCellsAndBadTargetsStayFree)
{
  Tissue s = Make(2, 0.2, 13);
  std::vector<double> targets = CellVolumes(s.Topology, s.Grid.Points.data());
  targets[1] = std::nan("");
  targets[2] = -1.0;
  CellVolumeConstraint constraint;
  // The exterior, a NaN and a negative target are left out.
  const int64_t expected = static_cast<int64_t>(targets.size()) - 1 -
    (s.Topology.Exterior == 1 || s.Topology.Exterior == 2 ? 1 : 2);
  EXPECT_EQ(constraint.SetTargets(s.Topology, targets), expected);
  EXPECT_EQ(constraint.SetTargets(s.Topology, {}), 0);
  // Without one wall triangle the two cells it separated are open: free too.
  GridTissue g = s.Grid;
  g.Triangles.erase(g.Triangles.begin() + 10);
  g.Labels.erase(g.Labels.begin() + 10);
  TissueTopology open;
  std::string error;
  ASSERT_TRUE(open.Build(g.NumberOfPoints(), g.Triangles, g.Labels, 1, error)) << error;
  const std::vector<double> all = CellVolumes(s.Topology, s.Grid.Points.data());
  const int64_t cutExterior = g.Labels.size() > 0 && (s.Grid.Labels[10][0] == 1 || s.Grid.Labels[10][1] == 1);
  EXPECT_EQ(constraint.SetTargets(open, all),
    static_cast<int64_t>(all.size()) - 1 - (cutExterior ? 1 : 2));
}
