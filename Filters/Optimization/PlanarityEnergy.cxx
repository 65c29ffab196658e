// SPDX-License-Identifier: BSD-3-Clause
#include "PlanarityEnergy.h"

#include "TissueTopology.h"

namespace tissuemesh
{
void FitInterfacePlanes(const CSR& interfaceTriangles, const double* unitNormals,
  const double* barycentres, std::vector<InterfacePlane>& planes, const ParallelFor& parallelFor)
{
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
        c += Vec3::From(barycentres + 3 * static_cast<int64_t>(*t));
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
