// SPDX-License-Identifier: BSD-3-Clause
// A hand-built conformal tissue for the optimiser's tests and benchmark: nx x ny x nz cubic cells
// of side `m` lattice steps, every wall between two cells (or a cell and the exterior) split into
// m x m squares of two triangles. All cells share their vertices (one complex, as the mesher
// makes it), each triangle carries the labels on either side and is wound so that its normal
// points from CellLabels[0] to CellLabels[1]. Cells are labelled 2.., the exterior is 1. A
// marching-cubes surface of a label image is not conformal, which is why this is built by hand.
#ifndef TestMeshOptimizationGrid_h
#define TestMeshOptimizationGrid_h

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace tissuemesh
{
namespace testing
{
struct GridTissue
{
  std::vector<double> Points; // x, y, z per vertex
  std::vector<std::array<int64_t, 3>> Triangles;
  std::vector<std::array<int64_t, 2>> Labels;
  int N[3] = { 0, 0, 0 };
  int M = 1;
  double Step = 1.0; // lattice step (physical)
  int64_t NumberOfPoints() const { return static_cast<int64_t>(this->Points.size() / 3); }
  /// Label of cell (a, b, c), or the exterior (1) outside the grid.
  int64_t CellLabel(int a, int b, int c) const
  {
    if (a < 0 || b < 0 || c < 0 || a >= N[0] || b >= N[1] || c >= N[2])
    {
      return 1;
    }
    return 2 + a + static_cast<int64_t>(N[0]) * (b + static_cast<int64_t>(N[1]) * c);
  }
};

inline GridTissue MakeGridTissue(int nx, int ny, int nz, int m, double step = 1.0)
{
  GridTissue g;
  g.N[0] = nx;
  g.N[1] = ny;
  g.N[2] = nz;
  g.M = m;
  g.Step = step;
  const int L[3] = { nx * m + 1, ny * m + 1, nz * m + 1 };
  std::vector<int64_t> id(static_cast<size_t>(L[0]) * L[1] * L[2], -1);
  auto index = [&](int i, int j, int k) { return (static_cast<size_t>(k) * L[1] + j) * L[0] + i; };
  for (int k = 0; k < L[2]; ++k)
    for (int j = 0; j < L[1]; ++j)
      for (int i = 0; i < L[0]; ++i)
      {
        if (i % m == 0 || j % m == 0 || k % m == 0)
        {
          id[index(i, j, k)] = g.NumberOfPoints();
          g.Points.push_back(i * step);
          g.Points.push_back(j * step);
          g.Points.push_back(k * step);
        }
      }
  // Walls normal to each axis: squares spanned by the two other axes, taken in the cyclic order
  // (axis+1, axis+2) so that their cross product points along +axis (low side -> high side).
  for (int axis = 0; axis < 3; ++axis)
  {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int w = 0; w <= g.N[axis]; ++w)
    {
      const int plane = w * m;
      for (int b = 0; b < L[v] - 1; ++b)
        for (int a = 0; a < L[u] - 1; ++a)
        {
          int cell[3];
          cell[u] = a / m;
          cell[v] = b / m;
          cell[axis] = w - 1;
          const int64_t low = g.CellLabel(cell[0], cell[1], cell[2]);
          cell[axis] = w;
          const int64_t high = g.CellLabel(cell[0], cell[1], cell[2]);
          int64_t corner[4];
          const int du[4] = { 0, 1, 1, 0 }, dv[4] = { 0, 0, 1, 1 };
          for (int c = 0; c < 4; ++c)
          {
            int p[3];
            p[axis] = plane;
            p[u] = a + du[c];
            p[v] = b + dv[c];
            corner[c] = id[index(p[0], p[1], p[2])];
          }
          // Alternate the diagonal so that the triangulation has no preferred direction.
          if ((a + b) % 2 == 0)
          {
            g.Triangles.push_back({ corner[0], corner[1], corner[2] });
            g.Triangles.push_back({ corner[0], corner[2], corner[3] });
          }
          else
          {
            g.Triangles.push_back({ corner[0], corner[1], corner[3] });
            g.Triangles.push_back({ corner[1], corner[2], corner[3] });
          }
          g.Labels.push_back({ low, high });
          g.Labels.push_back({ low, high });
        }
    }
  }
  return g;
}

/// Adds a uniform random offset in [-amplitude, amplitude] to every coordinate (fixed seed).
inline void Perturb(std::vector<double>& points, double amplitude, uint32_t seed)
{
  std::mt19937 rng(seed);
  for (double& x : points)
  {
    x += amplitude * (2.0 * (rng() / 4294967295.0) - 1.0);
  }
}
} // namespace testing
} // namespace tissuemesh

#endif
