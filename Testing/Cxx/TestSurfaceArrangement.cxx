// SPDX-License-Identifier: BSD-3-Clause
// Surface arrangement, checked three ways: hand-built corners whose angles are known (cells made
// of fans of several triangles, a spurious corner), the angle sum 2 pi at every regular surface
// corner of the real meshes, and the image's own references (voxel convexity, corner graph).
#include "CellComplexMesher.h"
#include "ImageCellComplex.h"
#include "ImageReference.h"
#include "QualityCriteria.h"
#include "TestTissueQualityMeshes.h"
#include "TissueMeshTesting.h"
#include "TissueQuality.h"
#include "TissueQualityMetrics.h"
#include "TissueTopology.h"

#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace tissuemesh;
using namespace tissuemesh::testing;
namespace q = tissuemesh::quality;

namespace
{
std::array<double, 2> OnCircle(double degrees)
{
  return { { std::cos(degrees * Pi / 180), std::sin(degrees * Pi / 180) } };
}

// Three prisms around the origin whose top and bottom faces are fans of several triangles at the
// origin; `cuts` are the directions (degrees, increasing, the first 0) where one cell ends and
// the next begins, and each cell's polygon gets extra rim points every 30 degrees.
TestMesh Fans(const std::array<double, 3>& cuts)
{
  std::vector<std::array<double, 2>> xy = { { { 0, 0 } } };
  std::vector<std::vector<int>> polygons(3);
  for (int c = 0; c < 3; ++c)
  {
    const double from = cuts[c], to = c == 2 ? 360.0 : cuts[c + 1];
    polygons[c].push_back(0);
    for (double a = from; a < to - 1e-9; a += std::min(30.0, to - a))
    {
      polygons[c].push_back(static_cast<int>(xy.size()));
      xy.push_back(OnCircle(a));
    }
  }
  // Each cell ends on the first rim point of the next.
  for (int c = 0; c < 3; ++c)
  {
    polygons[c].push_back(polygons[(c + 1) % 3][1]);
  }
  return PrismTissue(xy, polygons, { 2, 3, 4 }, 1.0);
}

// The expected angle of each cell label (2, 3, 4) from the cuts.
double Expected(const std::array<double, 3>& cuts, int64_t label)
{
  const int c = static_cast<int>(label - 2);
  return ((c == 2 ? 360.0 : cuts[c + 1]) - cuts[c]) * Pi / 180;
}

// The formula at one corner with these angles (radians): sqrt 2 - rms / (pi / 3), unclamped.
double Formula(std::initializer_list<std::array<double, 3>> corners)
{
  double sum = 0;
  for (const auto& a : corners)
  {
    for (double x : a)
    {
      sum += (x - 2 * Pi / 3) * (x - 2 * Pi / 3) / 3;
    }
  }
  return std::sqrt(2.0) - std::sqrt(sum / corners.size()) / (Pi / 3);
}

void CheckFanAngles(const std::array<double, 3>& cuts)
{
  const TestMesh m = Fans(cuts);
  const TissueTopology t = Topology(m);
  for (int64_t l : { 2, 3, 4 })
  {
    ASSERT_TRUE(t.IsCellClosed(t.CellIndex(l))) << "cell " << l;
    // The cell's top face is a fan of several triangles at the centre.
    EXPECT_GE(t.CellTriangles.Size(t.CellIndex(l)), 8);
  }
  const std::vector<double> xyz = m.Flat();
  const auto corners = q::SurfaceCornerAngles(t, xyz.data());
  ASSERT_EQ(corners.size(), 2u); // the centre, top and bottom
  for (const auto& c : corners)
  {
    EXPECT_FALSE(c.Spurious);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(c.Angles[k], Expected(cuts, t.Labels[c.Cells[k]]), 1e-12)
        << "cell " << t.Labels[c.Cells[k]];
    }
  }
}
} // namespace

TEST(SurfaceArrangement, UnequalAnglesFromFans)
{
  CheckFanAngles({ { 0, 60, 180 } });  // 60, 120, 180
  CheckFanAngles({ { 0, 100, 220 } }); // 100, 120, 140
}

TEST(SurfaceArrangement, FormulaOnKnownCorners)
{
  // 60/120/180 at two corners: deviations -60, 0, 60 degrees give sqrt 2 - sqrt(2/3).
  TestMesh a = Fans({ { 0, 60, 180 } });
  const TissueTopology ta = Topology(a);
  const std::vector<double> xa = a.Flat();
  const auto ca = q::SurfaceCornerAngles(ta, xa.data());
  const q::Score sa = q::SurfaceArrangement(ca);
  EXPECT_EQ(sa.Count, 2);
  EXPECT_NEAR(sa.Value, std::sqrt(2.0) - std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(sa.Value, Formula({ { { Pi / 3, 2 * Pi / 3, Pi } } }), 1e-12);

  // 100/120/140 alone is within 25 degrees rms of 120: clamped to 1. With the 60/120/180
  // corners the mean is below the clamp: sqrt 2 - sqrt(10/27).
  TestMesh b = Fans({ { 0, 100, 220 } });
  const TissueTopology tb = Topology(b);
  const std::vector<double> xb = b.Flat();
  auto cb = q::SurfaceCornerAngles(tb, xb.data());
  EXPECT_DOUBLE_EQ(q::SurfaceArrangement(cb).Value, 1.0);
  cb.insert(cb.end(), ca.begin(), ca.end());
  const q::Score both = q::SurfaceArrangement(cb);
  EXPECT_EQ(both.Count, 4);
  EXPECT_NEAR(both.Value, std::sqrt(2.0) - std::sqrt(10.0 / 27.0), 1e-12);
  const double d = 100 * Pi / 180, e = 140 * Pi / 180;
  EXPECT_NEAR(both.Value,
    Formula({ { { d, 2 * Pi / 3, e } }, { { d, 2 * Pi / 3, e } }, { { Pi / 3, 2 * Pi / 3, Pi } },
      { { Pi / 3, 2 * Pi / 3, Pi } } }),
    1e-12);
}

TEST(SurfaceArrangement, SpuriousCornerCountsZero)
{
  // The top plane z = 0 around O: cell 2 covers x < 0, cell 3 x > 0 (180 degrees each). Cell 4
  // is a wedge below O between them: it touches O only through its walls with 2 and 3, so it
  // has no exterior triangle there and its angle is 0. Deviations 60, 60, -120 degrees: the
  // corner scores sqrt 2 - sqrt 2 = 0.
  TestMesh m;
  const int64_t o = m.AddPoint(0, 0, 0);
  const int64_t n = m.AddPoint(0, 1, 0), s = m.AddPoint(0, -1, 0);
  const int64_t w = m.AddPoint(-1, 0, 0), e = m.AddPoint(1, 0, 0);
  m.AddTriangle(o, n, w, 2, 1); // top of cell 2 (normal +z)
  m.AddTriangle(o, w, s, 2, 1);
  m.AddTriangle(o, e, n, 3, 1); // top of cell 3
  m.AddTriangle(o, s, e, 3, 1);
  const int64_t dw = m.AddPoint(-0.3, 0, -1), de = m.AddPoint(0.3, 0, -1);
  const int64_t dn = m.AddPoint(0, 1, -1);
  m.AddTriangle(o, dw, n, 2, 4); // walls from O down between 2 and 4, 3 and 4
  m.AddTriangle(o, s, dw, 2, 4);
  m.AddTriangle(o, n, de, 4, 3);
  m.AddTriangle(o, de, s, 4, 3);
  m.AddTriangle(o, dn, n, 2, 3); // a wall between 2 and 3 beside the wedge
  const TissueTopology t = Topology(m);
  const std::vector<double> xyz = m.Flat();
  auto corners = q::SurfaceCornerAngles(t, xyz.data());
  // n and s are corners of the fragment too; O is the one under test.
  corners.erase(std::remove_if(corners.begin(), corners.end(),
                  [&](const q::SurfaceCorner& c) { return c.Vertex != o; }),
    corners.end());
  ASSERT_EQ(corners.size(), 1u);
  const q::SurfaceCorner& c = corners[0];
  EXPECT_TRUE(c.Spurious);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(c.Angles[k], t.Labels[c.Cells[k]] == 4 ? 0.0 : Pi, 1e-12);
  }
  const q::Score score = q::SurfaceArrangement(corners);
  EXPECT_EQ(score.Count, 1);
  EXPECT_NEAR(score.Value, 0.0, 1e-12);
}

TEST(SurfaceArrangement, VoxelConvexity)
{
  // Cell 2: an L of three voxels in a 2 x 2 square (hull 3.5 voxels); cell 3: a 2 x 1 x 1 bar.
  const uint16_t labels[12] = { 2, 2, 3, 3, 2, 1, 1, 1, 1, 1, 1, 1 }; // 4 x 3 x 1, x fastest
  std::vector<uint16_t> data(labels, labels + 12);
  // 4 x 3 x 1: row 0 = 2 2 3 3, row 1 = 2 1 1 1, row 2 = 1 1 1 1.
  LabelImageBuffer image;
  image.Data = data.data();
  image.Type = tissuemesh::LabelScalar::UInt16;
  image.Dimensions = { { 4, 3, 1 } };
  image.Spacing = { { 0.5, 2.0, 1.0 } };
  const std::vector<double> c = q::VoxelCellConvexities(image, { 2, 3, 7 }, SequentialFor);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0], 3.0 / 3.5, 1e-12);
  EXPECT_NEAR(c[1], 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(c[2])); // no voxel
}

TEST(SurfaceArrangement, CornerGraphAngles)
{
  // Lines to next corners at 90 (cells 0-1), 180 (1-2) and 0 degrees (0-2), at different
  // distances: cells 0, 1, 2 get 90, 90 and 180 degrees.
  const double p[3] = { 0, 0, 0 };
  const double next[3][3] = { { 0, 3, 0 }, { -2, 0, 0 }, { 5, 0, 0 } };
  std::array<double, 3> a{};
  ASSERT_TRUE(q::CornerGraphAngles(p, next, a));
  EXPECT_NEAR(a[0], Pi / 2, 1e-12);
  EXPECT_NEAR(a[1], Pi / 2, 1e-12);
  EXPECT_NEAR(a[2], Pi, 1e-12);
  // Tilted out of the plane the sum stays 2 pi; collinear lines have no plane.
  const double tilted[3][3] = { { 0, 3, 1.5 }, { -2, 0.2, 0 }, { 5, -1, -0.5 } };
  ASSERT_TRUE(q::CornerGraphAngles(p, tilted, a));
  EXPECT_NEAR(a[0] + a[1] + a[2], 2 * Pi, 1e-12);
  const double flat[3][3] = { { 1, 0, 0 }, { -2, 0, 0 }, { 3, 0, 0 } };
  EXPECT_FALSE(q::CornerGraphAngles(p, flat, a));
}

TEST(SurfaceArrangement, ImageCornerGraph)
{
  // 20 x 20 x 10 voxels, the tissue below z = 5 and the exterior (1) above: cell 4 fills y < 10,
  // cell 2 y >= 10 and x < 10, cell 3 y >= 10 and x >= 10. At the surface corner where the three
  // meet, the lines with the exterior run to -x, +x and +y: 90, 90 and 180 degrees.
  const int64_t nx = 20, ny = 20, nz = 10;
  std::vector<uint16_t> data(nx * ny * nz, 1);
  for (int64_t k = 0; k < 5; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i)
        data[i + nx * (j + ny * k)] = j < 10 ? 4 : (i < 10 ? 2 : 3);
  LabelImageBuffer image;
  image.Data = data.data();
  image.Dimensions = { { nx, ny, nz } };
  image.Spacing = { { 0.5, 0.5, 0.5 } };
  ImageCellComplex complex;
  std::string error;
  ASSERT_TRUE(q::ExtractCornerGraph(image, 1, SequentialFor, complex, error)) << error;
  int64_t unmeasured = -1;
  const auto corners = q::ImageCornerGraphAngles(complex, 1, &unmeasured);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(unmeasured, 0);
  const q::SurfaceCorner& c = corners[0];
  const auto& where = complex.Corners[c.Vertex].Position;
  EXPECT_NEAR(where[0], 4.75, 0.3);
  EXPECT_NEAR(where[1], 4.75, 0.3);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(c.Angles[k], c.Cells[k] == 4 ? Pi : Pi / 2, 1e-9) << "cell " << c.Cells[k];
  }
  EXPECT_NEAR(q::SurfaceArrangement(corners).Value, std::sqrt(2.0) - 1 / std::sqrt(2.0), 1e-9);
}

namespace
{
TissueTopology TopologyOf(vtkPolyData* mesh, std::vector<double>& xyz)
{
  xyz.resize(3 * mesh->GetNumberOfPoints());
  for (vtkIdType i = 0; i < mesh->GetNumberOfPoints(); ++i)
  {
    mesh->GetPoint(i, &xyz[3 * i]);
  }
  std::vector<std::array<int64_t, 3>> triangles(mesh->GetNumberOfCells());
  std::vector<std::array<int64_t, 2>> labels(mesh->GetNumberOfCells());
  vtkDataArray* cl = mesh->GetCellData()->GetArray("CellLabels");
  vtkNew<vtkIdList> ids;
  for (vtkIdType t = 0; t < mesh->GetNumberOfCells(); ++t)
  {
    mesh->GetCellPoints(t, ids);
    triangles[t] = { { ids->GetId(0), ids->GetId(1), ids->GetId(2) } };
    labels[t] = { { static_cast<int64_t>(cl->GetComponent(t, 0)),
      static_cast<int64_t>(cl->GetComponent(t, 1)) } };
  }
  TissueTopology topology;
  std::string error;
  EXPECT_TRUE(topology.Build(mesh->GetNumberOfPoints(), triangles, labels, 1, error)) << error;
  return topology;
}

// Checks the angles and the marks on the default mesh of a real image; returns the spurious
// corners away from the image box (-1 when the image is absent).
int64_t CheckRealMesh(const char* name)
{
  vtkSmartPointer<vtkImageData> image = ReadSharedImage(name);
  if (!image)
  {
    return -1;
  }
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->Update();
  vtkPolyData* mesh = mesher->GetOutput();
  EXPECT_GT(mesh->GetNumberOfCells(), 0);
  if (mesh->GetNumberOfCells() == 0)
  {
    return -1;
  }
  std::vector<double> xyz;
  const TissueTopology topology = TopologyOf(mesh, xyz);
  const auto corners = q::SurfaceCornerAngles(topology, xyz.data());
  int64_t regular = 0, spurious = 0, folded = 0;
  double worst = 0;
  for (const auto& c : corners)
  {
    if (c.Spurious || c.Folded)
    {
      spurious += c.Spurious ? 1 : 0;
      folded += c.Spurious ? 0 : 1;
      continue;
    }
    ++regular;
    const double sum = c.Angles[0] + c.Angles[1] + c.Angles[2];
    worst = std::max(worst, std::abs(sum - 2 * Pi) / (2 * Pi));
    EXPECT_NEAR(sum, 2 * Pi, 2 * Pi * 1e-9) << "corner at vertex " << c.Vertex << " ("
      << xyz[3 * c.Vertex] << ", " << xyz[3 * c.Vertex + 1] << ", " << xyz[3 * c.Vertex + 2]
      << "), angles " << c.Angles[0] << " " << c.Angles[1] << " " << c.Angles[2] << ", "
      << topology.VertexTriangles.Size(c.Vertex) << " triangles";
  }
  std::cout << name << ": " << corners.size() << " surface corners, " << regular
            << " regular (worst relative angle-sum error " << worst << "), " << spurious
            << " spurious, " << folded << " folded\n";
  EXPECT_GT(regular, 50);
  // Folds are a defect of a few corners, not of the reading.
  EXPECT_LT(folded, static_cast<int64_t>(corners.size()) / 20);

  // The filter marks the same spurious corners (those away from the image box) on its mesh.
  vtkNew<TissueQualityMetrics> quality;
  quality->SetInputData(0, mesh);
  quality->SetInputData(1, image);
  quality->SetComputeDice(false);
  quality->Update();
  vtkPolyData* scored = vtkPolyData::SafeDownCast(quality->GetOutputDataObject(2));
  EXPECT_NE(scored, nullptr);
  if (!scored)
  {
    return -1;
  }
  vtkDataArray* marks = scored->GetPointData()->GetArray("SpuriousCorner");
  vtkDataArray* kinds = scored->GetPointData()->GetArray("SurfaceCorner");
  EXPECT_TRUE(marks && kinds);
  if (!marks || !kinds)
  {
    return -1;
  }
  int64_t marked = 0, box = 0, counted = 0;
  for (vtkIdType v = 0; v < scored->GetNumberOfPoints(); ++v)
  {
    marked += marks->GetComponent(v, 0) > 0 ? 1 : 0;
    box += kinds->GetComponent(v, 0) == q::BoxCorner ? 1 : 0;
    const double k = kinds->GetComponent(v, 0);
    counted += k == q::CountedCorner || k == q::SpuriousCorner || k == q::FoldedCorner ? 1 : 0;
  }
  int64_t spuriousAway = 0;
  LabelImageBuffer box3;
  double origin[3], spacing[3];
  int dims[3];
  image->GetOrigin(origin);
  image->GetSpacing(spacing);
  image->GetDimensions(dims);
  for (int i = 0; i < 3; ++i)
  {
    box3.Origin[i] = origin[i];
    box3.Spacing[i] = spacing[i];
    box3.Dimensions[i] = dims[i];
  }
  for (const auto& c : corners)
  {
    spuriousAway += c.Spurious && !q::NearImageBox(&xyz[3 * c.Vertex], box3, q::BoxMarginVoxels);
  }
  EXPECT_EQ(marked, spuriousAway);
  EXPECT_EQ(box + counted, static_cast<int64_t>(corners.size()));
  vtkTable* criteria = vtkTable::SafeDownCast(quality->GetOutputDataObject(0));
  EXPECT_NE(criteria, nullptr);
  if (!criteria)
  {
    return -1;
  }
  vtkDataArray* field = criteria->GetFieldData()->GetArray("SpuriousCorners");
  EXPECT_NE(field, nullptr);
  if (!field)
  {
    return -1;
  }
  EXPECT_EQ(static_cast<int64_t>(field->GetComponent(0, 0)), marked);
  EXPECT_EQ(criteria->GetValueByName(3, "Count").ToTypeInt64(), counted);
  const std::string note = criteria->GetValueByName(3, "Note").ToString();
  EXPECT_NE(note.find(std::to_string(marked) + " spurious corners"), std::string::npos) << note;
  EXPECT_NE(note.find(std::to_string(box) + " corners at the image border left out"),
    std::string::npos)
    << note;
  return marked;
}
} // namespace

TEST(SurfaceArrangement, AnglesSumToTwoPiOnTheCrop)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  EXPECT_GE(CheckRealMesh("sam-crop-114cells.mha"), 0) << "the crop was not meshed and scored";
}

TEST(SurfaceArrangement, AnglesSumToTwoPiOnSam977)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-977cells.mha");
  // The repairs of the coarsening leave no spurious corner in the meristem (Meshing README): the
  // last two were a wall pinched along an edge whose far end holds the four cells' outer fans
  // while the protected corner lacks one of them.
  EXPECT_EQ(CheckRealMesh("sam-977cells.mha"), 0);
}
