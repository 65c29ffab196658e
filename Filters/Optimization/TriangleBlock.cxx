// SPDX-License-Identifier: BSD-3-Clause
// Compiled with -fno-math-errno and -fno-trapping-math (square roots as instructions and masked
// selects, so the loops vectorise), -fno-rounding-math (which CGAL's flags would set) and
// -ffp-contract=off (no fused multiply-add); see sources.cmake.
#include "TriangleBlock.h"

#include <cmath>

namespace tissuemesh
{
void ComputeTriangleBlock(
  TriangleBlock& b, double wq3, double ws3, double meanArea, const double origin[3])
{
  constexpr double k = 0.769800358919501; // 4 / (3 sqrt 3), as TriangleQualityEnergy
  const double ox = origin[0], oy = origin[1], oz = origin[2];
  const double s2k = ws3 * 2.0;
  // One lane per triangle. The arrays are distinct members of the block, so the compiler knows
  // that the stores do not overlap the loads.
  for (int l = 0; l < TriangleBlock::Size; ++l)
  {
    const double ax = b.Corner[0][l], ay = b.Corner[1][l], az = b.Corner[2][l];
    const double bx = b.Corner[3][l], by = b.Corner[4][l], bz = b.Corner[5][l];
    const double cx = b.Corner[6][l], cy = b.Corner[7][l], cz = b.Corner[8][l];
    // The operations of TriangleQualityEnergy, component by component, in its order.
    const double abx = bx - ax, aby = by - ay, abz = bz - az;
    const double bcx = cx - bx, bcy = cy - by, bcz = cz - bz;
    const double cax = ax - cx, cay = ay - cy, caz = az - cz;
    const double lab = std::sqrt(abx * abx + aby * aby + abz * abz);
    const double lbc = std::sqrt(bcx * bcx + bcy * bcy + bcz * bcz);
    const double lca = std::sqrt(cax * cax + cay * cay + caz * caz);
    const double acx = cx - ax, acy = cy - ay, acz = cz - az;
    const double nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    // The area is an input (ComputeTriangleBlockAreas's): twice it is the square root of the
    // normal's squared length exactly, one square root fewer.
    const double twiceArea = 2.0 * b.Area[l];
    const double prod = lab * lbc * lca;
    const bool ok = twiceArea > 0.0 && prod > 0.0;
    const double area = b.Area[l];
    const double perimeter = lab + lbc + lca;
    const double invProd = 1.0 / prod;
    const double f = area * perimeter * invProd;
    const double inv = 1.0 / twiceArea;
    const double ux = nx * inv, uy = ny * inv, uz = nz * inv;
    // dA/da = 1/2 u x (c - b), and cyclically.
    const double dA[9] = { (uy * bcz - uz * bcy) * 0.5, (uz * bcx - ux * bcz) * 0.5,
      (ux * bcy - uy * bcx) * 0.5, (uy * caz - uz * cay) * 0.5, (uz * cax - ux * caz) * 0.5,
      (ux * cay - uy * cax) * 0.5, (uy * abz - uz * aby) * 0.5, (uz * abx - ux * abz) * 0.5,
      (ux * aby - uy * abx) * 0.5 };
    const double iab = lbc * lca * invProd, ibc = lab * lca * invProd, ica = lab * lbc * invProd;
    const double uab[3] = { abx * iab, aby * iab, abz * iab };
    const double ubc[3] = { bcx * ibc, bcy * ibc, bcz * ibc };
    const double uca[3] = { cax * ica, cay * ica, caz * ica };
    const double sp = perimeter * invProd, ap = area * invProd;
    const double s2 = s2k * (area - meanArea);
    for (int j = 0; j < 3; ++j)
    {
      // df = (S/P) dA + (A/P) dS - f sum(dl_i / l_i); dE_qual = -k df. A degenerate triangle has
      // no gradients (as TriangleQualityEnergy).
      const double qa = (dA[j] * sp + (uca[j] - uab[j]) * ap - (uca[j] * ica - uab[j] * iab) * f) * (-k);
      const double qb = (dA[3 + j] * sp + (uab[j] - ubc[j]) * ap - (uab[j] * iab - ubc[j] * ibc) * f) * (-k);
      const double qc = (dA[6 + j] * sp + (ubc[j] - uca[j]) * ap - (ubc[j] * ibc - uca[j] * ica) * f) * (-k);
      const double da = ok ? dA[j] : 0.0, db = ok ? dA[3 + j] : 0.0, dc = ok ? dA[6 + j] : 0.0;
      b.Regularity[j][l] = (ok ? qa : 0.0) * wq3 + da * s2;
      b.Regularity[3 + j][l] = (ok ? qb : 0.0) * wq3 + db * s2;
      b.Regularity[6 + j][l] = (ok ? qc : 0.0) * wq3 + dc * s2;
    }
    b.EnergyQ[l] = ok ? 1.0 - k * f : 1.0;
    b.Normal[0][l] = ok ? ux : 0.0;
    b.Normal[1][l] = ok ? uy : 0.0;
    b.Normal[2][l] = ok ? uz : 0.0;
    // Dot(a - o, Cross(b - o, c - o)) / 6.
    const double pax = ax - ox, pay = ay - oy, paz = az - oz;
    const double pbx = bx - ox, pby = by - oy, pbz = bz - oz;
    const double pcx = cx - ox, pcy = cy - oy, pcz = cz - oz;
    b.Volume[l] = (pax * (pby * pcz - pbz * pcy) + pay * (pbz * pcx - pbx * pcz) +
                    paz * (pbx * pcy - pby * pcx)) / 6.0;
  }
}

void ComputeTriangleBlockAreas(TriangleBlock& b)
{
  for (int l = 0; l < TriangleBlock::Size; ++l)
  {
    const double abx = b.Corner[3][l] - b.Corner[0][l], aby = b.Corner[4][l] - b.Corner[1][l],
                 abz = b.Corner[5][l] - b.Corner[2][l];
    const double acx = b.Corner[6][l] - b.Corner[0][l], acy = b.Corner[7][l] - b.Corner[1][l],
                 acz = b.Corner[8][l] - b.Corner[2][l];
    const double nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    b.Area[l] = 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
    b.Normal[0][l] = nx;
    b.Normal[1][l] = ny;
    b.Normal[2][l] = nz;
  }
}
} // namespace tissuemesh
