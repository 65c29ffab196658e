// SPDX-License-Identifier: BSD-3-Clause
// EnergyMeshOptimizer on real and synthetic data: the 114-cell crop of a meristem and the
// synthetic tissue (SyntheticTissueSource, exact corners), meshed by CellComplexMesher, with
// LabelGradientFilter's pseudo-gradient and corners. Asserted at the defaults (the paper's
// weights, the cells held at their image volumes): topology unchanged, no inverted or degenerate
// triangle, lower total energy, better region consistency, corner distance, convexity and
// planarity residual, triangle quality within 0.02 of the initial mesh's (0.03 on the small
// synthetic cells). With the volumes left free (VolumeConstraint 0, the paper's descent), region
// consistency falls on these meshes (see Filters/Optimization/README.md): bounded and reported,
// and the constraint must also give the better Dice overlap, so that it fits the walls better
// and not only the volumes. KeepImageBorder must raise region consistency on the crop, whose
// border cuts cells. The measures come
// from TissueQualityMetrics, except two computed here without clamping: the mean distance from
// each image corner to the nearest mesh corner, and the planarity residual (RMS distance of each
// interface's vertices to their least-squares plane, averaged over interfaces).
#include "CellComplexMesher.h"
#include "EnergyMeshOptimizer.h"
#include "LabelGradientFilter.h"
#include "SyntheticTissueSource.h"
#include "TissueMeshTesting.h"
#include "TissueQualityMetrics.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <eigen3/Eigen/Dense>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace
{
struct Measures
{
  double Region = 0, Dice = 0, Convexity = 0, Triangle = 0, CornerDistance = 0, Planarity = 0;
  double PointCriterion = 0;
  double SignedVolume = 0; // mean (V_mesh - V_image) / V_image
};

double Criterion(vtkTable* table, const std::string& name)
{
  vtkStringArray* names = vtkStringArray::SafeDownCast(table->GetColumnByName("Criterion"));
  vtkDataArray* values = vtkDataArray::SafeDownCast(table->GetColumnByName("Value"));
  for (vtkIdType r = 0; r < table->GetNumberOfRows(); ++r)
  {
    if (names->GetValue(r) == name)
    {
      return values->GetTuple1(r);
    }
  }
  ADD_FAILURE() << "no criterion " << name;
  return std::nan("");
}

// Labels of the cells touching each vertex (exterior included), from CellLabels.
std::vector<std::set<int64_t>> VertexCells(vtkPolyData* mesh)
{
  std::vector<std::set<int64_t>> cells(mesh->GetNumberOfPoints());
  vtkDataArray* labels = mesh->GetCellData()->GetArray("CellLabels");
  vtkIdType npts;
  const vtkIdType* ids;
  vtkIdType t = 0;
  for (mesh->GetPolys()->InitTraversal(); mesh->GetPolys()->GetNextCell(npts, ids); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      cells[ids[k]].insert(static_cast<int64_t>(labels->GetComponent(t, 0)));
      cells[ids[k]].insert(static_cast<int64_t>(labels->GetComponent(t, 1)));
    }
  }
  return cells;
}

// Mean distance from each image corner to the nearest mesh vertex touched by 4 or more cells.
double CornerDistance(vtkPolyData* mesh, vtkPolyData* corners)
{
  const auto cells = VertexCells(mesh);
  std::vector<std::array<double, 3>> meshCorners;
  for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    if (cells[v].size() >= 4)
    {
      std::array<double, 3> p;
      mesh->GetPoint(v, p.data());
      meshCorners.push_back(p);
    }
  }
  double sum = 0;
  for (vtkIdType c = 0; c < corners->GetNumberOfPoints(); ++c)
  {
    double q[3];
    corners->GetPoint(c, q);
    double best = 1e300;
    for (const auto& p : meshCorners)
    {
      best = std::min(best, (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
          (p[2] - q[2]) * (p[2] - q[2]));
    }
    sum += std::sqrt(best);
  }
  return corners->GetNumberOfPoints() > 0 ? sum / corners->GetNumberOfPoints() : 0.0;
}

// Mean over interfaces (cell pairs with 3+ vertices) of the RMS distance of their vertices to
// their least-squares plane.
double PlanarityResidual(vtkPolyData* mesh)
{
  std::map<std::pair<int64_t, int64_t>, std::set<vtkIdType>> interfaces;
  vtkDataArray* labels = mesh->GetCellData()->GetArray("CellLabels");
  vtkIdType npts;
  const vtkIdType* ids;
  vtkIdType t = 0;
  for (mesh->GetPolys()->InitTraversal(); mesh->GetPolys()->GetNextCell(npts, ids); ++t)
  {
    int64_t a = static_cast<int64_t>(labels->GetComponent(t, 0));
    int64_t b = static_cast<int64_t>(labels->GetComponent(t, 1));
    auto& set = interfaces[{ std::min(a, b), std::max(a, b) }];
    set.insert(ids, ids + 3);
  }
  double sum = 0;
  int n = 0;
  for (const auto& kv : interfaces)
  {
    if (kv.second.size() < 4)
    {
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> pts;
    for (vtkIdType v : kv.second)
    {
      double p[3];
      mesh->GetPoint(v, p);
      pts.emplace_back(p[0], p[1], p[2]);
      mean += pts.back();
    }
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts)
    {
      cov += (p - mean) * (p - mean).transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    sum += std::sqrt(std::max(0.0, eig.eigenvalues()[0]) / pts.size());
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

Measures Measure(vtkPolyData* mesh, vtkImageData* image, vtkPolyData* corners)
{
  double signedVolumeError = 0;
  vtkNew<TissueQualityMetrics> q;
  q->SetInputData(0, mesh);
  q->SetInputData(1, image);
  q->SetInputData(2, corners);
  q->Update();
  vtkTable* table = q->GetOutput(0);
  {
    // Mean signed relative volume error, to say whether cells grow or shrink.
    vtkTable* cells = vtkTable::SafeDownCast(q->GetOutputDataObject(1));
    double sum = 0;
    int n = 0;
    for (vtkIdType r = 0; r < cells->GetNumberOfRows(); ++r)
    {
      const double vm = cells->GetValueByName(r, "MeshVolume").ToDouble();
      const double vi = cells->GetValueByName(r, "ImageVolume").ToDouble();
      if (std::isfinite(vm) && std::isfinite(vi) && vi > 0)
      {
        sum += (vm - vi) / vi;
        ++n;
      }
    }
    signedVolumeError = n > 0 ? sum / n : 0.0;
  }
  Measures m;
  m.Region = Criterion(table, "Region consistency");
  m.Dice = Criterion(table, "Region consistency (Dice)");
  m.Convexity = Criterion(table, "Cell convexity");
  m.Triangle = Criterion(table, "Triangle quality");
  m.PointCriterion = Criterion(table, "Interest point preservation");
  m.CornerDistance = CornerDistance(mesh, corners);
  m.Planarity = PlanarityResidual(mesh);
  m.SignedVolume = signedVolumeError;
  return m;
}

void Print(const char* what, const Measures& m)
{
  std::printf("%-34s region %.4f (volume %+.3f, Dice %.4f)  convexity %.4f  triangle %.4f  corner distance "
              "%.3f (criterion %.3f)  planarity residual %.3f\n",
    what, m.Region, m.SignedVolume, m.Dice, m.Convexity, m.Triangle, m.CornerDistance, m.PointCriterion,
    m.Planarity);
}

double Seconds(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

// The whole check on one label image; `truth` are the corners the corner distance is measured
// against (the image corners, or the exact ones of the synthetic tissue).
// `triangleTolerance` bounds the change of triangle quality at the defaults.
// `borderCuts`: the image border cuts cells, so KeepImageBorder must raise region consistency
// (otherwise it must only not lower it).
void CheckOptimisation(
  vtkImageData* image, vtkPolyData* truth, double triangleTolerance, bool borderCuts)
{
  auto t0 = std::chrono::steady_clock::now();
  vtkNew<LabelGradientFilter> gradient;
  gradient->SetInputData(image);
  gradient->Update();
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  // Sequential meshing is reproducible (Filters/Meshing/README.md): every run checks the same
  // mesh. Parallel meshes of the crop differ from run to run, and the margins compared below
  // (the Dice overlap against the free descent's, 0.002-0.013 on most of them) with them.
  mesher->SetUseParallel(false);
  // The optimiser's gains below were measured on the mesher without junction protection
  // (FacetAngle 30): on a protected mesh the junction points are held and the corners already
  // sit on the image's.
  mesher->SetProtectJunctions(false);
  mesher->SetFacetAngle(30.0);
  mesher->Update();
  vtkPolyData* mesh = mesher->GetOutput(0);
  ASSERT_GT(mesh->GetNumberOfPolys(), 1000);
  vtkPolyData* imageCorners = vtkPolyData::SafeDownCast(gradient->GetOutputDataObject(1));
  ASSERT_GT(imageCorners->GetNumberOfPoints(), 100);
  vtkPolyData* corners = truth ? truth : imageCorners;
  std::printf("gradient + mesh: %.1f s, %lld vertices, %lld triangles, %lld image corners\n",
    Seconds(t0), static_cast<long long>(mesh->GetNumberOfPoints()),
    static_cast<long long>(mesh->GetNumberOfPolys()),
    static_cast<long long>(imageCorners->GetNumberOfPoints()));

  t0 = std::chrono::steady_clock::now();
  vtkNew<EnergyMeshOptimizer> optimizer;
  optimizer->SetInputData(0, mesh);
  optimizer->SetInputConnection(1, gradient->GetOutputPort(0));
  optimizer->SetInputConnection(2, gradient->GetOutputPort(1));
  optimizer->Update();
  vtkPolyData* out = optimizer->GetOutput();
  std::printf("optimisation: %.2f s\n", Seconds(t0));

  // Topology unchanged.
  ASSERT_EQ(out->GetNumberOfPoints(), mesh->GetNumberOfPoints());
  ASSERT_EQ(out->GetNumberOfPolys(), mesh->GetNumberOfPolys());
  {
    vtkIdType n1, n2;
    const vtkIdType *a, *b;
    bool same = true;
    for (vtkIdType c = 0; c < out->GetNumberOfPolys() && same; ++c)
    {
      out->GetPolys()->GetCellAtId(c, n1, a);
      mesh->GetPolys()->GetCellAtId(c, n2, b);
      same = n1 == 3 && n2 == 3 && a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
    }
    EXPECT_TRUE(same);
  }
  vtkFieldData* fd = out->GetFieldData();
  EXPECT_EQ(fd->GetArray("InvertedTriangles")->GetTuple1(0), 0);
  EXPECT_EQ(fd->GetArray("DegenerateTriangles")->GetTuple1(0), 0);
  EXPECT_LT(fd->GetArray("EnergyTotal")->GetTuple1(20), fd->GetArray("EnergyTotal")->GetTuple1(0));
  std::printf("matched corners %g; energy total %.2f -> %.2f\n", fd->GetArray("MatchedCorners")->GetTuple1(0),
    fd->GetArray("EnergyTotal")->GetTuple1(0), fd->GetArray("EnergyTotal")->GetTuple1(20));
  for (const char* name : { "EnergyGradient", "EnergyPlanarity", "EnergyLine", "EnergyQuality",
         "EnergySize", "EnergyTotal", "VolumeError", "RejectedMoves" })
  {
    vtkDataArray* a = fd->GetArray(name);
    std::printf("%-16s", name);
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); i += 4)
    {
      std::printf(" %10.4g", a->GetTuple1(i));
    }
    std::printf("\n");
  }

  const Measures before = Measure(mesh, image, corners);
  const Measures after = Measure(out, image, corners);
  Print("initial mesh", before);
  Print("optimised (defaults)", after);
  // The defaults: region consistency, corners, convexity and planarity improve, and the
  // triangles keep their quality.
  EXPECT_GT(fd->GetArray("VolumeTargets")->GetTuple1(0), 50);
  // (The fragments that the crop's border cuts, a few tens of voxels, come in over several
  // steps: the mean ends at 0.004-0.011.)
  EXPECT_LT(fd->GetArray("VolumeError")->GetTuple1(20), 0.02);
  EXPECT_LT(fd->GetArray("VolumeError")->GetTuple1(20), 0.5 * fd->GetArray("VolumeError")->GetTuple1(0));
  EXPECT_GT(after.Region, before.Region);
  EXPECT_LT(after.CornerDistance, before.CornerDistance);
  EXPECT_GT(after.Convexity, before.Convexity);
  EXPECT_LT(after.Planarity, before.Planarity);
  EXPECT_LT(std::fabs(after.Triangle - before.Triangle), triangleTolerance);

  // The paper's descent, volumes free: the prior terms move the walls of an initial mesh that
  // already fits the cell volumes within 1-3 %, and the image term, flat within a voxel of a
  // wall, does not bring them back. Bounded and reported; the constraint must fit the image
  // better by Dice overlap too, which it does not optimise.
  auto paperDescent = [&](bool keepBorder) {
    vtkNew<EnergyMeshOptimizer> o;
    o->SetInputData(0, mesh);
    o->SetInputConnection(1, gradient->GetOutputPort(0));
    o->SetInputConnection(2, gradient->GetOutputPort(1));
    o->SetVolumeConstraint(0);
    o->SetKeepImageBorder(keepBorder);
    o->Update();
    EXPECT_EQ(o->GetOutput()->GetFieldData()->GetArray("InvertedTriangles")->GetTuple1(0), 0);
    EXPECT_EQ(o->GetOutput()->GetFieldData()->GetArray("DegenerateTriangles")->GetTuple1(0), 0);
    return Measure(o->GetOutput(), image, corners);
  };
  const Measures free = paperDescent(true);
  Print("volumes free (the paper's descent)", free);
  EXPECT_GT(free.Region, before.Region - 0.04);
  EXPECT_GT(after.Region, free.Region);
  EXPECT_GT(after.Dice, free.Dice);
  EXPECT_LT(free.CornerDistance, before.CornerDistance);
  EXPECT_GT(free.Convexity, before.Convexity);

  // The same with KeepImageBorder off: the vertices on the image box move freely and the box
  // walls count in the planes of the cells' outer surfaces.
  const Measures freeBorder = paperDescent(false);
  Print("volumes free, KeepImageBorder off", freeBorder);
  if (borderCuts)
  {
    EXPECT_GT(free.Region, freeBorder.Region);
  }
  else
  {
    EXPECT_GE(free.Region, freeBorder.Region - 1e-9);
  }

  // Image attachment + triangle quality + corner travel only (PlanarityWeight = LineWeight =
  // SizeWeight = 0), the paper's weights otherwise: it keeps or improves the triangles and brings
  // the corners in; its effect on region, convexity and planarity is only reported.
  vtkNew<EnergyMeshOptimizer> variant;
  variant->SetInputData(0, mesh);
  variant->SetInputConnection(1, gradient->GetOutputPort(0));
  variant->SetInputConnection(2, gradient->GetOutputPort(1));
  variant->SetPlanarityWeight(0);
  variant->SetLineWeight(0);
  variant->SetSizeWeight(0);
  variant->Update();
  const Measures imageRegularity = Measure(variant->GetOutput(), image, corners);
  Print("image + quality + corners", imageRegularity);
  EXPECT_EQ(variant->GetOutput()->GetFieldData()->GetArray("InvertedTriangles")->GetTuple1(0), 0);
  EXPECT_EQ(variant->GetOutput()->GetFieldData()->GetArray("DegenerateTriangles")->GetTuple1(0), 0);
  EXPECT_LT(imageRegularity.CornerDistance, before.CornerDistance);
  EXPECT_GT(imageRegularity.Triangle, before.Triangle - 0.02);
}

TEST(EnergyMeshOptimizerIntegration, RealCrop)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  CheckOptimisation(image, nullptr, 0.02, true);
}

TEST(EnergyMeshOptimizerIntegration, SyntheticTissueWithExactCorners)
{
  vtkNew<SyntheticTissueSource> source;
  source->Update();
  vtkImageData* image = vtkImageData::SafeDownCast(source->GetOutputDataObject(0));
  vtkPolyData* exact = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  ASSERT_NE(image, nullptr);
  ASSERT_NE(exact, nullptr);
  std::printf("synthetic tissue: %lld exact corners\n", static_cast<long long>(exact->GetNumberOfPoints()));
  // Small cells (CellSize 14: edges of about 5 voxels) on a strongly curved dome: the triangles
  // lose 0.02-0.025 here, against 0.01-0.015 on the crop and on the bundled sample.
  // Since the outer surfaces are split at their creases, KeepImageBorder makes no measurable
  // difference on this tissue (the same region consistency to 6 digits when this was written).
  CheckOptimisation(image, exact, 0.03, false);
}

TEST(EnergyMeshOptimizerIntegration, EachTermAloneLowersItsEnergyOnThePerturbedSyntheticTissue)
{
  vtkNew<SyntheticTissueSource> source;
  vtkNew<LabelGradientFilter> gradient;
  gradient->SetInputConnection(source->GetOutputPort(0));
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputConnection(source->GetOutputPort(0));
  mesher->SetProtectJunctions(false);
  mesher->SetFacetAngle(30.0);
  mesher->Update();
  gradient->Update();
  vtkNew<vtkPolyData> perturbed;
  perturbed->DeepCopy(mesher->GetOutputDataObject(0));
  std::mt19937 rng(17);
  for (vtkIdType i = 0; i < perturbed->GetNumberOfPoints(); ++i)
  {
    double p[3];
    perturbed->GetPoint(i, p);
    for (double& x : p)
    {
      x += 0.5 * (2.0 * (rng() / 4294967295.0) - 1.0); // half a voxel
    }
    perturbed->GetPoints()->SetPoint(i, p);
  }
  const char* names[5] = { "EnergyGradient", "EnergyPlanarity", "EnergyLine", "EnergyQuality",
    "EnergySize" };
  const double paper[5] = { 0.17, 0.47, 1.3, 2.0, 0.005 };
  for (int term = 0; term < 5; ++term)
  {
    vtkNew<EnergyMeshOptimizer> o;
    o->SetInputData(0, perturbed);
    o->SetInputConnection(1, gradient->GetOutputPort(0));
    double w[5] = { 0, 0, 0, 0, 0 };
    w[term] = paper[term];
    o->SetGradientWeight(w[0]);
    o->SetPlanarityWeight(w[1]);
    o->SetLineWeight(w[2]);
    o->SetQualityWeight(w[3]);
    o->SetSizeWeight(w[4]);
    o->Update();
    vtkFieldData* fd = o->GetOutput()->GetFieldData();
    const double first = fd->GetArray(names[term])->GetTuple1(0);
    const double last = fd->GetArray(names[term])->GetTuple1(20);
    std::printf("%s alone: %.6g -> %.6g\n", names[term], first, last);
    EXPECT_LT(last, first - 1e-3 * std::fabs(first)) << names[term];
    EXPECT_EQ(fd->GetArray("InvertedTriangles")->GetTuple1(0), 0) << names[term];
    EXPECT_EQ(fd->GetArray("DegenerateTriangles")->GetTuple1(0), 0) << names[term];
  }
}
