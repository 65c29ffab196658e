// SPDX-License-Identifier: BSD-3-Clause
// Triangle quality energy of the paper (equation 4) and its exact gradient.
//
//   E_qual(t) = 1 - 2/(3 sqrt 3) (sin A + sin B + sin C)
//
// With the law of sines, sin A + sin B + sin C = 2 area (l1 + l2 + l3) / (l1 l2 l3), so
// E_qual = 1 - k area perimeter / (l1 l2 l3), k = 4 / (3 sqrt 3): 0 for an equilateral triangle,
// 1 for a degenerate one. The gradient follows from the derivatives of the area and of the three
// edge lengths (the decomposition of the paper's figure 7); it is exact, not a finite difference.
#ifndef TriangleQualityEnergy_h
#define TriangleQualityEnergy_h

#include "Vec3.h"

namespace tissuemesh
{
/// Value of E_qual for the triangle (a, b, c) and its gradient with respect to each vertex
/// (the full derivative of this triangle's energy; the optimiser applies the paper's one third).
/// Also gives the area, the unit normal and the area gradients, which the quality gradient
/// needs anyway. A degenerate triangle (zero area or a zero edge) gives 1 and zero gradients.
inline double TriangleQualityEnergy(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga,
  Vec3& gb, Vec3& gc, double& area, Vec3& unitNormal, Vec3& dAa, Vec3& dAb, Vec3& dAc)
{
  constexpr double k = 0.769800358919501; // 4 / (3 sqrt 3)
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const double lab = Norm(ab), lbc = Norm(bc), lca = Norm(ca);
  const Vec3 n = Cross(ab, c - a);
  const double twiceArea = Norm(n);
  const double prod = lab * lbc * lca;
  if (!(twiceArea > 0.0) || !(prod > 0.0))
  {
    ga = gb = gc = dAa = dAb = dAc = unitNormal = Vec3();
    area = 0.5 * twiceArea;
    return 1.0;
  }
  area = 0.5 * twiceArea;
  const double perimeter = lab + lbc + lca;
  const double invProd = 1.0 / prod; // one division for the three inverse lengths
  const double f = area * perimeter * invProd;
  unitNormal = n * (1.0 / twiceArea);
  // Area gradients: dA/da = 1/2 (b - c) x n, and cyclically.
  dAa = Cross(unitNormal, bc) * 0.5;
  dAb = Cross(unitNormal, ca) * 0.5;
  dAc = Cross(unitNormal, ab) * 0.5;
  // Unit edge directions; d l_ab / d a = -uab, d l_ab / d b = uab, and so on.
  const double iab = lbc * lca * invProd, ibc = lab * lca * invProd, ica = lab * lbc * invProd;
  const Vec3 uab = ab * iab, ubc = bc * ibc, uca = ca * ica;
  const double sp = perimeter * invProd, ap = area * invProd;
  // df = (S/P) dA + (A/P) dS - f sum(dl_i / l_i)
  const Vec3 dfa = dAa * sp + (uca - uab) * ap - (uca * ica - uab * iab) * f;
  const Vec3 dfb = dAb * sp + (uab - ubc) * ap - (uab * iab - ubc * ibc) * f;
  const Vec3 dfc = dAc * sp + (ubc - uca) * ap - (ubc * ibc - uca * ica) * f;
  ga = dfa * (-k);
  gb = dfb * (-k);
  gc = dfc * (-k);
  return 1.0 - k * f;
}

/// E_qual and its gradient only.
inline double TriangleQualityEnergy(
  const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga, Vec3& gb, Vec3& gc)
{
  double area;
  Vec3 n, da, db, dc;
  return TriangleQualityEnergy(a, b, c, ga, gb, gc, area, n, da, db, dc);
}

/// Quality 1 - E_qual = 2/(3 sqrt 3) (sin A + sin B + sin C) of a triangle, in [0, 1].
inline double TriangleQuality(const Vec3& a, const Vec3& b, const Vec3& c)
{
  Vec3 ga, gb, gc;
  return 1.0 - TriangleQualityEnergy(a, b, c, ga, gb, gc);
}
} // namespace tissuemesh

#endif
