// SPDX-License-Identifier: BSD-3-Clause
// Size homogeneity energy of the paper (section 4.2.3): the squared difference between a
// triangle's area and the mean triangle area of the whole mesh,
//
//   E_size(t) = (A(t) - mean A)^2.
//
// Summed over all triangles, the derivative through the mean area cancels exactly
// (sum_t 2 (A(t) - mean A) = 0), so the exact gradient of the mesh sum with respect to a vertex
// is sum over its triangles of 2 (A(t) - mean A) dA(t)/dP: only the area gradient is needed.
#ifndef TriangleSizeEnergy_h
#define TriangleSizeEnergy_h

#include "Vec3.h"

namespace tissuemesh
{
/// Area of the triangle (a, b, c) and its gradient with respect to each vertex. A degenerate
/// triangle (zero normal) has a zero gradient.
inline double TriangleArea(
  const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga, Vec3& gb, Vec3& gc)
{
  const Vec3 n = Cross(b - a, c - a);
  const double twiceArea = Norm(n);
  if (!(twiceArea > 0.0))
  {
    ga = gb = gc = Vec3();
    return 0.0;
  }
  const Vec3 nh = n * (1.0 / twiceArea);
  ga = Cross(b - c, nh) * 0.5;
  gb = Cross(c - a, nh) * 0.5;
  gc = Cross(a - b, nh) * 0.5;
  return 0.5 * twiceArea;
}

/// E_size for a triangle of area `area` when the mesh's mean triangle area is `meanArea`, and
/// the factor 2 (A - mean A) that multiplies the area gradient in the exact mesh gradient.
inline double TriangleSizeEnergy(double area, double meanArea, double& areaFactor)
{
  const double d = area - meanArea;
  areaFactor = 2.0 * d;
  return d * d;
}
} // namespace tissuemesh

#endif
