// SPDX-License-Identifier: BSD-3-Clause
// The quality criteria as plain functions, on hand-built meshes whose answers are known exactly.
#include "QualityCriteria.h"
#include "TestTissueQualityMeshes.h"
#include "TissueTopology.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace tissuemesh;
using namespace tissuemesh::testing;
namespace q = tissuemesh::quality;

namespace
{
// Three prisms of height h around the origin O = (0, 0): two quarter squares and a half square
// (angles 90, 90 and 180 degrees at O).
TestMesh QuarterQuarterHalf(double h)
{
  const std::vector<std::array<double, 2>> xy = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 },
    { -1, 1 }, { -1, 0 }, { -1, -1 }, { 1, -1 } };
  const std::vector<std::vector<int>> polygons = { { 0, 1, 2, 3 }, { 0, 3, 4, 5 },
    { 6, 7, 1, 0, 5 } };
  return PrismTissue(xy, polygons, { 2, 3, 4 }, h);
}

// Three rhombi of a regular hexagon: 120 degrees each at the centre.
TestMesh ThreeRhombi(double h)
{
  std::vector<std::array<double, 2>> xy = { { 0, 0 } };
  for (int i = 0; i < 6; ++i)
  {
    xy.push_back({ { std::cos(i * Pi / 3), std::sin(i * Pi / 3) } });
  }
  const std::vector<std::vector<int>> polygons = { { 0, 1, 2, 3 }, { 0, 3, 4, 5 }, { 0, 5, 6, 1 } };
  return PrismTissue(xy, polygons, { 2, 3, 4 }, h);
}
} // namespace

TEST(TissueQualityCriteria, CubeCellVolumeConvexityTriangles)
{
  const double s = 2.5;
  const TestMesh m = CubeCell(s);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const int32_t cell = t.CellIndex(2);
  ASSERT_GE(cell, 0);
  EXPECT_TRUE(t.IsCellClosed(cell));
  const double volume = CellVolumes(t, xyz.data())[cell];
  EXPECT_NEAR(volume, s * s * s, 1e-12);
  const double hull = q::ConvexHullVolume(q::CellVertexCoordinates(t, xyz.data(), cell));
  EXPECT_NEAR(hull, s * s * s, 1e-12);
  const q::Score convexity = q::CellConvexity({ volume }, { hull }, { 1 });
  EXPECT_EQ(convexity.Count, 1);
  EXPECT_NEAR(convexity.Value, 1.0, 1e-12);
  // 24 congruent right isosceles triangles: sin 90 + 2 sin 45 = 1 + sqrt 2.
  const q::Score triangles = q::TriangleQuality(t, xyz.data());
  EXPECT_EQ(triangles.Count, 24);
  EXPECT_NEAR(triangles.Value, (1.0 + std::sqrt(2.0)) * 2.0 / (3.0 * std::sqrt(3.0)), 1e-12);
  EXPECT_NEAR(q::SizeHomogeneity(q::TriangleAreas(t, xyz.data())).Value, 1.0, 1e-12);
  // 24 triangles per cell: lightness min(1, 152 / 24) = 1; 304 triangles would give 0.5.
  EXPECT_DOUBLE_EQ(q::MeshLightness({ 24 }).Value, 1.0);
  EXPECT_DOUBLE_EQ(q::MeshLightness({ 304 }).Value, 0.5);
  EXPECT_DOUBLE_EQ(q::MeshLightness({ 152, 456 }).Value, 0.5);
}

TEST(TissueQualityCriteria, OctahedronIsEquilateral)
{
  const double a = 3.0;
  const TestMesh m = OctahedronCell(a);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const int32_t cell = t.CellIndex(2);
  EXPECT_TRUE(t.IsCellClosed(cell));
  const q::Score tri = q::TriangleQuality(t, xyz.data());
  EXPECT_EQ(tri.Count, 8);
  EXPECT_NEAR(tri.Value, 1.0, 1e-12);
  EXPECT_NEAR(q::TriangleEccentricityQuality(t, xyz.data()).Value, 1.0, 1e-12);
  const std::vector<double> areas = q::TriangleAreas(t, xyz.data());
  for (double area : areas)
  {
    EXPECT_NEAR(area, std::sqrt(3.0) / 4 * a * a, 1e-12);
  }
  EXPECT_NEAR(q::SizeHomogeneity(areas).Value, 1.0, 1e-12);
  EXPECT_NEAR(q::SizeHomogeneityRatio(areas).Value, 1.0, 1e-12);
  const double volume = CellVolumes(t, xyz.data())[cell];
  EXPECT_NEAR(volume, std::sqrt(2.0) / 3.0 * a * a * a, 1e-12);
  EXPECT_NEAR(q::ConvexHullVolume(q::CellVertexCoordinates(t, xyz.data(), cell)), volume, 1e-12);
}

TEST(TissueQualityCriteria, SingleTriangleFormulas)
{
  const double o[3] = { 0, 0, 0 }, x[3] = { 1, 0, 0 }, y[3] = { 0, 1, 0 };
  const double e[3] = { 0.5, std::sqrt(3.0) / 2, 0 };
  EXPECT_NEAR(q::TriangleSineQuality(o, x, e), 1.0, 1e-15);
  EXPECT_NEAR(q::TriangleSineQuality(o, x, y), (1 + std::sqrt(2.0)) * 2 / (3 * std::sqrt(3.0)), 1e-15);
  const double flat[3] = { 2, 0, 0 };
  EXPECT_DOUBLE_EQ(q::TriangleSineQuality(o, x, flat), 0.0);
  EXPECT_DOUBLE_EQ(q::TriangleSineQuality(o, o, x), 0.0);
  EXPECT_DOUBLE_EQ(q::TriangleArea(o, x, y), 0.5);
}

TEST(TissueQualityCriteria, HomogeneityFormula)
{
  // Areas 1 and 3: mean 2, population std 1, std/mean = 0.5.
  EXPECT_NEAR(q::SizeHomogeneity({ 1.0, 3.0 }).Value, std::sqrt(2.0) - 0.5, 1e-15);
  EXPECT_NEAR(q::SizeHomogeneityRatio({ 1.0, 3.0 }).Value, 1.0 - 0.5 / std::sqrt(2.0), 1e-15);
  // Areas 1, 1, 1, 9: mean 3, std sqrt(12) -> sqrt 2 - 1.1547 = 0.2595.
  EXPECT_NEAR(q::SizeHomogeneity({ 1, 1, 1, 9 }).Value, std::sqrt(2.0) - std::sqrt(12.0) / 3.0, 1e-15);
  // Very uneven: clamped at 0.
  EXPECT_DOUBLE_EQ(q::SizeHomogeneity({ 0.001, 0.001, 0.001, 100 }).Value, 0.0);
  EXPECT_EQ(q::SizeHomogeneity({}).Count, 0);
  EXPECT_TRUE(std::isnan(q::SizeHomogeneity({}).Value));
}

TEST(TissueQualityCriteria, LShapedCellHull)
{
  // Three unit cubes in an L (voxels (0,0), (1,0), (0,1) of a 2 x 2 x 1 image): volume 3; the
  // hull of its vertices is the prism over the pentagon (0,0) (2,0) (2,1) (1,2) (0,2), of area
  // 3.5, so convexity 6/7.
  auto image = LabelImage(2, 2, 1, [](int i, int j, int) { return (i == 1 && j == 1) ? 1 : 2; });
  const TestMesh m = VoxelFaceMesh(image);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const int32_t cell = t.CellIndex(2);
  ASSERT_GE(cell, 0);
  EXPECT_TRUE(t.IsCellClosed(cell));
  const double volume = CellVolumes(t, xyz.data())[cell];
  EXPECT_NEAR(volume, 3.0, 1e-12);
  const double hull = q::ConvexHullVolume(q::CellVertexCoordinates(t, xyz.data(), cell));
  EXPECT_NEAR(hull, 3.5, 1e-12);
  EXPECT_NEAR(q::CellConvexity({ volume }, { hull }, { 1 }).Value, 6.0 / 7.0, 1e-12);
}

TEST(TissueQualityCriteria, ClosedSurfaceMayTouchItself)
{
  // Two voxels of cell 2 that share only an edge: the cell's surface is a closed 2-cycle (the
  // divergence theorem holds) though not a manifold.
  auto image = LabelImage(2, 2, 1, [](int i, int j, int) { return i == j ? 2 : 3; });
  TestMesh m = VoxelFaceMesh(image);
  TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const int32_t cell = t.CellIndex(2);
  EXPECT_FALSE(t.IsCellClosed(cell)); // Core's check wants a manifold
  EXPECT_TRUE(q::IsCellSurfaceClosed(t, cell));
  EXPECT_NEAR(CellVolumes(t, xyz.data())[cell], 2.0, 1e-12);
  // Without one triangle, it is open.
  m.Triangles.erase(m.Triangles.begin());
  m.Labels.erase(m.Labels.begin());
  t = Topology(m);
  EXPECT_FALSE(q::IsCellSurfaceClosed(t, t.CellIndex(m.Labels[0][0])) &&
    q::IsCellSurfaceClosed(t, t.CellIndex(m.Labels[0][1])));
  int open = 0;
  for (int64_t l : { 2, 3 })
    open += q::IsCellSurfaceClosed(t, t.CellIndex(l)) ? 0 : 1;
  EXPECT_EQ(open, 1);
}

TEST(TissueQualityCriteria, HullOfDegenerateSets)
{
  EXPECT_DOUBLE_EQ(q::ConvexHullVolume({}), 0.0);
  EXPECT_DOUBLE_EQ(q::ConvexHullVolume({ 0, 0, 0, 1, 0, 0, 0, 1, 0 }), 0.0);
  // Coplanar points: a flat hull.
  EXPECT_NEAR(q::ConvexHullVolume({ 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0.5, 0.5, 0 }), 0.0, 1e-12);
  // A unit tetrahedron, with a repeated point and an interior point.
  EXPECT_NEAR(q::ConvexHullVolume({ 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.1, 0.1, 0.1 }),
    1.0 / 6.0, 1e-15);
}

TEST(TissueQualityCriteria, RegionConsistencyFormula)
{
  // Errors 10 % and 30 %, the third cell excluded: 1 - 0.2.
  const q::Score s = q::RegionConsistency({ 110, 70, 5 }, { 100, 100, 1 }, { 1, 1, 0 });
  EXPECT_EQ(s.Count, 2);
  EXPECT_NEAR(s.Value, 0.8, 1e-15);
  // A cell missing from the image (volume 0 or NaN) is left out.
  EXPECT_EQ(q::RegionConsistency({ 1, 1 }, { 0, std::nan("") }, { 1, 1 }).Count, 0);
  // Mean error above 100 %: 0.
  EXPECT_DOUBLE_EQ(q::RegionConsistency({ 300 }, { 100 }, { 1 }).Value, 0.0);
}

TEST(TissueQualityCriteria, SurfaceAnglesAt120Degrees)
{
  const TestMesh m = ThreeRhombi(1.0);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  for (int64_t l : { 2, 3, 4 })
  {
    EXPECT_TRUE(t.IsCellClosed(t.CellIndex(l))) << "cell " << l;
  }
  const auto corners = q::SurfaceCornerAngles(t, xyz.data());
  ASSERT_EQ(corners.size(), 2u); // the centre, top and bottom
  for (const auto& c : corners)
  {
    for (double a : c.Angles)
    {
      EXPECT_NEAR(a, 2 * Pi / 3, 1e-12);
    }
  }
  const q::Score s = q::SurfaceArrangement(corners);
  EXPECT_EQ(s.Count, 2);
  EXPECT_DOUBLE_EQ(s.Value, 1.0);
}

TEST(TissueQualityCriteria, SurfaceAnglesRightAndStraight)
{
  // 90, 90 and 180 degrees: mean squared deviation (2 (pi/6)^2 + (pi/3)^2) / 3 = pi^2 / 18,
  // so q = sqrt 2 - (pi / sqrt 18) / (pi / 3) = sqrt 2 - 1 / sqrt 2.
  const TestMesh m = QuarterQuarterHalf(2.0);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const auto corners = q::SurfaceCornerAngles(t, xyz.data());
  ASSERT_EQ(corners.size(), 2u);
  for (const auto& c : corners)
  {
    double sum = 0;
    for (int k = 0; k < 3; ++k)
    {
      const int64_t label = t.Labels[c.Cells[k]];
      EXPECT_NEAR(c.Angles[k], label == 4 ? Pi : Pi / 2, 1e-12) << "cell " << label;
      sum += c.Angles[k];
    }
    EXPECT_NEAR(sum, 2 * Pi, 1e-12);
  }
  EXPECT_NEAR(q::SurfaceArrangement(corners).Value, std::sqrt(2.0) - 1 / std::sqrt(2.0), 1e-12);
}

TEST(TissueQualityCriteria, SurfaceAnglesOnATiltedSurface)
{
  // The same tissue rotated and sheared into a non-axis frame keeps its projected angles when
  // rotated rigidly.
  TestMesh m = ThreeRhombi(1.5);
  const double ax = 0.3, az = 1.1;
  for (auto& p : m.Points)
  {
    const double y = std::cos(ax) * p[1] - std::sin(ax) * p[2];
    const double z = std::sin(ax) * p[1] + std::cos(ax) * p[2];
    const double x = std::cos(az) * p[0] - std::sin(az) * y;
    p = { { x + 10, std::sin(az) * p[0] + std::cos(az) * y - 4, z + 7 } };
  }
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const auto corners = q::SurfaceCornerAngles(t, xyz.data());
  ASSERT_EQ(corners.size(), 2u);
  for (const auto& c : corners)
    for (double a : c.Angles)
      EXPECT_NEAR(a, 2 * Pi / 3, 1e-12);
}

TEST(TissueQualityCriteria, InterestPointsDisplacedByKnownDistances)
{
  const TestMesh m = ThreeRhombi(20.0);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  const q::MeshCorners corners = q::FindMeshCorners(t, xyz.data());
  ASSERT_EQ(corners.Vertices.size(), 2u); // the centre at z = 0 and z = 20
  // Image corners 1.0 and 5.0 away from them (physical), voxel size 0.5: 2 and 10 voxels, mean
  // 6, q = sqrt 3 / 6.
  const std::vector<double> image = { 0.6, 0.8, 0.0, 0.0, 0.0, 25.0 };
  EXPECT_NEAR(q::NearestDistances(image, corners.Coordinates)[0], 1.0, 1e-15);
  EXPECT_NEAR(q::NearestDistances(image, corners.Coordinates)[1], 5.0, 1e-15);
  const q::Score s = q::InterestPointPreservation(image, corners.Coordinates, 0.5);
  EXPECT_EQ(s.Count, 2);
  EXPECT_NEAR(s.Value, std::sqrt(3.0) / 6.0, 1e-15);
  // Within sqrt 3 voxels on average: 1.
  EXPECT_DOUBLE_EQ(q::InterestPointPreservation(image, corners.Coordinates, 4.0).Value, 1.0);
  EXPECT_EQ(q::InterestPointPreservation(image, {}, 1.0).Count, 0);

  // Same labels: both mesh corners have the tuple (1, 2, 3, 4); an image corner with another
  // tuple is left out, one with 0 for the exterior is matched.
  EXPECT_TRUE(corners.HasTuple[0]);
  EXPECT_EQ(corners.Tuples[0], (std::array<int64_t, 4>{ { 1, 2, 3, 4 } }));
  const std::vector<double> image3 = { 0.6, 0.8, 0.0, 0.0, 0.0, 25.0, 0.0, 0.0, 10.0 };
  const std::vector<std::array<int64_t, 4>> tuples = { { { 1, 2, 3, 4 } }, { { 4, 3, 2, 0 } },
    { { 1, 2, 3, 5 } } };
  int64_t matched = -1;
  const q::Score same = q::InterestPointPreservationSameLabels(image3, tuples, corners, 1, 0.5, &matched);
  EXPECT_EQ(matched, 2);
  EXPECT_NEAR(same.Value, std::sqrt(3.0) / 6.0, 1e-15);
}

TEST(TissueQualityCriteria, NearestDistancesMatchBruteForce)
{
  // A deterministic cloud: the sorted sweep must agree with the brute-force minimum.
  std::vector<double> targets, queries;
  uint32_t state = 12345;
  auto next = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1 << 24) * 50.0;
  };
  for (int i = 0; i < 3 * 500; ++i)
    targets.push_back(next());
  for (int i = 0; i < 3 * 300; ++i)
    queries.push_back(next());
  const std::vector<double> d = q::NearestDistances(queries, targets);
  for (size_t i = 0; i < d.size(); ++i)
  {
    double best = 1e300;
    for (size_t j = 0; j < targets.size(); j += 3)
    {
      const double dx = queries[3 * i] - targets[j], dy = queries[3 * i + 1] - targets[j + 1],
                   dz = queries[3 * i + 2] - targets[j + 2];
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    EXPECT_DOUBLE_EQ(d[i], best);
  }
}

TEST(TissueQualityCriteria, RasterizedVoxelCellsAreExact)
{
  // A two-cell image with an irregular boundary; the voxel-face mesh voxelises back to exactly
  // its voxels, one run per row.
  auto image = LabelImage(9, 7, 6, [](int i, int j, int k) {
    if (i == 0 || j == 0 || k == 0 || i == 8 || j == 6 || k == 5)
      return 1;
    return (i + (j * k) % 3 < 5) ? 2 : 3;
  }, { { 0.5, 0.7, 1.3 } }, { { -2.0, 1.0, 3.0 } });
  const TestMesh m = VoxelFaceMesh(image);
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  q::VoxelGrid grid;
  grid.Dimensions = { { 9, 7, 6 } };
  grid.Origin = { { -2.0, 1.0, 3.0 } };
  grid.Spacing = { { 0.5, 0.7, 1.3 } };
  const auto* labels = static_cast<unsigned short*>(image->GetScalarPointer());
  for (int64_t label : { 2, 3 })
  {
    const int32_t cell = t.CellIndex(label);
    std::vector<char> inside(9 * 7 * 6, 0);
    const int64_t n = q::RasterizeCell(t, xyz.data(), cell, grid, [&](int64_t first, int64_t length) {
      for (int64_t i = first; i < first + length; ++i)
        inside[i] += 1;
    });
    int64_t expected = 0;
    for (size_t i = 0; i < inside.size(); ++i)
    {
      EXPECT_EQ(inside[i], labels[i] == label ? 1 : 0) << "voxel " << i << " label " << label;
      expected += labels[i] == label;
    }
    EXPECT_EQ(n, expected);
    EXPECT_NEAR(CellVolumes(t, xyz.data())[cell], expected * 0.5 * 0.7 * 1.3, 1e-9);
  }
}

TEST(TissueQualityCriteria, RasterizedOctahedronMatchesPointInside)
{
  // Row crossings against the analytic test |x| + |y| + |z| < r on a fine grid, vertices off
  // the voxel centres.
  const double a = 7.3;
  TestMesh m = OctahedronCell(a);
  const double r = a / std::sqrt(2.0);
  for (auto& p : m.Points)
  {
    p[0] += 0.123;
    p[1] += 0.0571;
    p[2] -= 0.031;
  }
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  q::VoxelGrid grid;
  grid.Dimensions = { { 30, 30, 30 } };
  grid.Origin = { { -7, -7, -7 } };
  grid.Spacing = { { 0.5, 0.5, 0.5 } };
  std::vector<char> inside(30 * 30 * 30, 0);
  q::RasterizeCell(t, xyz.data(), t.CellIndex(2), grid, [&](int64_t first, int64_t length) {
    for (int64_t i = first; i < first + length; ++i)
      inside[i] += 1;
  });
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 30; ++i)
      {
        const double x = -7 + 0.5 * i - 0.123, y = -7 + 0.5 * j - 0.0571, z = -7 + 0.5 * k + 0.031;
        const double d = std::abs(x) + std::abs(y) + std::abs(z);
        if (std::abs(d - r) > 1e-9)
        {
          EXPECT_EQ(inside[i + 30 * (j + 30 * k)], d < r ? 1 : 0) << i << " " << j << " " << k;
        }
      }
}
