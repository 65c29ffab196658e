// SPDX-License-Identifier: BSD-3-Clause
// LabelGradientFilter port 1 against the exact corners of SyntheticTissueSource (Voronoi cells
// in a dome): which true corners the image shows, and how far the image corners lie from them,
// with the plain window average and with the sub-voxel refinement (the default).
#include "LabelGradientFilter.h"
#include "SyntheticTissueSource.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>

namespace
{
using Tuple = std::array<int64_t, 4>;

std::map<Tuple, std::array<double, 3>> CornersByTuple(vtkPolyData* corners)
{
  std::map<Tuple, std::array<double, 3>> result;
  auto* labels = vtkTypeInt64Array::SafeDownCast(corners->GetPointData()->GetArray("CornerLabels"));
  EXPECT_NE(labels, nullptr);
  if (!labels)
  {
    return result;
  }
  for (vtkIdType i = 0; i < corners->GetNumberOfPoints(); ++i)
  {
    Tuple t;
    for (int k = 0; k < 4; ++k)
    {
      t[k] = labels->GetTypedComponent(i, k);
    }
    EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
    std::array<double, 3> p;
    corners->GetPoint(i, p.data());
    EXPECT_EQ(result.count(t), 0u) << "tuple repeated";
    result[t] = p;
  }
  return result;
}

struct Match
{
  size_t Truth = 0, Found = 0, Matched = 0, Near = 0; // Near: within half a voxel
  double Mean = 0, Worst = 0;
};

// Distances in voxels (per axis, in units of that axis' spacing).
Match Compare(const double spacing[3], int cells, int seed, bool refine)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetNumberOfCells(cells);
  source->SetSpacing(spacing[0], spacing[1], spacing[2]);
  source->SetRandomSeed(seed);
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputConnection(source->GetOutputPort(0));
  filter->SetRefineCorners(refine);
  filter->Update();
  const auto truth = CornersByTuple(source->GetCornersOutput());
  const auto found = CornersByTuple(filter->GetCornersOutput());
  Match m;
  m.Truth = truth.size();
  m.Found = found.size();
  for (const auto& t : truth)
  {
    const auto f = found.find(t.first);
    if (f == found.end())
    {
      continue;
    }
    double d2 = 0;
    for (int a = 0; a < 3; ++a)
    {
      const double d = (f->second[a] - t.second[a]) / spacing[a];
      d2 += d * d;
    }
    const double d = std::sqrt(d2);
    ++m.Matched;
    m.Near += d <= 0.5;
    m.Mean += d;
    m.Worst = std::max(m.Worst, d);
  }
  m.Mean /= std::max<size_t>(1, m.Matched);
  std::cout << (refine ? "refined:        " : "window average: ") << cells << " cells, spacing "
            << spacing[0] << " " << spacing[1] << " " << spacing[2] << ": " << m.Truth
            << " true corners, " << m.Found << " image corners, " << m.Matched
            << " with the same labels; distance mean " << m.Mean << " voxel, worst " << m.Worst
            << ", within half a voxel " << m.Near << "\n";
  return m;
}
} // namespace

TEST(ImageCornersSynthetic, MatchGroundTruth)
{
  const double unit[3] = { 1, 1, 1 };
  const double anisotropic[3] = { 0.5, 0.5, 1.0 };
  struct Case
  {
    const double* Spacing;
    int Cells, Seed;
  } cases[] = { { unit, 60, 1 }, { unit, 120, 3 }, { anisotropic, 40, 2 } };
  for (const Case& c : cases)
  {
    const Match plain = Compare(c.Spacing, c.Cells, c.Seed, false);
    const Match refined = Compare(c.Spacing, c.Cells, c.Seed, true);
    ASSERT_GT(plain.Truth, 20u);
    // Nearly every true corner shows as a 4-label window (the others are closer than a voxel to
    // another corner), and nearly every image corner is a true one.
    EXPECT_GE(plain.Matched, 0.95 * plain.Truth);
    EXPECT_GE(plain.Matched, 0.95 * plain.Found);
    EXPECT_EQ(refined.Matched, plain.Matched);
    // The window average: within a voxel and a half, half a voxel on average.
    EXPECT_LT(plain.Worst, 1.5);
    EXPECT_LT(plain.Mean, 0.7);
    // Refined: within half a voxel for at least 95 % of the corners, a fifth of a voxel on
    // average, and never farther than the window average's worst.
    EXPECT_GE(refined.Near, 0.95 * refined.Matched);
    EXPECT_LT(refined.Mean, 0.25);
    EXPECT_LT(refined.Mean, 0.5 * plain.Mean);
    EXPECT_LT(refined.Worst, 1.5);
  }
}
