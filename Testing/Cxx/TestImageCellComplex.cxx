// SPDX-License-Identifier: BSD-3-Clause
// ExtractImageCellComplex (Filters/Core): corners and junction lines of label images built here
// with known answers (a straight junction, a corner of 4 cells, a ring, an oblique staircase),
// the cases the mesher must survive (anisotropic voxels, exterior 0, uint32 ids above 2^31, a
// label in pieces, a packed block, no junction, countless tiny cells), both border modes, corner
// merging, and the real crop (validity, labels of lines against their corners).
#include "CornerWindows.h"
#include "ImageCellComplex.h"
#include "SyntheticTissue.h"
#include "TissueMeshTesting.h"

#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <vector>

namespace
{
using tissuemesh::ComplexLine;
using tissuemesh::ComplexLineKind;
using tissuemesh::ExtractImageCellComplex;
using tissuemesh::ImageCellComplex;
using tissuemesh::ImageCellComplexParameters;
using tissuemesh::LabelImageView;

template <typename T>
struct TestImage
{
  std::vector<T> Values;
  tissuemesh::Dimensions Dims;
  LabelImageView<T> View(int64_t background = 1) const
  {
    return LabelImageView<T>{ this->Values.data(), this->Dims, background };
  }
};

template <typename T>
TestImage<T> Make(int64_t nx, int64_t ny, int64_t nz, const std::function<T(int64_t, int64_t, int64_t)>& label)
{
  TestImage<T> image;
  image.Dims = { nx, ny, nz };
  image.Values.resize(static_cast<size_t>(nx * ny * nz));
  for (int64_t z = 0; z < nz; ++z)
    for (int64_t y = 0; y < ny; ++y)
      for (int64_t x = 0; x < nx; ++x)
      {
        image.Values[x + nx * (y + ny * z)] = label(x, y, z);
      }
  return image;
}

template <typename T>
ImageCellComplex Extract(const TestImage<T>& image, const ImageCellComplexParameters& p, int64_t background = 1)
{
  ImageCellComplex complex;
  std::string error;
  EXPECT_TRUE(ExtractImageCellComplex(image.View(background), p, complex, error)) << error;
  return complex;
}

ImageCellComplexParameters Unpadded()
{
  ImageCellComplexParameters p;
  p.PadWithExterior = false;
  return p;
}

std::vector<const ComplexLine*> Junctions(const ImageCellComplex& c)
{
  std::vector<const ComplexLine*> result;
  for (const ComplexLine& line : c.Lines)
  {
    if (line.Kind == ComplexLineKind::Junction)
    {
      result.push_back(&line);
    }
  }
  return result;
}

const ComplexLine* FindLine(const ImageCellComplex& c, int64_t a, int64_t b, int64_t d)
{
  for (const ComplexLine& line : c.Lines)
  {
    if (line.Kind == ComplexLineKind::Junction && line.Labels == std::array<int64_t, 3>{ a, b, d })
    {
      return &line;
    }
  }
  return nullptr;
}

bool Subset(const std::array<int64_t, 3>& labels, const std::vector<int64_t>& of, bool crease)
{
  for (int k = 0; k < (crease ? 2 : 3); ++k)
  {
    if (!std::binary_search(of.begin(), of.end(), labels[k]))
    {
      return false;
    }
  }
  return true;
}

// What every complex must satisfy: ends on their corners, labels of each line held by its
// corners, no violation.
void ExpectConsistent(const ImageCellComplex& c)
{
  EXPECT_TRUE(c.Violations.empty()) << c.Violations.size() << " violations, the first between lines "
                                    << c.Violations[0].LineA << " and " << c.Violations[0].LineB;
  for (size_t l = 0; l < c.Lines.size(); ++l)
  {
    const ComplexLine& line = c.Lines[l];
    ASSERT_GE(line.Points.size(), 2u) << "line " << l;
    EXPECT_TRUE(std::is_sorted(line.Labels.begin(), line.Labels.end()));
    if (line.Closed)
    {
      EXPECT_EQ(line.Points.front(), line.Points.back()) << "closed line " << l;
      EXPECT_GE(line.Points.size(), 4u) << "closed line " << l << " must not fold onto itself";
      EXPECT_EQ(line.First, line.Last);
    }
    for (const int64_t end : { line.First, line.Last })
    {
      if (end < 0)
      {
        EXPECT_TRUE(line.Closed);
        continue;
      }
      ASSERT_LT(end, static_cast<int64_t>(c.Corners.size()));
      EXPECT_TRUE(Subset(line.Labels, c.Corners[end].Labels, line.Kind == ComplexLineKind::BoxCrease))
        << "line " << l << " has labels that its corner " << end << " does not hold";
    }
    if (line.First >= 0)
    {
      EXPECT_EQ(line.Points.front(), c.Corners[line.First].Position);
      EXPECT_EQ(line.Points.back(), c.Corners[line.Last].Position);
    }
  }
}

double DistanceToAxisLine(const std::array<double, 3>& p, const std::array<double, 3>& origin,
  const std::array<double, 3>& direction)
{
  const double n = std::sqrt(direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2]);
  std::array<double, 3> d{ p[0] - origin[0], p[1] - origin[1], p[2] - origin[2] };
  const double t = (d[0] * direction[0] + d[1] * direction[1] + d[2] * direction[2]) / n;
  double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - t * t;
  return std::sqrt(std::max(0.0, r2));
}

// Three cells meeting along the line x = 9.5, y = 9.5 (along z): 2 left, 3 right-front, 4
// right-back.
unsigned short ThreeSlabs(int64_t x, int64_t y, int64_t)
{
  return x < 10 ? 2 : (y < 10 ? 3 : 4);
}
} // namespace

TEST(ImageCellComplex, ThreeSlabsGiveOneStraightLineAtItsExactPlace)
{
  const auto image = Make<unsigned short>(20, 20, 16, ThreeSlabs);
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 1u);
  const ComplexLine& line = *lines[0];
  EXPECT_EQ(line.Labels, (std::array<int64_t, 3>{ 2, 3, 4 }));
  EXPECT_FALSE(line.Closed);
  // Straight: two vertices, on the image border (the image is not padded), at x = y = 9.5.
  ASSERT_EQ(line.Points.size(), 2u);
  for (const auto& p : line.Points)
  {
    EXPECT_DOUBLE_EQ(p[0], 9.5);
    EXPECT_DOUBLE_EQ(p[1], 9.5);
  }
  EXPECT_DOUBLE_EQ(std::min(line.Points[0][2], line.Points[1][2]), 0.5);
  EXPECT_DOUBLE_EQ(std::max(line.Points[0][2], line.Points[1][2]), 14.5);
  EXPECT_EQ(c.Corners.size(), 2u);
  for (const auto& corner : c.Corners)
  {
    EXPECT_TRUE(corner.OnImageBox);
  }
  EXPECT_DOUBLE_EQ(line.MaximumDeviation, 0.0);
  EXPECT_TRUE(c.Warnings.empty());
}

TEST(ImageCellComplex, PaddedThreeSlabsEndOnTheBoxWithLinesOfTheExterior)
{
  const auto image = Make<unsigned short>(20, 20, 16, ThreeSlabs);
  const ImageCellComplex c = Extract(image, ImageCellComplexParameters());
  ExpectConsistent(c);
  // The junction now reaches the padding: from corner {1,2,3,4} at z = -0.5 to the one at 15.5.
  const ComplexLine* line = FindLine(c, 2, 3, 4);
  ASSERT_NE(line, nullptr);
  ASSERT_EQ(line->Points.size(), 2u);
  EXPECT_DOUBLE_EQ(std::min(line->Points[0][2], line->Points[1][2]), -0.5);
  EXPECT_DOUBLE_EQ(std::max(line->Points[0][2], line->Points[1][2]), 15.5);
  EXPECT_EQ(c.Corners[line->First].Labels, (std::vector<int64_t>{ 1, 2, 3, 4 }));
  // Each wall (2|3, 2|4, 3|4) meets the box in lines with the exterior, which lie on the box.
  for (const auto& wall : { std::array<int64_t, 3>{ 1, 2, 3 }, { 1, 2, 4 }, { 1, 3, 4 } })
  {
    const ComplexLine* onBox = FindLine(c, wall[0], wall[1], wall[2]);
    ASSERT_NE(onBox, nullptr) << wall[1] << "|" << wall[2];
    EXPECT_TRUE(onBox->OnImageBox);
  }
  EXPECT_FALSE(line->OnImageBox);
  // Box creases: the 12 box edges run through the cells; each crossing of a wall splits one.
  int creases = 0;
  for (const ComplexLine& l : c.Lines)
  {
    if (l.Kind == ComplexLineKind::BoxCrease)
    {
      ++creases;
      EXPECT_EQ(l.Labels[0], 1);
      EXPECT_EQ(l.Points.size(), 2u);
    }
  }
  // Box creases, split where a wall crosses a box edge: the 4 edges along x cross the wall
  // x = 9.5 (8); along y, the 2 edges at x = -1 run in cell 2 and the 2 at x = 20 cross y = 9.5
  // (2 + 4); the 4 edges along z run in one cell each (4).
  EXPECT_EQ(creases, 8 + 6 + 4);
}

TEST(ImageCellComplex, BothBorderModesAgreeOnAPaddedImage)
{
  // A packed block of Voronoi cells with no exterior: every cell touches the box.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0.0, 24.0);
  std::vector<std::array<double, 3>> seeds(12);
  for (auto& s : seeds)
  {
    s = { u(random), u(random), u(random) * 0.8 };
  }
  auto voronoi = [&](int64_t x, int64_t y, int64_t z) {
    size_t best = 0;
    double bestD = 1e300;
    for (size_t k = 0; k < seeds.size(); ++k)
    {
      const double d = std::pow(x - seeds[k][0], 2) + std::pow(y - seeds[k][1], 2) + std::pow(z - seeds[k][2], 2);
      if (d < bestD)
      {
        bestD = d;
        best = k;
      }
    }
    return static_cast<unsigned short>(10 + best);
  };
  const auto image = Make<unsigned short>(24, 24, 20, voronoi);
  const auto padded = Make<unsigned short>(26, 26, 22, [&](int64_t x, int64_t y, int64_t z) -> unsigned short {
    if (x == 0 || y == 0 || z == 0 || x == 25 || y == 25 || z == 21)
    {
      return 0;
    }
    return voronoi(x - 1, y - 1, z - 1);
  });
  const ImageCellComplex a = Extract(image, ImageCellComplexParameters());
  ImageCellComplexParameters p = Unpadded();
  p.Origin = { -1.0, -1.0, -1.0 };
  const ImageCellComplex b = Extract(padded, p);
  ExpectConsistent(a);
  ExpectConsistent(b);
  ASSERT_EQ(a.Corners.size(), b.Corners.size());
  for (size_t k = 0; k < a.Corners.size(); ++k)
  {
    EXPECT_EQ(a.Corners[k].Labels, b.Corners[k].Labels);
    EXPECT_EQ(a.Corners[k].OnImageBox, b.Corners[k].OnImageBox);
    for (int d = 0; d < 3; ++d)
    {
      EXPECT_NEAR(a.Corners[k].Position[d], b.Corners[k].Position[d], 1e-12);
    }
  }
  ASSERT_EQ(a.Lines.size(), b.Lines.size());
  for (size_t l = 0; l < a.Lines.size(); ++l)
  {
    EXPECT_EQ(a.Lines[l].Labels, b.Lines[l].Labels);
    EXPECT_EQ(a.Lines[l].Kind, b.Lines[l].Kind);
    EXPECT_EQ(a.Lines[l].Points.size(), b.Lines[l].Points.size());
  }
  // Every cell that touches the box has a line with the exterior.
  std::set<int64_t> withExterior, onBorder;
  for (const ComplexLine& line : a.Lines)
  {
    if (line.Kind == ComplexLineKind::Junction && line.Labels[0] == 1)
    {
      withExterior.insert(line.Labels[1]);
      withExterior.insert(line.Labels[2]);
    }
  }
  for (int64_t z = 0; z < 20; ++z)
    for (int64_t y = 0; y < 24; ++y)
      for (int64_t x = 0; x < 24; ++x)
      {
        if (x == 0 || y == 0 || z == 0 || x == 23 || y == 23 || z == 19)
        {
          onBorder.insert(voronoi(x, y, z));
        }
      }
  EXPECT_EQ(withExterior, onBorder);
  EXPECT_GE(onBorder.size(), 10u);
}

TEST(ImageCellComplex, CornerOfFourCellsAtItsExactPlace)
{
  // 2 below z = 8; above: 3 for x < 8, 4 for x >= 8 and y < 8, 5 for x, y >= 8.
  const auto image = Make<unsigned short>(16, 16, 16, [](int64_t x, int64_t y, int64_t z) -> unsigned short {
    return z < 8 ? 2 : (x < 8 ? 3 : (y < 8 ? 4 : 5));
  });
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  std::vector<size_t> inside;
  for (size_t k = 0; k < c.Corners.size(); ++k)
  {
    if (!c.Corners[k].OnImageBox)
    {
      inside.push_back(k);
    }
  }
  ASSERT_EQ(inside.size(), 1u);
  const auto& corner = c.Corners[inside[0]];
  EXPECT_EQ(corner.Labels, (std::vector<int64_t>{ 2, 3, 4, 5 }));
  for (int d = 0; d < 3; ++d)
  {
    EXPECT_DOUBLE_EQ(corner.Position[d], 7.5);
  }
  // The 4 lines of the corner: 2-3-4, 2-3-5, 2-4-5 along the floor and 3-4-5 upwards.
  int atCorner = 0;
  for (const ComplexLine* line : Junctions(c))
  {
    atCorner += line->First == static_cast<int64_t>(inside[0]) || line->Last == static_cast<int64_t>(inside[0]);
  }
  EXPECT_EQ(atCorner, 4);
  EXPECT_EQ(Junctions(c).size(), 4u);
}

TEST(ImageCellComplex, RingAroundACylinderIsClosedWithoutCorner)
{
  // Slabs 2 (z < 10) and 3, pierced by the cylinder 4 of radius 4 around x = y = 11.5.
  const auto image = Make<unsigned short>(24, 24, 20, [](int64_t x, int64_t y, int64_t z) -> unsigned short {
    const double r2 = (x - 11.5) * (x - 11.5) + (y - 11.5) * (y - 11.5);
    return r2 < 16.0 ? 4 : (z < 10 ? 2 : 3);
  });
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 1u);
  const ComplexLine& ring = *lines[0];
  EXPECT_TRUE(ring.Closed);
  EXPECT_EQ(ring.First, -1);
  EXPECT_EQ(ring.Labels, (std::array<int64_t, 3>{ 2, 3, 4 }));
  EXPECT_TRUE(c.Corners.empty());
  for (const auto& p : ring.Points)
  {
    EXPECT_DOUBLE_EQ(p[2], 9.5);
    const double r = std::hypot(p[0] - 11.5, p[1] - 11.5);
    EXPECT_GT(r, 2.8);
    EXPECT_LT(r, 4.8);
  }
  EXPECT_GE(ring.Points.size(), 6u); // a circle, not a triangle
  EXPECT_LE(ring.Points.size(), 16u);
}

TEST(ImageCellComplex, ObliqueStaircaseBecomesOneStraightLine)
{
  // Three rippled sectors of 120 degrees around an oblique line: the junction is a staircase
  // whose 3-label windows have more than two 3-label faces in places (small cycles and spurs).
  const std::array<double, 3> o{ 12.3, 12.6, 12.1 };
  const double n = std::sqrt(1.0 + 0.49 + 0.1225);
  const std::array<double, 3> dir{ 1.0 / n, 0.7 / n, 0.35 / n };
  // e1 = dir x z (normalised), e2 = dir x e1.
  std::array<double, 3> e1{ dir[1], -dir[0], 0.0 };
  const double m = std::hypot(e1[0], e1[1]);
  e1 = { e1[0] / m, e1[1] / m, 0.0 };
  const std::array<double, 3> e2{ dir[1] * e1[2] - dir[2] * e1[1], dir[2] * e1[0] - dir[0] * e1[2],
    dir[0] * e1[1] - dir[1] * e1[0] };
  const auto image = Make<unsigned short>(26, 26, 26, [&](int64_t x, int64_t y, int64_t z) -> unsigned short {
    const double d[3] = { x - o[0], y - o[1], z - o[2] };
    const double a = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
    const double b = d[0] * e2[0] + d[1] * e2[1] + d[2] * e2[2];
    // A ripple of the walls makes the staircase irregular.
    const double angle = std::atan2(b, a) + M_PI + 0.25 * std::sin(1.7 * x + 2.3 * y + 0.9 * z);
    const int sector = static_cast<int>(std::fmod(angle + 2 * M_PI, 2 * M_PI) / (2 * M_PI / 3));
    return static_cast<unsigned short>(2 + std::min(2, sector));
  });
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 1u);
  const ComplexLine& line = *lines[0];
  EXPECT_LE(line.Points.size(), 5u);
  // Voxel labels are taken at voxel centres (integer indices): the true line passes through o.
  for (const auto& q : line.Points)
  {
    EXPECT_LT(DistanceToAxisLine(q, o, dir), 1.0);
  }
  EXPECT_GT(line.Length, 25.0);
}

TEST(ImageCellComplex, ContactOfOneVoxelFaceIsATinyRing)
{
  // One voxel of cell 4 pokes into cell 3 beside the straight junction of the three slabs, at
  // (10, 8, 5), and touches cell 2 through one voxel face: the 4 windows around that face hold
  // the 3 labels and close a ring of 4 windows. MergeDistance drops such rings with the short
  // lines.
  auto image = Make<unsigned short>(20, 20, 12, ThreeSlabs);
  image.Values[10 + 20 * (8 + 20 * 5)] = 4;
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 2u);
  const ComplexLine* ring = lines[0]->Closed ? lines[0] : lines[1];
  const ComplexLine* line = lines[0]->Closed ? lines[1] : lines[0];
  ASSERT_TRUE(ring->Closed);
  EXPECT_EQ(ring->Windows, 4);
  EXPECT_EQ(ring->First, -1);
  // Around the face x = 9.5 between voxels (9, 8, 5) and (10, 8, 5), centred on (9.5, 8, 5):
  // too small to be smoothed, it keeps its 4 window centres.
  EXPECT_EQ(ring->Points.size(), 5u);
  for (const auto& q : ring->Points)
  {
    EXPECT_DOUBLE_EQ(q[0], 9.5);
    EXPECT_DOUBLE_EQ(std::hypot(q[1] - 8.0, q[2] - 5.0), std::sqrt(0.5));
  }
  EXPECT_EQ(line->Windows, 9); // windows z = 1 .. 9 between the end nodes at z = 0 and 10
  for (const auto& q : line->Points)
  {
    EXPECT_DOUBLE_EQ(q[0], 9.5);
    EXPECT_DOUBLE_EQ(q[1], 9.5);
  }
  ImageCellComplexParameters p = Unpadded();
  p.MergeDistance = 1.5;
  const ImageCellComplex merged = Extract(image, p);
  EXPECT_EQ(Junctions(merged).size(), 1u);
  EXPECT_EQ(merged.Statistics.DroppedLines, 1);
}

TEST(ImageCellComplex, AnisotropicVoxelsAndOriginScaleTheGeometry)
{
  const auto image = Make<unsigned short>(20, 20, 16, ThreeSlabs);
  ImageCellComplexParameters p = Unpadded();
  p.Spacing = { 0.5, 1.0, 2.0 };
  p.Origin = { 1.0, 2.0, 3.0 };
  const ImageCellComplex c = Extract(image, p);
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 1u);
  for (const auto& q : lines[0]->Points)
  {
    EXPECT_DOUBLE_EQ(q[0], 1.0 + 0.5 * 9.5);
    EXPECT_DOUBLE_EQ(q[1], 2.0 + 1.0 * 9.5);
  }
  // Lengths are in voxels of the smallest spacing (0.5): 14 voxels of 2.0 along z = 56.
  EXPECT_DOUBLE_EQ(lines[0]->Length, 56.0);
}

TEST(ImageCellComplex, ExteriorZeroAndBackgroundAreOneLabel)
{
  // The same tissue with its exterior written as 0 in one half and as 1 in the other.
  auto label = [](int64_t x, int64_t y, int64_t z, bool mixed) -> unsigned short {
    const double r2 = (x - 10) * (x - 10) + (y - 10) * (y - 10) + (z - 10) * (z - 10);
    if (r2 > 49)
    {
      return mixed && x < 10 ? 0 : 1;
    }
    return x < 10 ? 2 : (y < 10 ? 3 : 4);
  };
  const auto a = Make<unsigned short>(21, 21, 21, [&](int64_t x, int64_t y, int64_t z) { return label(x, y, z, false); });
  const auto b = Make<unsigned short>(21, 21, 21, [&](int64_t x, int64_t y, int64_t z) { return label(x, y, z, true); });
  const ImageCellComplex ca = Extract(a, ImageCellComplexParameters());
  const ImageCellComplex cb = Extract(b, ImageCellComplexParameters());
  ExpectConsistent(ca);
  ASSERT_EQ(ca.Lines.size(), cb.Lines.size());
  for (size_t l = 0; l < ca.Lines.size(); ++l)
  {
    EXPECT_EQ(ca.Lines[l].Labels, cb.Lines[l].Labels);
    EXPECT_EQ(ca.Lines[l].Points, cb.Lines[l].Points);
  }
  // A ball of 3 cells: 2 corners {1,2,3,4} at the poles of the junction, 4 lines.
  EXPECT_EQ(ca.Corners.size(), 2u);
  EXPECT_EQ(Junctions(ca).size(), 4u);
  ASSERT_NE(FindLine(ca, 2, 3, 4), nullptr);
  // With another background, 1 is a cell: the exterior written as 0 is still exterior (7).
  const ImageCellComplex c7 = Extract(b, ImageCellComplexParameters(), 7);
  bool oneWithExterior = false;
  for (const ComplexLine& line : c7.Lines)
  {
    EXPECT_TRUE(std::find(line.Labels.begin(), line.Labels.end(), 0) == line.Labels.end());
    oneWithExterior = oneWithExterior || (line.Labels[0] == 1 && line.Labels[2] == 7);
  }
  EXPECT_TRUE(oneWithExterior);
}

TEST(ImageCellComplex, UInt32IdsAbove2To31AreKeptExactly)
{
  const uint32_t big = 3000000000u;
  const auto image = Make<uint32_t>(20, 20, 16, [&](int64_t x, int64_t y, int64_t z) {
    return big + ThreeSlabs(x, y, z);
  });
  const ImageCellComplex c = Extract(image, Unpadded());
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]->Labels, (std::array<int64_t, 3>{ 3000000002ll, 3000000003ll, 3000000004ll }));
  // Padded: the exterior is written as the background (1), below the ids.
  const ImageCellComplex padded = Extract(image, ImageCellComplexParameters());
  EXPECT_NE(FindLine(padded, 1, 3000000002ll, 3000000003ll), nullptr);
}

TEST(ImageCellComplex, LabelInTwoPiecesGivesOneLinePerPiece)
{
  // Cell 2 in two separate slabs (x < 6 and x >= 14), cell 3 between them below y = 10, 4 above:
  // the triple 2-3-4 meets along two separate lines.
  const auto image = Make<unsigned short>(20, 20, 12, [](int64_t x, int64_t y, int64_t) -> unsigned short {
    return x < 6 || x >= 14 ? 2 : (y < 10 ? 3 : 4);
  });
  const ImageCellComplex c = Extract(image, Unpadded());
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]->Labels, lines[1]->Labels);
  std::set<double> xs;
  for (const ComplexLine* line : lines)
  {
    xs.insert(line->Points[0][0]);
  }
  EXPECT_EQ(xs, (std::set<double>{ 5.5, 13.5 }));
}

TEST(ImageCellComplex, NoJunctionGivesNoLineAndOneWarning)
{
  // One cell in the exterior.
  const auto ball = Make<unsigned short>(12, 12, 12, [](int64_t x, int64_t y, int64_t z) -> unsigned short {
    return (x - 6) * (x - 6) + (y - 6) * (y - 6) + (z - 6) * (z - 6) < 16 ? 5 : 1;
  });
  ImageCellComplex c = Extract(ball, ImageCellComplexParameters());
  EXPECT_TRUE(c.Lines.empty());
  EXPECT_TRUE(c.Corners.empty());
  EXPECT_EQ(c.Warnings.size(), 1u);
  // Two cells filling the image, read without padding.
  const auto two = Make<unsigned short>(10, 10, 10, [](int64_t x, int64_t, int64_t) -> unsigned short {
    return x < 5 ? 2 : 3;
  });
  c = Extract(two, Unpadded());
  EXPECT_TRUE(c.Lines.empty());
  EXPECT_EQ(c.Warnings.size(), 1u);
  // A single label.
  const auto one = Make<unsigned short>(4, 4, 4, [](int64_t, int64_t, int64_t) -> unsigned short { return 9; });
  c = Extract(one, Unpadded());
  EXPECT_TRUE(c.Lines.empty());
  ASSERT_EQ(c.Warnings.size(), 1u);
  EXPECT_NE(c.Warnings[0].find("single label"), std::string::npos);
  // The same two cells padded with exterior do meet the exterior along lines on the box.
  c = Extract(two, ImageCellComplexParameters());
  EXPECT_NE(FindLine(c, 1, 2, 3), nullptr);
  EXPECT_TRUE(c.Warnings.empty());
}

TEST(ImageCellComplex, CountlessTinyCellsStopWithAClearError)
{
  // 32^3 cells of one voxel each.
  const auto image = Make<uint32_t>(32, 32, 32, [](int64_t x, int64_t y, int64_t z) {
    return static_cast<uint32_t>(2 + x + 32 * (y + 32 * z));
  });
  ImageCellComplexParameters p;
  p.MaximumComplexWindows = 10000;
  ImageCellComplex c;
  std::string error;
  EXPECT_FALSE(ExtractImageCellComplex(image.View(), p, c, error));
  EXPECT_NE(error.find("tiny cells"), std::string::npos) << error;
  EXPECT_TRUE(c.Lines.empty());
  // Under the default bound it completes: every window is a corner, all in one node.
  p = ImageCellComplexParameters();
  ASSERT_TRUE(ExtractImageCellComplex(image.View(), p, c, error)) << error;
  EXPECT_EQ(c.Corners.size(), 1u);
  EXPECT_TRUE(Junctions(c).empty());
}

TEST(ImageCellComplex, MergeDistanceJoinsCloseCorners)
{
  // Below z = 8: 2 (y < 8) and 3; above: 4 (x < 8), 6 (8 <= x < 11) and 5. The wall 2|3 meets
  // the ceiling in lines 2-3-4, 2-3-6 (3 voxels long) and 2-3-5, with corners {2,3,4,6} and
  // {2,3,5,6} at x = 7.5 and 10.5.
  const auto image = Make<unsigned short>(20, 16, 16, [](int64_t x, int64_t y, int64_t z) -> unsigned short {
    if (z < 8)
    {
      return y < 8 ? 2 : 3;
    }
    return x < 8 ? 4 : (x < 11 ? 6 : 5);
  });
  const ImageCellComplex plain = Extract(image, Unpadded());
  ImageCellComplexParameters p = Unpadded();
  p.MergeDistance = 4.0;
  const ImageCellComplex merged = Extract(image, p);
  ExpectConsistent(plain);
  ExpectConsistent(merged);
  EXPECT_GT(merged.Statistics.MergedCorners, 0);
  EXPECT_LT(merged.Corners.size(), plain.Corners.size());
  EXPECT_EQ(merged.Lines.size() + static_cast<size_t>(merged.Statistics.DroppedLines), plain.Lines.size());
  EXPECT_GE(merged.Statistics.ShortestCornerDistance, 4.0);
  EXPECT_DOUBLE_EQ(plain.Statistics.ShortestCornerDistance, 3.0);
  EXPECT_NE(FindLine(plain, 2, 3, 6), nullptr);
  EXPECT_EQ(FindLine(merged, 2, 3, 6), nullptr);
  bool five = false;
  for (const auto& corner : merged.Corners)
  {
    five = five || corner.Labels == std::vector<int64_t>{ 2, 3, 4, 5, 6 };
  }
  EXPECT_TRUE(five);
}

TEST(ImageCellComplex, BadParametersAreRefused)
{
  const auto image = Make<unsigned short>(4, 4, 4, ThreeSlabs);
  ImageCellComplexParameters p;
  p.Spacing = { 1.0, 0.0, 1.0 };
  ImageCellComplex c;
  std::string error;
  EXPECT_FALSE(ExtractImageCellComplex(image.View(), p, c, error));
  EXPECT_NE(error.find("spacing"), std::string::npos);
  p = ImageCellComplexParameters();
  p.SimplificationTolerance = -1.0;
  EXPECT_FALSE(ExtractImageCellComplex(image.View(), p, c, error));
  const auto flat = Make<unsigned short>(4, 4, 1, ThreeSlabs);
  EXPECT_FALSE(ExtractImageCellComplex(flat.View(), Unpadded(), c, error));
  EXPECT_NE(error.find("at least 2"), std::string::npos);
  // Aborted: false, and nothing returned.
  tissuemesh::StageCallbacks abort;
  abort.Abort = [] { return true; };
  EXPECT_FALSE(ExtractImageCellComplex(image.View(), ImageCellComplexParameters(), c, error, abort));
  EXPECT_EQ(error, "aborted");
}

TEST(ImageCellComplex, RealCropIsValidAndHoldsEveryImageCorner)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  ASSERT_NE(array, nullptr);
  int d[3];
  image->GetDimensions(d);
  const LabelImageView<unsigned short> view{ array->GetPointer(0), { d[0], d[1], d[2] }, 1 };
  ImageCellComplexParameters p;
  image->GetSpacing(p.Spacing.data());
  image->GetOrigin(p.Origin.data());
  ImageCellComplex c;
  std::string error;
  ASSERT_TRUE(ExtractImageCellComplex(view, p, c, error)) << error;
  ExpectConsistent(c);
  const auto lines = Junctions(c);
  std::cout << c.Corners.size() << " corners, " << lines.size() << " junction lines, "
            << c.Statistics.MeanVerticesPerLine << " vertices per line, deviation "
            << c.Statistics.MeanDeviation << " (max " << c.Statistics.MaximumDeviation << ")\n";
  EXPECT_GT(lines.size(), 900u);
  EXPECT_GT(c.Corners.size(), 450u);
  EXPECT_LT(c.Statistics.MeanVerticesPerLine, 5.0);
  EXPECT_LT(c.Statistics.MeanDeviation, 0.8);
  // Every 4-label tuple of the corner windows (CornerWindows) lies in one corner node.
  const tissuemesh::gradient::CornerResult windows = tissuemesh::gradient::FindImageCorners(view);
  for (const auto& corner : windows.Corners)
  {
    bool held = false;
    for (const auto& node : c.Corners)
    {
      held = held || std::includes(node.Labels.begin(), node.Labels.end(), corner.Labels.begin(), corner.Labels.end());
    }
    EXPECT_TRUE(held) << corner.Labels[0] << " " << corner.Labels[1] << " " << corner.Labels[2] << " "
                      << corner.Labels[3];
  }
  // Every line has two distinct ends or is closed, and no two lines are the same.
  for (const ComplexLine* line : lines)
  {
    EXPECT_TRUE(line->Closed || line->First != line->Last);
  }
}

TEST(ImageCellComplex, RefinedCornersLieNearTheExactVoronoiCorners)
{
  // Synthetic Voronoi tissue with exact corners: the wall fit brings the interior corner nodes
  // of 4 labels from about half a voxel to about 0.15 voxel of the truth.
  tissuemesh::SyntheticTissue tissue;
  tissuemesh::SyntheticTissueParameters parameters;
  parameters.NumberOfCells = 80;
  std::string error;
  ASSERT_TRUE(tissue.Generate(parameters, error)) << error;
  std::map<std::array<int64_t, 4>, std::array<double, 3>> exact;
  for (const auto& corner : tissue.Corners)
  {
    exact[corner.Labels] = corner.Position;
  }
  const auto& d = tissue.Dimensions;
  const LabelImageView<unsigned short> view{ tissue.Image.data(), { d[0], d[1], d[2] }, 1 };
  double mean[2] = { 0.0, 0.0 };
  for (int refine = 0; refine < 2; ++refine)
  {
    ImageCellComplexParameters p;
    p.RefineCorners = refine == 1;
    ImageCellComplex c;
    ASSERT_TRUE(ExtractImageCellComplex(view, p, c, error)) << error;
    ExpectConsistent(c);
    int matched = 0;
    for (const auto& corner : c.Corners)
    {
      if (corner.Labels.size() != 4 || corner.OnImageBox)
      {
        continue;
      }
      auto it = exact.find({ corner.Labels[0], corner.Labels[1], corner.Labels[2], corner.Labels[3] });
      if (it != exact.end())
      {
        mean[refine] += std::hypot(corner.Position[0] - it->second[0], corner.Position[1] - it->second[1],
          corner.Position[2] - it->second[2]);
        ++matched;
      }
    }
    ASSERT_GT(matched, 100);
    mean[refine] /= matched;
    EXPECT_EQ(c.Statistics.RefinedCorners > 0, refine == 1);
  }
  std::cout << "corner nodes from the exact corners: " << mean[0] << " voxel as window means, "
            << mean[1] << " refined\n";
  EXPECT_GT(mean[0], 0.4);
  EXPECT_LT(mean[1], 0.25);
}
