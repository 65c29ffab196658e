// SPDX-License-Identifier: BSD-3-Clause
// Planarity energy (paper section 4.2.2; Documentation/design.md): each vertex is drawn towards the
// mean plane of every interface it lies on (an interface is a pair of cells, the exterior
// included, so a cell's outer surface is one more interface).
//
// The plane of an interface has as normal the normalised mean of the unit normals of its
// triangles and goes through the mean of their barycentres. As the paper says, the planes are
// frozen while the gradient is evaluated (they are refitted at the start of each iteration), so
// the gradient at a vertex is the derivative of its distances to fixed planes.
//
// Distance function: rho(d) = d^2 / 2 for |d| <= 1 (one length unit), |d| - 1/2 beyond (a Huber
// function with a knee at one unit). Far from the plane it is the paper's distance; near it, its derivative is
// the authors' published pull -((p - b).n) n with its length clipped to 1, so a vertex settles on
// the plane instead of oscillating across it with a constant unit force.
#ifndef PlanarityEnergy_h
#define PlanarityEnergy_h

#include "Vec3.h"

#include <cmath>
#include <cstdint>

namespace tissuemesh
{
/// Mean plane of one interface. `Valid` is false when the interface's normals cancel out (for
/// instance a closed surface such as the whole outer surface of a lone cell): such an interface
/// has no mean plane and contributes nothing.
struct InterfacePlane
{
  Vec3 Normal;
  Vec3 Point;
  bool Valid = false;
};

/// Huber distance of p to the plane (knee at distance 1) and its gradient with respect to p.
inline double PlaneEnergy(const Vec3& p, const InterfacePlane& plane, Vec3& grad)
{
  if (!plane.Valid)
  {
    grad = Vec3();
    return 0.0;
  }
  const double d = Dot(p - plane.Point, plane.Normal);
  const double ad = std::fabs(d);
  if (ad <= 1.0)
  {
    grad = plane.Normal * d;
    return 0.5 * d * d;
  }
  grad = plane.Normal * (d > 0 ? 1.0 : -1.0);
  return ad - 0.5;
}

/// The plane of an interface from the sums, over its `count` fitted triangles, of their unit
/// normals and of their barycentres: normal = the normalised mean normal, point = the mean
/// barycentre (Documentation/design.md). Normals that cancel (mean normal shorter than 1e-6)
/// define no plane.
inline InterfacePlane PlaneFromSums(const Vec3& normalSum, const Vec3& pointSum, int32_t count)
{
  InterfacePlane plane;
  const double len = Norm(normalSum);
  plane.Valid = count > 0 && len > 1e-6 * count;
  plane.Normal = plane.Valid ? normalSum * (1.0 / len) : Vec3();
  plane.Point = count > 0 ? pointSum * (1.0 / count) : Vec3();
  return plane;
}
} // namespace tissuemesh

#endif
