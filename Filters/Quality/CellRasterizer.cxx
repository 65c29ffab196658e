// SPDX-License-Identifier: BSD-3-Clause
// Voxelisation of one closed cell of the mesh by row crossings, for the Dice overlap of the
// authors' region criterion. Rows run along x; each outward-oriented triangle that a row crosses
// adds +1 (entering) or -1 (leaving) at the crossing, and the voxels of the row whose centre has
// a positive winding number are inside.
#include "QualityCriteria.h"

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
namespace quality
{
namespace
{
// Edge function of the (y, z) projection, always evaluated from the lower vertex id to the
// higher one so that two triangles sharing an edge compute the same number.
double EdgeFunction(const double* pa, const double* pb, double y, double z)
{
  return (pb[1] - pa[1]) * (z - pa[2]) - (pb[2] - pa[2]) * (y - pa[1]);
}

struct Crossing
{
  double X;
  int Winding;
  bool operator<(const Crossing& o) const { return X < o.X || (X == o.X && Winding < o.Winding); }
};
} // namespace

std::vector<std::pair<int64_t, int64_t>> CellVoxelRuns(
  const TissueTopology& topology, const double* points, int32_t cell, const VoxelGrid& grid)
{
  std::vector<std::pair<int64_t, int64_t>> runs;
  if (cell < 0 || cell >= topology.CellTriangles.Rows() || grid.Dimensions[0] <= 0 ||
    grid.Dimensions[1] <= 0 || grid.Dimensions[2] <= 0 || !(grid.Spacing[0] > 0) ||
    !(grid.Spacing[1] > 0) || !(grid.Spacing[2] > 0))
  {
    return runs;
  }
  // Rows (j, k) covered by the cell's bounding box.
  double lo[3] = { 1e300, 1e300, 1e300 }, hi[3] = { -1e300, -1e300, -1e300 };
  for (const int32_t* it = topology.CellTriangles.Begin(cell);
       it != topology.CellTriangles.End(cell); ++it)
  {
    for (int32_t v : topology.Triangles[std::abs(*it) - 1])
    {
      for (int i = 0; i < 3; ++i)
      {
        lo[i] = std::min(lo[i], points[3 * v + i]);
        hi[i] = std::max(hi[i], points[3 * v + i]);
      }
    }
  }
  int64_t first[3], last[3];
  for (int i = 0; i < 3; ++i)
  {
    first[i] = std::max<int64_t>(0, static_cast<int64_t>(
      std::ceil((lo[i] - grid.Origin[i]) / grid.Spacing[i])));
    last[i] = std::min<int64_t>(grid.Dimensions[i] - 1, static_cast<int64_t>(
      std::floor((hi[i] - grid.Origin[i]) / grid.Spacing[i])));
    if (!(lo[i] <= hi[i]) || first[i] > last[i])
    {
      return runs;
    }
  }
  const int64_t nj = last[1] - first[1] + 1;
  const int64_t nk = last[2] - first[2] + 1;
  std::vector<std::vector<Crossing>> rows(static_cast<size_t>(nj * nk));

  for (const int32_t* it = topology.CellTriangles.Begin(cell);
       it != topology.CellTriangles.End(cell); ++it)
  {
    const auto& tri = topology.Triangles[std::abs(*it) - 1];
    int32_t ids[3] = { tri[0], tri[1], tri[2] };
    if (*it < 0)
    {
      std::swap(ids[1], ids[2]); // orient outward from the cell
    }
    const double* p[3] = { points + 3 * ids[0], points + 3 * ids[1], points + 3 * ids[2] };
    // Outward normal's x component, times 2 area: its sign says entering (< 0) or leaving.
    const double nx = (p[1][1] - p[0][1]) * (p[2][2] - p[0][2]) -
      (p[1][2] - p[0][2]) * (p[2][1] - p[0][1]);
    if (nx == 0.0)
    {
      continue; // edge-on: no row crosses its interior
    }
    const int winding = nx < 0.0 ? +1 : -1;
    const double orient = nx > 0.0 ? 1.0 : -1.0;
    double ylo = std::min({ p[0][1], p[1][1], p[2][1] });
    double yhi = std::max({ p[0][1], p[1][1], p[2][1] });
    double zlo = std::min({ p[0][2], p[1][2], p[2][2] });
    double zhi = std::max({ p[0][2], p[1][2], p[2][2] });
    const int64_t j0 = std::max(first[1],
      static_cast<int64_t>(std::ceil((ylo - grid.Origin[1]) / grid.Spacing[1])));
    const int64_t j1 = std::min(last[1],
      static_cast<int64_t>(std::floor((yhi - grid.Origin[1]) / grid.Spacing[1])));
    const int64_t k0 = std::max(first[2],
      static_cast<int64_t>(std::ceil((zlo - grid.Origin[2]) / grid.Spacing[2])));
    const int64_t k1 = std::min(last[2],
      static_cast<int64_t>(std::floor((zhi - grid.Origin[2]) / grid.Spacing[2])));
    for (int64_t k = k0; k <= k1; ++k)
    {
      const double z = grid.Origin[2] + k * grid.Spacing[2];
      for (int64_t j = j0; j <= j1; ++j)
      {
        const double y = grid.Origin[1] + j * grid.Spacing[1];
        bool inside = true;
        double bary[3];
        for (int e = 0; e < 3 && inside; ++e)
        {
          const int32_t a = ids[e], b = ids[(e + 1) % 3];
          const double sign = a < b ? 1.0 : -1.0;
          const double f = a < b ? EdgeFunction(points + 3 * a, points + 3 * b, y, z)
                                 : EdgeFunction(points + 3 * b, points + 3 * a, y, z);
          const double side = orient * sign * f; // > 0 inside the triangle
          // On the edge: the point belongs to the triangle on the positive side of the
          // canonical (low id -> high id) edge, so it is counted once.
          inside = side > 0.0 || (side == 0.0 && orient * sign > 0.0);
          bary[(e + 2) % 3] = side; // weight of the vertex opposite edge e
        }
        if (!inside)
        {
          continue;
        }
        const double total = bary[0] + bary[1] + bary[2];
        double x;
        if (total > 0.0)
        {
          x = (bary[0] * p[0][0] + bary[1] * p[1][0] + bary[2] * p[2][0]) / total;
        }
        else
        {
          x = p[0][0];
        }
        rows[static_cast<size_t>((k - first[2]) * nj + (j - first[1]))].push_back({ x, winding });
      }
    }
  }

  for (int64_t k = 0; k < nk; ++k)
  {
    for (int64_t j = 0; j < nj; ++j)
    {
      auto& row = rows[static_cast<size_t>(k * nj + j)];
      if (row.empty())
      {
        continue;
      }
      std::sort(row.begin(), row.end());
      const int64_t base = grid.Dimensions[0] * ((k + first[2]) * grid.Dimensions[1] + j + first[1]);
      int w = 0;
      for (size_t r = 0; r < row.size(); ++r)
      {
        const int before = w;
        w += row[r].Winding;
        if (before <= 0 && w > 0 && r + 1 < row.size())
        {
          // Inside from row[r].X up to the crossing that brings the winding back to 0.
          size_t s = r + 1;
          int ws = w;
          for (; s < row.size(); ++s)
          {
            ws += row[s].Winding;
            if (ws <= 0)
            {
              break;
            }
          }
          if (s == row.size())
          {
            break; // unbalanced crossings (open cell): stop this row
          }
          const double xin = row[r].X, xout = row[s].X;
          const int64_t i0 = std::max<int64_t>(0,
            static_cast<int64_t>(std::ceil((xin - grid.Origin[0]) / grid.Spacing[0])));
          int64_t i1 = std::min<int64_t>(grid.Dimensions[0] - 1,
            static_cast<int64_t>(std::ceil((xout - grid.Origin[0]) / grid.Spacing[0])) - 1);
          if (i1 >= i0)
          {
            runs.emplace_back(base + i0, i1 - i0 + 1);
          }
          w = ws;
          r = s;
        }
      }
    }
  }
  return runs;
}

} // namespace quality
} // namespace tissuemesh
