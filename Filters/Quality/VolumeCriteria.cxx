// SPDX-License-Identifier: BSD-3-Clause
// Region consistency and cell convexity (paper section 5), from per-cell volumes.
#include "QualityCriteria.h"

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
namespace quality
{

Score RegionConsistency(const std::vector<double>& meshVolumes,
  const std::vector<double>& imageVolumes, const std::vector<char>& use)
{
  Score s;
  double sum = 0.0;
  const size_t n = std::min({ meshVolumes.size(), imageVolumes.size(), use.size() });
  for (size_t c = 0; c < n; ++c)
  {
    if (use[c] && imageVolumes[c] > 0.0 && std::isfinite(meshVolumes[c]))
    {
      sum += std::abs(meshVolumes[c] - imageVolumes[c]) / imageVolumes[c];
      ++s.Count;
    }
  }
  if (s.Count > 0)
  {
    // A mean volume error above 100 % scores 0 rather than a negative value.
    s.Value = std::max(0.0, 1.0 - sum / s.Count);
  }
  return s;
}

Score CellConvexity(const std::vector<double>& meshVolumes, const std::vector<double>& hullVolumes,
  const std::vector<char>& use)
{
  Score s;
  double sum = 0.0;
  const size_t n = std::min({ meshVolumes.size(), hullVolumes.size(), use.size() });
  for (size_t c = 0; c < n; ++c)
  {
    if (use[c] && hullVolumes[c] > 0.0 && std::isfinite(meshVolumes[c]))
    {
      sum += meshVolumes[c] / hullVolumes[c];
      ++s.Count;
    }
  }
  if (s.Count > 0)
  {
    s.Value = std::min(1.0, std::max(0.0, sum / s.Count));
  }
  return s;
}

Score MeanOver(const std::vector<double>& values, const std::vector<char>& use)
{
  Score s;
  double sum = 0.0;
  const size_t n = std::min(values.size(), use.size());
  for (size_t c = 0; c < n; ++c)
  {
    if (use[c] && std::isfinite(values[c]))
    {
      sum += values[c];
      ++s.Count;
    }
  }
  if (s.Count > 0)
  {
    s.Value = sum / s.Count;
  }
  return s;
}

bool IsCellSurfaceClosed(const TissueTopology& topology, int32_t cell)
{
  if (cell < 0 || cell >= topology.CellTriangles.Rows() || topology.CellTriangles.Size(cell) == 0)
  {
    return false;
  }
  // Each undirected edge (low, high) gets +1 per use low -> high and -1 per use high -> low.
  std::vector<std::pair<uint64_t, int>> uses;
  uses.reserve(3 * topology.CellTriangles.Size(cell));
  for (const int32_t* it = topology.CellTriangles.Begin(cell);
       it != topology.CellTriangles.End(cell); ++it)
  {
    const auto& tri = topology.Triangles[std::abs(*it) - 1];
    const int sign = *it < 0 ? -1 : 1;
    for (int k = 0; k < 3; ++k)
    {
      const uint32_t a = static_cast<uint32_t>(tri[k]);
      const uint32_t b = static_cast<uint32_t>(tri[(k + 1) % 3]);
      const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      uses.emplace_back(key, a < b ? sign : -sign);
    }
  }
  std::sort(uses.begin(), uses.end());
  for (size_t i = 0; i < uses.size();)
  {
    int balance = 0;
    size_t j = i;
    for (; j < uses.size() && uses[j].first == uses[i].first; ++j)
    {
      balance += uses[j].second;
    }
    if (balance != 0)
    {
      return false;
    }
    i = j;
  }
  return true;
}

std::vector<double> CellVertexCoordinates(
  const TissueTopology& topology, const double* points, int32_t cell)
{
  std::vector<int32_t> ids;
  ids.reserve(3 * topology.CellTriangles.Size(cell));
  for (const int32_t* it = topology.CellTriangles.Begin(cell);
       it != topology.CellTriangles.End(cell); ++it)
  {
    const auto& t = topology.Triangles[std::abs(*it) - 1];
    ids.insert(ids.end(), t.begin(), t.end());
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<double> xyz(3 * ids.size());
  for (size_t i = 0; i < ids.size(); ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      xyz[3 * i + k] = points[3 * static_cast<size_t>(ids[i]) + k];
    }
  }
  return xyz;
}

} // namespace quality
} // namespace tissuemesh
