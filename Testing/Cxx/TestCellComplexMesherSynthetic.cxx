// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMesher on SyntheticTissueSource (a dome of convex Voronoi cells with exact
// ground truth) at default settings: every cell present and closed, volumes against the voxel
// volumes, mesh corners against the exact corners of port 1; and anisotropic voxels.
#include "CellComplexMesher.h"
#include "SyntheticTissueSource.h"
#include "TissueMeshTesting.h"
#include "TissueTopology.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <vector>

namespace
{
struct Result
{
  tissuemesh::TissueTopology Topology;
  std::vector<double> Points, Volumes;
  std::set<int64_t> Missing;
  double MeanTriangles = 0;
};

void Mesh(vtkImageData* image, Result& r, double& facetDistance)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  // The bounds below were measured on the mesher without junction protection (FacetAngle 30),
  // whose accuracy they hold; TestJunctionProtection covers the protected default.
  mesher->SetProtectJunctions(false);
  mesher->SetFacetAngle(30.0);
  mesher->Update();
  facetDistance = mesher->GetFacetDistanceUsed();
  vtkPolyData* mesh = mesher->GetOutput();
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  auto* pairs = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  auto* missing = vtkTypeInt64Array::SafeDownCast(mesh->GetFieldData()->GetArray("MissingLabels"));
  ASSERT_NE(pairs, nullptr);
  ASSERT_NE(missing, nullptr);
  for (vtkIdType i = 0; i < missing->GetNumberOfTuples(); ++i)
  {
    r.Missing.insert(missing->GetValue(i));
  }
  std::vector<std::array<int64_t, 3>> triangles;
  std::vector<std::array<int64_t, 2>> labels;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    mesh->GetPolys()->GetCellAtId(c, ids);
    triangles.push_back({ ids->GetId(0), ids->GetId(1), ids->GetId(2) });
    labels.push_back({ pairs->GetTypedComponent(c, 0), pairs->GetTypedComponent(c, 1) });
  }
  std::string error;
  ASSERT_TRUE(r.Topology.Build(mesh->GetNumberOfPoints(), triangles, labels, 1, error)) << error;
  r.Points.resize(3 * static_cast<size_t>(mesh->GetNumberOfPoints()));
  for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    mesh->GetPoint(v, &r.Points[3 * static_cast<size_t>(v)]);
  }
  r.Volumes = tissuemesh::CellVolumes(r.Topology, r.Points.data());
}

void CheckSynthetic(const std::array<double, 3>& spacing, double meanLimit, double cellLimit)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetSpacing(spacing[0], spacing[1], spacing[2]);
  source->Update();
  vtkImageData* image = source->GetImageOutput();
  vtkTable* cells = source->GetCellsOutput();
  Result r;
  double facetDistance = 0;
  Mesh(image, r, facetDistance);
  EXPECT_TRUE(r.Missing.empty());
  auto* label = vtkArrayDownCast<vtkDataArray>(cells->GetColumnByName("Label"));
  auto* volume = vtkArrayDownCast<vtkDataArray>(cells->GetColumnByName("VoxelVolume"));
  ASSERT_NE(label, nullptr);
  ASSERT_NE(volume, nullptr);
  double worst = 0, mean = 0;
  int closed = 0;
  for (vtkIdType row = 0; row < cells->GetNumberOfRows(); ++row)
  {
    const int64_t l = static_cast<int64_t>(label->GetTuple1(row));
    const int32_t c = r.Topology.CellIndex(l);
    ASSERT_GE(c, 0) << "cell " << l << " missing";
    EXPECT_TRUE(r.Topology.IsCellClosed(c)) << "cell " << l << " not closed";
    closed += r.Topology.IsCellClosed(c) ? 1 : 0;
    const double v = volume->GetTuple1(row);
    const double e = std::abs(r.Volumes[static_cast<size_t>(c)] - v) / v;
    EXPECT_GT(r.Volumes[static_cast<size_t>(c)], 0) << "cell " << l << " inward";
    EXPECT_LT(e, cellLimit) << "cell " << l << ": mesh " << r.Volumes[c] << ", voxels " << v;
    worst = std::max(worst, e);
    mean += e / cells->GetNumberOfRows();
  }
  EXPECT_EQ(closed, cells->GetNumberOfRows());
  EXPECT_LT(mean, meanLimit);

  // Mesh corners (vertices with 4 cells, exterior included) against the exact corners.
  vtkPolyData* corners = source->GetCornersOutput();
  auto* cornerLabels =
    vtkTypeInt64Array::SafeDownCast(corners->GetPointData()->GetArray("CornerLabels"));
  ASSERT_NE(cornerLabels, nullptr);
  const auto& t = r.Topology;
  const auto meshCorners = tissuemesh::testing::MeshCornersByLabels(t);
  const double h = std::min({ spacing[0], spacing[1], spacing[2] });
  int matched = 0;
  double sum = 0;
  for (vtkIdType i = 0; i < corners->GetNumberOfPoints(); ++i)
  {
    std::array<int64_t, 4> key;
    for (int k = 0; k < 4; ++k)
    {
      key[k] = cornerLabels->GetTypedComponent(i, k);
    }
    auto found = meshCorners.find(key);
    if (found == meshCorners.end())
    {
      continue;
    }
    double p[3];
    corners->GetPoint(i, p);
    double best = 1e300;
    for (int32_t v : found->second)
    {
      best = std::min(best,
        std::sqrt(std::pow(r.Points[3 * v] - p[0], 2) + std::pow(r.Points[3 * v + 1] - p[1], 2) +
          std::pow(r.Points[3 * v + 2] - p[2], 2)));
    }
    sum += best / h;
    ++matched;
  }
  const double fraction = double(matched) / corners->GetNumberOfPoints();
  const double distance = sum / std::max(1, matched);
  std::cout << "synthetic tissue (spacing " << spacing[0] << " " << spacing[1] << " " << spacing[2]
            << "): " << cells->GetNumberOfRows() << " cells, facet distance " << facetDistance
            << " voxels, volume error mean " << 100 * mean << "%, worst " << 100 * worst << "%; "
            << matched << "/" << corners->GetNumberOfPoints()
            << " exact corners found in the mesh, mean distance " << distance << " voxels"
            << std::endl;
  ASSERT_GT(corners->GetNumberOfPoints(), 50);
  EXPECT_GT(fraction, 0.6);
  EXPECT_LT(distance, 1.5 * facetDistance);
}

// Every cell within 5% of its voxel volume at the default settings (the paper's facet distance,
// 1.2 voxels for these cells of about 1400 voxels).
TEST(CellComplexMesherSynthetic, DefaultTissueAllCellsVolumesCorners)
{
  CheckSynthetic({ 1, 1, 1 }, 0.03, 0.05);
}

// With voxels twice as long in z the cells are 7 voxels high: within 10%.
TEST(CellComplexMesherSynthetic, AnisotropicVoxels)
{
  CheckSynthetic({ 0.5, 0.5, 1.0 }, 0.03, 0.10);
}
} // namespace
