// SPDX-License-Identifier: BSD-3-Clause
// Triangle quality energy of the paper (equation 4) and its exact gradient.
//
//   E_qual(t) = 1 - 2/(3 sqrt 3) (sin A + sin B + sin C)
//
// With the law of sines, sin A + sin B + sin C = 2 area (l1 + l2 + l3) / (l1 l2 l3), so
// E_qual = 1 - k area perimeter / (l1 l2 l3), k = 4 / (3 sqrt 3): 0 for an equilateral triangle,
// 1 for a degenerate one. The gradient follows from the derivatives of the area and of the three
// edge lengths (the decomposition of the paper's figure 7); it is exact, not a finite difference.
#ifndef TissueMeshTriangleQualityEnergy_h
#define TissueMeshTriangleQualityEnergy_h

#include "Vec3.h"

namespace tissuemesh
{
/// Value of E_qual for the triangle (a, b, c) and its gradient with respect to each vertex
/// (the full derivative of this triangle's energy; the optimiser applies the paper's one third).
/// A degenerate triangle (zero area or a zero edge) gives 1 and a zero gradient.
inline double TriangleQualityEnergy(
  const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga, Vec3& gb, Vec3& gc)
{
  constexpr double k = 0.769800358919501; // 4 / (3 sqrt 3)
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const double lab = Norm(ab), lbc = Norm(bc), lca = Norm(ca);
  const Vec3 n = Cross(ab, c - a);
  const double twiceArea = Norm(n);
  const double prod = lab * lbc * lca;
  if (!(twiceArea > 0.0) || !(prod > 0.0))
  {
    ga = gb = gc = Vec3();
    return 1.0;
  }
  const double area = 0.5 * twiceArea;
  const double perimeter = lab + lbc + lca;
  const double f = area * perimeter / prod;
  const Vec3 nh = n * (1.0 / twiceArea);
  // Area gradients: 1/2 (opposite edge) x unit normal.
  const Vec3 dAa = Cross(b - c, nh) * 0.5;
  const Vec3 dAb = Cross(c - a, nh) * 0.5;
  const Vec3 dAc = Cross(a - b, nh) * 0.5;
  // Unit edge directions; d l_ab / d a = -uab, d l_ab / d b = uab, and so on.
  const Vec3 uab = ab * (1.0 / lab), ubc = bc * (1.0 / lbc), uca = ca * (1.0 / lca);
  const double sp = perimeter / prod, ap = area / prod;
  // df = (S/P) dA + (A/P) dS - f sum(dl_i / l_i)
  const Vec3 dfa = dAa * sp + (uca - uab) * ap - (uca * (1.0 / lca) - uab * (1.0 / lab)) * f;
  const Vec3 dfb = dAb * sp + (uab - ubc) * ap - (uab * (1.0 / lab) - ubc * (1.0 / lbc)) * f;
  const Vec3 dfc = dAc * sp + (ubc - uca) * ap - (ubc * (1.0 / lbc) - uca * (1.0 / lca)) * f;
  ga = dfa * (-k);
  gb = dfb * (-k);
  gc = dfc * (-k);
  return 1.0 - k * f;
}

/// Quality 1 - E_qual = 2/(3 sqrt 3) (sin A + sin B + sin C) of a triangle, in [0, 1].
inline double TriangleQuality(const Vec3& a, const Vec3& b, const Vec3& c)
{
  Vec3 ga, gb, gc;
  return 1.0 - TriangleQualityEnergy(a, b, c, ga, gb, gc);
}
} // namespace tissuemesh

#endif
