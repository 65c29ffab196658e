// SPDX-License-Identifier: BSD-3-Clause
#include "PlanarityEnergy.h"

#include "TissueTopology.h"

namespace tissuemesh
{
void FitInterfacePlanes(const CSR& interfaceTriangles, const double* unitNormals,
  const std::array<int32_t, 3>* triangles, const double* points,
  std::vector<InterfacePlane>& planes, const ParallelFor& parallelFor)
{
  // From the points rather than from a per-triangle array: the triangle pass writes less, and
  // the points are within the caches.
  constexpr double third = 1.0 / 3.0;
  const int32_t ni = interfaceTriangles.Rows();
  planes.resize(ni);
  parallelFor(ni, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i)
    {
      const int32_t r = static_cast<int32_t>(i);
      Vec3 n, c;
      const int32_t count = interfaceTriangles.Size(r);
      for (const int32_t* t = interfaceTriangles.Begin(r); t != interfaceTriangles.End(r); ++t)
      {
        n += Vec3::From(unitNormals + 3 * static_cast<int64_t>(*t));
        const double* a = points + 3 * static_cast<int64_t>(triangles[*t][0]);
        const double* b = points + 3 * static_cast<int64_t>(triangles[*t][1]);
        const double* d = points + 3 * static_cast<int64_t>(triangles[*t][2]);
        c += Vec3((a[0] + b[0] + d[0]) * third, (a[1] + b[1] + d[1]) * third,
          (a[2] + b[2] + d[2]) * third);
      }
      InterfacePlane& plane = planes[i];
      const double len = Norm(n);
      // Normals that cancel (mean normal shorter than 1e-6) define no plane.
      plane.Valid = count > 0 && len > 1e-6 * count;
      plane.Normal = plane.Valid ? n * (1.0 / len) : Vec3();
      plane.Point = count > 0 ? c * (1.0 / count) : Vec3();
    }
  });
}
} // namespace tissuemesh
