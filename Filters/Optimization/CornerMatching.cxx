// SPDX-License-Identifier: BSD-3-Clause
#include "CornerMatching.h"

#include "TissueTopology.h"

#include <algorithm>
#include <limits>
#include <map>

namespace tissuemesh
{
namespace
{
using Tuple = std::array<int64_t, 4>;

// Sorted tuple with label 0 read as exterior; false when the labels are not 4 distinct ones.
bool Normalise(Tuple& t, int64_t exteriorLabel)
{
  for (auto& l : t)
  {
    if (l == 0)
    {
      l = exteriorLabel;
    }
  }
  std::sort(t.begin(), t.end());
  return std::adjacent_find(t.begin(), t.end()) == t.end();
}
} // namespace

std::vector<CornerMatch> MatchCorners(const TissueTopology& topology, const double* points,
  const std::vector<std::array<int64_t, 4>>& imageLabels,
  const std::vector<double>& imagePositions, int64_t exteriorLabel)
{
  struct Target
  {
    double Sum[3] = { 0, 0, 0 };
    int Count = 0;
    int32_t Vertex = -1;
    double Distance2 = std::numeric_limits<double>::infinity();
  };
  std::map<Tuple, Target> targets;
  const size_t n = std::min(imageLabels.size(), imagePositions.size() / 3);
  for (size_t i = 0; i < n; ++i)
  {
    Tuple t = imageLabels[i];
    if (!Normalise(t, exteriorLabel))
    {
      continue;
    }
    Target& target = targets[t];
    for (int k = 0; k < 3; ++k)
    {
      target.Sum[k] += imagePositions[3 * i + k];
    }
    ++target.Count;
  }
  for (auto& kv : targets)
  {
    for (int k = 0; k < 3; ++k)
    {
      kv.second.Sum[k] /= kv.second.Count;
    }
  }

  for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
  {
    if (topology.VertexCells.Size(v) != 4)
    {
      continue;
    }
    Tuple t;
    int k = 0;
    for (const int32_t* c = topology.VertexCells.Begin(v); c != topology.VertexCells.End(v); ++c)
    {
      t[k++] = topology.Labels[*c];
    }
    if (!Normalise(t, exteriorLabel))
    {
      continue;
    }
    auto it = targets.find(t);
    if (it == targets.end())
    {
      continue;
    }
    Target& target = it->second;
    double d2 = 0;
    for (int a = 0; a < 3; ++a)
    {
      const double d = points[3 * static_cast<int64_t>(v) + a] - target.Sum[a];
      d2 += d * d;
    }
    if (d2 < target.Distance2) // strict: the lowest vertex id wins ties
    {
      target.Distance2 = d2;
      target.Vertex = v;
    }
  }

  std::vector<CornerMatch> matches;
  for (const auto& kv : targets)
  {
    if (kv.second.Vertex >= 0)
    {
      CornerMatch m;
      m.Vertex = kv.second.Vertex;
      for (int a = 0; a < 3; ++a)
      {
        m.Target[a] = kv.second.Sum[a];
      }
      matches.push_back(m);
    }
  }
  std::sort(matches.begin(), matches.end(),
    [](const CornerMatch& a, const CornerMatch& b) { return a.Vertex < b.Vertex; });
  return matches;
}
} // namespace tissuemesh
