// SPDX-License-Identifier: BSD-3-Clause
// The floor of the mesh stage: plain CGAL Mesh_3, read plus mesh of a label image, sequential,
// with CellComplexMesher's default criteria and no junction protection.
//
//   RawMesh3 IMAGE.inr[.gz] [BACKGROUND_LABEL (1)] [FACET_ANGLE (20)]
//
// It reads the image with CGAL's own reader, makes BACKGROUND_LABEL exterior (0), takes the
// mesher's automatic facet distance (cbrt(mean cell volume) / (3 pi) voxels), and meshes with
// facet size 10, cell radius-edge ratio 4 and cell size 60 voxels, without perturbation or
// exudation. It prints one line: read and mesh seconds, vertices, boundary triangles, peak memory.
// benchmark_pipeline.py runs it in the same script as the tissuemesh command, as the reference
// of its ratios.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Random.h>
#include <CGAL/make_mesh_3.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>

namespace
{
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<K>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Relabels `background` as 0 and returns the mean cell volume in voxels (cells: labels other
// than 0), or 0 when the image holds no 16-bit or 8-bit unsigned labels.
template <typename T>
double ExteriorAndMeanCell(CGAL::Image_3& image, int64_t background)
{
  T* v = static_cast<T*>(image.data());
  const std::size_t n = image.xdim() * image.ydim() * image.zdim();
  std::set<T> labels;
  std::size_t inside = 0;
  T last = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (static_cast<int64_t>(v[i]) == background)
    {
      v[i] = 0;
    }
    if (v[i] != 0)
    {
      ++inside;
      if (v[i] != last)
      {
        labels.insert(v[i]);
        last = v[i];
      }
    }
  }
  return labels.empty() ? 0.0 : static_cast<double>(inside) / labels.size();
}
}

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: RawMesh3 IMAGE.inr[.gz] [BACKGROUND_LABEL] [FACET_ANGLE]\n");
    return 2;
  }
  const int64_t background = argc > 2 ? std::atoll(argv[2]) : 1;
  const double angle = argc > 3 ? std::atof(argv[3]) : 20.0;
  CGAL::get_default_random() = CGAL::Random(1);

  const double t0 = Now();
  CGAL::Image_3 image;
  if (!image.read(argv[1]))
  {
    std::fprintf(stderr, "RawMesh3: cannot read %s\n", argv[1]);
    return 1;
  }
  double meanCell = 0.0;
  const bool isUnsigned = image.image()->sign == SGN_UNSIGNED;
  if (image.image()->wordKind == WK_FIXED && isUnsigned && image.image()->wdim == 2)
  {
    meanCell = ExteriorAndMeanCell<uint16_t>(image, background);
  }
  else if (image.image()->wordKind == WK_FIXED && isUnsigned && image.image()->wdim == 1)
  {
    meanCell = ExteriorAndMeanCell<uint8_t>(image, background);
  }
  if (!(meanCell > 0.0))
  {
    std::fprintf(stderr, "RawMesh3: %s holds no 8- or 16-bit unsigned labels\n", argv[1]);
    return 1;
  }
  const double t1 = Now();

  const double voxel = std::min({ image.vx(), image.vy(), image.vz() });
  const double distance =
    std::max(0.05, std::cbrt(meanCell * image.vx() * image.vy() * image.vz()) / (3.0 * CGAL_PI) / voxel);
  Domain domain = Domain::create_labeled_image_mesh_domain(image);
  namespace p = CGAL::parameters;
  Criteria criteria(p::facet_angle = angle, p::facet_size = 10.0 * voxel,
    p::facet_distance = distance * voxel, p::cell_radius_edge_ratio = 4.0,
    p::cell_size = 60.0 * voxel);
  C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, p::no_perturb(), p::no_exude());
  const double t2 = Now();

  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  std::printf("RawMesh3: read %.3f s, mesh %.3f s, read+mesh %.3f s; facet angle %g, distance "
              "%.3f voxels; %zu vertices, %zu boundary triangles; peak %.0f MiB\n",
    t1 - t0, t2 - t1, t2 - t0, angle, distance, c3t3.triangulation().number_of_vertices(),
    static_cast<std::size_t>(c3t3.number_of_facets_in_complex()), usage.ru_maxrss / 1024.0);
  return 0;
}
