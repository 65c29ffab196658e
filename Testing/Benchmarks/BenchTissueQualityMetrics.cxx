// SPDX-License-Identifier: BSD-3-Clause
// Scores the default mesh of the real 977-cell meristem against its image and corners, and prints
// the time of each criterion (target: all seven in under 2 s on 2 cores), with 1 and 2 threads,
// against a VTK yardstick in the same run: vtkMassProperties (volume and area of a triangle
// mesh, one pass over the triangles) on the same mesh.
//
// The mesh is CellComplexMesher's default output when the mesher is in the build, otherwise the
// voxel-face mesh of the image (every face between two labels), which is ~100 times heavier.
#include "Measure.h"
#include "TissueQualityMetrics.h"

#include "../Cxx/TestTissueQualityMeshes.h"

#if __has_include("CellComplexMesher.h")
#include "CellComplexMesher.h"
#define BENCH_HAVE_MESHER 1
#endif
#if __has_include("LabelGradientFilter.h")
#include "LabelGradientFilter.h"
#define BENCH_HAVE_GRADIENT 1
#endif

#include "vtkImageData.h"
#include "vtkMassProperties.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTable.h"

#include <cstdio>
#include <string>

using tissuemesh::bench::Now;

int main(int argc, char* argv[])
{
  const std::string name = argc > 1 ? argv[1] : "sam-977cells.mha";
  vtkSmartPointer<vtkImageData> image = tissuemesh::bench::ReadSharedImage(name);
  if (!image)
  {
    std::printf("BenchTissueQualityMetrics: %s is absent, nothing measured\n", name.c_str());
    return 0;
  }
  int dims[3];
  image->GetDimensions(dims);
  std::printf("image %s: %d x %d x %d voxels\n", name.c_str(), dims[0], dims[1], dims[2]);

  double t = Now();
  vtkSmartPointer<vtkPolyData> mesh;
#ifdef BENCH_HAVE_MESHER
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->Update();
  mesh = vtkPolyData::SafeDownCast(mesher->GetOutputDataObject(0));
  std::printf("mesh: CellComplexMesher defaults (facet distance %.3f voxels), %.2f s\n",
    mesher->GetFacetDistanceUsed(), Now() - t);
#else
  mesh = tissuemesh::testing::ToPolyData(tissuemesh::testing::VoxelFaceMesh(image));
  std::printf("mesh: voxel-face mesh (no CellComplexMesher in this build), %.2f s\n", Now() - t);
#endif
  std::printf("mesh: %lld points, %lld triangles\n", static_cast<long long>(mesh->GetNumberOfPoints()),
    static_cast<long long>(mesh->GetNumberOfCells()));

  t = Now();
  vtkSmartPointer<vtkPolyData> corners;
#ifdef BENCH_HAVE_GRADIENT
  vtkNew<LabelGradientFilter> gradient;
  gradient->SetInputData(image);
  gradient->Update();
  corners = vtkPolyData::SafeDownCast(gradient->GetOutputDataObject(1));
  std::printf("image corners: LabelGradientFilter port 1, %lld corners, %.2f s\n",
    static_cast<long long>(corners->GetNumberOfPoints()), Now() - t);
#else
  corners = tissuemesh::testing::ImageCorners(image);
  std::printf("image corners: reference 2x2x2 windows, %lld corners, %.2f s\n",
    static_cast<long long>(corners->GetNumberOfPoints()), Now() - t);
#endif

  double yardstick = 0;
  {
    t = Now();
    vtkNew<vtkMassProperties> mass;
    mass->SetInputData(mesh);
    mass->Update();
    yardstick = Now() - t;
    std::printf("yardstick vtkMassProperties (whole mesh, one pass): %.3f s (volume %.4g)\n",
      yardstick, mass->GetVolume());
  }

  for (int threads : { 1, 2 })
  {
    vtkSMPTools::Initialize(threads);
    vtkNew<TissueQualityMetrics> quality;
    quality->SetInputData(0, mesh);
    quality->SetInputData(1, image);
    quality->SetInputData(2, corners);
    tissuemesh::bench::ResetPeakMemory();
    t = Now();
    quality->Update();
    const double total = Now() - t;
    vtkTable* table = vtkTable::SafeDownCast(quality->GetOutputDataObject(0));
    vtkTable* cells = vtkTable::SafeDownCast(quality->GetOutputDataObject(1));
    std::printf("\n%d thread(s): TissueQualityMetrics %.3f s in all (%.1fx the yardstick), peak "
                "%.0f MiB, %lld cells\n",
      threads, total, total / yardstick, tissuemesh::bench::PeakMemoryMiB(),
      static_cast<long long>(cells->GetNumberOfRows()));
    std::printf("  %-44s %8s %6s %8s\n", "criterion", "value", "count", "seconds");
    std::printf("  %-44s %8s %6s %8.3f\n", "(reading the mesh, topology, output)", "", "",
      quality->GetPreparationSeconds());
    double seven = quality->GetPreparationSeconds();
    for (vtkIdType r = 0; r < table->GetNumberOfRows(); ++r)
    {
      if (r < 7)
      {
        seven += quality->GetCriterionSeconds(static_cast<int>(r));
      }
      std::printf("  %-44s %8.4f %6lld %8.3f%s\n",
        table->GetValueByName(r, "Criterion").ToString().c_str(),
        table->GetValueByName(r, "Value").ToDouble(),
        static_cast<long long>(table->GetValueByName(r, "Count").ToLongLong()),
        quality->GetCriterionSeconds(static_cast<int>(r)),
        table->GetValueByName(r, "Computed").ToInt() ? "" : "  (not computed)");
    }
    std::printf("  the seven criteria with the shared preparation: %.3f s (target < 2 s)\n", seven);
  }
  vtkSMPTools::Initialize(0);
  return 0;
}
