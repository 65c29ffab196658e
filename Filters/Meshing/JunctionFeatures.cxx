// SPDX-License-Identifier: BSD-3-Clause
#include "JunctionFeatures.h"
#include "ComplexLineGeometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace tissuemesh
{
namespace detail
{

bool ExtractJunctionFeatures(const CompactImage& image, const ImageCellComplexParameters& base,
  const StageCallbacks& callbacks, JunctionFeatureSet& features, std::string& error)
{
  ImageCellComplexParameters parameters = base;
  parameters.PadWithExterior = false; // the compact image is padded already
  parameters.Spacing = image.Spacing;
  parameters.Origin = image.Origin;
  ImageCellComplex complex;
  bool ok = false;
  if (image.Wide())
  {
    LabelImageView<int32_t> view;
    view.Values = image.Data32.get();
    view.Dims = image.Dimensions;
    view.Background = 0;
    ok = ExtractImageCellComplex(view, parameters, complex, error, callbacks);
  }
  else
  {
    LabelImageView<uint16_t> view;
    view.Values = image.Data16.get();
    view.Dims = image.Dimensions;
    view.Background = 0;
    ok = ExtractImageCellComplex(view, parameters, complex, error, callbacks);
  }
  if (!ok)
  {
    return false;
  }
  std::vector<char> invalid(complex.Lines.size(), 0);
  for (const ComplexViolation& v : complex.Violations)
  {
    for (const int64_t line : { v.LineA, v.LineB })
    {
      if (line >= 0 && static_cast<size_t>(line) < invalid.size())
      {
        invalid[static_cast<size_t>(line)] = 1;
      }
    }
  }
  features = JunctionFeatureSet();
  features.Corners = static_cast<int64_t>(complex.Corners.size());
  features.Statistics = complex.Statistics;
  features.Warnings = complex.Warnings;
  for (size_t l = 0; l < complex.Lines.size(); ++l)
  {
    const ComplexLine& line = complex.Lines[l];
    if (invalid[l])
    {
      ++features.InvalidLines;
      continue;
    }
    if (line.Points.size() < 2)
    {
      continue;
    }
    features.Lines.push_back(line.Points);
    features.Labels.push_back({ static_cast<int32_t>(line.Labels[0]),
      static_cast<int32_t>(line.Labels[1]), static_cast<int32_t>(line.Labels[2]) });
  }
  if (features.InvalidLines > 0)
  {
    std::ostringstream s;
    s << features.InvalidLines << " junction line(s) come closer than "
      << parameters.ValidityDistance
      << " voxel to another line away from their ends and are not protected";
    features.Warnings.push_back(s.str());
  }
  return true;
}

JunctionBallPlan PlanJunctionBalls(const std::vector<FeaturePolyline>& lines, double edgeSize,
  double minimalSize, const ParallelFor& parallelFor)
{
  using P3 = std::array<double, 3>;
  const double spacingFactor = 1.5;
  const double clearFactor = 0.4;
  const size_t L = lines.size();
  JunctionBallPlan plan;
  plan.Radius.assign(L, 0.0);
  plan.Length.assign(L, 0.0);
  plan.Intervals.assign(L, 0);
  plan.Ends.assign(L, { -1, -1 });
  auto protectable = [&](size_t l) { return lines[l].size() >= 2; };
  // Corners: the end points, shared exactly by the lines that meet there, numbered in the order
  // of their positions.
  std::map<P3, int> cornerOf;
  for (size_t l = 0; l < L; ++l)
  {
    if (protectable(l) && lines[l].front() != lines[l].back())
    {
      cornerOf.emplace(lines[l].front(), 0);
      cornerOf.emplace(lines[l].back(), 0);
    }
  }
  for (auto& c : cornerOf)
  {
    c.second = static_cast<int>(plan.CornerPositions.size());
    plan.CornerPositions.push_back(c.first);
  }
  for (size_t l = 0; l < L; ++l)
  {
    if (protectable(l) && lines[l].front() != lines[l].back())
    {
      plan.Ends[l] = { cornerOf[lines[l].front()], cornerOf[lines[l].back()] };
    }
  }
  // Samples of every line (about half a voxel apart) in a hash grid, for the clearance.
  const double cellSize = std::max(1e-9, edgeSize);
  auto key = [&](const P3& q) {
    return std::array<int64_t, 3>{ static_cast<int64_t>(std::floor(q[0] / cellSize)),
      static_cast<int64_t>(std::floor(q[1] / cellSize)),
      static_cast<int64_t>(std::floor(q[2] / cellSize)) };
  };
  auto packed = [](const std::array<int64_t, 3>& c) {
    // 21 bits per axis: grid cells are at least a voxel, and images are far below 2^20 of them.
    return (static_cast<uint64_t>(c[0] & 0x1fffff) << 42) |
      (static_cast<uint64_t>(c[1] & 0x1fffff) << 21) | static_cast<uint64_t>(c[2] & 0x1fffff);
  };
  std::unordered_map<uint64_t, std::vector<std::pair<P3, int>>> grid;
  std::vector<std::vector<P3>> samples(L);
  for (size_t l = 0; l < L; ++l)
  {
    if (!protectable(l))
    {
      continue;
    }
    const FeaturePolyline& line = lines[l];
    for (size_t k = 0; k + 1 < line.size(); ++k)
    {
      const double d = Distance(line[k], line[k + 1]);
      plan.Length[l] += d;
      const int n = std::max(1, static_cast<int>(std::ceil(d / (0.5 * minimalSize))));
      for (int j = 0; j < n; ++j)
      {
        const double t = static_cast<double>(j) / n;
        samples[l].push_back({ line[k][0] + t * (line[k + 1][0] - line[k][0]),
          line[k][1] + t * (line[k + 1][1] - line[k][1]),
          line[k][2] + t * (line[k + 1][2] - line[k][2]) });
      }
    }
    samples[l].push_back(line.back());
    for (const P3& q : samples[l])
    {
      grid[packed(key(q))].emplace_back(q, static_cast<int>(l));
    }
  }
  auto shareCorner = [&](size_t a, size_t b) {
    for (int x : plan.Ends[a])
      for (int y : plan.Ends[b])
        if (x >= 0 && x == y)
          return true;
    return false;
  };
  // Each line's clearance reads the grid only: lines in parallel.
  parallelFor(static_cast<int64_t>(L), [&](int64_t first, int64_t last) {
    for (size_t l = static_cast<size_t>(first); l < static_cast<size_t>(last); ++l)
    {
      if (!protectable(l))
      {
        continue;
      }
      // Squared distances, one square root at the end (the same minimum, exactly).
      double clearance2 = edgeSize * edgeSize;
      for (const P3& q : samples[l])
      {
        const auto c = key(q);
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
            {
              auto f = grid.find(packed({ c[0] + dx, c[1] + dy, c[2] + dz }));
              if (f == grid.end())
                continue;
              for (const auto& other : f->second)
              {
                const P3& o = other.first;
                const double d2 = (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
                  (q[2] - o[2]) * (q[2] - o[2]);
                if (d2 >= clearance2 || other.second == static_cast<int>(l) ||
                  shareCorner(l, static_cast<size_t>(other.second)))
                  continue;
                clearance2 = d2;
              }
            }
      }
      const double clearance = clearance2 < edgeSize * edgeSize ? std::sqrt(clearance2) : edgeSize;
      const double target = std::max(minimalSize, std::min(0.5 * edgeSize, clearFactor * clearance));
      // Uniform spacing: n intervals of d, radius d / spacingFactor.
      const int n =
        std::max(1, static_cast<int>(std::round(plan.Length[l] / (spacingFactor * target))));
      plan.Intervals[l] = n;
      plan.Radius[l] = plan.Length[l] / n / spacingFactor;
    }
  });
  plan.CornerRadius.assign(plan.CornerPositions.size(), 0.5 * edgeSize);
  for (size_t l = 0; l < L; ++l)
    for (int e : plan.Ends[l])
      if (e >= 0)
        plan.CornerRadius[static_cast<size_t>(e)] =
          std::min(plan.CornerRadius[static_cast<size_t>(e)], plan.Radius[l]);
  return plan;
}

} // namespace detail
} // namespace tissuemesh
