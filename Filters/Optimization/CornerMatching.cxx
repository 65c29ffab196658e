// SPDX-License-Identifier: BSD-3-Clause
#include "CornerMatching.h"

#include "TissueTopology.h"

#include <algorithm>
#include <limits>
#include <utility>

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
  // The image corners' tuples, sorted (ties in input order), and one target per distinct tuple:
  // a sorted array and a binary search rather than a tree of thousands of nodes.
  const size_t n = std::min(imageLabels.size(), imagePositions.size() / 3);
  std::vector<std::pair<Tuple, size_t>> keyed;
  keyed.reserve(n);
  for (size_t i = 0; i < n; ++i)
  {
    Tuple t = imageLabels[i];
    if (Normalise(t, exteriorLabel))
    {
      keyed.emplace_back(t, i);
    }
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Tuple> tuples;
  std::vector<Target> targets;
  for (size_t i = 0; i < keyed.size(); ++i)
  {
    if (tuples.empty() || tuples.back() != keyed[i].first)
    {
      tuples.push_back(keyed[i].first);
      targets.emplace_back();
    }
    Target& target = targets.back();
    for (int k = 0; k < 3; ++k)
    {
      target.Sum[k] += imagePositions[3 * keyed[i].second + k];
    }
    ++target.Count;
  }
  for (Target& target : targets)
  {
    for (int k = 0; k < 3; ++k)
    {
      target.Sum[k] /= target.Count;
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
    const auto it = std::lower_bound(tuples.begin(), tuples.end(), t);
    if (it == tuples.end() || *it != t)
    {
      continue;
    }
    Target& target = targets[it - tuples.begin()];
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
  for (const Target& target : targets)
  {
    if (target.Vertex >= 0)
    {
      CornerMatch m;
      m.Vertex = target.Vertex;
      for (int a = 0; a < 3; ++a)
      {
        m.Target[a] = target.Sum[a];
      }
      matches.push_back(m);
    }
  }
  std::sort(matches.begin(), matches.end(),
    [](const CornerMatch& a, const CornerMatch& b) { return a.Vertex < b.Vertex; });
  return matches;
}
} // namespace tissuemesh
