// SPDX-License-Identifier: BSD-3-Clause
// Interest point preservation and surface arrangement (paper section 5): criteria measured at the
// cell corners of the mesh.
#include "QualityCriteria.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace tissuemesh
{
namespace quality
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

double Dist2(const double* a, const double* b)
{
  const double d[3] = { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

// Nearest-point search over a set sorted by x: scan outward from the query's x until the x gap
// alone exceeds the best distance. Exact, deterministic, and fast for points spread in 3-D.
class SortedByX
{
public:
  explicit SortedByX(const std::vector<double>& xyz)
    : Points(xyz)
  {
    this->Order.resize(xyz.size() / 3);
    std::iota(this->Order.begin(), this->Order.end(), 0);
    std::sort(this->Order.begin(), this->Order.end(), [&](size_t a, size_t b) {
      return xyz[3 * a] < xyz[3 * b] || (xyz[3 * a] == xyz[3 * b] && a < b);
    });
    this->X.resize(this->Order.size());
    for (size_t i = 0; i < this->Order.size(); ++i)
    {
      this->X[i] = xyz[3 * this->Order[i]];
    }
  }

  double NearestDistance(const double* q) const
  {
    double best = std::numeric_limits<double>::infinity();
    if (this->X.empty())
    {
      return best;
    }
    const size_t start = std::lower_bound(this->X.begin(), this->X.end(), q[0]) - this->X.begin();
    for (size_t i = start; i < this->X.size(); ++i)
    {
      const double dx = this->X[i] - q[0];
      if (dx * dx > best)
      {
        break;
      }
      best = std::min(best, Dist2(q, &this->Points[3 * this->Order[i]]));
    }
    for (size_t i = start; i-- > 0;)
    {
      const double dx = q[0] - this->X[i];
      if (dx * dx > best)
      {
        break;
      }
      best = std::min(best, Dist2(q, &this->Points[3 * this->Order[i]]));
    }
    return std::sqrt(best);
  }

private:
  const std::vector<double>& Points;
  std::vector<size_t> Order;
  std::vector<double> X;
};

Score PointScore(double sumDistanceVoxels, int64_t count)
{
  Score s;
  if (count > 0)
  {
    const double mean = sumDistanceVoxels / count;
    s.Count = count;
    s.Value = mean > 0.0 ? std::min(1.0, std::sqrt(3.0) / mean) : 1.0;
  }
  return s;
}
} // namespace

std::vector<double> NearestDistances(
  const std::vector<double>& queries, const std::vector<double>& targets)
{
  const SortedByX index(targets);
  std::vector<double> d(queries.size() / 3);
  for (size_t i = 0; i < d.size(); ++i)
  {
    d[i] = index.NearestDistance(&queries[3 * i]);
  }
  return d;
}

Score InterestPointPreservation(const std::vector<double>& imageCorners,
  const std::vector<double>& meshCorners, double voxelSize)
{
  if (meshCorners.empty() || imageCorners.empty() || !(voxelSize > 0.0))
  {
    return Score();
  }
  double sum = 0.0;
  for (double d : NearestDistances(imageCorners, meshCorners))
  {
    sum += d / voxelSize;
  }
  return PointScore(sum, static_cast<int64_t>(imageCorners.size() / 3));
}

MeshCorners FindMeshCorners(const TissueTopology& topology, const double* points)
{
  MeshCorners corners;
  for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
  {
    const int32_t n = topology.CellCount(v);
    if (n < 4)
    {
      continue;
    }
    corners.Vertices.push_back(v);
    corners.Coordinates.insert(corners.Coordinates.end(), points + 3 * v, points + 3 * v + 3);
    std::array<int64_t, 4> tuple{ { 0, 0, 0, 0 } };
    if (n == 4)
    {
      for (int k = 0; k < 4; ++k)
      {
        tuple[k] = topology.Labels[topology.VertexCells.Begin(v)[k]];
      }
      std::sort(tuple.begin(), tuple.end()); // Labels is sorted, but say so
    }
    corners.Tuples.push_back(tuple);
    corners.HasTuple.push_back(n == 4 ? 1 : 0);
  }
  return corners;
}

Score InterestPointPreservationSameLabels(const std::vector<double>& imageCorners,
  const std::vector<std::array<int64_t, 4>>& imageTuples, const MeshCorners& meshCorners,
  int64_t exteriorLabel, double voxelSize, int64_t* matched)
{
  if (matched)
  {
    *matched = 0;
  }
  if (!(voxelSize > 0.0) || imageTuples.size() != imageCorners.size() / 3)
  {
    return Score();
  }
  // Mesh corners grouped by tuple.
  std::map<std::array<int64_t, 4>, std::vector<double>> byTuple;
  for (size_t i = 0; i < meshCorners.Tuples.size(); ++i)
  {
    if (meshCorners.HasTuple[i])
    {
      auto& xyz = byTuple[meshCorners.Tuples[i]];
      xyz.insert(xyz.end(), &meshCorners.Coordinates[3 * i], &meshCorners.Coordinates[3 * i + 3]);
    }
  }
  double sum = 0.0;
  int64_t count = 0;
  for (size_t i = 0; i < imageTuples.size(); ++i)
  {
    std::array<int64_t, 4> key = imageTuples[i];
    for (auto& l : key)
    {
      l = (l == 0) ? exteriorLabel : l;
    }
    std::sort(key.begin(), key.end());
    auto it = byTuple.find(key);
    if (it == byTuple.end())
    {
      continue;
    }
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < it->second.size(); j += 3)
    {
      best = std::min(best, Dist2(&imageCorners[3 * i], &it->second[j]));
    }
    sum += std::sqrt(best) / voxelSize;
    ++count;
  }
  if (matched)
  {
    *matched = count;
  }
  return PointScore(sum, count);
}

std::vector<SurfaceCorner> SurfaceCornerAngles(const TissueTopology& topology, const double* points)
{
  std::vector<SurfaceCorner> corners;
  const int32_t ext = topology.Exterior;
  if (ext < 0)
  {
    return corners;
  }
  for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
  {
    if (topology.CellCount(v) != 4 || !topology.TouchesExterior(v))
    {
      continue;
    }
    SurfaceCorner corner;
    corner.Vertex = v;
    int k = 0;
    for (const int32_t* c = topology.VertexCells.Begin(v); c != topology.VertexCells.End(v); ++c)
    {
      if (*c != ext)
      {
        corner.Cells[k++] = *c;
      }
    }
    const double* p = points + 3 * v;

    // Exterior triangles around v, each rotated so that v comes first and wound so that its
    // normal points to the exterior.
    struct Fan
    {
      int Cell;
      double U[3], W[3];
    };
    std::vector<Fan> fans;
    double normal[3] = { 0, 0, 0 };
    for (const int32_t* t = topology.VertexTriangles.Begin(v); t != topology.VertexTriangles.End(v);
         ++t)
    {
      const auto& cells = topology.TriangleCells[*t];
      if (cells[0] != ext && cells[1] != ext)
      {
        continue;
      }
      const int32_t inside = cells[0] == ext ? cells[1] : cells[0];
      // Winding points from cells[0] to cells[1]: keep it when cells[1] is the exterior.
      const bool flip = cells[0] == ext;
      const auto& tri = topology.Triangles[*t];
      int slot = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
      int32_t b = tri[(slot + 1) % 3];
      int32_t c = tri[(slot + 2) % 3];
      if (flip)
      {
        std::swap(b, c);
      }
      Fan f;
      f.Cell = std::find(corner.Cells.begin(), corner.Cells.end(), inside) - corner.Cells.begin();
      for (int i = 0; i < 3; ++i)
      {
        f.U[i] = points[3 * b + i] - p[i];
        f.W[i] = points[3 * c + i] - p[i];
      }
      const double n[3] = { f.U[1] * f.W[2] - f.U[2] * f.W[1], f.U[2] * f.W[0] - f.U[0] * f.W[2],
        f.U[0] * f.W[1] - f.U[1] * f.W[0] };
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (len > 0.0)
      {
        for (int i = 0; i < 3; ++i)
        {
          normal[i] += n[i] / len;
        }
      }
      fans.push_back(f);
    }
    const double nl =
      std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(nl > 0.0))
    {
      continue; // no tangent plane (the exterior triangles cancel out): not measurable
    }
    for (double& x : normal)
    {
      x /= nl;
    }
    std::array<bool, 3> hasFan{ { false, false, false } };
    for (const Fan& f : fans)
    {
      if (f.Cell > 2)
      {
        continue;
      }
      hasFan[f.Cell] = true;
      double u[3], w[3];
      const double du = f.U[0] * normal[0] + f.U[1] * normal[1] + f.U[2] * normal[2];
      const double dw = f.W[0] * normal[0] + f.W[1] * normal[1] + f.W[2] * normal[2];
      for (int i = 0; i < 3; ++i)
      {
        u[i] = f.U[i] - du * normal[i];
        w[i] = f.W[i] - dw * normal[i];
      }
      const double cross[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
        u[0] * w[1] - u[1] * w[0] };
      const double sine = cross[0] * normal[0] + cross[1] * normal[1] + cross[2] * normal[2];
      const double cosine = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
      corner.Angles[f.Cell] += std::atan2(sine, cosine);
      corner.Folded = corner.Folded || sine < 0.0;
    }
    corner.Spurious = !(hasFan[0] && hasFan[1] && hasFan[2]);
    corners.push_back(corner);
  }
  return corners;
}

Score SurfaceArrangement(const std::vector<SurfaceCorner>& corners)
{
  Score s;
  if (corners.empty())
  {
    return s;
  }
  double sum = 0.0;
  for (const auto& c : corners)
  {
    double cornerSum = 0.0;
    for (double theta : c.Angles)
    {
      cornerSum += (theta - 2.0 * Pi / 3.0) * (theta - 2.0 * Pi / 3.0);
    }
    sum += cornerSum / 3.0;
  }
  s.Count = static_cast<int64_t>(corners.size());
  const double rms = std::sqrt(sum / s.Count);
  s.Value = std::min(1.0, std::max(0.0, std::sqrt(2.0) - rms / (Pi / 3.0)));
  return s;
}

} // namespace quality
} // namespace tissuemesh
