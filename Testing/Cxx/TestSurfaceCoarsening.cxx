// SPDX-License-Identifier: BSD-3-Clause
// SurfaceCoarsening (VTK-free): a finely triangulated cell comes out lighter and still closed, and
// no collapse makes two triangles of the same three points, even on a cell with a fragment that
// is one flat tetrahedron (as Mesh_3 may leave).
#include "SurfaceCoarsening.h"
#include "TissueTopology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace
{
using tissuemesh::CoarsenTissueSurface;
using tissuemesh::SurfaceCoarseningParameters;
using tissuemesh::SurfaceCoarseningStatistics;

struct Surface
{
  std::vector<double> Points;
  std::vector<std::array<int64_t, 3>> Triangles;
  std::vector<std::array<int64_t, 2>> Labels; // the normal points from Labels[0] to Labels[1]

  int64_t AddPoint(double x, double y, double z)
  {
    this->Points.insert(this->Points.end(), { x, y, z });
    return static_cast<int64_t>(this->Points.size() / 3) - 1;
  }
  void AddTriangle(int64_t a, int64_t b, int64_t c, int64_t inside, int64_t outside)
  {
    this->Triangles.push_back({ a, b, c });
    this->Labels.push_back({ inside, outside });
  }
};

/// Two cubes of side `size`, cells 2 (x < size) and 3 (x > size), in the exterior 1, every face
/// cut into squares of side size / n, two triangles each; the squares on the plane x = size form
/// the wall between the two. The wall's rim is a junction line of the three cells.
void AddTwoCubes(Surface& s, double size, int n)
{
  const int nx = 2 * n + 1, ny = n + 1;
  std::vector<int64_t> ids(static_cast<size_t>(nx * ny * ny), -1);
  const double step = size / n;
  auto point = [&](int i, int j, int k) {
    int64_t& id = ids[static_cast<size_t>((k * ny + j) * nx + i)];
    if (id < 0)
    {
      id = s.AddPoint(step * i, step * j, step * k);
    }
    return id;
  };
  // The cell of the lattice box whose lowest corner is (i, j, k).
  auto cell = [&](int i, int j, int k) -> int64_t {
    if (i < 0 || j < 0 || k < 0 || i >= 2 * n || j >= n || k >= n)
    {
      return 1;
    }
    return i < n ? 2 : 3;
  };
  const int size3[3] = { 2 * n, n, n };
  for (int a = 0; a < 3; ++a)
  {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int x = 0; x <= size3[a]; ++x)
    {
      for (int y = 0; y < size3[b]; ++y)
      {
        for (int z = 0; z < size3[c]; ++z)
        {
          int lo[3], hi[3], q[4][3];
          lo[a] = x - 1, lo[b] = y, lo[c] = z;
          hi[a] = x, hi[b] = y, hi[c] = z;
          const int64_t minus = cell(lo[0], lo[1], lo[2]), plus = cell(hi[0], hi[1], hi[2]);
          if (minus == plus)
          {
            continue;
          }
          const int corner[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
          int64_t v[4];
          for (int m = 0; m < 4; ++m)
          {
            q[m][a] = x, q[m][b] = y + corner[m][0], q[m][c] = z + corner[m][1];
            v[m] = point(q[m][0], q[m][1], q[m][2]);
          }
          // (b, c, a) is right-handed: the square wound 0 1 2 3 faces +a, from minus to plus.
          s.AddTriangle(v[0], v[1], v[2], minus, plus);
          s.AddTriangle(v[0], v[2], v[3], minus, plus);
        }
      }
    }
  }
}

/// CellCount for each point: the distinct labels of its triangles.
std::vector<uint8_t> CellCounts(const Surface& s)
{
  std::vector<std::set<int64_t>> cells(s.Points.size() / 3);
  for (size_t t = 0; t < s.Triangles.size(); ++t)
  {
    for (int64_t v : s.Triangles[t])
    {
      cells[static_cast<size_t>(v)].insert(s.Labels[t].begin(), s.Labels[t].end());
    }
  }
  std::vector<uint8_t> counts;
  for (const auto& c : cells)
  {
    counts.push_back(static_cast<uint8_t>(c.size()));
  }
  return counts;
}

SurfaceCoarseningParameters Parameters()
{
  SurfaceCoarseningParameters p;
  p.TargetEdgeLength = 6.0;
  p.MaximumDistance = 2.0;
  p.MaximumExteriorDistance = 2.0;
  p.ExteriorLabel = 1;
  return p;
}

int DuplicateTriangles(const std::vector<std::array<int64_t, 3>>& triangles)
{
  std::set<std::array<int64_t, 3>> seen;
  int duplicates = 0;
  for (auto t : triangles)
  {
    std::sort(t.begin(), t.end());
    duplicates += seen.insert(t).second ? 0 : 1;
  }
  return duplicates;
}

bool AllClosed(const Surface& s, std::string& error)
{
  tissuemesh::TissueTopology topology;
  if (!topology.Build(static_cast<int64_t>(s.Points.size() / 3), s.Triangles, s.Labels, 1, error))
  {
    return false;
  }
  for (size_t c = 0; c < topology.Labels.size(); ++c)
  {
    if (static_cast<int32_t>(c) != topology.Exterior && !topology.ClosedCells()[c])
    {
      error = "cell " + std::to_string(topology.Labels[c]) + " is open";
      return false;
    }
  }
  return true;
}

/// Coarsens a closed surface without protected lines, and checks that it stays a valid tissue
/// surface (closed cells, no two triangles on the same points) after some collapses.
void CoarsenAndCheck(Surface& s)
{
  std::string error;
  ASSERT_TRUE(AllClosed(s, error)) << error;
  std::vector<uint8_t> counts = CellCounts(s);
  std::vector<int32_t> junction;
  SurfaceCoarseningStatistics statistics;
  ASSERT_TRUE(CoarsenTissueSurface(s.Points, s.Triangles, s.Labels, counts, junction, {},
    Parameters(), statistics, error))
    << error;
  EXPECT_GT(statistics.Collapses, 0);
  EXPECT_EQ(DuplicateTriangles(s.Triangles), 0);
  EXPECT_TRUE(AllClosed(s, error)) << error;
}
} // namespace

TEST(SurfaceCoarsening, FineCubeComesOutLighterAndClosed)
{
  Surface s;
  AddTwoCubes(s, 12.0, 6); // edges of 2 against a target of 6
  const size_t before = s.Triangles.size();
  CoarsenAndCheck(s);
  EXPECT_LT(s.Triangles.size(), before / 2) << before << " triangles before";
  // Vertices are removed, never moved: every point still lies on a face of the cubes.
  for (size_t v = 0; v < s.Points.size() / 3; ++v)
  {
    int onFace = 0;
    for (int k = 0; k < 3; ++k)
    {
      const double x = s.Points[3 * v + k];
      onFace += (x == 0.0 || x == 12.0 || (k == 0 && x == 24.0)) ? 1 : 0;
    }
    EXPECT_GE(onFace, 1) << "point " << v;
  }
}

TEST(SurfaceCoarsening, NoTwoTrianglesOnTheSamePointsFromAFlatTetrahedron)
{
  // Cell 2 is a cube beside cell 3 and, apart from them, one flat tetrahedron: a square whose
  // two diagonals lie at heights 0 and h. Collapsing a side edge of the square keeps the link
  // condition on the points (the edge's two apices are its ends' only common neighbours) but
  // folds the tetrahedron into two triangles on the same three points.
  Surface s;
  AddTwoCubes(s, 12.0, 6);
  const double h = 0.05, x0 = 30.0;
  const int64_t p0 = s.AddPoint(x0, 0, 0), p1 = s.AddPoint(x0 + 1.5, 1.5, 0);
  const int64_t p2 = s.AddPoint(x0 + 1.5, 0, h), p3 = s.AddPoint(x0, 1.5, h);
  // Wound outward: p2 and p3 lie above the diagonal p0 p1.
  s.AddTriangle(p0, p1, p2, 2, 1);
  s.AddTriangle(p0, p3, p1, 2, 1);
  s.AddTriangle(p0, p2, p3, 2, 1);
  s.AddTriangle(p1, p3, p2, 2, 1);
  CoarsenAndCheck(s);
  // The tetrahedron keeps its four triangles: any collapse of it folds it.
  int onTetrahedron = 0;
  for (const auto& t : s.Triangles)
  {
    onTetrahedron += s.Points[3 * static_cast<size_t>(t[0])] >= x0 ? 1 : 0;
  }
  EXPECT_EQ(onTetrahedron, 4);
}

TEST(TissueTopology, TwoTrianglesOnTheSamePointsAreRefused)
{
  Surface s;
  AddTwoCubes(s, 2.0, 1);
  const auto t = s.Triangles[0];
  s.AddTriangle(t[2], t[1], t[0], 3, 1);
  tissuemesh::TissueTopology topology;
  std::string error;
  const int64_t points = static_cast<int64_t>(s.Points.size() / 3);
  EXPECT_FALSE(topology.Build(points, s.Triangles, s.Labels, 1, error));
  EXPECT_NE(error.find("same three points"), std::string::npos) << error;
}
