// SPDX-License-Identifier: BSD-3-Clause
// The criteria measured on the label image itself (see ImageReference.h).
#include "ImageReference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <type_traits>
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

// The vertices of the 2-D convex hull of points sorted lexicographically (Andrew's monotone chain,
// collinear points dropped); fewer than 3 points are all kept. Exact integer arithmetic.
void PlaneHull(const std::vector<std::array<int64_t, 2>>& pts, std::vector<std::array<int64_t, 2>>& hull)
{
  hull.clear();
  if (pts.size() < 3)
  {
    hull = pts;
    return;
  }
  auto cross = [](const std::array<int64_t, 2>& o, const std::array<int64_t, 2>& a,
                 const std::array<int64_t, 2>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  hull.assign(2 * pts.size(), { { 0, 0 } });
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i)
  {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0)
    {
      --k;
    }
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;)
  {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0)
    {
      --k;
    }
    hull[k++] = pts[i];
  }
  hull.resize(k - 1); // the last point repeats the first
}

// The voxel corners (integer corner indices x, y, z) that can be vertices of the hull of a cell's
// voxels: in each plane z = const of corners, the vertices of the 2-D hull of the row ends there
// (a point inside the hull of its own plane is inside the 3-D hull). Exact integer arithmetic.
std::vector<std::array<int64_t, 3>> HullCandidates(const std::vector<RowExtent>& rows)
{
  // Per corner plane z and corner row y: the smallest and largest corner x (each voxel row
  // touches two corner rows in two corner planes), sorted by z then y.
  struct CornerRow
  {
    int64_t Z, Y, First, Last;
  };
  std::vector<CornerRow> corner;
  corner.reserve(4 * rows.size());
  for (const RowExtent& r : rows)
  {
    for (int64_t z : { r.K, r.K + 1 })
    {
      for (int64_t y : { r.J, r.J + 1 })
      {
        corner.push_back({ z, y, r.First, r.Last + 1 });
      }
    }
  }
  std::sort(corner.begin(), corner.end(),
    [](const CornerRow& a, const CornerRow& b) { return a.Z != b.Z ? a.Z < b.Z : a.Y < b.Y; });
  size_t merged = 0;
  for (size_t i = 0; i < corner.size(); ++i)
  {
    if (merged > 0 && corner[merged - 1].Z == corner[i].Z && corner[merged - 1].Y == corner[i].Y)
    {
      corner[merged - 1].First = std::min(corner[merged - 1].First, corner[i].First);
      corner[merged - 1].Last = std::max(corner[merged - 1].Last, corner[i].Last);
    }
    else
    {
      corner[merged++] = corner[i];
    }
  }
  corner.resize(merged);
  std::vector<std::array<int64_t, 3>> out;
  std::vector<std::array<int64_t, 2>> pts, hull;
  for (size_t b = 0; b < corner.size();)
  {
    // Points (y, x) of one plane, sorted by y then x.
    pts.clear();
    size_t e = b;
    for (; e < corner.size() && corner[e].Z == corner[b].Z; ++e)
    {
      pts.push_back({ { corner[e].Y, corner[e].First } });
      if (corner[e].Last != corner[e].First)
      {
        pts.push_back({ { corner[e].Y, corner[e].Last } });
      }
    }
    PlaneHull(pts, hull);
    for (const auto& p : hull)
    {
      out.push_back({ { p[1], p[0], corner[b].Z } });
    }
    b = e;
  }
  return out;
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

bool NearImageBox(const double* p, const LabelImageBuffer& image, double marginVoxels)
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
  const LabelImageBuffer& image, const std::vector<int64_t>& labels, const ParallelFor& parallelFor)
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
    for (int64_t c = begin; c < end; ++c)
    {
      // Corner index n is the face between voxels n - 1 and n: the hull in corner units times
      // the voxel volume.
      const double hull = GridConvexHullVolume(HullCandidates(rows[c])) * voxelVolume;
      if (voxels[c] > 0 && hull > 0.0)
      {
        convexity[c] = voxels[c] * voxelVolume / hull;
      }
    }
  });
  return convexity;
}

bool CornerGraphAngles(const double p[3], const double next[3][3], std::array<double, 3>& angles)
{
  // Unit directions of the lines, the normal of the plane through their tips, and each
  // direction's angle in that plane.
  double d[3][3];
  for (int k = 0; k < 3; ++k)
  {
    for (int a = 0; a < 3; ++a)
    {
      d[k][a] = next[k][a] - p[a];
    }
    const double l = std::sqrt(d[k][0] * d[k][0] + d[k][1] * d[k][1] + d[k][2] * d[k][2]);
    if (!(l > 0.0))
    {
      return false;
    }
    Unit(d[k]);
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
    return false;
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
  for (int k = 0; k < 3; ++k)
  {
    const double x = d[k][0] * u[0] + d[k][1] * u[1] + d[k][2] * u[2];
    const double y = d[k][0] * w[0] + d[k][1] * w[1] + d[k][2] * w[2];
    phi[k] = std::atan2(y, x);
    if (phi[k] < 0.0)
    {
      phi[k] += 2.0 * Pi;
    }
  }
  // Lines 0-1 and 0-2 bound cell 0, 0-1 and 1-2 cell 1, 1-2 and 0-2 cell 2.
  auto sector = [&](int a, int b, int other) {
    const double s = std::abs(phi[b] - phi[a]);
    const double lo = std::min(phi[a], phi[b]), hi = std::max(phi[a], phi[b]);
    return phi[other] > lo && phi[other] < hi ? 2.0 * Pi - s : s;
  };
  angles = { { sector(0, 2, 1), sector(0, 1, 2), sector(1, 2, 0) } };
  return true;
}

std::vector<SurfaceCorner> ImageCornerGraphAngles(
  const ImageCellComplex& complex, int64_t exteriorLabel, int64_t* unmeasured)
{
  // The junction lines at each corner, by their labels.
  std::vector<std::map<std::array<int64_t, 3>, int64_t>> lines(complex.Corners.size());
  for (size_t i = 0; i < complex.Lines.size(); ++i)
  {
    const ComplexLine& line = complex.Lines[i];
    if (line.Kind != ComplexLineKind::Junction || line.Closed || line.First < 0 || line.Last < 0 ||
      line.First == line.Last)
    {
      continue;
    }
    for (int64_t end : { line.First, line.Last })
    {
      lines[end].emplace(line.Labels, static_cast<int64_t>(i)); // the first of a triple
    }
  }
  std::vector<SurfaceCorner> out;
  int64_t missed = 0;
  for (size_t c = 0; c < complex.Corners.size(); ++c)
  {
    const ComplexCorner& corner = complex.Corners[c];
    const auto& l = corner.Labels;
    if (corner.OnImageBox || l.size() != 4 ||
      std::count(l.begin(), l.end(), exteriorLabel) != 1)
    {
      continue; // not a surface corner of the tissue
    }
    std::array<int64_t, 3> cells{};
    int k = 0;
    for (int64_t x : l)
    {
      if (x != exteriorLabel)
      {
        cells[k++] = x;
      }
    }
    const int pairs[3][2] = { { 0, 1 }, { 1, 2 }, { 0, 2 } };
    double next[3][3];
    bool found = true;
    for (int p = 0; p < 3 && found; ++p)
    {
      std::array<int64_t, 3> key{ { exteriorLabel, cells[pairs[p][0]], cells[pairs[p][1]] } };
      std::sort(key.begin(), key.end());
      auto it = lines[c].find(key);
      found = it != lines[c].end();
      if (found)
      {
        const ComplexLine& line = complex.Lines[it->second];
        const int64_t other = line.First == static_cast<int64_t>(c) ? line.Last : line.First;
        for (int a = 0; a < 3; ++a)
        {
          next[p][a] = complex.Corners[other].Position[a];
        }
      }
    }
    SurfaceCorner s;
    if (!found || !CornerGraphAngles(corner.Position.data(), next, s.Angles))
    {
      ++missed;
      continue;
    }
    s.Vertex = static_cast<int32_t>(c);
    for (int i = 0; i < 3; ++i)
    {
      s.Cells[i] = static_cast<int32_t>(cells[i]);
    }
    out.push_back(s);
  }
  if (unmeasured)
  {
    *unmeasured = missed;
  }
  return out;
}

bool ExtractCornerGraph(const LabelImageBuffer& image, int64_t exteriorLabel,
  const ParallelFor& parallelFor, ImageCellComplex& complex, std::string& error)
{
  ImageCellComplexParameters parameters;
  for (int i = 0; i < 3; ++i)
  {
    parameters.Spacing[i] = std::abs(image.Spacing[i]);
    parameters.Origin[i] = image.Origin[i];
  }
  // Only the corners and which lines join them matter: no smoothing, no box creases, and no
  // check that the lines meet only at their ends.
  parameters.BoxCreases = false;
  parameters.SmoothingHalfWidth = 0;
  parameters.CheckValidity = false;
  StageCallbacks callbacks;
  callbacks.For = parallelFor;
  bool ok = false;
  WithLabels(image, [&](const auto* data) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(data)>>;
    LabelImageView<T> view;
    view.Values = data;
    view.Dims = image.Dimensions;
    view.Background = exteriorLabel;
    ok = ExtractImageCellComplex(view, parameters, complex, error, callbacks);
  });
  return ok;
}

} // namespace quality
} // namespace tissuemesh
