// SPDX-License-Identifier: BSD-3-Clause
// TetrahedraSurface (VTK-free): stray pieces of a label (a tetrahedron of one cell inside
// another, a bubble of exterior inside a cell) join the label around them; a cell's largest
// piece, a second piece of many tetrahedra and the exterior on the hull stay as they are. A cell
// in two fans around an edge ends in one, whatever the labels between its fans.
#include "TetrahedraSurface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace
{
using tissuemesh::detail::AbsorbStrayPieces;
using tissuemesh::detail::FaceNeighbours;
using tissuemesh::detail::RepairNonManifoldEdges;
using tissuemesh::detail::TetrahedralMesh;

/// An n x n x n block of unit cubes, each cut into the 6 tetrahedra around its main diagonal
/// (consistent between neighbouring cubes). Tetrahedra 6c .. 6c+5 belong to cube
/// c = (k n + j) n + i.
TetrahedralMesh CubeBlock(int n)
{
  TetrahedralMesh mesh;
  const int m = n + 1;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i)
        mesh.Points.insert(mesh.Points.end(), { double(i), double(j), double(k) });
  auto id = [m](int i, int j, int k) { return static_cast<int64_t>((k * m + j) * m + i); };
  const int permutations[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 },
    { 2, 1, 0 } };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : permutations)
        {
          int c[3] = { i, j, k };
          std::array<int64_t, 4> tet;
          tet[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s)
          {
            ++c[p[s]];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          // Odd permutations give negatively oriented tetrahedra: swap two vertices.
          const bool odd = (p[0] == 0 && p[1] == 2) || (p[0] == 1 && p[1] == 0) ||
            (p[0] == 2 && p[1] == 1);
          if (odd)
          {
            std::swap(tet[2], tet[3]);
          }
          mesh.Tetrahedra.push_back(tet);
        }
  mesh.Labels.assign(mesh.Tetrahedra.size(), 1);
  return mesh;
}

int64_t Cube(int n, int i, int j, int k)
{
  return (static_cast<int64_t>(k) * n + j) * n + i;
}
} // namespace

TEST(TetrahedraSurface, StrayPiecesJoinTheLabelAroundThem)
{
  const int n = 6;
  TetrahedralMesh mesh = CubeBlock(n);
  std::vector<int32_t> labels(mesh.Tetrahedra.size(), 1);
  // Cell 2: a 2 x 2 x 2 block of cubes (48 tetrahedra), and apart from it one tetrahedron.
  for (int k = 1; k < 3; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 3; ++i)
        for (int t = 0; t < 6; ++t)
          labels[static_cast<size_t>(6 * Cube(n, i, j, k) + t)] = 2;
  const size_t strayTetrahedron = static_cast<size_t>(6 * Cube(n, 4, 4, 4) + 1);
  labels[strayTetrahedron] = 2;
  // Cell 3: two cubes of 6 tetrahedra each, far apart: a second piece of many tetrahedra.
  for (int t = 0; t < 6; ++t)
  {
    labels[static_cast<size_t>(6 * Cube(n, 4, 1, 1) + t)] = 3;
    labels[static_cast<size_t>(6 * Cube(n, 1, 4, 4) + t)] = 3;
  }
  // Exterior: one tetrahedron inside cell 1 (a bubble) and the whole layer z < 1 (on the hull).
  const size_t bubble = static_cast<size_t>(6 * Cube(n, 4, 2, 3) + 3);
  labels[bubble] = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      for (int t = 0; t < 6; ++t)
        labels[static_cast<size_t>(6 * Cube(n, i, j, 0) + t)] = 0;
  std::vector<int32_t> before = labels;

  const auto neighbours = FaceNeighbours(mesh);
  const int64_t changed = AbsorbStrayPieces(mesh, neighbours, labels);
  EXPECT_EQ(changed, 2);
  EXPECT_EQ(labels[strayTetrahedron], 1);
  EXPECT_EQ(labels[bubble], 1);
  for (size_t t = 0; t < labels.size(); ++t)
  {
    if (t != strayTetrahedron && t != bubble)
    {
      EXPECT_EQ(labels[t], before[t]) << "tetrahedron " << t;
    }
  }
  // A cell of one cube keeps a stray tetrahedron: it is a seventh of its volume.
  labels = before;
  const size_t small = static_cast<size_t>(6 * Cube(n, 3, 3, 1) + 2);
  for (int t = 0; t < 6; ++t)
  {
    labels[static_cast<size_t>(6 * Cube(n, 1, 1, 4) + t)] = 4;
  }
  labels[small] = 4;
  EXPECT_EQ(AbsorbStrayPieces(mesh, neighbours, labels), 2);
  EXPECT_EQ(labels[small], 4);
}

TEST(TetrahedraSurface, WhatStaysAndWhatGoesFirst)
{
  const int n = 8;
  TetrahedralMesh mesh = CubeBlock(n);
  const auto neighbours = FaceNeighbours(mesh);
  std::vector<int32_t> labels(mesh.Tetrahedra.size(), 1);
  auto tet = [&](int i, int j, int k, int t) {
    return static_cast<size_t>(6 * Cube(n, i, j, k) + t);
  };
  // Cell 5 is one tetrahedron: its largest piece.
  labels[tet(6, 6, 6, 0)] = 5;
  // A tetrahedron of exterior with a face on the hull (x = 0): the outside, not a bubble.
  labels[tet(0, 4, 4, 3)] = 0;
  // Cell 6: a 2 x 2 x 2 block of cubes (volume 8) and two stray pieces, one tetrahedron (1/6)
  // and two (1/3). Its budget, 5 % of 8.5, takes either piece but not both: the smaller goes.
  for (int k = 1; k < 3; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 3; ++i)
        for (int t = 0; t < 6; ++t)
          labels[tet(i, j, k, t)] = 6;
  const size_t single = tet(5, 1, 5, 0);
  const size_t pair[2] = { tet(1, 5, 5, 0), tet(1, 5, 5, 1) }; // sharing a face
  labels[single] = 6;
  labels[pair[0]] = labels[pair[1]] = 6;
  const std::vector<int32_t> before = labels;
  EXPECT_EQ(AbsorbStrayPieces(mesh, neighbours, labels), 1);
  EXPECT_EQ(labels[single], 1);
  EXPECT_EQ(labels[pair[0]], 6);
  EXPECT_EQ(labels[pair[1]], 6);
  EXPECT_EQ(labels[tet(6, 6, 6, 0)], 5);
  EXPECT_EQ(labels[tet(0, 4, 4, 3)], 0);

  // A label to keep gives nothing (cell 6) and takes nothing (cell 1: the bubble inside it,
  // its only neighbour, stays); a flagged tetrahedron keeps its piece.
  labels = before;
  const size_t bubble = tet(4, 4, 2, 2), flagged = tet(4, 2, 6, 1);
  labels[bubble] = 0;
  labels[flagged] = 0;
  std::vector<char> keepLabels(7, 0), keepTetrahedra(labels.size(), 0);
  keepLabels[6] = 1;
  EXPECT_EQ(AbsorbStrayPieces(mesh, neighbours, labels, keepTetrahedra, keepLabels), 2);
  EXPECT_EQ(labels[single], 6);
  keepLabels.assign(7, 0);
  keepLabels[1] = 1;
  keepTetrahedra[flagged] = 1;
  labels = before;
  labels[bubble] = 0;
  labels[flagged] = 0;
  EXPECT_EQ(AbsorbStrayPieces(mesh, neighbours, labels, keepTetrahedra, keepLabels), 0);
  EXPECT_EQ(labels[bubble], 0);
  EXPECT_EQ(labels[flagged], 0);
}

/// Five tetrahedra around the edge from (0, 0, -1) to (0, 0, 1), tetrahedron i between the ring
/// points i and i + 1 (positively oriented, like the block's).
TetrahedralMesh EdgeRing()
{
  TetrahedralMesh mesh;
  mesh.Points = { 0, 0, -1, 0, 0, 1 };
  const int n = 5;
  for (int i = 0; i < n; ++i)
  {
    const double a = 2.0 * 3.14159265358979 * i / n;
    mesh.Points.insert(mesh.Points.end(), { std::cos(a), std::sin(a), 0.0 });
  }
  for (int i = 0; i < n; ++i)
  {
    mesh.Tetrahedra.push_back({ 0, 1, 2 + i, 2 + (i + 1) % n });
  }
  mesh.Labels.assign(mesh.Tetrahedra.size(), 1);
  return mesh;
}

/// Whether each label's tetrahedra around the ring form one run (cyclically).
bool OneRunPerLabel(const std::vector<int32_t>& ring)
{
  const size_t n = ring.size();
  std::vector<int32_t> starts;
  for (size_t i = 0; i < n; ++i)
  {
    if (ring[i] != ring[(i + n - 1) % n])
    {
      starts.push_back(ring[i]);
    }
  }
  std::sort(starts.begin(), starts.end());
  return std::adjacent_find(starts.begin(), starts.end()) == starts.end();
}

TEST(TetrahedraSurface, TwoFansOfACellAroundAnEdgeBecomeOne)
{
  const TetrahedralMesh mesh = EdgeRing();
  const auto neighbours = FaceNeighbours(mesh);
  std::vector<std::array<int64_t, 3>> triangles;
  std::vector<std::array<int32_t, 2>> cells;
  // Cell 1 in two fans, 3 between them on one side, 2 and 4 on the other. The most frequent
  // label around the edge is a tie, and the lowest of it, 2, does not touch the first fan:
  // handing that fan to 2 would give 2 two fans, which it would hand back.
  std::vector<int32_t> labels = { 1, 3, 1, 2, 4 };
  EXPECT_GT(RepairNonManifoldEdges(mesh, neighbours, labels, triangles, cells), 0);
  EXPECT_TRUE(OneRunPerLabel(labels)) << labels[0] << labels[1] << labels[2] << labels[3]
                                      << labels[4];
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 1), 1);
  // The same with the labels turned around the ring, so that either fan may go first.
  for (int shift = 1; shift < 5; ++shift)
  {
    std::vector<int32_t> ring = { 1, 3, 1, 2, 4 };
    std::rotate(ring.begin(), ring.begin() + shift, ring.end());
    RepairNonManifoldEdges(mesh, neighbours, ring, triangles, cells);
    EXPECT_TRUE(OneRunPerLabel(ring)) << "shift " << shift;
    EXPECT_EQ(std::count(ring.begin(), ring.end(), 1), 1) << "shift " << shift;
  }
}
