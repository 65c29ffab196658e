// SPDX-License-Identifier: BSD-3-Clause
// EnergyMeshOptimizer on shapes that once came out wrong with exit status 0:
// - a cell enclosed by another (a ball of label 3 inside a ball of label 2): its wall is one
//   closed surface with no junction line, whose single mean plane went through the inner cell
//   and flattened it (Dice 0.17-0.29, convexity 0.5 against 0.88 / 1.00 before optimisation);
// - vertices must stay in the voxel box of the image with 1:1:10 voxels, with the largest
//   accepted MaximumStep, and (in the input mesh's box) without a Gradient input;
// - settings that are not numbers within their range (NaN, infinity, MaximumStep 1e9) are
//   refused with one error instead of being clamped or run;
// - the surface corners of the real crop: wall vertices sliding past a held corner turned its
//   exterior triangles over on the corner's tangent plane (2 folded corners instead of 1).
#include "CellComplexMesher.h"
#include "EnergyMeshOptimizer.h"
#include "LabelGradientFilter.h"
#include "SyntheticTissueSource.h"
#include "TissueQualityMetrics.h"
#include "TissueMeshTesting.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTable.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>

using tissuemesh::testing::Messages;

namespace
{
// 40^3 voxels: exterior 1, a ball of label 2 (radius 15) holding a ball of label 3 (radius 7).
vtkSmartPointer<vtkImageData> NestedBalls()
{
  const int n = 40;
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n, n, n);
  vtkNew<vtkUnsignedShortArray> labels;
  labels->SetName("Labels");
  labels->SetNumberOfTuples(static_cast<vtkIdType>(n) * n * n);
  for (int z = 0; z < n; ++z)
  {
    for (int y = 0; y < n; ++y)
    {
      for (int x = 0; x < n; ++x)
      {
        const double r = std::sqrt((x - 19.5) * (x - 19.5) + (y - 19.5) * (y - 19.5) +
          (z - 19.5) * (z - 19.5));
        labels->SetValue(x + n * (y + n * z), r <= 7 ? 3 : (r <= 15 ? 2 : 1));
      }
    }
  }
  image->GetPointData()->SetScalars(labels);
  return image;
}

struct CellShape
{
  double Dice = 0, Convexity = 0;
};

CellShape ShapeOf(TissueQualityMetrics* quality, int64_t label)
{
  quality->Update();
  vtkTable* cells = quality->GetOutput(1);
  vtkDataArray* labels = vtkDataArray::SafeDownCast(cells->GetColumnByName("Label"));
  vtkDataArray* dice = vtkDataArray::SafeDownCast(cells->GetColumnByName("Dice"));
  vtkDataArray* convexity = vtkDataArray::SafeDownCast(cells->GetColumnByName("Convexity"));
  for (vtkIdType r = 0; labels && dice && convexity && r < cells->GetNumberOfRows(); ++r)
  {
    if (static_cast<int64_t>(labels->GetTuple1(r)) == label)
    {
      return { dice->GetTuple1(r), convexity->GetTuple1(r) };
    }
  }
  ADD_FAILURE() << "no row for cell " << label;
  return {};
}

// The pipeline of the command on `image`, the mesher sequential (reproducible).
struct Pipeline
{
  vtkNew<LabelGradientFilter> Gradient;
  vtkNew<CellComplexMesher> Mesher;
  vtkNew<EnergyMeshOptimizer> Optimizer;
  vtkNew<TissueQualityMetrics> Initial, Final;

  explicit Pipeline(vtkImageData* image, bool withGradient = true, double facetAngle = 20.0)
  {
    this->Mesher->SetFacetAngle(facetAngle);
    this->Gradient->SetInputData(image);
    this->Mesher->SetInputData(image);
    this->Mesher->SetUseParallel(false);
    this->Optimizer->SetInputConnection(0, this->Mesher->GetOutputPort(0));
    if (withGradient)
    {
      this->Optimizer->SetInputConnection(1, this->Gradient->GetOutputPort(0));
      this->Optimizer->SetInputConnection(2, this->Gradient->GetOutputPort(1));
    }
    this->Initial->SetInputConnection(0, this->Mesher->GetOutputPort(0));
    this->Final->SetInputConnection(0, this->Optimizer->GetOutputPort(0));
    for (TissueQualityMetrics* q : { this->Initial.Get(), this->Final.Get() })
    {
      q->SetInputData(1, image);
      q->SetInputConnection(2, this->Gradient->GetOutputPort(1));
    }
  }
};

// Largest distance, in voxels along each axis, by which a vertex of `mesh` lies outside the
// box [low, high].
double MostOutside(vtkPolyData* mesh, const double low[3], const double high[3],
  const double spacing[3])
{
  double most = 0;
  for (vtkIdType i = 0; i < mesh->GetNumberOfPoints(); ++i)
  {
    double p[3];
    mesh->GetPoint(i, p);
    for (int a = 0; a < 3; ++a)
    {
      most = std::max(most, std::max(low[a] - p[a], p[a] - high[a]) / spacing[a]);
    }
  }
  return most;
}

// The box of the image's voxels: half a voxel beyond the first and last grid points.
void VoxelBox(vtkImageData* image, double low[3], double high[3])
{
  double bounds[6], spacing[3];
  image->GetBounds(bounds);
  image->GetSpacing(spacing);
  for (int a = 0; a < 3; ++a)
  {
    low[a] = bounds[2 * a] - 0.5 * spacing[a];
    high[a] = bounds[2 * a + 1] + 0.5 * spacing[a];
  }
}
} // namespace

TEST(OptimizerShapes, AnEnclosedCellKeepsItsShape)
{
  vtkSmartPointer<vtkImageData> image = NestedBalls();
  // At the paper's FacetAngle 30; at the default 20 the ball of radius 7 gets fewer, larger
  // triangles (Dice 0.81 before the optimisation, 0.71 after, measured).
  Pipeline p(image, true, 30.0);
  const CellShape before = ShapeOf(p.Initial, 3), after = ShapeOf(p.Final, 3);
  const CellShape outerBefore = ShapeOf(p.Initial, 2), outerAfter = ShapeOf(p.Final, 2);
  std::printf("enclosed cell 3: Dice %.3f -> %.3f, convexity %.3f -> %.3f; enclosing cell 2: "
              "Dice %.3f -> %.3f, convexity %.3f -> %.3f\n",
    before.Dice, after.Dice, before.Convexity, after.Convexity, outerBefore.Dice, outerAfter.Dice,
    outerBefore.Convexity, outerAfter.Convexity);
  ASSERT_GT(before.Dice, 0.8);
  // One plane through the closed wall gave Dice 0.17-0.29 and convexity about 0.5.
  EXPECT_GT(after.Dice, 0.75);
  EXPECT_GT(after.Convexity, 0.75);
  EXPECT_GT(outerAfter.Dice, 0.9);
}

TEST(OptimizerShapes, VerticesStayInTheVoxelBoxWithFlatVoxels)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetSpacing(1, 1, 10);
  source->Update();
  vtkImageData* image = vtkImageData::SafeDownCast(source->GetOutputDataObject(0));
  Pipeline p(image);
  p.Final->Update();
  p.Initial->Update();
  double low[3], high[3], spacing[3];
  VoxelBox(image, low, high);
  image->GetSpacing(spacing);
  const double outside = MostOutside(p.Optimizer->GetOutput(), low, high, spacing);
  vtkDataArray* diceBefore =
    vtkDataArray::SafeDownCast(p.Initial->GetOutput(1)->GetColumnByName("Dice"));
  vtkDataArray* diceAfter =
    vtkDataArray::SafeDownCast(p.Final->GetOutput(1)->GetColumnByName("Dice"));
  ASSERT_TRUE(diceBefore && diceAfter);
  double before = 0, after = 0;
  for (vtkIdType r = 0; r < diceBefore->GetNumberOfTuples(); ++r)
  {
    before += diceBefore->GetTuple1(r) / diceBefore->GetNumberOfTuples();
  }
  for (vtkIdType r = 0; r < diceAfter->GetNumberOfTuples(); ++r)
  {
    after += diceAfter->GetTuple1(r) / diceAfter->GetNumberOfTuples();
  }
  std::printf("1:1:10 voxels: mean Dice %.3f -> %.3f, most outside the voxel box %.3f voxel\n",
    before, after, outside);
  EXPECT_LE(outside, 1e-9);
  EXPECT_GT(after, before - 0.02);
}

TEST(OptimizerShapes, TheLargestStepKeepsVerticesInTheBox)
{
  vtkNew<SyntheticTissueSource> source;
  source->Update();
  vtkImageData* image = vtkImageData::SafeDownCast(source->GetOutputDataObject(0));
  Pipeline p(image);
  p.Optimizer->SetMaximumStep(EnergyMeshOptimizer::MaximumStepLimit);
  p.Optimizer->Update();
  double low[3], high[3], spacing[3];
  VoxelBox(image, low, high);
  image->GetSpacing(spacing);
  EXPECT_LE(MostOutside(p.Optimizer->GetOutput(), low, high, spacing), 1e-9);
}

TEST(OptimizerShapes, WithoutAGradientVerticesStayInTheMeshBox)
{
  vtkNew<SyntheticTissueSource> source;
  source->Update();
  Pipeline p(vtkImageData::SafeDownCast(source->GetOutputDataObject(0)), false);
  p.Optimizer->SetMaximumStep(5.0);
  Messages quiet(p.Optimizer); // the warning that the volumes are free
  p.Optimizer->Update();
  double bounds[6];
  p.Mesher->GetOutput()->GetBounds(bounds);
  const double low[3] = { bounds[0], bounds[2], bounds[4] };
  const double high[3] = { bounds[1], bounds[3], bounds[5] };
  const double unit[3] = { 1, 1, 1 };
  ASSERT_GT(p.Optimizer->GetOutput()->GetNumberOfPoints(), 0);
  EXPECT_LE(MostOutside(p.Optimizer->GetOutput(), low, high, unit), 1e-9);
}

TEST(OptimizerShapes, SettingsThatAreNotNumbersInRangeAreRefused)
{
  vtkSmartPointer<vtkImageData> image = NestedBalls();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case
  {
    const char* Name;
    void (EnergyMeshOptimizer::*Set)(double);
    double Value;
  };
  const Case cases[] = { { "MaximumStep", &EnergyMeshOptimizer::SetMaximumStep, nan },
    { "MaximumStep", &EnergyMeshOptimizer::SetMaximumStep, 1e9 },
    { "PlanarityWeight", &EnergyMeshOptimizer::SetPlanarityWeight, nan },
    { "LineWeight", &EnergyMeshOptimizer::SetLineWeight, inf },
    { "GradientWeight", &EnergyMeshOptimizer::SetGradientWeight, nan },
    { "QualityWeight", &EnergyMeshOptimizer::SetQualityWeight, inf },
    { "SizeWeight", &EnergyMeshOptimizer::SetSizeWeight, nan },
    { "VolumeConstraint", &EnergyMeshOptimizer::SetVolumeConstraint, nan },
    { "LengthUnit", &EnergyMeshOptimizer::SetLengthUnit, inf } };
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  mesher->Update();
  for (const Case& c : cases)
  {
    vtkNew<EnergyMeshOptimizer> o;
    (o.Get()->*c.Set)(c.Value);
    o->SetInputData(0, mesher->GetOutput());
    Messages m(o);
    vtkNew<vtkCallbackCommand> quiet; // the executive reports the failure too
    o->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, quiet);
    o->Update();
    EXPECT_NE(m.Errors.find(c.Name), std::string::npos) << c.Name << " " << c.Value << ": "
                                                       << m.Errors;
    EXPECT_EQ(o->GetOutput()->GetNumberOfPoints(), 0) << c.Name;
  }
}

TEST(OptimizerShapes, AnEnclosedCellKeepsItsShapeAtTheDefaultFacetAngle)
{
  vtkSmartPointer<vtkImageData> image = NestedBalls();
  Pipeline p(image);
  const CellShape before = ShapeOf(p.Initial, 3), after = ShapeOf(p.Final, 3);
  ASSERT_GT(before.Dice, 0.8);
  EXPECT_GT(after.Dice, 0.7);
  EXPECT_GT(after.Convexity, 0.85);
  EXPECT_GT(ShapeOf(p.Final, 2).Dice, 0.9);
}

// The number of folded surface corners (the arrangement's FoldedCorners) a quality filter counts.
int64_t FoldedCorners(TissueQualityMetrics* quality)
{
  quality->Update();
  vtkDataArray* folded = quality->GetOutput(0)->GetFieldData()->GetArray("FoldedCorners");
  EXPECT_NE(folded, nullptr);
  return folded ? static_cast<int64_t>(folded->GetComponent(0, 0)) : -1;
}

TEST(OptimizerShapes, TheOptimiserAddsNoFoldedCornerToTheRealCrop)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  Pipeline p(image);
  for (TissueQualityMetrics* q : { p.Initial.Get(), p.Final.Get() })
  {
    q->SetComputeDice(false);
    q->SetComputeImageReference(false);
  }
  const int64_t before = FoldedCorners(p.Initial);
  const int64_t after = FoldedCorners(p.Final);
  std::cout << "crop: " << before << " folded surface corners before optimisation, " << after
            << " after\n";
  EXPECT_LE(after, before);
}
