// SPDX-License-Identifier: BSD-3-Clause
// The criteria measured on the label image itself (see ImageReference.h).
#include "ImageReference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

namespace tissuemesh
{
namespace quality
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

// The first and last voxel of one row (fixed j, k) of one cell.
struct RowExtent
{
  int64_t J, K, First, Last;
};

template <typename T>
void CollectRowExtents(const T* data, const std::array<int64_t, 3>& d,
  const std::unordered_map<int64_t, size_t>& index, std::vector<std::vector<RowExtent>>& rows,
  std::vector<int64_t>& voxels)
{
  for (int64_t k = 0; k < d[2]; ++k)
  {
    for (int64_t j = 0; j < d[1]; ++j)
    {
      const T* row = data + d[0] * (j + d[1] * k);
      int64_t i = 0;
      while (i < d[0])
      {
        const T v = row[i];
        int64_t e = i + 1;
        while (e < d[0] && row[e] == v)
        {
          ++e;
        }
        auto it = index.find(static_cast<int64_t>(v));
        if (it != index.end())
        {
          auto& r = rows[it->second];
          voxels[it->second] += e - i;
          if (!r.empty() && r.back().J == j && r.back().K == k)
          {
            r.back().Last = e - 1; // a later run of the same cell in this row
          }
          else
          {
            r.push_back({ j, k, i, e - 1 });
          }
        }
        i = e;
      }
    }
  }
}

void Unit(double v[3])
{
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int i = 0; i < 3; ++i)
  {
    v[i] /= l;
  }
}

void Cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
} // namespace

bool NearImageBox(const double* p, const QualityImage& image, double marginVoxels)
{
  for (int i = 0; i < 3; ++i)
  {
    const double a = image.Origin[i];
    const double b = image.Origin[i] + (image.Dimensions[i] - 1) * image.Spacing[i];
    const double margin = (0.5 + marginVoxels) * std::abs(image.Spacing[i]);
    if (p[i] < std::min(a, b) + margin || p[i] > std::max(a, b) - margin)
    {
      return true;
    }
  }
  return false;
}

std::vector<double> VoxelCellConvexities(
  const QualityImage& image, const std::vector<int64_t>& labels, const ParallelFor& parallelFor)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> convexity(labels.size(), nan);
  if (!image.Data || image.NumberOfVoxels() <= 0)
  {
    return convexity;
  }
  std::unordered_map<int64_t, size_t> index;
  for (size_t i = 0; i < labels.size(); ++i)
  {
    index.emplace(labels[i], i);
  }
  std::vector<std::vector<RowExtent>> rows(labels.size());
  std::vector<int64_t> voxels(labels.size(), 0);
  WithLabels(image,
    [&](const auto* data) { CollectRowExtents(data, image.Dimensions, index, rows, voxels); });
  const auto& s = image.Spacing;
  const double voxelVolume = std::abs(s[0] * s[1] * s[2]);
  parallelFor(static_cast<int64_t>(labels.size()), [&](int64_t begin, int64_t end) {
    std::vector<double> xyz;
    for (int64_t c = begin; c < end; ++c)
    {
      xyz.clear();
      for (const RowExtent& r : rows[c])
      {
        for (double x : { r.First - 0.5, r.Last + 0.5 })
        {
          for (double y : { r.J - 0.5, r.J + 0.5 })
          {
            for (double z : { r.K - 0.5, r.K + 0.5 })
            {
              xyz.push_back(image.Origin[0] + x * s[0]);
              xyz.push_back(image.Origin[1] + y * s[1]);
              xyz.push_back(image.Origin[2] + z * s[2]);
            }
          }
        }
      }
      const double hull = ConvexHullVolume(xyz);
      if (voxels[c] > 0 && hull > 0.0)
      {
        convexity[c] = voxels[c] * voxelVolume / hull;
      }
    }
  });
  return convexity;
}

std::vector<std::array<int64_t, 3>> NextCornersAlongJunctions(const std::vector<double>& corners,
  const std::vector<std::array<int64_t, 4>>& canonicalLabels, int64_t exteriorLabel)
{
  // Corners by each triple of their labels that holds the exterior.
  const size_t n = canonicalLabels.size();
  std::map<std::array<int64_t, 3>, std::vector<int64_t>> byLine;
  auto lines = [&](const std::array<int64_t, 4>& l, std::array<std::array<int64_t, 3>, 3>& out) {
    // l is sorted with one exterior; the three lines are the exterior with each pair of cells.
    std::array<int64_t, 3> cells{};
    int k = 0;
    for (int64_t x : l)
    {
      if (x != exteriorLabel && k < 3)
      {
        cells[k++] = x;
      }
    }
    const int pairs[3][2] = { { 0, 1 }, { 1, 2 }, { 0, 2 } };
    for (int p = 0; p < 3; ++p)
    {
      std::array<int64_t, 3> t{ { exteriorLabel, cells[pairs[p][0]], cells[pairs[p][1]] } };
      std::sort(t.begin(), t.end());
      out[p] = t;
    }
    return k == 3;
  };
  std::vector<char> surface(n, 0);
  std::vector<std::array<std::array<int64_t, 3>, 3>> cornerLines(n);
  for (size_t i = 0; i < n; ++i)
  {
    const auto& l = canonicalLabels[i];
    const int exteriors = static_cast<int>(std::count(l.begin(), l.end(), exteriorLabel));
    const bool distinct = std::adjacent_find(l.begin(), l.end()) == l.end();
    if (exteriors == 1 && distinct && lines(l, cornerLines[i]))
    {
      surface[i] = 1;
      for (const auto& t : cornerLines[i])
      {
        byLine[t].push_back(static_cast<int64_t>(i));
      }
    }
  }
  std::vector<std::array<int64_t, 3>> next(n, { { -1, -1, -1 } });
  for (size_t i = 0; i < n; ++i)
  {
    if (!surface[i])
    {
      continue;
    }
    for (int p = 0; p < 3; ++p)
    {
      double best = std::numeric_limits<double>::infinity();
      for (int64_t j : byLine[cornerLines[i][p]])
      {
        if (j == static_cast<int64_t>(i))
        {
          continue;
        }
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a)
        {
          const double d = corners[3 * j + a] - corners[3 * i + a];
          d2 += d * d;
        }
        if (d2 > 0.0 && d2 < best)
        {
          best = d2;
          next[i][p] = j;
        }
      }
    }
  }
  return next;
}

std::vector<SurfaceCorner> ImageCornerGraphAngles(const std::vector<double>& corners,
  const std::vector<std::array<int64_t, 4>>& labels, int64_t exteriorLabel, int64_t* unmeasured)
{
  std::vector<std::array<int64_t, 4>> canonical(labels);
  for (auto& l : canonical)
  {
    for (auto& x : l)
    {
      x = x == 0 ? exteriorLabel : x;
    }
    std::sort(l.begin(), l.end());
  }
  const auto next = NextCornersAlongJunctions(corners, canonical, exteriorLabel);
  std::vector<SurfaceCorner> out;
  int64_t missed = 0;
  for (size_t i = 0; i < canonical.size(); ++i)
  {
    const auto& l = canonical[i];
    if (std::count(l.begin(), l.end(), exteriorLabel) != 1 ||
      std::adjacent_find(l.begin(), l.end()) != l.end())
    {
      continue; // not a surface corner
    }
    if (next[i][0] < 0 || next[i][1] < 0 || next[i][2] < 0)
    {
      ++missed;
      continue;
    }
    // Unit directions of the lines (cells 0-1, 1-2, 0-2), the normal of the plane through
    // their tips, and each direction's angle in that plane.
    double d[3][3];
    for (int p = 0; p < 3; ++p)
    {
      for (int a = 0; a < 3; ++a)
      {
        d[p][a] = corners[3 * next[i][p] + a] - corners[3 * i + a];
      }
      Unit(d[p]);
    }
    double e1[3], e2[3], normal[3];
    for (int a = 0; a < 3; ++a)
    {
      e1[a] = d[1][a] - d[0][a];
      e2[a] = d[2][a] - d[0][a];
    }
    Cross(e1, e2, normal);
    const double nl = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(nl > 1e-12))
    {
      ++missed;
      continue;
    }
    for (double& x : normal)
    {
      x /= nl;
    }
    double u[3], w[3];
    const double dn = d[0][0] * normal[0] + d[0][1] * normal[1] + d[0][2] * normal[2];
    for (int a = 0; a < 3; ++a)
    {
      u[a] = d[0][a] - dn * normal[a];
    }
    Unit(u);
    Cross(normal, u, w);
    double phi[3];
    for (int p = 0; p < 3; ++p)
    {
      const double x = d[p][0] * u[0] + d[p][1] * u[1] + d[p][2] * u[2];
      const double y = d[p][0] * w[0] + d[p][1] * w[1] + d[p][2] * w[2];
      phi[p] = std::atan2(y, x);
      if (phi[p] < 0.0)
      {
        phi[p] += 2.0 * Pi;
      }
    }
    // The sector between two lines that does not hold the third is the angle of the cell the
    // two lines share: lines 0-1 and 0-2 bound cell 0, 0-1 and 1-2 cell 1, 1-2 and 0-2 cell 2.
    auto sector = [&](int a, int b, int other) {
      double s = std::abs(phi[b] - phi[a]);
      const double lo = std::min(phi[a], phi[b]), hi = std::max(phi[a], phi[b]);
      const bool inside = phi[other] > lo && phi[other] < hi;
      return inside ? 2.0 * Pi - s : s;
    };
    SurfaceCorner c;
    c.Vertex = static_cast<int32_t>(i);
    int k = 0;
    for (int64_t x : l)
    {
      if (x != exteriorLabel)
      {
        c.Cells[k++] = static_cast<int32_t>(x);
      }
    }
    c.Angles = { { sector(0, 2, 1), sector(0, 1, 2), sector(1, 2, 0) } };
    out.push_back(c);
  }
  if (unmeasured)
  {
    *unmeasured = missed;
  }
  return out;
}

} // namespace quality
} // namespace tissuemesh
