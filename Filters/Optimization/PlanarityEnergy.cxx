// SPDX-License-Identifier: BSD-3-Clause
#include "PlanarityEnergy.h"

namespace tissuemesh
{
void FitInterfacePlanes(const int32_t* fitPlane, int64_t triangleCount, int32_t planeCount,
  const double* unitNormals, const std::array<int32_t, 3>* triangles, const double* points,
  std::vector<InterfacePlane>& planes)
{
  // In triangle order rather than plane by plane: a plane's triangles lie apart in the triangle
  // array, and reading them by plane missed the caches at each (the planes in parallel took
  // about 3 times as long on one thread as this sequential pass). Normal and Point hold the sums
  // until the end. The barycentres come from the points rather than from a per-triangle array:
  // the triangle pass writes less, and the points are within the caches.
  constexpr double third = 1.0 / 3.0;
  planes.assign(static_cast<size_t>(planeCount) + 1, InterfacePlane());
  std::vector<int32_t> count(static_cast<size_t>(planeCount) + 1, 0);
  for (int64_t t = 0; t < triangleCount; ++t)
  {
    // A triangle fitted to no plane adds to one more, dropped at the end: no branch.
    const int32_t i = fitPlane[t] >= 0 ? fitPlane[t] : planeCount;
    InterfacePlane& plane = planes[i];
    plane.Normal += Vec3::From(unitNormals + 3 * t);
    const double* a = points + 3 * static_cast<int64_t>(triangles[t][0]);
    const double* b = points + 3 * static_cast<int64_t>(triangles[t][1]);
    const double* d = points + 3 * static_cast<int64_t>(triangles[t][2]);
    plane.Point += Vec3((a[0] + b[0] + d[0]) * third, (a[1] + b[1] + d[1]) * third,
      (a[2] + b[2] + d[2]) * third);
    ++count[i];
  }
  for (int32_t i = 0; i < planeCount; ++i)
  {
    InterfacePlane& plane = planes[i];
    const double len = Norm(plane.Normal);
    // Normals that cancel (mean normal shorter than 1e-6) define no plane.
    plane.Valid = count[i] > 0 && len > 1e-6 * count[i];
    plane.Normal = plane.Valid ? plane.Normal * (1.0 / len) : Vec3();
    plane.Point = count[i] > 0 ? plane.Point * (1.0 / count[i]) : Vec3();
  }
  planes.pop_back();
}
} // namespace tissuemesh
