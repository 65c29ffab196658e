// SPDX-License-Identifier: BSD-3-Clause
// Line (junction contour) energy: the Laplacian energy of the junction lines (paper section
// 4.2.2; Documentation/design.md). Junction lines are the edges bordered by 3 or more cells, the
// exterior included. The energy is a quarter of the sum of their squared lengths,
//
//   E_line = 1/4 sum over junction edges (u, v) of |P(u) - P(v)|^2,
//
// whose exact gradient at a vertex is 1/2 sum over its junction neighbours u of (P(v) - P(u)) =
// deg(v)/2 (P(v) - mean of the neighbours). On a junction line (2 junction neighbours) this is
// exactly P(v) - mean: a descent step with weight w pulls the vertex by w times its offset from
// the barycentre of its two line neighbours, the paper's "laplacian smoothing" force and the
// authors' published one. Interface vertices off the lines have no junction edge and feel nothing.
#ifndef LineEnergy_h
#define LineEnergy_h

#include "Vec3.h"

#include <cstdint>

namespace tissuemesh
{
/// This vertex's share of E_line (1/8 of the squared length of each of its junction edges, so
/// that the shares of both end points add up to the edge's 1/4 |e|^2) and the exact gradient of
/// E_line with respect to P(v). `points` is x, y, z per vertex; `begin`/`end` its junction
/// neighbours.
inline double LineEnergy(const double* points, int32_t v, const int32_t* begin,
  const int32_t* end, Vec3& grad)
{
  const Vec3 p = Vec3::From(points + 3 * static_cast<int64_t>(v));
  grad = Vec3();
  double e = 0.0;
  for (const int32_t* it = begin; it != end; ++it)
  {
    const Vec3 d = p - Vec3::From(points + 3 * static_cast<int64_t>(*it));
    grad += d;
    e += Dot(d, d);
  }
  grad *= 0.5;
  return 0.125 * e;
}
} // namespace tissuemesh

#endif
