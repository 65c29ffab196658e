// SPDX-License-Identifier: BSD-3-Clause
// Volume of a convex hull with CGAL. The only translation unit of the stage that includes CGAL,
// because its templates are slow to compile.
#include "QualityCriteria.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/convex_hull_3.h>

#include <cmath>
#include <exception>
#include <limits>

namespace tissuemesh
{
namespace quality
{

double ConvexHullVolume(const std::vector<double>& xyz, std::string* error)
{
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  using Polyhedron = CGAL::Polyhedron_3<Kernel>;

  const size_t n = xyz.size() / 3;
  if (n < 4)
  {
    return 0.0;
  }
  for (double x : xyz)
  {
    if (!std::isfinite(x))
    {
      if (error)
      {
        *error = "a vertex coordinate is not finite";
      }
      return std::numeric_limits<double>::quiet_NaN(); // CGAL's predicates assume finite input
    }
  }
  try
  {
    std::vector<Point> pts;
    pts.reserve(n);
    for (size_t i = 0; i < n; ++i)
    {
      pts.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    // The hull's facets are computed with exact predicates. Its volume is the sum of the signed
    // tetrahedra from a reference point to each facet, summed exactly (Mpzf, a multi-precision
    // float) and rounded once: convex_hull_3 orders facets by pointer (std::map of handles) and
    // may split a planar face of 4 or more vertices either way, so a floating-point sum would
    // change in the last bits from run to run; the exact sum does not.
    Polyhedron hull;
    CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
    if (hull.size_of_facets() < 4)
    {
      return 0.0; // coplanar (or collinear) points: the hull is flat
    }
    const Point ref = pts.front();
    auto det = [&](const Point& a, const Point& b, const Point& c) {
      const CGAL::Mpzf ax = CGAL::Mpzf(a.x()) - CGAL::Mpzf(ref.x());
      const CGAL::Mpzf ay = CGAL::Mpzf(a.y()) - CGAL::Mpzf(ref.y());
      const CGAL::Mpzf az = CGAL::Mpzf(a.z()) - CGAL::Mpzf(ref.z());
      const CGAL::Mpzf bx = CGAL::Mpzf(b.x()) - CGAL::Mpzf(ref.x());
      const CGAL::Mpzf by = CGAL::Mpzf(b.y()) - CGAL::Mpzf(ref.y());
      const CGAL::Mpzf bz = CGAL::Mpzf(b.z()) - CGAL::Mpzf(ref.z());
      const CGAL::Mpzf cx = CGAL::Mpzf(c.x()) - CGAL::Mpzf(ref.x());
      const CGAL::Mpzf cy = CGAL::Mpzf(c.y()) - CGAL::Mpzf(ref.y());
      const CGAL::Mpzf cz = CGAL::Mpzf(c.z()) - CGAL::Mpzf(ref.z());
      return ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
    };
    CGAL::Mpzf sixVolume(0);
    for (auto f = hull.facets_begin(); f != hull.facets_end(); ++f)
    {
      auto h = f->facet_begin();
      const Point& p0 = h->vertex()->point();
      ++h;
      // Fan-triangulate the facet (convex_hull_3 gives triangles, but do not rely on it).
      for (auto g = h; std::next(g) != f->facet_begin(); ++g)
      {
        const Point& p1 = g->vertex()->point();
        const Point& p2 = std::next(g)->vertex()->point();
        sixVolume += det(p0, p1, p2);
      }
    }
    return std::abs(sixVolume.to_double()) / 6.0;
  }
  catch (const std::exception& e)
  {
    if (error)
    {
      *error = e.what();
    }
  }
  catch (...)
  {
    if (error)
    {
      *error = "unknown error in CGAL::convex_hull_3";
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

} // namespace quality
} // namespace tissuemesh
