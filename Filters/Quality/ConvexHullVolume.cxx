// SPDX-License-Identifier: BSD-3-Clause
// Volume of a convex hull with CGAL. The only translation unit of the stage that includes CGAL,
// because its templates are slow to compile.
#include "QualityCriteria.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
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
  try
  {
    std::vector<Point> pts;
    pts.reserve(n);
    for (size_t i = 0; i < n; ++i)
    {
      pts.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    // The hull's facets are computed with exact predicates; its volume is then the sum of the
    // signed tetrahedra from the first point to each facet (all positive, the hull being convex).
    Polyhedron hull;
    CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
    if (hull.size_of_facets() < 4)
    {
      return 0.0; // coplanar (or collinear) points: the hull is flat
    }
    const Point ref = hull.vertices_begin()->point();
    double volume = 0.0;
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
        volume += CGAL::to_double(CGAL::volume(ref, p0, p1, p2));
      }
    }
    return std::abs(volume);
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
