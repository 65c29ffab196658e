// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMesher on the whole meristem (sam-977cells, 428 x 428 x 344 voxels) at the default
// settings, sequential and parallel: wall time, peak memory, vertices, triangles per cell, cells
// present. Yardstick in the same run: vtkDiscreteFlyingEdges3D (ParaView's VTK) on the same image,
// which extracts voxel-resolution cell surfaces without any refinement.
//
// Usage: BenchCellComplexMesher [image.mha] [--no-yardstick]   (default: sam-977cells.mha)
#include "CellComplexMesher.h"
#include "Measure.h"

#include "vtkDiscreteFlyingEdges3D.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnstructuredGrid.h"
#include "vtkCellData.h"


#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>

namespace
{
struct Numbers
{
  double Seconds = 0, Cpu = 0, PeakMiB = 0;
  double Phases[6] = { 0, 0, 0, 0, 0, 0 };
  int Rounds = 0;
  vtkIdType Vertices = 0, Triangles = 0, Tetrahedra = 0;
  int64_t Present = 0, Missing = 0, Labels = 0;
  double TrianglesPerCell = 0;
};

Numbers RunMesher(vtkImageData* image, bool parallel)
{
  using namespace tissuemesh::bench;
  Numbers n;
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(parallel);
  ResetPeakMemory();
  const double t0 = Now();
  const double c0 = CpuSeconds();
  mesher->Update();
  n.Seconds = Now() - t0;
  n.Cpu = CpuSeconds() - c0;
  n.Phases[0] = mesher->GetLabelSeconds();
  n.Phases[1] = mesher->GetSeedSeconds();
  n.Phases[2] = mesher->GetRefineSeconds();
  n.Phases[3] = mesher->GetExtractSeconds();
  n.Phases[4] = mesher->GetCoarsenSeconds();
  n.Phases[5] = mesher->GetJunctionSeconds();
  n.Rounds = mesher->GetNumberOfRounds();
  n.PeakMiB = PeakMemoryMiB();
  vtkPolyData* mesh = mesher->GetOutput();
  n.Vertices = mesh->GetNumberOfPoints();
  n.Triangles = mesh->GetNumberOfCells();
  n.Tetrahedra = mesher->GetTetrahedra()->GetNumberOfCells();
  auto* pairs = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  std::map<int64_t, int64_t> perCell;
  for (vtkIdType t = 0; pairs && t < pairs->GetNumberOfTuples(); ++t)
  {
    for (int k = 0; k < 2; ++k)
    {
      const int64_t label = pairs->GetTypedComponent(t, k);
      if (label != mesher->GetBackgroundLabel())
      {
        ++perCell[label];
      }
    }
  }
  n.Present = static_cast<int64_t>(perCell.size());
  int64_t sum = 0;
  for (const auto& e : perCell)
  {
    sum += e.second;
  }
  n.TrianglesPerCell = n.Present ? double(sum) / n.Present : 0;
  auto* missing = mesh->GetFieldData()->GetArray("MissingLabels");
  auto* labels = mesh->GetFieldData()->GetArray("Labels");
  n.Missing = missing ? missing->GetNumberOfTuples() : -1;
  n.Labels = labels ? labels->GetNumberOfTuples() : -1;
  return n;
}

void Print(const char* name, const Numbers& n)
{
  std::printf("%-22s %7.2f s  peak %7.0f MiB  %8lld vertices  %8lld triangles  %8lld tets  "
              "%6.1f triangles/cell  %lld/%lld cells present, %lld missing\n",
    name, n.Seconds, n.PeakMiB, static_cast<long long>(n.Vertices),
    static_cast<long long>(n.Triangles), static_cast<long long>(n.Tetrahedra), n.TrianglesPerCell,
    static_cast<long long>(n.Present), static_cast<long long>(n.Labels),
    static_cast<long long>(n.Missing));
  std::printf("%-22s cpu %.2f s; phases: labels %.2f s, seeds %.2f s (junction lines and their "
              "protection %.2f s), CGAL refine %.2f s, surface and checks %.2f s, coarsening "
              "%.2f s; %d refinement round(s)\n",
    "", n.Cpu, n.Phases[0], n.Phases[1], n.Phases[5], n.Phases[2], n.Phases[3], n.Phases[4],
    n.Rounds);
}
}

int main(int argc, char* argv[])
{
  using namespace tissuemesh::bench;
  vtkSmartPointer<vtkImageData> image;
  bool withYardstick = true;
  if (argc > 1 && std::strcmp(argv[argc - 1], "--no-yardstick") == 0)
  {
    withYardstick = false;
    --argc;
  }
  if (argc > 1)
  {
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(argv[1]);
    reader->Update();
    image = reader->GetOutput();
  }
  else
  {
    image = ReadSharedImage("sam-977cells.mha");
  }
  if (!image || image->GetNumberOfPoints() == 0)
  {
    std::printf("BenchCellComplexMesher: no image (sam-977cells.mha absent?): nothing measured\n");
    return 0;
  }
  int d[3];
  image->GetDimensions(d);
  std::printf("BenchCellComplexMesher: %d x %d x %d voxels, %s CGAL parallel support\n", d[0],
    d[1], d[2], CellComplexMesher::HasParallelSupport() ? "with" : "without");

  // Cells the mesher must deliver: every label other than 0 and 1 with at least
  // MinimumCellVoxels voxels (smaller fragments are reported, not meshed).
  std::map<int64_t, int64_t> voxelCounts;
  {
    vtkDataArray* labels = image->GetPointData()->GetScalars();
    for (vtkIdType i = 0; i < labels->GetNumberOfTuples(); ++i)
    {
      ++voxelCounts[static_cast<int64_t>(labels->GetComponent(i, 0))];
    }
  }
  vtkNew<CellComplexMesher> defaults;
  int64_t expected = 0;
  for (const auto& e : voxelCounts)
  {
    expected += (e.first != 0 && e.first != 1 && e.second >= defaults->GetMinimumCellVoxels());
  }
  std::printf("cells with >= %lld voxels: %lld\n",
    static_cast<long long>(defaults->GetMinimumCellVoxels()), static_cast<long long>(expected));

  const Numbers sequential = RunMesher(image, false);
  Print("mesher, sequential", sequential);
  std::fflush(stdout);
  const Numbers parallel = RunMesher(image, true);
  Print("mesher, parallel", parallel);

  std::printf("target < 5 s with every cell of >= %lld voxels present: sequential %s, parallel %s\n",
    static_cast<long long>(defaults->GetMinimumCellVoxels()),
    sequential.Seconds < 5 && sequential.Present == expected ? "met" : "NOT met",
    parallel.Seconds < 5 && parallel.Present == expected ? "met" : "NOT met");
  std::fflush(stdout);
  if (!withYardstick)
  {
    return 0;
  }
  // Yardstick: every label's voxel surface by discrete flying edges (no refinement at all).
  std::set<int64_t> values;
  for (const auto& e : voxelCounts)
  {
    values.insert(e.first);
  }
  vtkNew<vtkDiscreteFlyingEdges3D> edges;
  edges->SetInputData(image);
  int c = 0;
  for (int64_t v : values)
  {
    if (v != 0 && v != 1)
    {
      edges->SetValue(c++, static_cast<double>(v));
    }
  }
  edges->ComputeNormalsOff();
  edges->ComputeGradientsOff();
  ResetPeakMemory();
  const double t0 = Now();
  edges->Update();
  const double yardstick = Now() - t0;
  std::printf("%-22s %7.2f s  peak %7.0f MiB  %8lld triangles (%.0f per cell)\n",
    "vtkDiscreteFlyingEdges3D", yardstick, PeakMemoryMiB(),
    static_cast<long long>(edges->GetOutput()->GetNumberOfCells()),
    c ? double(edges->GetOutput()->GetNumberOfCells()) / c : 0.0);
  std::printf("ratio mesher/yardstick: sequential %.3f, parallel %.3f\n",
    sequential.Seconds / yardstick, parallel.Seconds / yardstick);
  return 0;
}
