// SPDX-License-Identifier: BSD-3-Clause
// LabelGradientFilter port 1: image cell corners from 2x2x2 windows with exactly 4 labels.
#include "CornerWindows.h"
#include "LabelGradientFilter.h"
#include "TissueMeshTesting.h"

#include "vtkCellArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <functional>
#include <map>
#include <set>
#include <vector>

using namespace tissuemesh::gradient;

namespace
{
using Labeller = std::function<unsigned short(int, int, int)>;

vtkSmartPointer<vtkImageData> MakeImage(int nx, int ny, int nz, const Labeller& label,
  const double spacing[3] = nullptr, const double origin[3] = nullptr)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(nx, ny, nz);
  if (spacing)
  {
    image->SetSpacing(spacing);
  }
  if (origin)
  {
    image->SetOrigin(origin);
  }
  vtkNew<vtkUnsignedShortArray> array;
  array->SetName("ImageScalars");
  array->SetNumberOfTuples(vtkIdType(nx) * ny * nz);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
      {
        array->SetValue(x + nx * (y + ny * vtkIdType(z)), label(x, y, z));
      }
  image->GetPointData()->SetScalars(array);
  return image;
}

struct Found
{
  std::array<int64_t, 4> Labels;
  std::array<double, 3> Point;
  int Windows;
};

// The window definition (RefineCorners off) unless `refine`.
std::vector<Found> RunCorners(vtkImageData* image, int background = 1, bool refine = false)
{
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  filter->SetBackgroundLabel(background);
  filter->SetRefineCorners(refine);
  filter->Update();
  vtkPolyData* corners = filter->GetCornersOutput();
  auto* labels = vtkTypeInt64Array::SafeDownCast(corners->GetPointData()->GetArray("CornerLabels"));
  auto* windows = vtkIntArray::SafeDownCast(corners->GetPointData()->GetArray("WindowCount"));
  std::vector<Found> result;
  if (!labels || !windows || labels->GetNumberOfComponents() != 4)
  {
    ADD_FAILURE() << "CornerLabels (int64 x4) or WindowCount missing";
    return result;
  }
  EXPECT_EQ(corners->GetNumberOfVerts(), corners->GetNumberOfPoints());
  for (vtkIdType i = 0; i < corners->GetNumberOfPoints(); ++i)
  {
    Found f;
    for (int k = 0; k < 4; ++k)
    {
      f.Labels[k] = labels->GetTypedComponent(i, k);
    }
    corners->GetPoint(i, f.Point.data());
    f.Windows = windows->GetValue(i);
    result.push_back(f);
  }
  return result;
}
} // namespace

TEST(ImageCorners, FourCellJunctionLine)
{
  // Four quadrants meet along a vertical line: every window on it holds the same 4 labels, and
  // their average is the middle of the line.
  const double spacing[3] = { 0.5, 1.0, 2.0 };
  const double origin[3] = { 10, 20, 30 };
  auto image = MakeImage(10, 10, 7, [](int x, int y, int) { return 2 + (x >= 5) + 2 * (y >= 5); },
    spacing, origin);
  const std::vector<Found> corners = RunCorners(image);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(corners[0].Labels, (std::array<int64_t, 4>{ 2, 3, 4, 5 }));
  EXPECT_EQ(corners[0].Windows, 6);
  EXPECT_DOUBLE_EQ(corners[0].Point[0], 10 + 4.5 * 0.5);
  EXPECT_DOUBLE_EQ(corners[0].Point[1], 20 + 4.5 * 1.0);
  EXPECT_DOUBLE_EQ(corners[0].Point[2], 30 + 3.0 * 2.0); // windows z 0.5 .. 5.5
}

TEST(ImageCorners, SurfaceCornerWithExteriorWrittenAsBackground)
{
  // Below z = 4 the exterior (0 for x < 5, 1 for x >= 5: one label), above three cells.
  auto label = [](int x, int y, int z) -> unsigned short {
    if (z < 4)
    {
      return x < 5 ? 0 : 1;
    }
    return x >= 5 ? 4 : (y < 5 ? 2 : 3);
  };
  auto image = MakeImage(10, 10, 8, label);
  std::vector<Found> corners = RunCorners(image);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(corners[0].Labels, (std::array<int64_t, 4>{ 1, 2, 3, 4 }));
  EXPECT_EQ(corners[0].Windows, 1);
  EXPECT_DOUBLE_EQ(corners[0].Point[0], 4.5);
  EXPECT_DOUBLE_EQ(corners[0].Point[1], 4.5);
  EXPECT_DOUBLE_EQ(corners[0].Point[2], 3.5);

  // With BackgroundLabel 9, label 1 is a cell and 0 alone is the exterior, written as 9. Along
  // x 4|5, z 3|4 the windows hold 0 1 below and 2 4 (y < 4) or 3 4 (y > 4) above; the window at
  // y 4|5 holds all five labels and only adds its centre to those two tuples.
  corners = RunCorners(image, 9);
  for (const Found& c : corners)
  {
    EXPECT_TRUE(std::is_sorted(c.Labels.begin(), c.Labels.end()));
    EXPECT_EQ(std::count(c.Labels.begin(), c.Labels.end(), 0), 0) << "0 must be written as 9";
  }
  std::set<std::array<int64_t, 4>> tuples;
  for (const Found& c : corners)
  {
    tuples.insert(c.Labels);
  }
  EXPECT_EQ(tuples, (std::set<std::array<int64_t, 4>>{ { 1, 2, 4, 9 }, { 1, 3, 4, 9 } }));
}

TEST(ImageCorners, FiveLabelWindowRefinesExistingCornersOnly)
{
  // Quadrants 2 3 4 5 along z; from z = 5 up, quadrant 5 becomes 6. The window at z 4|5 holds
  // 2 3 4 5 6: it adds its centre to (2 3 4 5) and (2 3 4 6), found elsewhere, and creates none
  // of (2 3 5 6), (2 4 5 6), (3 4 5 6).
  auto label = [](int x, int y, int z) -> unsigned short {
    const int q = (x >= 5) + 2 * (y >= 5);
    return q == 3 && z >= 5 ? 6 : static_cast<unsigned short>(2 + q);
  };
  auto image = MakeImage(10, 10, 9, label);
  const std::vector<Found> corners = RunCorners(image);
  ASSERT_EQ(corners.size(), 2u);
  EXPECT_EQ(corners[0].Labels, (std::array<int64_t, 4>{ 2, 3, 4, 5 }));
  EXPECT_EQ(corners[1].Labels, (std::array<int64_t, 4>{ 2, 3, 4, 6 }));
  // (2 3 4 5): windows z = 0.5 .. 3.5 plus the 5-label one at 4.5: mean 2.5.
  EXPECT_EQ(corners[0].Windows, 5);
  EXPECT_DOUBLE_EQ(corners[0].Point[2], (0.5 + 1.5 + 2.5 + 3.5 + 4.5) / 5);
  // (2 3 4 6): windows z = 5.5 .. 7.5 plus 4.5.
  EXPECT_EQ(corners[1].Windows, 4);
  EXPECT_DOUBLE_EQ(corners[1].Point[2], (4.5 + 5.5 + 6.5 + 7.5) / 4);
  EXPECT_DOUBLE_EQ(corners[1].Point[0], 4.5);

  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  filter->SetRefineCorners(false);
  filter->Update();
  vtkFieldData* fd = filter->GetCornersOutput()->GetFieldData();
  ASSERT_NE(fd->GetArray("ManyLabelWindows"), nullptr);
  EXPECT_EQ(fd->GetArray("ManyLabelWindows")->GetTuple1(0), 1.0);
  EXPECT_EQ(fd->GetArray("FourLabelWindows")->GetTuple1(0), 7.0);
}

// The real crop: 351 distinct 4-label tuples, 58 of them with the exterior, and the positions of
// a brute-force scan written here.
TEST(ImageCorners, RealCropHas351Tuples)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  const std::vector<Found> corners = RunCorners(image);
  EXPECT_EQ(corners.size(), 351u);
  const auto withExterior = std::count_if(
    corners.begin(), corners.end(), [](const Found& c) { return c.Labels[0] == 1; });
  EXPECT_EQ(withExterior, 58);

  // Brute force: every window, labels merged and counted with std::set.
  int dims[3];
  image->GetDimensions(dims);
  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  ASSERT_NE(array, nullptr);
  const unsigned short* v = array->GetPointer(0);
  std::map<std::array<int64_t, 4>, std::pair<std::array<double, 3>, int>> reference;
  std::vector<std::pair<std::set<int64_t>, std::array<double, 3>>> many;
  for (int z = 0; z + 1 < dims[2]; ++z)
    for (int y = 0; y + 1 < dims[1]; ++y)
      for (int x = 0; x + 1 < dims[0]; ++x)
      {
        std::set<int64_t> labels;
        for (int k = 0; k < 8; ++k)
        {
          const int64_t value = v[(x + (k & 1)) + dims[0] * ((y + ((k >> 1) & 1)) + dims[1] * vtkIdType(z + (k >> 2)))];
          labels.insert(value == 0 ? 1 : value);
        }
        const std::array<double, 3> centre{ x + 0.5, y + 0.5, z + 0.5 };
        if (labels.size() == 4)
        {
          std::array<int64_t, 4> t;
          std::copy(labels.begin(), labels.end(), t.begin());
          auto& r = reference[t];
          for (int a = 0; a < 3; ++a)
          {
            r.first[a] += centre[a];
          }
          ++r.second;
        }
        else if (labels.size() > 4)
        {
          many.emplace_back(labels, centre);
        }
      }
  EXPECT_EQ(reference.size(), 351u);
  std::map<std::array<int64_t, 4>, std::pair<std::array<double, 3>, int>> extra;
  for (const auto& m : many)
  {
    const std::vector<int64_t> l(m.first.begin(), m.first.end());
    for (size_t a = 0; a < l.size(); ++a)
      for (size_t b = a + 1; b < l.size(); ++b)
        for (size_t c = b + 1; c < l.size(); ++c)
          for (size_t d = c + 1; d < l.size(); ++d)
          {
            const std::array<int64_t, 4> t{ l[a], l[b], l[c], l[d] };
            if (reference.count(t))
            {
              for (int k = 0; k < 3; ++k)
              {
                extra[t].first[k] += m.second[k];
              }
              ++extra[t].second;
            }
          }
  }
  ASSERT_EQ(corners.size(), reference.size());
  size_t i = 0;
  for (const auto& r : reference)
  {
    const Found& c = corners[i++];
    ASSERT_EQ(c.Labels, r.first);
    const auto& e = extra[r.first];
    const int windows = r.second.second + e.second;
    EXPECT_EQ(c.Windows, windows);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_NEAR(c.Point[a], (r.second.first[a] + e.first[a]) / windows, 1e-9);
    }
  }
  // Sub-voxel refinement (the default) keeps the tuples and window counts and moves the points by
  // at most 1.5 voxel.
  const std::vector<Found> refined = RunCorners(image, 1, true);
  ASSERT_EQ(refined.size(), corners.size());
  int moved = 0;
  for (size_t k = 0; k < refined.size(); ++k)
  {
    EXPECT_EQ(refined[k].Labels, corners[k].Labels);
    EXPECT_EQ(refined[k].Windows, corners[k].Windows);
    double d2 = 0;
    for (int a = 0; a < 3; ++a)
    {
      d2 += (refined[k].Point[a] - corners[k].Point[a]) * (refined[k].Point[a] - corners[k].Point[a]);
    }
    EXPECT_LE(std::sqrt(d2), 1.5 + 1e-9);
    moved += d2 > 0;
  }
  EXPECT_GT(moved, 300) << "most corners of the real crop are refined";
  std::cout << "real crop: " << moved << " of " << refined.size() << " corners refined\n";
  std::cout << "real crop: " << corners.size() << " corners, " << withExterior
            << " with the exterior, " << many.size() << " windows with 5+ labels\n";
}
