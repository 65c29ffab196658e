// SPDX-License-Identifier: BSD-3-Clause
// Speed of EnergyMeshOptimizer: 20 iterations on a tissue mesh, printed as vertex-iterations per
// second with 1 and 2 threads, against vtkWindowedSincPolyDataFilter (20 iterations, on as many
// threads) on the same mesh in the same run. Each filter runs several times, in alternation with
// the others, and its best run counts: timings on a shared virtual machine vary by up to half.
//
// Meshes: the real meristem sam-977cells meshed by CellComplexMesher at its default settings and
// at FacetDistance 1 voxel, when the mesher is built in; otherwise hand-built conformal grid
// tissues of a similar size (about 26 k and 160 k vertices), which the output says.
#include "EnergyMeshOptimizer.h"
#include "Measure.h"
#include "MeshOptimization.h"
#include "SpatialOrder.h"
#include "TissueMeshInput.h"
#include "TissueTopology.h"

#include "../Cxx/TestMeshOptimizationGrid.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkWindowedSincPolyDataFilter.h"

#if __has_include("CellComplexMesher.h") && __has_include("LabelGradientFilter.h")
#include "CellComplexMesher.h"
#include "LabelGradientFilter.h"
#define TISSUEMESH_BENCH_REAL 1
#endif


#include <cmath>
#include <cstdio>
#include <string>

namespace
{
using tissuemesh::bench::CpuSeconds;
using tissuemesh::bench::Now;

struct Timing
{
  double Wall = 0, Cpu = 0;
};

struct Case
{
  std::string Name;
  vtkSmartPointer<vtkPolyData> Mesh;
  vtkSmartPointer<vtkImageData> Gradient;
  vtkSmartPointer<vtkPolyData> Corners;
};

vtkSmartPointer<vtkPolyData> GridMesh(const tissuemesh::testing::GridTissue& g)
{
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(g.NumberOfPoints());
  for (vtkIdType i = 0; i < g.NumberOfPoints(); ++i)
  {
    pts->SetPoint(i, g.Points.data() + 3 * i);
  }
  mesh->SetPoints(pts);
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("CellLabels");
  labels->SetNumberOfComponents(2);
  for (size_t t = 0; t < g.Triangles.size(); ++t)
  {
    const vtkIdType ids[3] = { g.Triangles[t][0], g.Triangles[t][1], g.Triangles[t][2] };
    polys->InsertNextCell(3, ids);
    const vtkTypeInt64 l[2] = { g.Labels[t][0], g.Labels[t][1] };
    labels->InsertNextTypedTuple(l);
  }
  mesh->SetPolys(polys);
  mesh->GetCellData()->AddArray(labels);
  return mesh;
}

vtkSmartPointer<vtkImageData> WallImage(const tissuemesh::testing::GridTissue& g)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  const double period = g.M * g.Step;
  int dims[3];
  for (int a = 0; a < 3; ++a)
  {
    dims[a] = static_cast<int>(std::ceil(g.N[a] * period)) + 5;
  }
  image->SetDimensions(dims);
  image->SetOrigin(-2, -2, -2);
  vtkNew<vtkFloatArray> values;
  values->SetName("LabelGradient");
  values->SetNumberOfTuples(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2]);
  const double k = 2 * M_PI / period;
  vtkIdType n = 0;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        values->SetValue(n++, static_cast<float>(3 + std::cos(k * (x - 2)) +
            std::cos(k * (y - 2)) + std::cos(k * (z - 2))));
      }
  image->GetPointData()->AddArray(values);
  return image;
}

Case GridCase(int n, int m, const char* what)
{
  tissuemesh::testing::GridTissue g = tissuemesh::testing::MakeGridTissue(n, n, n, m, 1.5);
  Case c;
  c.Gradient = WallImage(g);
  tissuemesh::testing::Perturb(g.Points, 0.4, 7);
  c.Mesh = GridMesh(g);
  c.Name = std::string("hand-built grid tissue ") + std::to_string(n) + "^3 cells (" + what + ")";
  return c;
}

Timing TimeOptimizer(const Case& c, int threads, vtkPolyData* keep = nullptr, double volumeConstraint = 1.0)
{
  vtkSMPTools::Initialize(threads);
  vtkNew<EnergyMeshOptimizer> o;
  o->SetVolumeConstraint(volumeConstraint);
  o->SetInputData(0, c.Mesh);
  if (c.Gradient)
  {
    o->SetInputData(1, c.Gradient);
  }
  if (c.Corners)
  {
    o->SetInputData(2, c.Corners);
  }
  const double t0 = Now(), c0 = CpuSeconds();
  o->Update();
  const Timing t{ Now() - t0, CpuSeconds() - c0 };
  if (keep)
  {
    keep->ShallowCopy(o->GetOutput());
  }
  return t;
}

// The VTK-free loop alone (topology and conversions excluded), 1 thread.
Timing TimeCoreLoop(const Case& c)
{
  vtkPolyData* mesh = c.Mesh;
  tissuemesh::TissueMeshArrays arrays;
  std::string error;
  if (!tissuemesh::ReadTissueMesh(mesh, arrays, error) || !arrays.LabelProblem.empty())
  {
    std::fprintf(stderr, "the mesh cannot be read: %s%s\n", error.c_str(),
      arrays.LabelProblem.c_str());
    return Timing{};
  }
  // The same renumbering as the filter.
  std::vector<int64_t> newToOld, oldToNew;
  tissuemesh::RenumberForLocality(
    arrays.Points, mesh->GetNumberOfPoints(), arrays.Triangles, arrays.Labels, newToOld, oldToNew);
  const std::vector<double> points = tissuemesh::PointsInOrder(arrays.Points, newToOld);
  const auto& tris = arrays.Triangles;
  const auto& labels = arrays.Labels;
  tissuemesh::TissueTopology topo;
  topo.Build(mesh->GetNumberOfPoints(), tris, labels, 1, error);
  tissuemesh::MeshOptimizer opt;
  tissuemesh::OptimizerSettings settings;
  opt.Setup(topo, points, nullptr, settings, error);
  std::vector<tissuemesh::EnergyValues> history;
  std::vector<int64_t> rejected;
  const double t0 = Now(), c0 = CpuSeconds();
  opt.Run(history, rejected);
  return Timing{ Now() - t0, CpuSeconds() - c0 };
}

// vtkWindowedSincPolyDataFilter runs its loops with vtkSMPTools: timed on the same number of
// threads as the optimiser it is compared with.
Timing TimeWindowedSinc(const Case& c, int threads)
{
  vtkSMPTools::Initialize(threads);
  vtkNew<vtkWindowedSincPolyDataFilter> s;
  s->SetInputData(c.Mesh);
  s->SetNumberOfIterations(20);
  const double t0 = Now(), c0 = CpuSeconds();
  s->Update();
  return Timing{ Now() - t0, CpuSeconds() - c0 };
}

// The run of the smaller wall time.
Timing Best(const Timing& a, const Timing& b)
{
  return b.Wall < a.Wall ? b : a;
}

// `rounds` rounds, each timing every configuration once, in the same order: a slow minute of the
// machine slows the optimiser and the smoother alike, and the best of each is compared.
void Run(const Case& c, int rounds)
{
  const double nv = static_cast<double>(c.Mesh->GetNumberOfPoints());
  std::printf("\n== %s: %lld vertices, %lld triangles%s\n", c.Name.c_str(),
    static_cast<long long>(nv), static_cast<long long>(c.Mesh->GetNumberOfPolys()),
    c.Gradient ? ", with gradient image" : "");
  vtkNew<vtkPolyData> out;
  TimeOptimizer(c, 2); // warm-up: first-touch page faults and thread start are not timed
  const Timing none{ 1e300, 1e300 };
  Timing t1 = none, t2 = none, free1 = none, core = none, sinc1 = none, sinc2 = none;
  for (int r = 0; r < rounds; ++r)
  {
    t1 = Best(t1, TimeOptimizer(c, 1, r == 0 ? out.Get() : nullptr));
    sinc1 = Best(sinc1, TimeWindowedSinc(c, 1));
    t2 = Best(t2, TimeOptimizer(c, 2));
    sinc2 = Best(sinc2, TimeWindowedSinc(c, 2));
    free1 = Best(free1, TimeOptimizer(c, 1, nullptr, 0.0));
    core = Best(core, TimeCoreLoop(c));
  }
  const double vi = 20.0 * nv;
  std::printf("best of %d rounds, each running every line once\n", rounds);
  std::printf("                                               wall s    cpu s   M vertex-iterations/s (per cpu s)\n");
  std::printf("EnergyMeshOptimizer, 1 thread, whole filter : %8.3f %8.3f   %6.2f (%6.2f)\n", t1.Wall,
    t1.Cpu, vi / t1.Wall / 1e6, vi / t1.Cpu / 1e6);
  std::printf("EnergyMeshOptimizer, 2 threads, whole filter: %8.3f %8.3f   %6.2f (%6.2f)\n", t2.Wall,
    t2.Cpu, vi / t2.Wall / 1e6, vi / t2.Cpu / 1e6);
  std::printf("  the same, VolumeConstraint 0, 1 thread     : %8.3f %8.3f   %6.2f (%6.2f)\n", free1.Wall,
    free1.Cpu, vi / free1.Wall / 1e6, vi / free1.Cpu / 1e6);
  std::printf("descent loop alone, 1 thread, no image      : %8.3f %8.3f   %6.2f (%6.2f)\n", core.Wall,
    core.Cpu, vi / core.Wall / 1e6, vi / core.Cpu / 1e6);
  std::printf("vtkWindowedSincPolyDataFilter, 1 thread     : %8.3f %8.3f\n", sinc1.Wall, sinc1.Cpu);
  std::printf("vtkWindowedSincPolyDataFilter, 2 threads    : %8.3f %8.3f\n", sinc2.Wall, sinc2.Cpu);
  std::printf("ratio windowed sinc / optimiser, same threads: 1 thread %.2f wall (%.2f cpu); "
              "2 threads %.2f wall\n",
    sinc1.Wall / t1.Wall, sinc1.Cpu / t1.Cpu, sinc2.Wall / t2.Wall);
  vtkDataArray* inv = out->GetFieldData()->GetArray("InvertedTriangles");
  vtkDataArray* deg = out->GetFieldData()->GetArray("DegenerateTriangles");
  if (inv && deg)
  {
    std::printf("inverted %g, degenerate %g triangles after optimisation\n", inv->GetTuple1(0), deg->GetTuple1(0));
  }
  std::printf("peak memory %.0f MiB\n", tissuemesh::bench::PeakMemoryMiB());
}
} // namespace

int main()
{
#ifdef TISSUEMESH_BENCH_REAL
  vtkSmartPointer<vtkImageData> image = tissuemesh::bench::ReadSharedImage("sam-977cells.mha");
  if (image)
  {
    vtkNew<LabelGradientFilter> gradient;
    gradient->SetInputData(image);
    gradient->Update();
    for (double facetDistance : { 0.0, 1.0 })
    {
      vtkNew<CellComplexMesher> mesher;
      mesher->SetInputData(image);
      mesher->SetFacetDistance(facetDistance);
      const double t0 = Now();
      mesher->Update();
      std::printf("\nmeshing sam-977cells, FacetDistance %g: %.1f s\n", facetDistance, Now() - t0);
      Case c;
      c.Name = facetDistance == 0.0 ? "sam-977cells, default mesher settings"
                                    : "sam-977cells, FacetDistance 1 voxel";
      c.Mesh = vtkSmartPointer<vtkPolyData>::New();
      c.Mesh->ShallowCopy(mesher->GetOutputDataObject(0));
      c.Gradient = vtkSmartPointer<vtkImageData>::New();
      c.Gradient->ShallowCopy(gradient->GetOutputDataObject(0));
      c.Corners = vtkSmartPointer<vtkPolyData>::New();
      c.Corners->ShallowCopy(gradient->GetOutputDataObject(1));
      Run(c, facetDistance == 0.0 ? 7 : 3);
    }
    return 0;
  }
  std::printf("sam-977cells.mha is absent: using hand-built meshes instead\n");
#else
  std::printf("CellComplexMesher / LabelGradientFilter are not in this build: the meshes are "
              "hand-built conformal grid tissues of the real meshes' sizes\n");
#endif
  Run(GridCase(11, 3, "size of the default sam-977cells mesh"), 7);
  Run(GridCase(16, 4, "size of the FacetDistance 1 mesh"), 3);
  return 0;
}
