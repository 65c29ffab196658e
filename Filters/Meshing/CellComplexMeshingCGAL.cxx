// SPDX-License-Identifier: BSD-3-Clause
// The only translation unit that instantiates CGAL Mesh_3 (it takes long to compile).
//
// Bounded runtime: CGAL 5.5's sequential refinement has no callback and checks its vertex bound
// and stop flag only between its phases, so the facet and cell criteria are wrapped: every 1024th
// evaluation counts the vertices, calls the abort and progress callbacks (on the calling thread
// only), and once a limit is hit every element is declared good, which empties CGAL's queues at
// once. The same flag is CGAL's stop pointer, which the parallel mesher checks in its tasks.

// The parallel mesher can count its vertices only with this (its insertions are a little slower).
#define CGAL_CONCURRENT_COMPACT_CONTAINER_APPROXIMATE_SIZE 1

#include "CellComplexMeshingCGAL.h"
#include "ComplexLineGeometry.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/ImageIO.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_3/Image_to_labeled_function_wrapper.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_domain_with_polyline_features_3.h>
#include <CGAL/Mesh_edge_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Random.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/refine_mesh_3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <exception>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace tissuemesh
{
namespace detail
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Mesh_domain_with_polyline_features_3<CGAL::Labeled_mesh_domain_3<Kernel>>;

/// Shared state of the wrapped criteria: limits, stop flag, callbacks.
struct Guard
{
  std::atomic<bool> Stop{ false };
  std::atomic<int> Reason{ 0 }; // 1: vertex bound, 2: abort
  std::atomic<uint64_t> Calls{ 0 };
  std::atomic<uint64_t> BadVerdicts{ 0 };
  int64_t MaximumVertices = 0;
  int64_t StartVertices = 0;
  bool Parallel = false;
  std::thread::id Caller;
  const StageCallbacks* Callbacks = nullptr;
  double ProgressFrom = 0, ProgressTo = 1;
  std::chrono::steady_clock::time_point LastProgress;

  template <typename Tr>
  bool Check(const Tr& tr)
  {
    if (this->Stop.load(std::memory_order_relaxed))
    {
      return true;
    }
    const uint64_t n = this->Calls.fetch_add(1, std::memory_order_relaxed);
    if ((n & 1023) != 0)
    {
      return false;
    }
    // The parallel containers cannot be counted safely from here: the number of bad verdicts (each
    // leads to at most one insertion) bounds the growth from above.
    const int64_t vertices = this->Parallel
      ? this->StartVertices + static_cast<int64_t>(this->BadVerdicts.load())
      : static_cast<int64_t>(tr.number_of_vertices());
    if (this->MaximumVertices > 0 && vertices >= this->MaximumVertices)
    {
      this->Reason = 1;
      this->Stop = true;
      return true;
    }
    if (this->Callbacks != nullptr && std::this_thread::get_id() == this->Caller)
    {
      if (this->Callbacks->Abort && this->Callbacks->Abort())
      {
        this->Reason = 2;
        this->Stop = true;
        return true;
      }
      const auto now = std::chrono::steady_clock::now();
      if (this->Callbacks->Progress && now - this->LastProgress > std::chrono::milliseconds(200))
      {
        this->LastProgress = now;
        // The final size is unknown: a saturating curve in the number of new vertices.
        const double added = static_cast<double>(vertices - this->StartVertices);
        const double scale = 2.0 * static_cast<double>(this->StartVertices) + 1000.0;
        const double f = added / (added + scale);
        this->Callbacks->Progress(
          this->ProgressFrom + f * (this->ProgressTo - this->ProgressFrom), "Refining (CGAL Mesh_3)");
      }
    }
    return false;
  }
};

/// Facet distance per surface patch: the tissue's outer surface (a patch with the exterior, 0)
/// is curved, where chords lose volume, and gets its own bound; interfaces between cells are
/// nearly flat.
template <typename Tr>
struct PatchDistance
{
  double Interface = 1, Exterior = 1;
  typename Tr::Geom_traits::FT operator()(
    const typename Tr::Bare_point&, int, const typename Tr::Vertex::Index& index) const
  {
    const auto* patch = boost::get<Domain::Surface_patch_index>(&index);
    if (patch != nullptr && (patch->first == 0 || patch->second == 0))
    {
      return this->Exterior;
    }
    return this->Interface;
  }
};

template <typename Tr>
class GuardedFacetCriteria : public CGAL::Mesh_facet_criteria_3<Tr>
{
  using Base = CGAL::Mesh_facet_criteria_3<Tr>;

public:
  using typename Base::Is_facet_bad;
  GuardedFacetCriteria(double angle, double size, const PatchDistance<Tr>& distance,
    CGAL::Mesh_facet_topology topology, Guard* guard)
    : Base(angle, size, distance, topology)
    , G(guard)
  {
  }
  Is_facet_bad operator()(const Tr& tr, const typename Tr::Facet& facet) const
  {
    if (this->G->Check(tr))
    {
      return Is_facet_bad();
    }
    Is_facet_bad bad = Base::operator()(tr, facet);
    if (bad)
    {
      this->G->BadVerdicts.fetch_add(1, std::memory_order_relaxed);
    }
    return bad;
  }

private:
  Guard* G;
};

template <typename Tr>
class GuardedCellCriteria : public CGAL::Mesh_cell_criteria_3<Tr>
{
  using Base = CGAL::Mesh_cell_criteria_3<Tr>;

public:
  using typename Base::Is_cell_bad;
  GuardedCellCriteria(double radiusEdge, double size, Guard* guard)
    : Base(radiusEdge, size)
    , G(guard)
  {
  }
  Is_cell_bad operator()(const Tr& tr, const typename Tr::Cell_handle& cell) const
  {
    if (this->G->Check(tr))
    {
      return Is_cell_bad();
    }
    Is_cell_bad bad = Base::operator()(tr, cell);
    if (bad)
    {
      this->G->BadVerdicts.fetch_add(1, std::memory_order_relaxed);
    }
    return bad;
  }

private:
  Guard* G;
};

/// What both concurrency tags share through a virtual interface.
struct EngineBase
{
  virtual ~EngineBase() = default;
  virtual bool Protect(const std::vector<FeaturePolyline>& lines, const JunctionBallPlan& plan,
    double edgeSize, double minimalSize, bool spaced, std::string& error) = 0;
  virtual int64_t InsertSurface(const std::vector<SurfaceSeed>& seeds) = 0;
  virtual int64_t InsertInterior(const std::vector<InteriorSeed>& seeds) = 0;
  virtual bool Refine(const StageCallbacks& callbacks, double from, double to,
    std::string& error) = 0;
  virtual void Extract(TetrahedralMesh& mesh) const = 0;
  virtual int64_t Vertices() const = 0;
};

template <typename ConcurrencyTag>
struct Engine : public EngineBase
{
  using Tr = typename CGAL::Mesh_triangulation_3<Domain, CGAL::Default, ConcurrencyTag>::type;
  using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
  using EdgeCriteria = CGAL::Mesh_edge_criteria_3<Tr>;
  using Criteria =
    CGAL::Mesh_criteria_3<Tr, EdgeCriteria, GuardedFacetCriteria<Tr>, GuardedCellCriteria<Tr>>;
  using Point = typename Tr::Bare_point;

  const CompactImage& Image;
  CGAL::Image_3 CgalImage;
  CGAL::Random Random;
  /// The calling thread's CGAL default generator as it was: restored when the engine goes, so
  /// that meshing leaves the state of a process that uses CGAL elsewhere as it found it.
  CGAL::Random CallersDefaultRandom = CGAL::get_default_random();
  /// The seed, and the thread the engine was built on (CGAL's default generator is per thread).
  uint32_t Seed = 0;
  std::thread::id Builder = std::this_thread::get_id();
  std::unique_ptr<Domain> MeshDomain;
  Guard Limits;
  PhysicalCriteria Physical;
  C3t3 Complex;
  double EdgeSize = 1;
  /// Protected polyline of each CGAL curve index (index 0 unused).
  std::vector<int32_t> CurveLine;

  ~Engine() override { CGAL::get_default_random() = this->CallersDefaultRandom; }
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  Engine(const CompactImage& image, const PhysicalCriteria& criteria, uint32_t seed,
    int64_t maximumVertices)
    : Image(image)
    , Random(seed)
    , Seed(seed)
    , Physical(criteria)
  {
    // CGAL draws from its default generator in places we do not control: seed it too (for
    // the engine's lifetime; see CallersDefaultRandom).
    CGAL::get_default_random() = CGAL::Random(seed);
    const bool wide = image.Wide();
    _image* im = ::_createImage(1, 1, 1, 1, image.Spacing[0], image.Spacing[1], image.Spacing[2],
      wide ? 4 : 2, WK_FIXED, wide ? SGN_SIGNED : SGN_UNSIGNED);
    if (im == nullptr)
    {
      throw std::runtime_error("cannot allocate the CGAL image header");
    }
    ImageIO_free(im->data);
    im->xdim = static_cast<std::size_t>(image.Dimensions[0]);
    im->ydim = static_cast<std::size_t>(image.Dimensions[1]);
    im->zdim = static_cast<std::size_t>(image.Dimensions[2]);
    im->tx = image.Origin[0];
    im->ty = image.Origin[1];
    im->tz = image.Origin[2];
    // The image views our buffer; it does not own it.
    im->data = wide ? static_cast<void*>(const_cast<int32_t*>(image.Data32.get()))
                    : static_cast<void*>(const_cast<uint16_t*>(image.Data16.get()));
    this->CgalImage = CGAL::Image_3(im, CGAL::Image_3::DO_NOT_OWN_THE_DATA);

    Domain::Fct function;
    if (wide)
    {
      function = CGAL::Mesh_3::Image_to_labeled_function_wrapper<int32_t, int, int>(
        this->CgalImage, CGAL::Identity<int>(), 0);
    }
    else
    {
      function = CGAL::Mesh_3::Image_to_labeled_function_wrapper<uint16_t, int, int>(
        this->CgalImage, CGAL::Identity<int>(), 0);
    }
    // One voxel beyond the padded grid on every side, like CGAL's own bounding box of an image.
    const auto& d = image.Dimensions;
    const auto& s = image.Spacing;
    const auto& o = image.Origin;
    const CGAL::Bbox_3 box(o[0] - s[0], o[1] - s[1], o[2] - s[2], o[0] + d[0] * s[0],
      o[1] + d[1] * s[1], o[2] + d[2] * s[2]);
    // Boundary points to 1/100 of the smallest voxel size (CGAL's bound is relative to the
    // bounding box diagonal; its default, 1e-3, is a quarter voxel on the crop).
    const double h = std::min({ s[0], s[1], s[2] });
    const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) +
      CGAL::square(box.ymax() - box.ymin()) + CGAL::square(box.zmax() - box.zmin()));
    this->MeshDomain.reset(new Domain(
      function, box, 0.01 * h / diagonal, CGAL::Null_subdomain_index(), &this->Random));

    this->Limits.MaximumVertices = maximumVertices;
    this->Limits.Parallel = std::is_same<ConcurrencyTag, CGAL::Parallel_tag>::value;
  }

  Point VoxelCentre(int64_t index) const
  {
    const auto& d = this->Image.Dimensions;
    const int64_t i = index % d[0];
    const int64_t j = (index / d[0]) % d[1];
    const int64_t k = index / (d[0] * d[1]);
    return Point(this->Image.Origin[0] + i * this->Image.Spacing[0],
      this->Image.Origin[1] + j * this->Image.Spacing[1],
      this->Image.Origin[2] + k * this->Image.Spacing[2]);
  }

  /// Inserts p starting the point location at hint, the vertex inserted last: consecutive points
  /// near each other are then located in a few steps each instead of a walk across the
  /// triangulation. hint is always a live vertex (the one just returned) or null.
  bool InsertPoint(const Point& p, int dimension, const typename Domain::Index& index,
    typename Tr::Vertex_handle& hint)
  {
    Tr& tr = this->Complex.triangulation();
    const auto before = tr.number_of_vertices();
    typename Tr::Vertex_handle v =
      tr.insert(tr.geom_traits().construct_weighted_point_3_object()(p), hint);
    if (v != typename Tr::Vertex_handle())
    {
      hint = v;
    }
    if (v == typename Tr::Vertex_handle() || tr.number_of_vertices() == before)
    {
      return false; // already there
    }
    this->Complex.set_dimension(v, dimension);
    this->Complex.set_index(v, index);
    return true;
  }

  bool Protect(const std::vector<FeaturePolyline>& lines, const JunctionBallPlan& plan,
    double edgeSize, double minimalSize, bool spaced, std::string& error) override
  {
    // On another thread than the engine's (beside the seeds), that thread's CGAL default
    // generator is seeded as the engine's was, and given back as it was afterwards.
    struct SeededDefaultRandom
    {
      bool Other;
      CGAL::Random Callers = CGAL::get_default_random();
      SeededDefaultRandom(bool other, uint32_t seed)
        : Other(other)
      {
        if (this->Other)
        {
          CGAL::get_default_random() = CGAL::Random(seed);
        }
      }
      ~SeededDefaultRandom()
      {
        if (this->Other)
        {
          CGAL::get_default_random() = this->Callers;
        }
      }
    } seeded(std::this_thread::get_id() != this->Builder, this->Seed);
    using Polyline = std::vector<Point>;
    std::vector<Polyline> polylines;
    std::vector<int32_t> lineOfPolyline;
    for (size_t l = 0; l < lines.size(); ++l)
    {
      if (lines[l].size() < 2)
      {
        continue;
      }
      Polyline p;
      p.reserve(lines[l].size());
      for (const auto& q : lines[l])
      {
        p.emplace_back(q[0], q[1], q[2]);
      }
      polylines.push_back(std::move(p));
      lineOfPolyline.push_back(static_cast<int32_t>(l));
    }
    if (polylines.empty())
    {
      return true;
    }
    std::vector<typename Domain::Curve_index> curves;
    this->MeshDomain->add_features(polylines.begin(), polylines.end(), std::back_inserter(curves));
    for (size_t i = 0; i < curves.size(); ++i)
    {
      const size_t c = static_cast<size_t>(curves[i]);
      if (this->CurveLine.size() <= c)
      {
        this->CurveLine.resize(c + 1, -1);
      }
      this->CurveLine[c] = lineOfPolyline[i];
    }
    this->EdgeSize = edgeSize;
    if (spaced)
    {
      return this->PlaceBalls(lines, plan, curves, lineOfPolyline);
    }
    Guard& g = this->Limits;
    g.Stop = false;
    g.Reason = 0;
    PatchDistance<Tr> distance;
    GuardedFacetCriteria<Tr> facets(30, 0, distance, CGAL::FACET_VERTICES_ON_SURFACE, &g);
    GuardedCellCriteria<Tr> cells(0, 0, &g);
    Criteria criteria(EdgeCriteria(this->EdgeSize), facets, cells);
    CGAL::Mesh_error_code code = CGAL::CGAL_MESH_3_NO_ERROR;
    using Sizing = CGAL::Mesh_3::internal::Edge_criteria_sizing_field_wrapper<EdgeCriteria>;
    CGAL::Mesh_3::Protect_edges_sizing_field<C3t3, Domain, Sizing> protect(this->Complex,
      *this->MeshDomain, Sizing(criteria.edge_criteria_object()), minimalSize,
      static_cast<std::size_t>(g.MaximumVertices), &code, &g.Stop);
    protect.set_nonlinear_growth_of_balls(true);
    protect(true); // with the balls refined until no two of different lines meet
    if (code != CGAL::CGAL_MESH_3_NO_ERROR)
    {
      error = "the protection of the junction lines stopped: " + CGAL::mesh_error_string(code);
      return false;
    }
    return true;
  }

  /// Protecting balls placed along the lines directly, where `plan` says (PlanJunctionBalls).
  /// Placing the balls cannot fail.
  bool PlaceBalls(const std::vector<FeaturePolyline>& lines, const JunctionBallPlan& plan,
    const std::vector<typename Domain::Curve_index>& curves, const std::vector<int32_t>& lineOf)
  {
    using P3 = std::array<double, 3>;
    const size_t L = curves.size();
    Tr& tr = this->Complex.triangulation();
    const auto cwp = tr.geom_traits().construct_weighted_point_3_object();
    std::vector<std::pair<typename Domain::Corner_index, Point>> domainCorners;
    this->MeshDomain->get_corners(std::back_inserter(domainCorners));
    std::map<P3, typename Domain::Corner_index> cornerIndex;
    for (const auto& c : domainCorners)
    {
      cornerIndex[{ CGAL::to_double(c.second.x()), CGAL::to_double(c.second.y()),
        CGAL::to_double(c.second.z()) }] = c.first;
    }
    std::vector<typename Tr::Vertex_handle> cornerVertex(plan.CornerPositions.size());
    // A ball hidden by another (inside it) is no vertex: its line is protected the less there.
    // Balls are inserted line by line, so the last vertex is a good start for the next location.
    typename Tr::Vertex_handle hint;
    auto insert = [&](const P3& q, double r, int dim, const typename Domain::Index& index) {
      const auto before = tr.number_of_vertices();
      typename Tr::Vertex_handle v = tr.insert(cwp(Point(q[0], q[1], q[2]), r * r), hint);
      if (v != typename Tr::Vertex_handle())
      {
        hint = v;
      }
      if (v == typename Tr::Vertex_handle() || tr.number_of_vertices() == before)
      {
        return typename Tr::Vertex_handle();
      }
      this->Complex.set_dimension(v, dim);
      this->Complex.set_index(v, index);
      return v;
    };
    for (size_t c = 0; c < plan.CornerPositions.size(); ++c)
    {
      auto f = cornerIndex.find(plan.CornerPositions[c]);
      if (f == cornerIndex.end())
      {
        continue;
      }
      typename Tr::Vertex_handle v = insert(plan.CornerPositions[c], plan.CornerRadius[c], 0,
        this->MeshDomain->index_from_corner_index(f->second));
      if (v != typename Tr::Vertex_handle())
      {
        this->Complex.add_to_complex(v, f->second);
      }
      cornerVertex[c] = v;
    }
    for (size_t i = 0; i < L; ++i)
    {
      const size_t line = static_cast<size_t>(lineOf[i]);
      const FeaturePolyline& l = lines[line];
      const std::array<int, 2>& ends = plan.Ends[line];
      const double radius = plan.Radius[line];
      const int n = plan.Intervals[line];
      const double d = plan.Length[line] / n;
      const typename Domain::Index index = this->MeshDomain->index_from_curve_index(curves[i]);
      typename Tr::Vertex_handle previous =
        ends[0] >= 0 ? cornerVertex[static_cast<size_t>(ends[0])] : typename Tr::Vertex_handle();
      typename Tr::Vertex_handle first = previous;
      // Walk the polyline by arc length.
      size_t seg = 0;
      double walked = 0.0;
      for (int k = 1; k < (ends[0] >= 0 ? n : n + 1); ++k)
      {
        const double s = (ends[0] >= 0 ? k : k - 1) * d;
        while (seg + 1 < l.size() - 1 && walked + Distance(l[seg], l[seg + 1]) < s)
        {
          walked += Distance(l[seg], l[seg + 1]);
          ++seg;
        }
        const double sl = Distance(l[seg], l[seg + 1]);
        const double t = sl > 0 ? std::min(1.0, (s - walked) / sl) : 0.0;
        const P3 q{ l[seg][0] + t * (l[seg + 1][0] - l[seg][0]), l[seg][1] + t * (l[seg + 1][1] - l[seg][1]),
          l[seg][2] + t * (l[seg + 1][2] - l[seg][2]) };
        typename Tr::Vertex_handle v = insert(q, radius, 1, index);
        if (v != typename Tr::Vertex_handle() && previous != typename Tr::Vertex_handle())
        {
          this->Complex.add_to_complex(previous, v, curves[i]);
        }
        if (first == typename Tr::Vertex_handle())
        {
          first = v;
        }
        previous = v;
      }
      typename Tr::Vertex_handle last =
        ends[1] >= 0 ? cornerVertex[static_cast<size_t>(ends[1])] : first;
      if (last != typename Tr::Vertex_handle() && previous != typename Tr::Vertex_handle() &&
        last != previous)
      {
        this->Complex.add_to_complex(previous, last, curves[i]);
      }
    }
    return true;
  }

  // Seeds are inserted in their order, each located from the vertex inserted last: consecutive
  // seeds are of the same cell, so near each other (a spatial sort first would gain little).
  int64_t InsertSurface(const std::vector<SurfaceSeed>& seeds) override
  {
    const auto intersect = this->MeshDomain->construct_intersection_object();
    int64_t inserted = 0;
    typename Tr::Vertex_handle hint;
    for (const SurfaceSeed& seed : seeds)
    {
      const Point a = this->VoxelCentre(seed.From);
      const Point b = this->VoxelCentre(seed.To);
      const typename Domain::Intersection hit = intersect(typename Kernel::Segment_3(a, b));
      if (std::get<2>(hit) == 0)
      {
        continue; // no label change found on the segment (cannot happen between two labels)
      }
      inserted += this->InsertPoint(std::get<0>(hit), 2, std::get<1>(hit), hint) ? 1 : 0;
    }
    return inserted;
  }

  int64_t InsertInterior(const std::vector<InteriorSeed>& seeds) override
  {
    int64_t inserted = 0;
    typename Tr::Vertex_handle hint;
    for (const InteriorSeed& seed : seeds)
    {
      const typename Domain::Index index =
        this->MeshDomain->index_from_subdomain_index(seed.Cell);
      inserted += this->InsertPoint(this->VoxelCentre(seed.Voxel), 3, index, hint) ? 1 : 0;
    }
    return inserted;
  }

  bool Refine(const StageCallbacks& callbacks, double from, double to,
    std::string& error) override
  {
    if (this->Complex.triangulation().dimension() < 3)
    {
      error = "too few initial points to start the refinement (the triangulation is flat)";
      return false;
    }
    Guard& g = this->Limits;
    g.Stop = false;
    g.Reason = 0;
    g.Calls = 0;
    g.BadVerdicts = 0;
    g.StartVertices = static_cast<int64_t>(this->Complex.triangulation().number_of_vertices());
    g.Caller = std::this_thread::get_id();
    g.Callbacks = &callbacks;
    g.ProgressFrom = from;
    g.ProgressTo = to;
    g.LastProgress = std::chrono::steady_clock::now();

    PatchDistance<Tr> distance;
    distance.Interface = this->Physical.FacetDistanceLength;
    distance.Exterior = this->Physical.ExteriorFacetDistanceLength;
    const CGAL::Mesh_facet_topology topology = this->Physical.FacetTopology == 2
      ? CGAL::FACET_VERTICES_ON_SAME_SURFACE_PATCH_WITH_ADJACENCY_CHECK
      : (this->Physical.FacetTopology == 1 ? CGAL::FACET_VERTICES_ON_SAME_SURFACE_PATCH
                                           : CGAL::FACET_VERTICES_ON_SURFACE);
    GuardedFacetCriteria<Tr> facets(
      this->Physical.FacetAngle, this->Physical.FacetSizeLength, distance, topology, &g);
    GuardedCellCriteria<Tr> cells(
      this->Physical.CellRadiusEdgeRatio, this->Physical.TetrahedronSizeLength, &g);
    Criteria criteria(EdgeCriteria(this->EdgeSize), facets, cells);
    CGAL::Mesh_error_code code = CGAL::CGAL_MESH_3_NO_ERROR;
    namespace p = CGAL::parameters;
    CGAL::refine_mesh_3(this->Complex, *this->MeshDomain, criteria, p::no_perturb(),
      p::no_exude(), p::no_reset_c3t3(),
      p::mesh_3_options(p::pointer_to_error_code = &code,
        p::pointer_to_stop_atomic_boolean = &g.Stop));
    if (g.Reason == 1)
    {
      std::ostringstream s;
      s << "refinement stopped at about " << g.MaximumVertices
        << " vertices (MaximumNumberOfVertices): the parameters ask for a mesh that is too fine "
           "or cannot be reached; raise FacetDistance/FacetSize or lower FacetAngle";
      error = s.str();
      return false;
    }
    if (g.Reason == 2)
    {
      error = "aborted by the user";
      return false;
    }
    return true;
  }

  void Extract(TetrahedralMesh& mesh) const override
  {
    const Tr& tr = this->Complex.triangulation();
    std::unordered_map<typename Tr::Vertex_handle, int64_t> index;
    mesh.Points.clear();
    mesh.PointFeature.clear();
    mesh.Tetrahedra.clear();
    mesh.Labels.clear();
    mesh.Neighbours.clear();
    std::unordered_map<typename Tr::Cell_handle, int64_t> cellIndex;
    const size_t cells = static_cast<size_t>(this->Complex.number_of_cells_in_complex());
    cellIndex.reserve(cells);
    index.reserve(static_cast<size_t>(tr.number_of_vertices()));
    mesh.Tetrahedra.reserve(cells);
    mesh.Labels.reserve(cells);
    mesh.Neighbours.reserve(cells);
    for (auto c = this->Complex.cells_in_complex_begin(); c != this->Complex.cells_in_complex_end();
         ++c)
    {
      const typename Tr::Cell_handle h = c;
      cellIndex.emplace(h, static_cast<int64_t>(cellIndex.size()));
    }
    for (auto c = this->Complex.cells_in_complex_begin(); c != this->Complex.cells_in_complex_end();
         ++c)
    {
      std::array<int64_t, 4> across;
      for (int k = 0; k < 4; ++k)
      {
        const auto found = cellIndex.find(c->neighbor(k));
        across[k] = found == cellIndex.end() ? -1 : found->second;
      }
      mesh.Neighbours.push_back(across);
      std::array<int64_t, 4> tet;
      for (int k = 0; k < 4; ++k)
      {
        const typename Tr::Vertex_handle v = c->vertex(k);
        auto found = index.find(v);
        if (found == index.end())
        {
          found = index.emplace(v, static_cast<int64_t>(mesh.Points.size() / 3)).first;
          const auto& p = tr.point(v);
          mesh.Points.push_back(CGAL::to_double(p.x()));
          mesh.Points.push_back(CGAL::to_double(p.y()));
          mesh.Points.push_back(CGAL::to_double(p.z()));
          mesh.PointFeature.push_back(this->FeatureOf(v));
        }
        tet[k] = found->second;
      }
      mesh.Tetrahedra.push_back(tet);
      mesh.Labels.push_back(static_cast<int32_t>(this->Complex.subdomain_index(c)));
    }
  }

  int32_t FeatureOf(const typename Tr::Vertex_handle& v) const
  {
    const int dimension = this->Complex.in_dimension(v);
    if (dimension == 0)
    {
      return -2;
    }
    if (dimension == 1)
    {
      const typename Tr::Vertex::Index index = v->index();
      const auto* curve = boost::get<typename Domain::Curve_index>(&index);
      if (curve != nullptr && static_cast<size_t>(*curve) < this->CurveLine.size())
      {
        return this->CurveLine[static_cast<size_t>(*curve)];
      }
    }
    return -1;
  }

  int64_t Vertices() const override
  {
    return static_cast<int64_t>(this->Complex.triangulation().number_of_vertices());
  }
};

std::string DescribeCgalFailure(const char* what)
{
  return std::string("CGAL Mesh_3 failed: ") + what;
}
} // namespace

struct Mesh3Session::Impl
{
  std::unique_ptr<EngineBase> Engine;
  bool Parallel = false;
};

Mesh3Session::Mesh3Session(const CompactImage& image, const PhysicalCriteria& criteria,
  uint32_t seed, bool parallel, int64_t maximumNumberOfVertices)
  : Internals(new Impl)
{
#ifdef CGAL_LINKED_WITH_TBB
  if (parallel)
  {
    this->Internals->Engine.reset(
      new Engine<CGAL::Parallel_tag>(image, criteria, seed, maximumNumberOfVertices));
    this->Internals->Parallel = true;
    return;
  }
#else
  (void)parallel;
#endif
  this->Internals->Engine.reset(
    new Engine<CGAL::Sequential_tag>(image, criteria, seed, maximumNumberOfVertices));
}

Mesh3Session::~Mesh3Session() = default;

bool Mesh3Session::ProtectFeatures(const std::vector<FeaturePolyline>& lines,
  const JunctionBallPlan& plan, double edgeSize, double minimalSize, bool spaced,
  std::string& error)
{
  try
  {
    return this->Internals->Engine->Protect(lines, plan, edgeSize, minimalSize, spaced, error);
  }
  catch (const CGAL::Failure_exception& e)
  {
    error = DescribeCgalFailure(e.what());
  }
  catch (const std::exception& e)
  {
    error = DescribeCgalFailure(e.what());
  }
  return false;
}

int64_t Mesh3Session::InsertSurfaceSeeds(const std::vector<SurfaceSeed>& seeds)
{
  return this->Internals->Engine->InsertSurface(seeds);
}

int64_t Mesh3Session::InsertInteriorSeeds(const std::vector<InteriorSeed>& seeds)
{
  return this->Internals->Engine->InsertInterior(seeds);
}

bool Mesh3Session::Refine(const StageCallbacks& callbacks, double progressFrom,
  double progressTo, std::string& error)
{
  try
  {
    return this->Internals->Engine->Refine(callbacks, progressFrom, progressTo, error);
  }
  catch (const CGAL::Failure_exception& e)
  {
    error = DescribeCgalFailure(e.what());
  }
  catch (const std::exception& e)
  {
    error = DescribeCgalFailure(e.what());
  }
  catch (...)
  {
    error = DescribeCgalFailure("unknown exception");
  }
  return false;
}

void Mesh3Session::Extract(TetrahedralMesh& mesh) const
{
  this->Internals->Engine->Extract(mesh);
}

int64_t Mesh3Session::NumberOfVertices() const
{
  return this->Internals->Engine->Vertices();
}

bool Mesh3Session::IsParallel() const
{
  return this->Internals->Parallel;
}

} // namespace detail

bool CellComplexMeshingHasParallel()
{
#ifdef CGAL_LINKED_WITH_TBB
  return true;
#else
  return false;
#endif
}

} // namespace tissuemesh
