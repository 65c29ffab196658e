// SPDX-License-Identifier: BSD-3-Clause
// Volume of a convex hull with CGAL. The only translation unit of the stage that includes CGAL,
// because its templates are slow to compile.
#include "QualityCriteria.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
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

double GridConvexHullVolume(const std::vector<std::array<int64_t, 3>>& points, std::string* error)
{
  if (points.size() < 4)
  {
    return 0.0;
  }
  std::array<int64_t, 3> low = points.front();
  std::array<int64_t, 3> high = points.front();
  for (const auto& p : points)
  {
    for (int a = 0; a < 3; ++a)
    {
      low[a] = std::min(low[a], p[a]);
      high[a] = std::max(high[a], p[a]);
    }
  }
  // Coordinates below 2^14 after the shift: plane coefficients stay below 2^44 and every
  // determinant below 2^46, all exact in a double's 53 bits.
  const int64_t limit = int64_t(1) << 14;
  if (high[0] - low[0] >= limit || high[1] - low[1] >= limit || high[2] - low[2] >= limit)
  {
    std::vector<double> xyz;
    xyz.reserve(3 * points.size());
    for (const auto& p : points)
    {
      xyz.insert(xyz.end(), { double(p[0]), double(p[1]), double(p[2]) });
    }
    return ConvexHullVolume(xyz, error);
  }
  using Kernel = CGAL::Simple_cartesian<double>;
  using Point = Kernel::Point_3;
  try
  {
    std::vector<Point> pts;
    pts.reserve(points.size());
    for (const auto& p : points)
    {
      pts.emplace_back(double(p[0] - low[0]), double(p[1] - low[1]), double(p[2] - low[2]));
    }
    // An indexed triangle set: no halfedge structure to build for a volume.
    std::vector<Point> vertices;
    std::vector<std::array<std::size_t, 3>> faces;
    CGAL::convex_hull_3(pts.begin(), pts.end(), vertices, faces);
    if (faces.size() < 4)
    {
      return 0.0; // coplanar (or collinear) points: the hull is flat
    }
    // Six times the volume, an integer sum of integer determinants: exact, whatever the order.
    double sixVolume = 0.0;
    for (const auto& f : faces)
    {
      const Point& p0 = vertices[f[0]];
      const Point& p1 = vertices[f[1]];
      const Point& p2 = vertices[f[2]];
      sixVolume += p0.x() * (p1.y() * p2.z() - p1.z() * p2.y()) -
        p0.y() * (p1.x() * p2.z() - p1.z() * p2.x()) + p0.z() * (p1.x() * p2.y() - p1.y() * p2.x());
    }
    return std::abs(sixVolume) / 6.0;
  }
  catch (const std::exception& e)
  {
    if (error)
    {
      *error = e.what();
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

} // namespace quality
} // namespace tissuemesh
