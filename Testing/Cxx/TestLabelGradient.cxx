// SPDX-License-Identifier: BSD-3-Clause
// LabelGradientFilter port 0: the label count of paper section 4.2.1, its Gaussian smoothing and
// gradient. The fast count is checked against a brute-force reference written here, on
// hand-built images with known answers, random Voronoi tissues and the real meristem crop.
#include "CornerWindows.h"
#include "LabelCount.h"
#include "LabelGradientFilter.h"
#include "PhysicalGradient.h"
#include "SeparableGaussian.h"
#include "TissueMeshTesting.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <vector>

using namespace tissuemesh::gradient;
using tissuemesh::Dimensions;
using tissuemesh::LabelImageView;

namespace
{
// ---- brute-force reference: the definition, voxel by voxel ---------------------------------
template <typename T>
std::vector<float> ReferenceCount(const std::vector<T>& labels, const Dimensions& d,
  const double spacing[3], double radius, int64_t background)
{
  const double smallest = std::min({ std::abs(spacing[0]), std::abs(spacing[1]), std::abs(spacing[2]) });
  const double r = radius * smallest;
  int reach[3];
  for (int a = 0; a < 3; ++a)
  {
    reach[a] = static_cast<int>(std::ceil(r / std::abs(spacing[a]) * (1.0 + 1e-9)));
  }
  std::vector<float> result(labels.size());
  for (int64_t z = 0; z < d[2]; ++z)
    for (int64_t y = 0; y < d[1]; ++y)
      for (int64_t x = 0; x < d[0]; ++x)
      {
        std::vector<int64_t> seen;
        bool exterior = false;
        for (int dz = -reach[2]; dz <= reach[2]; ++dz)
          for (int dy = -reach[1]; dy <= reach[1]; ++dy)
            for (int dx = -reach[0]; dx <= reach[0]; ++dx)
            {
              const int64_t X = x + dx, Y = y + dy, Z = z + dz;
              if (X < 0 || Y < 0 || Z < 0 || X >= d[0] || Y >= d[1] || Z >= d[2])
              {
                continue;
              }
              const double px = dx * spacing[0] / smallest, py = dy * spacing[1] / smallest,
                           pz = dz * spacing[2] / smallest;
              if (px * px + py * py + pz * pz > radius * radius * (1.0 + 1e-9))
              {
                continue;
              }
              const T v = labels[X + d[0] * (Y + d[1] * Z)];
              if (v == T(0) || static_cast<int64_t>(v) == background)
              {
                exterior = true;
              }
              else
              {
                seen.push_back(static_cast<int64_t>(v));
              }
            }
        std::sort(seen.begin(), seen.end());
        const size_t distinct = static_cast<size_t>(std::unique(seen.begin(), seen.end()) - seen.begin());
        const size_t count = distinct + (exterior ? 1 : 0);
        result[x + d[0] * (y + d[1] * z)] = static_cast<float>(exterior ? 2 * count : count);
      }
  return result;
}

// A random tissue: nearest of a few seeds, some of them exterior (0 or background).
template <typename T>
std::vector<T> VoronoiLabels(const Dimensions& d, int seeds, unsigned seed, const std::vector<T>& values)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::array<double, 3>> points(seeds);
  for (auto& p : points)
  {
    p = { u(random) * d[0], u(random) * d[1], u(random) * d[2] };
  }
  std::vector<T> labels(static_cast<size_t>(d[0] * d[1] * d[2]));
  for (int64_t z = 0; z < d[2]; ++z)
    for (int64_t y = 0; y < d[1]; ++y)
      for (int64_t x = 0; x < d[0]; ++x)
      {
        int best = 0;
        double bestDistance = 1e300;
        for (int s = 0; s < seeds; ++s)
        {
          const double dx = x - points[s][0], dy = y - points[s][1], dz = 1.3 * (z - points[s][2]);
          const double dist = dx * dx + dy * dy + dz * dz;
          if (dist < bestDistance)
          {
            bestDistance = dist;
            best = s;
          }
        }
        labels[x + d[0] * (y + d[1] * z)] = values[best % values.size()];
      }
  return labels;
}

template <typename T>
void ExpectCountMatchesReference(const std::vector<T>& labels, const Dimensions& d,
  const double spacing[3], double radius, int64_t background)
{
  const LabelImageView<T> view{ labels.data(), d, background };
  const std::vector<float> fast = ComputeLabelCount(view, spacing, radius);
  const std::vector<float> reference = ReferenceCount(labels, d, spacing, radius, background);
  ASSERT_EQ(fast.size(), reference.size());
  int64_t mismatches = 0, first = -1;
  for (size_t i = 0; i < fast.size(); ++i)
  {
    if (fast[i] != reference[i])
    {
      if (first < 0)
      {
        first = static_cast<int64_t>(i);
      }
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0) << "radius " << radius << " spacing " << spacing[0] << " "
                           << spacing[1] << " " << spacing[2] << ", first at voxel " << first
                           << ": fast " << (first >= 0 ? fast[first] : 0.f) << " reference "
                           << (first >= 0 ? reference[first] : 0.f);
}

vtkSmartPointer<vtkImageData> MakeImage(const Dimensions& d, const std::vector<unsigned short>& labels,
  const double spacing[3] = nullptr, const double origin[3] = nullptr)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(static_cast<int>(d[0]), static_cast<int>(d[1]), static_cast<int>(d[2]));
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
  array->SetNumberOfTuples(static_cast<vtkIdType>(labels.size()));
  std::copy(labels.begin(), labels.end(), array->GetPointer(0));
  image->GetPointData()->SetScalars(array);
  return image;
}

class EventCounter : public vtkCommand
{
public:
  static EventCounter* New() { return new EventCounter; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (event == vtkCommand::ErrorEvent)
    {
      ++this->Errors;
    }
    else if (event == vtkCommand::WarningEvent)
    {
      ++this->Warnings;
      this->Message = data ? static_cast<const char*>(data) : "";
    }
  }
  int Errors = 0;
  int Warnings = 0;
  std::string Message;
};

// A field whose smoothing is a 1-D problem along x (constant along y and z): the expected
// smoothed value, with the truncated, renormalised Gaussian, computed here in double.
std::vector<double> SmoothProfile(const std::vector<double>& f, double sigma)
{
  const int h = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  const int n = static_cast<int>(f.size());
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i)
  {
    double sum = 0, weight = 0;
    for (int k = -h; k <= h; ++k)
    {
      if (i + k >= 0 && i + k < n)
      {
        const double w = std::exp(-0.5 * k * k / (sigma * sigma));
        sum += w * f[i + k];
        weight += w;
      }
    }
    out[i] = sum / weight;
  }
  return out;
}
} // namespace

// ---- hand-built images with known answers ---------------------------------------------------

TEST(LabelCount, OneLabelEverywhereIsOne)
{
  const Dimensions d{ 9, 7, 6 };
  const std::vector<unsigned short> labels(9 * 7 * 6, 5);
  const double spacing[3] = { 1, 1, 1 };
  for (double radius : { 0.5, 1.0, 1.5, 3.0 })
  {
    const std::vector<float> count =
      ComputeLabelCount(LabelImageView<unsigned short>{ labels.data(), d, 1 }, spacing, radius);
    EXPECT_TRUE(std::all_of(count.begin(), count.end(), [](float v) { return v == 1.0f; }));
  }
  // All exterior, 0 and the background label mixed: one label (the exterior), doubled.
  std::vector<unsigned short> exterior(labels.size(), 1);
  for (size_t i = 0; i < exterior.size(); i += 3)
  {
    exterior[i] = 0;
  }
  const std::vector<float> count =
    ComputeLabelCount(LabelImageView<unsigned short>{ exterior.data(), d, 1 }, spacing, 1.5);
  EXPECT_TRUE(std::all_of(count.begin(), count.end(), [](float v) { return v == 2.0f; }));
}

TEST(LabelCount, PlanarInterfaceProfile)
{
  const Dimensions d{ 14, 5, 4 };
  std::vector<unsigned short> labels(14 * 5 * 4);
  for (size_t i = 0; i < labels.size(); ++i)
  {
    labels[i] = (i % 14) < 7 ? 2 : 3;
  }
  const double spacing[3] = { 1, 1, 1 };
  const LabelImageView<unsigned short> view{ labels.data(), d, 1 };
  // Radius r: the voxels within floor(r) of the interface (between x = 6 and 7) see 2 labels.
  const std::vector<std::pair<double, std::set<int>>> cases{ { 0.9, {} }, { 1.0, { 6, 7 } },
    { 1.5, { 6, 7 } }, { 2.5, { 5, 6, 7, 8 } }, { 3.2, { 4, 5, 6, 7, 8, 9 } } };
  for (const auto& c : cases)
  {
    const std::vector<float> count = ComputeLabelCount(view, spacing, c.first);
    for (int64_t i = 0; i < static_cast<int64_t>(count.size()); ++i)
    {
      const int x = static_cast<int>(i % 14);
      ASSERT_EQ(count[i], c.second.count(x) ? 2.0f : 1.0f) << "radius " << c.first << " x " << x;
    }
  }
}

TEST(LabelCount, FourCellJunction)
{
  // Quadrants around the vertical line between voxels 4|5 in x and in y.
  const Dimensions d{ 10, 10, 5 };
  std::vector<unsigned short> labels(10 * 10 * 5);
  for (int z = 0; z < 5; ++z)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x)
      {
        labels[x + 10 * (y + 10 * z)] = static_cast<unsigned short>(2 + (x >= 5) + 2 * (y >= 5));
      }
  const double spacing[3] = { 1, 1, 1 };
  const std::vector<float> count =
    ComputeLabelCount(LabelImageView<unsigned short>{ labels.data(), d, 1 }, spacing, 1.5);
  auto at = [&](int x, int y, int z) { return count[x + 10 * (y + 10 * z)]; };
  for (int z = 0; z < 5; ++z)
  {
    EXPECT_EQ(at(4, 4, z), 4.0f); // the diagonal neighbour (5, 5) is in the ball (sqrt 2 < 1.5)
    EXPECT_EQ(at(5, 5, z), 4.0f);
    EXPECT_EQ(at(4, 5, z), 4.0f);
    EXPECT_EQ(at(3, 4, z), 2.0f); // reaches y = 5, not x = 5
    EXPECT_EQ(at(4, 6, z), 2.0f);
    EXPECT_EQ(at(3, 3, z), 1.0f); // (4, 4) is its farthest reach
    EXPECT_EQ(at(8, 1, z), 1.0f);
  }
  // With Radius 1 the diagonal is out: (4, 4) sees itself, (5, 4) and (4, 5).
  const std::vector<float> small =
    ComputeLabelCount(LabelImageView<unsigned short>{ labels.data(), d, 1 }, spacing, 1.0);
  EXPECT_EQ(small[4 + 10 * (4 + 10 * 2)], 3.0f);
}

TEST(LabelCount, ExteriorDoubling)
{
  // A cell (label 2) in x >= 6; exterior below: label 0 for x < 3, background 1 for 3 <= x < 6.
  const Dimensions d{ 12, 4, 4 };
  std::vector<unsigned short> labels(12 * 4 * 4);
  for (size_t i = 0; i < labels.size(); ++i)
  {
    const int x = static_cast<int>(i % 12);
    labels[i] = x < 3 ? 0 : (x < 6 ? 1 : 2);
  }
  const double spacing[3] = { 1, 1, 1 };
  std::vector<float> count =
    ComputeLabelCount(LabelImageView<unsigned short>{ labels.data(), d, 1 }, spacing, 1.5);
  const float expected[12] = { 2, 2, 2, 2, 2, 4, 4, 1, 1, 1, 1, 1 };
  for (size_t i = 0; i < count.size(); ++i)
  {
    ASSERT_EQ(count[i], expected[i % 12]) << "x " << i % 12; // 0|1 is no interface: 2, not 4
  }
  // With BackgroundLabel 7, label 1 is a cell: the 0|1 interface is a surface (4), 1|2 an
  // interface between cells (2).
  count = ComputeLabelCount(LabelImageView<unsigned short>{ labels.data(), d, 7 }, spacing, 1.5);
  const float expected7[12] = { 2, 2, 4, 4, 1, 2, 2, 1, 1, 1, 1, 1 };
  for (size_t i = 0; i < count.size(); ++i)
  {
    ASSERT_EQ(count[i], expected7[i % 12]) << "x " << i % 12;
  }
}

// ---- brute force on random tissues: every label type, radius and spacing ------------------

TEST(LabelCount, MatchesBruteForceOnRandomTissues)
{
  const Dimensions d{ 23, 19, 15 };
  const double spacings[3][3] = { { 1, 1, 1 }, { 1, 1, 2 }, { 0.5, 0.7, 1.3 } };
  unsigned seed = 11;
  for (const auto& spacing : spacings)
  {
    for (double radius : { 0.5, 1.0, 1.5, 2.3, 3.7 })
    {
      ++seed;
      ExpectCountMatchesReference(
        VoronoiLabels<unsigned short>(d, 30, seed, { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 300, 65535 }), d,
        spacing, radius, 1);
      ExpectCountMatchesReference(VoronoiLabels<signed char>(d, 25, seed, { -5, 0, 1, 2, 3, 4, 127 }),
        d, spacing, radius, -5);
      ExpectCountMatchesReference(
        VoronoiLabels<long long>(d, 25, seed, { 0, 1, 2, -7, 1LL << 40, 3, 4, 5 }), d, spacing,
        radius, 1);
    }
  }
  ExpectCountMatchesReference(VoronoiLabels<unsigned char>(d, 20, 3, { 0, 1, 2, 3, 4, 5, 255 }), d,
    spacings[0], 1.5, 1);
  ExpectCountMatchesReference(VoronoiLabels<int>(d, 20, 4, { 0, 1, 2, 3, 4, -1 }), d, spacings[1], 1.5, -1);
  ExpectCountMatchesReference(
    VoronoiLabels<unsigned long long>(d, 20, 5, { 0, 1, 2, 3, ~0ull }), d, spacings[2], 1.5, 1);
}

// Tiny images, where the ball is wider than the image along some axes (every border case).
TEST(LabelCount, MatchesBruteForceOnTinyImages)
{
  const Dimensions shapes[] = { { 2, 2, 2 }, { 2, 3, 17 }, { 1, 5, 4 }, { 7, 1, 1 }, { 3, 3, 3 } };
  const double spacings[2][3] = { { 1, 1, 1 }, { 0.3, 1.0, 0.6 } };
  unsigned seed = 100;
  for (const Dimensions& d : shapes)
  {
    for (const auto& spacing : spacings)
    {
      for (double radius : { 0.3, 1.0, 1.5, 2.9, 6.0 })
      {
        ExpectCountMatchesReference(
          VoronoiLabels<short>(d, 6, ++seed, { 0, 1, 2, 3, 4, 5 }), d, spacing, radius, 1);
      }
    }
  }
}

TEST(LabelCount, MatchesBruteForceOnRealCrop)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  int dims[3];
  image->GetDimensions(dims);
  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  ASSERT_NE(array, nullptr);
  const Dimensions d{ dims[0], dims[1], dims[2] };
  const std::vector<unsigned short> labels(array->GetPointer(0), array->GetPointer(0) + d[0] * d[1] * d[2]);
  const double unit[3] = { 1, 1, 1 };
  ExpectCountMatchesReference(labels, d, unit, 1.5, 1);
  // A sub-block, anisotropic and with a larger ball.
  const Dimensions s{ 60, 50, 40 };
  std::vector<unsigned short> block(static_cast<size_t>(s[0] * s[1] * s[2]));
  for (int64_t z = 0; z < s[2]; ++z)
    for (int64_t y = 0; y < s[1]; ++y)
      for (int64_t x = 0; x < s[0]; ++x)
      {
        block[x + s[0] * (y + s[1] * z)] = labels[(x + 50) + d[0] * ((y + 60) + d[1] * (z + 40))];
      }
  const double anisotropic[3] = { 0.2, 0.2, 0.45 };
  ExpectCountMatchesReference(block, s, anisotropic, 2.2, 1);
  ExpectCountMatchesReference(block, s, unit, 3.0, 1);
}

// ---- smoothing and gradient -----------------------------------------------------------------

TEST(SeparableGaussian, MatchesDirectConvolution)
{
  const Dimensions d{ 11, 9, 8 };
  std::mt19937 random(7);
  std::uniform_real_distribution<float> u(0.0f, 8.0f);
  std::vector<float> values(11 * 9 * 8);
  for (float& v : values)
  {
    v = u(random);
  }
  const std::array<double, 3> sigma{ 1.5, 1.1, 0.7 };
  std::vector<float> smoothed = values;
  GaussianSmooth(smoothed.data(), d, sigma);
  // Direct 3-D sum with the separable weights, renormalised over the voxels inside the image.
  int h[3];
  for (int a = 0; a < 3; ++a)
  {
    h[a] = static_cast<int>(std::ceil(3.0 * sigma[a]));
  }
  double worst = 0.0;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
      {
        double sum = 0, weight = 0;
        for (int k = -h[2]; k <= h[2]; ++k)
          for (int j = -h[1]; j <= h[1]; ++j)
            for (int i = -h[0]; i <= h[0]; ++i)
            {
              if (x + i < 0 || x + i >= d[0] || y + j < 0 || y + j >= d[1] || z + k < 0 || z + k >= d[2])
              {
                continue;
              }
              const double w = std::exp(-0.5 * (i * i / (sigma[0] * sigma[0]) +
                                                  j * j / (sigma[1] * sigma[1]) + k * k / (sigma[2] * sigma[2])));
              sum += w * values[(x + i) + d[0] * ((y + j) + d[1] * (z + k))];
              weight += w;
            }
        worst = std::max(worst, std::abs(sum / weight - smoothed[x + d[0] * (y + d[1] * z)]));
      }
  EXPECT_LT(worst, 2e-5);
}

TEST(PhysicalGradient, ExactOnLinearField)
{
  const Dimensions d{ 7, 6, 5 };
  const double spacing[3] = { 0.5, 2.0, -1.5 };
  std::vector<float> f(7 * 6 * 5);
  for (int z = 0; z < 5; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 7; ++x)
      {
        // f = 3 X - 2 Y + 0.5 Z in physical coordinates X = x sx, ...
        f[x + 7 * (y + 6 * z)] = static_cast<float>(3 * x * 0.5 - 2 * y * 2.0 + 0.5 * z * -1.5);
      }
  std::vector<float> g(3 * f.size());
  ComputePhysicalGradient(f.data(), d, spacing, nullptr, g.data(), 0, 5);
  for (size_t i = 0; i < f.size(); ++i)
  {
    ASSERT_NEAR(g[3 * i + 0], 3.0f, 1e-5);
    ASSERT_NEAR(g[3 * i + 1], -2.0f, 1e-5);
    ASSERT_NEAR(g[3 * i + 2], 0.5f, 1e-5);
  }
  // A direction matrix rotating x onto y: world gradient = D^-T (gradient along the axes).
  const double rotation[9] = { 0, -1, 0, 1, 0, 0, 0, 0, 1 }; // its own inverse transpose
  ComputePhysicalGradient(f.data(), d, spacing, rotation, g.data(), 0, 5);
  EXPECT_NEAR(g[0], 2.0f, 1e-5);
  EXPECT_NEAR(g[1], 3.0f, 1e-5);
  EXPECT_NEAR(g[2], 0.5f, 1e-5);
}

// ---- the filter -------------------------------------------------------------------------------

TEST(LabelGradientFilter, PlanarInterfaceSmoothedProfileAndGradient)
{
  const Dimensions d{ 20, 9, 8 };
  std::vector<unsigned short> labels(20 * 9 * 8);
  for (size_t i = 0; i < labels.size(); ++i)
  {
    labels[i] = (i % 20) < 10 ? 4 : 9;
  }
  const double spacing[3] = { 0.5, 0.5, 0.5 };
  const double origin[3] = { -3, 2, 7 };
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(MakeImage(d, labels, spacing, origin));
  filter->Update();
  vtkImageData* out = filter->GetGradientOutput();
  ASSERT_EQ(out->GetNumberOfPoints(), 20 * 9 * 8);
  EXPECT_EQ(out->GetSpacing()[0], 0.5);
  EXPECT_EQ(out->GetOrigin()[2], 7.0);
  auto* field = vtkFloatArray::SafeDownCast(out->GetPointData()->GetArray("LabelGradient"));
  auto* vectors = vtkFloatArray::SafeDownCast(out->GetPointData()->GetArray("LabelGradientVector"));
  ASSERT_NE(field, nullptr);
  ASSERT_NE(vectors, nullptr);
  ASSERT_EQ(vectors->GetNumberOfComponents(), 3);
  // Raw profile 1 1 ... 2 2 ... 1 (x = 9, 10), smoothed with sigma 1.5 voxels.
  std::vector<double> raw(20, 1.0);
  raw[9] = raw[10] = 2.0;
  const std::vector<double> expected = SmoothProfile(raw, 1.5);
  for (vtkIdType i = 0; i < field->GetNumberOfTuples(); ++i)
  {
    const int x = static_cast<int>(i % 20);
    ASSERT_NEAR(field->GetValue(i), expected[x], 2e-5) << "x " << x;
    const double gx = (x == 0 || x == 19)
      ? (expected[x == 0 ? 1 : 19] - expected[x == 0 ? 0 : 18]) / 0.5
      : (expected[x + 1] - expected[x - 1]) / (2 * 0.5);
    ASSERT_NEAR(vectors->GetTypedComponent(i, 0), gx, 1e-4) << "x " << x;
    ASSERT_NEAR(vectors->GetTypedComponent(i, 1), 0.0, 1e-4);
    ASSERT_NEAR(vectors->GetTypedComponent(i, 2), 0.0, 1e-4);
  }
  // The peak sits on the interface, and the gradient points to it from both sides.
  EXPECT_GT(expected[9], expected[7]);
  EXPECT_GT(vectors->GetTypedComponent(5, 0), 0.0f);
  EXPECT_LT(vectors->GetTypedComponent(14, 0), 0.0f);
  EXPECT_EQ(filter->GetCornersOutput()->GetNumberOfPoints(), 0);
}

// The image volume of every cell, for the optimiser's volume constraint: field arrays on port 0,
// labels ascending, the exterior (BackgroundLabel and 0) left out, count x voxel volume.
TEST(LabelGradientFilter, WritesTheCellVolumes)
{
  const Dimensions d{ 300, 300, 2 }; // enough voxels to be counted in several blocks
  std::vector<unsigned short> labels(300 * 300 * 2);
  std::map<int, int64_t> counts;
  std::mt19937 rng(3);
  for (size_t i = 0; i < labels.size(); ++i)
  {
    // Runs of random length and label: 0, 1 (exterior), 5, 7, 12 or a large label.
    static const int values[6] = { 0, 1, 5, 7, 12, 65000 };
    static int current = 5, left = 0;
    if (left-- <= 0)
    {
      current = values[rng() % 6];
      left = static_cast<int>(rng() % 200);
    }
    labels[i] = static_cast<unsigned short>(current);
    ++counts[current];
  }
  const double spacing[3] = { 0.5, 0.25, 2.0 };
  const double origin[3] = { 0, 0, 0 };
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(MakeImage(d, labels, spacing, origin));
  filter->Update();
  vtkFieldData* fd = filter->GetGradientOutput()->GetFieldData();
  vtkDataArray* ids = fd->GetArray("CellVolumeLabels");
  vtkDataArray* volumes = fd->GetArray("CellVolumes");
  ASSERT_NE(ids, nullptr);
  ASSERT_NE(volumes, nullptr);
  EXPECT_EQ(ids->GetDataType(), VTK_TYPE_INT64);
  EXPECT_EQ(volumes->GetDataType(), VTK_DOUBLE);
  counts.erase(0);
  counts.erase(1);
  ASSERT_EQ(ids->GetNumberOfTuples(), static_cast<vtkIdType>(counts.size()));
  vtkIdType i = 0;
  for (const auto& kv : counts)
  {
    EXPECT_EQ(ids->GetTuple1(i), kv.first);
    EXPECT_EQ(volumes->GetTuple1(i), kv.second * 0.25);
    ++i;
  }
}

TEST(LabelGradientFilter, SingleLabelGivesConstantFieldAndAWarning)
{
  const Dimensions d{ 8, 8, 8 };
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(MakeImage(d, std::vector<unsigned short>(512, 17)));
  vtkNew<EventCounter> events;
  filter->AddObserver(vtkCommand::WarningEvent, events);
  filter->AddObserver(vtkCommand::ErrorEvent, events);
  filter->Update();
  EXPECT_EQ(events->Errors, 0);
  EXPECT_EQ(events->Warnings, 1);
  EXPECT_NE(events->Message.find("single label"), std::string::npos) << events->Message;
  auto* field = vtkFloatArray::SafeDownCast(
    filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"));
  auto* vectors = vtkFloatArray::SafeDownCast(
    filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradientVector"));
  ASSERT_NE(field, nullptr);
  for (vtkIdType i = 0; i < 512; ++i)
  {
    ASSERT_NEAR(field->GetValue(i), 1.0f, 1e-6);
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_NEAR(vectors->GetTypedComponent(i, c), 0.0f, 1e-5);
    }
  }
  EXPECT_EQ(filter->GetCornersOutput()->GetNumberOfPoints(), 0);
}

// The filter = count, then smoothing, then gradient (same kernels, sequential), bit for bit, and
// the same with 1 and 2 threads.
TEST(LabelGradientFilter, MatchesKernelsAndIsThreadIndependent)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  int dims[3];
  image->GetDimensions(dims);
  const Dimensions d{ dims[0], dims[1], dims[2] };
  const int64_t n = d[0] * d[1] * d[2];
  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  ASSERT_NE(array, nullptr);

  const double spacing[3] = { 1, 1, 1 };
  const LabelImageView<unsigned short> view{ array->GetPointer(0), d, 1 };
  std::vector<float> expected = ComputeLabelCount(view, spacing, 1.5);
  GaussianSmooth(expected.data(), d, { 1.5, 1.5, 1.5 });
  std::vector<float> expectedGradient(3 * n);
  ComputePhysicalGradient(expected.data(), d, spacing, nullptr, expectedGradient.data(), 0, d[2]);

  std::vector<float> fields[2], gradients[2];
  std::vector<double> corners[2];
  for (int threads = 1; threads <= 2; ++threads)
  {
    vtkSMPTools::LocalScope(vtkSMPTools::Config{ threads, "STDThread", false }, [&] {
      EXPECT_EQ(vtkSMPTools::GetEstimatedNumberOfThreads(), threads);
      vtkNew<LabelGradientFilter> filter;
      filter->SetInputData(image);
      filter->Update();
      auto* f = vtkFloatArray::SafeDownCast(
        filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"));
      auto* g = vtkFloatArray::SafeDownCast(
        filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradientVector"));
      ASSERT_NE(f, nullptr);
      fields[threads - 1].assign(f->GetPointer(0), f->GetPointer(0) + n);
      gradients[threads - 1].assign(g->GetPointer(0), g->GetPointer(0) + 3 * n);
      vtkPolyData* c = filter->GetCornersOutput();
      for (vtkIdType i = 0; i < c->GetNumberOfPoints(); ++i)
      {
        double p[3];
        c->GetPoint(i, p);
        corners[threads - 1].insert(corners[threads - 1].end(), p, p + 3);
      }
    });
  }
  ASSERT_EQ(fields[0].size(), static_cast<size_t>(n));
  EXPECT_EQ(0, std::memcmp(fields[0].data(), expected.data(), n * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(gradients[0].data(), expectedGradient.data(), 3 * n * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(fields[0].data(), fields[1].data(), n * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(gradients[0].data(), gradients[1].data(), 3 * n * sizeof(float)));
  EXPECT_EQ(corners[0], corners[1]);
  EXPECT_FALSE(corners[0].empty());
}

// Without LabelGradientVector the field is the same, bit for bit; the ranges the filter caches
// in its arrays are those VTK would compute.
TEST(LabelGradientFilter, VectorsCanBeLeftOutAndRangesAreCached)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  vtkNew<LabelGradientFilter> full;
  full->SetInputData(image);
  full->Update();
  vtkNew<LabelGradientFilter> fieldOnly;
  fieldOnly->SetInputData(image);
  fieldOnly->ComputeGradientVectorsOff();
  fieldOnly->Update();
  vtkPointData* a = full->GetGradientOutput()->GetPointData();
  vtkPointData* b = fieldOnly->GetGradientOutput()->GetPointData();
  auto* f = vtkFloatArray::SafeDownCast(a->GetArray("LabelGradient"));
  auto* g = vtkFloatArray::SafeDownCast(a->GetArray("LabelGradientVector"));
  auto* f2 = vtkFloatArray::SafeDownCast(b->GetArray("LabelGradient"));
  ASSERT_NE(f, nullptr);
  ASSERT_NE(g, nullptr);
  ASSERT_NE(f2, nullptr);
  EXPECT_EQ(b->GetArray("LabelGradientVector"), nullptr);
  EXPECT_EQ(b->GetVectors(), nullptr);
  const vtkIdType n = f->GetNumberOfValues();
  ASSERT_EQ(f2->GetNumberOfValues(), n);
  EXPECT_EQ(0, std::memcmp(f->GetPointer(0), f2->GetPointer(0), n * sizeof(float)));
  EXPECT_EQ(full->GetGradientOutput()->GetFieldData()->GetArray("CellVolumes")->GetNumberOfTuples(),
    fieldOnly->GetGradientOutput()->GetFieldData()->GetArray("CellVolumes")->GetNumberOfTuples());

  ASSERT_TRUE(f->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
  ASSERT_TRUE(g->GetInformation()->Has(vtkDataArray::L2_NORM_RANGE()));
  for (vtkFloatArray* cached : { f, g })
  {
    vtkNew<vtkFloatArray> plain; // the same values without a cache: VTK computes the ranges
    plain->SetNumberOfComponents(cached->GetNumberOfComponents());
    plain->SetArray(cached->GetPointer(0), cached->GetNumberOfValues(), 1);
    const int comps = cached->GetNumberOfComponents();
    for (int c = (comps > 1 ? -1 : 0); c < comps; ++c)
    {
      double r[2], expected[2];
      cached->GetRange(r, c);
      plain->GetRange(expected, c);
      EXPECT_EQ(r[0], expected[0]) << cached->GetName() << " component " << c;
      EXPECT_EQ(r[1], expected[1]) << cached->GetName() << " component " << c;
      cached->GetFiniteRange(r, c);
      EXPECT_EQ(r[0], expected[0]) << cached->GetName() << " component " << c;
      EXPECT_EQ(r[1], expected[1]) << cached->GetName() << " component " << c;
    }
  }
}

TEST(LabelGradientFilter, ReportsProgressAndHonoursAbort)
{
  const Dimensions d{ 40, 40, 40 };
  const std::vector<unsigned short> labels = VoronoiLabels<unsigned short>(d, 40, 3, { 1, 2, 3, 4, 5, 6, 7 });
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(MakeImage(d, labels));
  std::vector<double> progress;
  vtkNew<vtkCallbackCommand> record;
  struct Context
  {
    std::vector<double>* Progress;
    LabelGradientFilter* Filter;
    bool Abort;
  } context{ &progress, filter, false };
  record->SetClientData(&context);
  record->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
    auto* c = static_cast<Context*>(client);
    c->Progress->push_back(*static_cast<double*>(call));
    if (c->Abort && *static_cast<double*>(call) > 0.3)
    {
      c->Filter->AbortExecuteOn();
    }
  });
  filter->AddObserver(vtkCommand::ProgressEvent, record);
  filter->Update();
  ASSERT_GE(progress.size(), 10u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
  EXPECT_EQ(filter->GetGradientOutput()->GetNumberOfPoints(), 40 * 40 * 40);

  // Abort part-way: the filter stops early and leaves empty outputs, without error.
  progress.clear();
  context.Abort = true;
  filter->Modified();
  vtkNew<EventCounter> events;
  filter->AddObserver(vtkCommand::ErrorEvent, events);
  filter->Update();
  EXPECT_EQ(events->Errors, 0);
  ASSERT_FALSE(progress.empty());
  // The executive still reports 1 at the end; the filter itself stopped after the block where
  // the abort came.
  EXPECT_EQ(std::count_if(progress.begin(), progress.end(), [](double p) { return p > 0.6 && p < 1.0; }), 0);
  EXPECT_EQ(filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"), nullptr);
  filter->AbortExecuteOff();
}

// Anisotropic voxels: the ball and the Gaussian are physical. With spacing (1, 1, 2) and Radius
// 2.5, the ball reaches 1 slice along z and the Gaussian has sigma 1.25 slices.
TEST(LabelGradientFilter, AnisotropicSpacingIsPhysical)
{
  const Dimensions d{ 6, 5, 16 };
  std::vector<unsigned short> labels(6 * 5 * 16);
  for (size_t i = 0; i < labels.size(); ++i)
  {
    labels[i] = (i / 30) < 8 ? 2 : 5;
  }
  const double spacing[3] = { 1, 1, 2 };
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(MakeImage(d, labels, spacing));
  filter->SetRadius(2.5);
  filter->Update();
  auto* field = vtkFloatArray::SafeDownCast(
    filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"));
  auto* vectors = vtkFloatArray::SafeDownCast(
    filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradientVector"));
  ASSERT_NE(field, nullptr);
  std::vector<double> raw(16, 1.0);
  raw[7] = raw[8] = 2.0;
  const std::vector<double> expected = SmoothProfile(raw, 1.25);
  for (vtkIdType i = 0; i < field->GetNumberOfTuples(); ++i)
  {
    const int z = static_cast<int>(i / 30);
    ASSERT_NEAR(field->GetValue(i), expected[z], 2e-5) << "z " << z;
    if (z > 0 && z < 15)
    {
      ASSERT_NEAR(vectors->GetTypedComponent(i, 2), (expected[z + 1] - expected[z - 1]) / 4.0, 1e-4);
    }
    ASSERT_NEAR(vectors->GetTypedComponent(i, 0), 0.0, 1e-5);
  }
}

// A direction matrix (the grid rotated by 90 degrees about z): corners are placed in world
// coordinates and gradient vectors turned with the grid.
TEST(LabelGradientFilter, DirectionMatrixIsHonoured)
{
  const Dimensions d{ 10, 10, 6 };
  std::vector<unsigned short> labels(10 * 10 * 6);
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x)
      {
        labels[x + 10 * (y + 10 * z)] = static_cast<unsigned short>(2 + (x >= 5) + 2 * (y >= 3));
      }
  const double origin[3] = { 1, 2, 3 };
  vtkSmartPointer<vtkImageData> plain = MakeImage(d, labels, nullptr, origin);
  vtkSmartPointer<vtkImageData> turned = MakeImage(d, labels, nullptr, origin);
  turned->SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1);
  vtkNew<LabelGradientFilter> a, b;
  a->SetInputData(plain);
  a->Update();
  b->SetInputData(turned);
  b->Update();
  ASSERT_EQ(b->GetCornersOutput()->GetNumberOfPoints(), 1);
  double p[3];
  b->GetCornersOutput()->GetPoint(0, p);
  // index (4.5, 2.5, 2.5) -> origin + D index = (1 - 2.5, 2 + 4.5, 3 + 2.5)
  EXPECT_DOUBLE_EQ(p[0], -1.5);
  EXPECT_DOUBLE_EQ(p[1], 6.5);
  EXPECT_DOUBLE_EQ(p[2], 5.5);
  auto* ga = vtkFloatArray::SafeDownCast(a->GetGradientOutput()->GetPointData()->GetArray("LabelGradientVector"));
  auto* gb = vtkFloatArray::SafeDownCast(b->GetGradientOutput()->GetPointData()->GetArray("LabelGradientVector"));
  ASSERT_NE(gb, nullptr);
  for (vtkIdType i = 0; i < ga->GetNumberOfTuples(); ++i)
  {
    ASSERT_NEAR(gb->GetTypedComponent(i, 0), -ga->GetTypedComponent(i, 1), 1e-6);
    ASSERT_NEAR(gb->GetTypedComponent(i, 1), ga->GetTypedComponent(i, 0), 1e-6);
    ASSERT_NEAR(gb->GetTypedComponent(i, 2), ga->GetTypedComponent(i, 2), 1e-6);
  }
  EXPECT_EQ(b->GetGradientOutput()->GetDirectionMatrix()->GetElement(0, 1), -1.0);
}
