// SPDX-License-Identifier: BSD-3-Clause
// LabelGradientFilter port 2: the image's junction lines and corner nodes as vtkPolyData, placed
// with the image's origin, spacing and extent, with the same lines as ExtractImageCellComplex,
// one warning when there is no junction, and documented defaults equal to the XML's.
#include "ImageCellComplex.h"
#include "LabelGradientFilter.h"
#include "TissueMeshTesting.h"

#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace
{
class WarningCounter : public vtkCommand
{
public:
  static WarningCounter* New() { return new WarningCounter; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Count;
    this->Message = data ? static_cast<const char*>(data) : "";
  }
  int Count = 0;
  std::string Message;
};

vtkSmartPointer<vtkImageData> MakeImage(const int extent[6], const double spacing[3],
  const double origin[3], const std::function<unsigned short(int, int, int)>& label)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetExtent(const_cast<int*>(extent));
  image->SetSpacing(spacing[0], spacing[1], spacing[2]);
  image->SetOrigin(origin[0], origin[1], origin[2]);
  vtkNew<vtkUnsignedShortArray> array;
  array->SetName("Labels");
  array->SetNumberOfTuples(image->GetNumberOfPoints());
  vtkIdType i = 0;
  for (int z = extent[4]; z <= extent[5]; ++z)
    for (int y = extent[2]; y <= extent[3]; ++y)
      for (int x = extent[0]; x <= extent[1]; ++x)
      {
        array->SetValue(i++, label(x - extent[0], y - extent[2], z - extent[4]));
      }
  image->GetPointData()->SetScalars(array);
  return image;
}

unsigned short ThreeSlabs(int x, int y, int)
{
  return x < 10 ? 2 : (y < 10 ? 3 : 4);
}

// The polyline with these labels and kind 0, or -1.
vtkIdType FindJunction(vtkPolyData* lines, int64_t a, int64_t b, int64_t c)
{
  auto* labels = vtkTypeInt64Array::SafeDownCast(lines->GetCellData()->GetArray("JunctionLabels"));
  auto* kind = vtkIntArray::SafeDownCast(lines->GetCellData()->GetArray("JunctionKind"));
  if (!labels || !kind)
  {
    return -1;
  }
  for (vtkIdType cell = 0; cell < lines->GetNumberOfCells(); ++cell)
  {
    if (kind->GetValue(cell) == 0 && labels->GetTypedComponent(cell, 0) == a &&
      labels->GetTypedComponent(cell, 1) == b && labels->GetTypedComponent(cell, 2) == c)
    {
      return cell;
    }
  }
  return -1;
}
} // namespace

TEST(LabelGradientJunctions, ThreeSlabsLineAtItsPhysicalPlace)
{
  const int extent[6] = { 10, 29, 0, 19, 0, 15 };
  const double spacing[3] = { 0.5, 1.0, 2.0 }, origin[3] = { 1.0, 2.0, 3.0 };
  vtkSmartPointer<vtkImageData> image = MakeImage(extent, spacing, origin, ThreeSlabs);
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  filter->Update();
  vtkPolyData* lines = filter->GetJunctionsOutput();
  ASSERT_NE(lines, nullptr);
  for (const char* name : { "JunctionLabels", "JunctionKind", "LabelCount", "OnImageBox", "Closed", "Deviation" })
  {
    EXPECT_NE(lines->GetCellData()->GetArray(name), nullptr) << name;
  }
  const vtkIdType cell = FindJunction(lines, 2, 3, 4);
  ASSERT_GE(cell, 0);
  vtkCell* polyline = lines->GetCell(cell);
  ASSERT_EQ(polyline->GetNumberOfPoints(), 2);
  // Index x = 10 + 9.5 (the extent starts at 10), y = 9.5, z from -0.5 to 15.5 (the padding).
  double a[3], b[3];
  lines->GetPoint(polyline->GetPointId(0), a);
  lines->GetPoint(polyline->GetPointId(1), b);
  EXPECT_DOUBLE_EQ(a[0], 1.0 + 0.5 * 19.5);
  EXPECT_DOUBLE_EQ(a[1], 2.0 + 9.5);
  EXPECT_DOUBLE_EQ(std::min(a[2], b[2]), 3.0 + 2.0 * -0.5);
  EXPECT_DOUBLE_EQ(std::max(a[2], b[2]), 3.0 + 2.0 * 15.5);
  // Corner nodes are vertex cells whose points are the lines' ends.
  auto* kind = vtkIntArray::SafeDownCast(lines->GetCellData()->GetArray("JunctionKind"));
  vtkIdType corners = 0, creases = 0;
  for (vtkIdType c = 0; c < lines->GetNumberOfCells(); ++c)
  {
    corners += kind->GetValue(c) == 2;
    creases += kind->GetValue(c) == 1;
  }
  EXPECT_EQ(corners, lines->GetNumberOfVerts());
  EXPECT_LT(polyline->GetPointId(0), corners);
  EXPECT_LT(polyline->GetPointId(1), corners);
  EXPECT_EQ(creases, 18);
  auto* onBox = vtkUnsignedCharArray::SafeDownCast(lines->GetCellData()->GetArray("OnImageBox"));
  EXPECT_EQ(onBox->GetValue(cell), 0);
  const vtkIdType withExterior = FindJunction(lines, 1, 2, 3);
  ASSERT_GE(withExterior, 0);
  EXPECT_EQ(onBox->GetValue(withExterior), 1);
}

TEST(LabelGradientJunctions, NoJunctionGivesOneWarning)
{
  const int extent[6] = { 0, 11, 0, 11, 0, 11 };
  const double spacing[3] = { 1, 1, 1 }, origin[3] = { 0, 0, 0 };
  // One cell in the exterior: walls, but no junction line.
  vtkSmartPointer<vtkImageData> ball = MakeImage(extent, spacing, origin, [](int x, int y, int z) {
    return static_cast<unsigned short>((x - 6) * (x - 6) + (y - 6) * (y - 6) + (z - 6) * (z - 6) < 16 ? 5 : 1);
  });
  vtkNew<LabelGradientFilter> filter;
  vtkNew<WarningCounter> warnings;
  filter->AddObserver(vtkCommand::WarningEvent, warnings);
  filter->SetInputData(ball);
  filter->Update();
  EXPECT_EQ(warnings->Count, 1);
  EXPECT_NE(warnings->Message.find("junction"), std::string::npos) << warnings->Message;
  EXPECT_EQ(filter->GetJunctionsOutput()->GetNumberOfCells(), 0);
  EXPECT_GT(filter->GetGradientOutput()->GetNumberOfPoints(), 0);
  // A single label: the existing warning only, not a second one about junctions.
  vtkSmartPointer<vtkImageData> one = MakeImage(extent, spacing, origin, [](int, int, int) -> unsigned short { return 4; });
  warnings->Count = 0;
  filter->SetInputData(one);
  filter->Update();
  EXPECT_EQ(warnings->Count, 1);
  // The cell fills the image: the box is its surface, with its 12 edges as creases between the
  // 8 box corners, and no junction line.
  vtkPolyData* lines = filter->GetJunctionsOutput();
  auto* kind = vtkIntArray::SafeDownCast(lines->GetCellData()->GetArray("JunctionKind"));
  ASSERT_NE(kind, nullptr);
  int count[3] = { 0, 0, 0 };
  for (vtkIdType c = 0; c < lines->GetNumberOfCells(); ++c)
  {
    ++count[kind->GetValue(c)];
  }
  EXPECT_EQ(count[0], 0);
  EXPECT_EQ(count[1], 12);
  EXPECT_EQ(count[2], 8);
  // Switched off: port 2 is empty, and the other ports are as before.
  filter->ComputeJunctionLinesOff();
  filter->SetInputData(ball);
  warnings->Count = 0;
  filter->Update();
  EXPECT_EQ(warnings->Count, 0);
  EXPECT_EQ(filter->GetJunctionsOutput()->GetNumberOfCells(), 0);
  EXPECT_GT(filter->GetGradientOutput()->GetNumberOfPoints(), 0);
}

TEST(LabelGradientJunctions, DefaultsAreClampedAndEqualTheXML)
{
  vtkNew<LabelGradientFilter> filter;
  EXPECT_EQ(filter->GetJunctionSmoothing(), tissuemesh::ImageCellComplexParameters().SmoothingHalfWidth);
  EXPECT_EQ(filter->GetJunctionTolerance(), tissuemesh::ImageCellComplexParameters().SimplificationTolerance);
  EXPECT_EQ(filter->GetJunctionMergeDistance(), tissuemesh::ImageCellComplexParameters().MergeDistance);
  filter->SetJunctionTolerance(100.0);
  EXPECT_EQ(filter->GetJunctionTolerance(), 10.0);
  filter->SetJunctionMergeDistance(-1.0);
  EXPECT_EQ(filter->GetJunctionMergeDistance(), 0.0);
  filter->SetJunctionSmoothing(50);
  EXPECT_EQ(filter->GetJunctionSmoothing(), 20);

  const std::string path = tissuemesh::testing::SampleDataFile("../Plugin/XML/Gradient.xml");
  if (path.empty())
  {
    GTEST_SKIP() << "Plugin/XML/Gradient.xml not found next to the sample data";
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  auto defaultOf = [&](const std::string& name) {
    const size_t at = xml.find("name=\"" + name + "\"");
    const size_t value = xml.find("default_values=\"", at);
    if (at == std::string::npos || value == std::string::npos)
    {
      return std::string("missing");
    }
    const size_t start = value + 16;
    return xml.substr(start, xml.find('"', start) - start);
  };
  vtkNew<LabelGradientFilter> fresh;
  EXPECT_EQ(std::stod(defaultOf("JunctionSmoothing")), fresh->GetJunctionSmoothing());
  EXPECT_EQ(std::stod(defaultOf("JunctionTolerance")), fresh->GetJunctionTolerance());
  EXPECT_EQ(std::stod(defaultOf("JunctionMergeDistance")), fresh->GetJunctionMergeDistance());
  EXPECT_EQ(std::stod(defaultOf("ComputeJunctionLines")), fresh->GetComputeJunctionLines() ? 1.0 : 0.0);
}

TEST(LabelGradientJunctions, RealCropMatchesTheCellComplex)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  vtkNew<LabelGradientFilter> filter;
  vtkNew<WarningCounter> warnings;
  filter->AddObserver(vtkCommand::WarningEvent, warnings);
  filter->SetInputData(image);
  filter->Update();
  EXPECT_EQ(warnings->Count, 0) << warnings->Message;
  vtkPolyData* lines = filter->GetJunctionsOutput();

  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  int d[3];
  image->GetDimensions(d);
  tissuemesh::ImageCellComplexParameters p;
  image->GetSpacing(p.Spacing.data());
  tissuemesh::ImageCellComplex complex;
  std::string error;
  ASSERT_TRUE(tissuemesh::ExtractImageCellComplex(
    tissuemesh::LabelImageView<unsigned short>{ array->GetPointer(0), { d[0], d[1], d[2] }, 1 }, p, complex, error));
  EXPECT_EQ(lines->GetNumberOfVerts(), static_cast<vtkIdType>(complex.Corners.size()));
  EXPECT_EQ(lines->GetNumberOfLines(), static_cast<vtkIdType>(complex.Lines.size()));
  auto* violations = vtkTypeInt64Array::SafeDownCast(lines->GetFieldData()->GetArray("JunctionViolations"));
  ASSERT_NE(violations, nullptr);
  EXPECT_EQ(violations->GetNumberOfTuples(), 0);
  // Every line's end points are corner vertices, and a line's labels are held by its corners.
  auto* labels = vtkTypeInt64Array::SafeDownCast(lines->GetCellData()->GetArray("JunctionLabels"));
  auto* kind = vtkIntArray::SafeDownCast(lines->GetCellData()->GetArray("JunctionKind"));
  const vtkIdType corners = lines->GetNumberOfVerts();
  for (vtkIdType c = corners; c < lines->GetNumberOfCells(); ++c)
  {
    ASSERT_NE(kind->GetValue(c), 2);
    vtkCell* line = lines->GetCell(c);
    const vtkIdType first = line->GetPointId(0), last = line->GetPointId(line->GetNumberOfPoints() - 1);
    if (first != last)
    {
      EXPECT_LT(first, corners);
      EXPECT_LT(last, corners);
    }
    EXPECT_LE(labels->GetTypedComponent(c, 0), labels->GetTypedComponent(c, 1));
  }
}
