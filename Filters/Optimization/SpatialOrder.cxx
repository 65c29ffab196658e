// SPDX-License-Identifier: BSD-3-Clause
#include "SpatialOrder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

namespace tissuemesh
{
namespace
{
// Spreads the low 21 bits of x to every third bit.
uint64_t Spread(uint64_t x)
{
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}
}

std::vector<int64_t> MortonOrder(const double* points, int64_t n)
{
  std::vector<int64_t> order(static_cast<size_t>(std::max<int64_t>(0, n)));
  std::iota(order.begin(), order.end(), int64_t(0));
  if (n < 2)
  {
    return order;
  }
  double lo[3] = { points[0], points[1], points[2] }, hi[3] = { lo[0], lo[1], lo[2] };
  for (int64_t i = 1; i < n; ++i)
  {
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], points[3 * i + a]);
      hi[a] = std::max(hi[a], points[3 * i + a]);
    }
  }
  const double extent = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300 });
  const double scale = 2097151.0 / extent;
  // (key, index) pairs sorted together, the sort reading contiguous memory instead of looking
  // the keys up: a least-significant-digit radix sort, 8 bits at a time (stable, so ties keep
  // the index order, as sorting the pairs would), in 8 linear passes instead of n log n
  // comparisons; a digit that all keys share costs only its count.
  std::vector<std::pair<uint64_t, int64_t>> keys(order.size()), buffer(order.size());
  for (int64_t i = 0; i < n; ++i)
  {
    uint64_t key = 0;
    for (int a = 0; a < 3; ++a)
    {
      const double q = std::floor((points[3 * i + a] - lo[a]) * scale);
      const uint64_t c = static_cast<uint64_t>(std::min(2097151.0, std::max(0.0, q)));
      key |= Spread(c) << a;
    }
    keys[i] = { key, i };
  }
  for (int shift = 0; shift < 64; shift += 8)
  {
    int64_t start[256] = {};
    for (const auto& k : keys)
    {
      ++start[(k.first >> shift) & 255u];
    }
    if (*std::max_element(start, start + 256) == n)
    {
      continue; // every key has this digit
    }
    int64_t sum = 0;
    for (int64_t& c : start)
    {
      const int64_t count = c;
      c = sum;
      sum += count;
    }
    for (const auto& k : keys)
    {
      buffer[start[(k.first >> shift) & 255u]++] = k;
    }
    keys.swap(buffer);
  }
  for (int64_t i = 0; i < n; ++i)
  {
    order[i] = keys[i].second;
  }
  return order;
}

void RenumberForLocality(const std::vector<double>& points, int64_t n,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int64_t, 2>>& labels,
  std::vector<int64_t>& newToOld, std::vector<int64_t>& oldToNew)
{
  newToOld = MortonOrder(points.data(), n);
  oldToNew.assign(static_cast<size_t>(n), 0);
  for (int64_t i = 0; i < n; ++i)
  {
    oldToNew[static_cast<size_t>(newToOld[static_cast<size_t>(i)])] = i;
  }
  // A counting sort by the smallest new vertex of each triangle; equal keys keep the input order.
  const size_t nTriangles = triangles.size();
  std::vector<int64_t> start(static_cast<size_t>(n) + 1, 0);
  std::vector<int64_t> first(nTriangles);
  for (size_t t = 0; t < nTriangles; ++t)
  {
    for (auto& v : triangles[t])
    {
      v = oldToNew[static_cast<size_t>(v)];
    }
    first[t] = std::min({ triangles[t][0], triangles[t][1], triangles[t][2] });
    ++start[static_cast<size_t>(first[t]) + 1];
  }
  for (int64_t i = 0; i < n; ++i)
  {
    start[static_cast<size_t>(i) + 1] += start[static_cast<size_t>(i)];
  }
  std::vector<std::array<int64_t, 3>> sortedTriangles(nTriangles);
  std::vector<std::array<int64_t, 2>> sortedLabels(nTriangles);
  for (size_t t = 0; t < nTriangles; ++t)
  {
    const int64_t to = start[static_cast<size_t>(first[t])]++;
    sortedTriangles[static_cast<size_t>(to)] = triangles[t];
    sortedLabels[static_cast<size_t>(to)] = labels[t];
  }
  triangles.swap(sortedTriangles);
  labels.swap(sortedLabels);
}

std::vector<double> PointsInOrder(const std::vector<double>& points, const std::vector<int64_t>& newToOld)
{
  std::vector<double> ordered(3 * newToOld.size());
  for (size_t i = 0; i < newToOld.size(); ++i)
  {
    for (size_t k = 0; k < 3; ++k)
    {
      ordered[3 * i + k] = points[3 * static_cast<size_t>(newToOld[i]) + k];
    }
  }
  return ordered;
}
}
