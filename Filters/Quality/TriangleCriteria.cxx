// SPDX-License-Identifier: BSD-3-Clause
// Triangle quality, size homogeneity and mesh lightness (paper section 5).
#include "QualityCriteria.h"

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
namespace quality
{
namespace
{
double Length(const double a[3], const double b[3])
{
  const double d[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

double Clamp01(double x)
{
  return std::min(1.0, std::max(0.0, x));
}
} // namespace

double TriangleArea(const double a[3], const double b[3], const double c[3])
{
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double w[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
    u[0] * w[1] - u[1] * w[0] };
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

double TriangleSineQuality(const double a[3], const double b[3], const double c[3])
{
  // sin A = 2 area / (|AB| |AC|), and so on: the sum is 2 area (la + lb + lc) / (la lb lc).
  const double la = Length(b, c);
  const double lb = Length(c, a);
  const double lc = Length(a, b);
  const double product = la * lb * lc;
  if (!(product > 0.0))
  {
    return 0.0; // two vertices at the same place: a flat triangle
  }
  const double sum = 2.0 * TriangleArea(a, b, c) * (la + lb + lc) / product;
  return Clamp01(sum * 2.0 / (3.0 * std::sqrt(3.0)));
}

Score TriangleQuality(const TissueTopology& topology, const double* points)
{
  Score s;
  if (topology.NumberOfTriangles == 0)
  {
    return s;
  }
  double sum = 0.0;
  for (const auto& t : topology.Triangles)
  {
    sum += TriangleSineQuality(points + 3 * t[0], points + 3 * t[1], points + 3 * t[2]);
  }
  s.Count = topology.NumberOfTriangles;
  s.Value = sum / s.Count;
  return s;
}

Score TriangleEccentricityQuality(const TissueTopology& topology, const double* points)
{
  Score s = TriangleQuality(topology, points);
  if (s.Count > 0)
  {
    s.Value = Clamp01(1.0 - 2.0 * (1.0 - s.Value));
  }
  return s;
}

std::vector<double> TriangleAreas(const TissueTopology& topology, const double* points)
{
  std::vector<double> areas(topology.Triangles.size());
  for (size_t i = 0; i < areas.size(); ++i)
  {
    const auto& t = topology.Triangles[i];
    areas[i] = TriangleArea(points + 3 * t[0], points + 3 * t[1], points + 3 * t[2]);
  }
  return areas;
}

namespace
{
// std(A) / mean(A), population standard deviation; false when it is undefined.
bool CoefficientOfVariation(const std::vector<double>& areas, double& cv)
{
  if (areas.empty())
  {
    return false;
  }
  double sum = 0.0;
  for (double a : areas)
  {
    sum += a;
  }
  const double mean = sum / areas.size();
  if (!(mean > 0.0))
  {
    return false;
  }
  double sq = 0.0;
  for (double a : areas)
  {
    sq += (a - mean) * (a - mean);
  }
  cv = std::sqrt(sq / areas.size()) / mean;
  return true;
}
} // namespace

Score SizeHomogeneity(const std::vector<double>& areas)
{
  Score s;
  double cv;
  if (CoefficientOfVariation(areas, cv))
  {
    s.Count = static_cast<int64_t>(areas.size());
    s.Value = Clamp01(std::sqrt(2.0) - cv);
  }
  return s;
}

Score SizeHomogeneityRatio(const std::vector<double>& areas)
{
  Score s;
  double cv;
  if (CoefficientOfVariation(areas, cv))
  {
    s.Count = static_cast<int64_t>(areas.size());
    s.Value = Clamp01(1.0 - cv / std::sqrt(2.0));
  }
  return s;
}

Score MeshLightness(const std::vector<int64_t>& trianglesPerCell)
{
  Score s;
  if (trianglesPerCell.empty())
  {
    return s;
  }
  double sum = 0.0;
  for (int64_t n : trianglesPerCell)
  {
    sum += static_cast<double>(n);
  }
  const double mean = sum / trianglesPerCell.size();
  s.Count = static_cast<int64_t>(trianglesPerCell.size());
  s.Value = mean > 0.0 ? std::min(1.0, LightnessReferenceTriangles / mean) : 1.0;
  return s;
}

} // namespace quality
} // namespace tissuemesh
