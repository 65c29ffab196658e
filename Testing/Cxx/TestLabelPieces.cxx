// SPDX-License-Identifier: BSD-3-Clause
// LabelPieces (a label in separate pieces, and the label range) and what LabelGradientFilter
// makes of it: a warning naming the split labels and the SplitLabels field array; an error for
// labels outside 0 .. 2^32 - 1.
#include "LabelGradientFilter.h"
#include "LabelPieces.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace tissuemesh;
using namespace tissuemesh::gradient;

namespace
{
// A 6 x 6 x 6 volume of exterior (1) with the given voxels set.
struct Volume
{
  std::vector<int> Values = std::vector<int>(216, 1);
  void Set(int x, int y, int z, int label) { this->Values[x + 6 * (y + 6 * z)] = label; }
  LabelPieceReport Pieces() const
  {
    return FindLabelPieces(LabelImageView<int>{ this->Values.data(), { 6, 6, 6 }, 1 });
  }
};
} // namespace

TEST(LabelPieces, FaceNeighboursJoinEdgesAndCornersDoNot)
{
  Volume v;
  // Label 2: an L of face neighbours across rows and slices: one piece.
  v.Set(0, 0, 0, 2);
  v.Set(1, 0, 0, 2);
  v.Set(1, 1, 0, 2);
  v.Set(1, 1, 1, 2);
  // Label 3: two voxels touching by an edge only, and a third far away: three pieces.
  v.Set(4, 4, 4, 3);
  v.Set(5, 5, 4, 3);
  v.Set(0, 5, 5, 3);
  // Label 4: a U whose arms join only through its base, two rows down.
  for (int y = 2; y <= 4; ++y)
  {
    v.Set(3, y, 0, 4);
    v.Set(5, y, 0, 4);
  }
  v.Set(4, 4, 0, 4);
  const LabelPieceReport r = v.Pieces();
  ASSERT_EQ(r.Split.size(), 1u);
  EXPECT_EQ(r.Split[0].Label, 3);
  EXPECT_EQ(r.Split[0].Pieces, 3);
  EXPECT_EQ(r.Minimum, 1);
  EXPECT_EQ(r.Maximum, 4);
}

TEST(LabelPieces, TheExteriorMayBeInPieces)
{
  Volume v;
  for (int z = 0; z < 6; ++z)
  {
    for (int y = 0; y < 6; ++y)
    {
      v.Set(2, y, z, 5); // a wall of label 5 cuts the exterior in two
    }
  }
  v.Set(0, 0, 0, 0); // label 0 is exterior too
  EXPECT_TRUE(v.Pieces().Split.empty());
  EXPECT_EQ(v.Pieces().Minimum, 0);
}

namespace
{
vtkSmartPointer<vtkImageData> SlabImage(int secondLabel, int labelType = VTK_INT)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(12, 12, 12);
  vtkSmartPointer<vtkDataArray> labels =
    vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(labelType));
  labels->SetNumberOfTuples(12 * 12 * 12);
  for (int z = 0; z < 12; ++z)
  {
    for (int y = 0; y < 12; ++y)
    {
      for (int x = 0; x < 12; ++x)
      {
        // Exterior 1 around; slabs z 2-4 and 8-10 of label 2, between them label `secondLabel`.
        int label = 1;
        if (x >= 2 && x <= 9 && y >= 2 && y <= 9)
        {
          label = (z >= 2 && z <= 4) || (z >= 8 && z <= 10) ? 2 : (z >= 5 && z <= 7 ? secondLabel : 1);
        }
        labels->SetTuple1(x + 12 * (y + 12 * z), label);
      }
    }
  }
  image->GetPointData()->SetScalars(labels);
  return image;
}

struct GradientRun
{
  std::string Errors, Warnings;
  vtkSmartPointer<vtkPolyData> Corners;
};

GradientRun Gradient(vtkImageData* image)
{
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  GradientRun run;
  vtkNew<vtkCallbackCommand> command;
  command->SetClientData(&run);
  command->SetCallback([](vtkObject*, unsigned long event, void* self, void* data) {
    auto* r = static_cast<GradientRun*>(self);
    (event == vtkCommand::ErrorEvent ? r->Errors : r->Warnings) += static_cast<const char*>(data);
  });
  filter->AddObserver(vtkCommand::ErrorEvent, command);
  filter->AddObserver(vtkCommand::WarningEvent, command);
  vtkNew<vtkCallbackCommand> quiet;
  filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, quiet);
  filter->Update();
  run.Corners = vtkPolyData::SafeDownCast(filter->GetOutputDataObject(1));
  return run;
}
} // namespace

TEST(LabelPieces, TheFilterNamesALabelInTwoPieces)
{
  const GradientRun run = Gradient(SlabImage(3));
  EXPECT_TRUE(run.Errors.empty()) << run.Errors;
  EXPECT_NE(run.Warnings.find("separate pieces"), std::string::npos) << run.Warnings;
  EXPECT_NE(run.Warnings.find(" 2(2)"), std::string::npos) << run.Warnings;
  auto* split = vtkTypeInt64Array::SafeDownCast(run.Corners->GetFieldData()->GetArray("SplitLabels"));
  ASSERT_NE(split, nullptr);
  ASSERT_EQ(split->GetNumberOfTuples(), 1);
  EXPECT_EQ(split->GetTypedComponent(0, 0), 2);
  EXPECT_EQ(split->GetTypedComponent(0, 1), 2);
}

TEST(LabelPieces, AWholeLabelIsNotNamed)
{
  const GradientRun run = Gradient(SlabImage(2)); // the middle slab joins both: one piece
  EXPECT_EQ(run.Warnings.find("separate pieces"), std::string::npos) << run.Warnings;
  auto* split = run.Corners->GetFieldData()->GetArray("SplitLabels");
  ASSERT_NE(split, nullptr);
  EXPECT_EQ(split->GetNumberOfTuples(), 0);
}

TEST(LabelPieces, LabelsOutsideTheCellIdRangeAreRefused)
{
  const GradientRun negative = Gradient(SlabImage(-5));
  EXPECT_NE(negative.Errors.find("label -5"), std::string::npos) << negative.Errors;
  const GradientRun large = Gradient(SlabImage(0, VTK_LONG_LONG));
  EXPECT_TRUE(large.Errors.empty()) << large.Errors;
  vtkSmartPointer<vtkImageData> image = SlabImage(3, VTK_LONG_LONG);
  image->GetPointData()->GetScalars()->SetTuple1(5 + 12 * (5 + 12 * 6), 4294967296.0);
  const GradientRun above = Gradient(image);
  EXPECT_NE(above.Errors.find("above 4294967295"), std::string::npos) << above.Errors;
}
