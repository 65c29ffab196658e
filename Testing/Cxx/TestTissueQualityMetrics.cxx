// SPDX-License-Identifier: BSD-3-Clause
// TissueQualityMetrics as a VTK filter: the criteria and cell tables on hand-built meshes with
// known answers, bad input (clear messages, partial results marked), thread independence, the
// synthetic tissue and the real crop.
#include "TestTissueQualityMeshes.h"
#include "TissueMeshTesting.h"
#include "TissueQualityMetrics.h"

#include "vtkAbstractArray.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkSMPTools.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTrivialProducer.h"

#if __has_include("SyntheticTissueSource.h")
#include "SyntheticTissueSource.h"
#define TISSUEMESH_HAVE_SYNTHETIC_SOURCE 1
#endif
#if __has_include("CellComplexMesher.h")
#include "CellComplexMesher.h"
#define TISSUEMESH_HAVE_MESHER 1
#endif

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <string>

using namespace tissuemesh::testing;

namespace
{
struct Row
{
  double Value;
  double Target;
  int Computed;
  std::string Note;
  int64_t Count;
};

struct Result
{
  std::vector<std::string> Names;
  std::map<std::string, Row> Rows;
  vtkSmartPointer<vtkTable> Criteria, Cells;

  const Row& operator[](const std::string& name) const { return this->Rows.at(name); }
  double Cell(const char* column, int64_t label) const
  {
    vtkAbstractArray* labels = this->Cells->GetColumnByName("Label");
    for (vtkIdType r = 0; r < this->Cells->GetNumberOfRows(); ++r)
    {
      if (labels->GetVariantValue(r).ToLongLong() == label)
      {
        return this->Cells->GetValueByName(r, column).ToDouble();
      }
    }
    ADD_FAILURE() << "no row for label " << label;
    return std::nan("");
  }
};

Result Score(TissueQualityMetrics* f, vtkPolyData* mesh, vtkImageData* image = nullptr,
  vtkPolyData* corners = nullptr)
{
  f->SetInputData(0, mesh);
  if (image)
    f->SetInputData(1, image);
  if (corners)
    f->SetInputData(2, corners);
  f->Update();
  Result r;
  r.Criteria = vtkTable::SafeDownCast(f->GetOutputDataObject(0));
  r.Cells = vtkTable::SafeDownCast(f->GetOutputDataObject(1));
  EXPECT_TRUE(r.Criteria && r.Cells);
  if (!r.Criteria || r.Criteria->GetNumberOfRows() == 0)
  {
    return r;
  }
  for (vtkIdType i = 0; i < r.Criteria->GetNumberOfRows(); ++i)
  {
    const std::string name = r.Criteria->GetValueByName(i, "Criterion").ToString();
    r.Names.push_back(name);
    r.Rows[name] = { r.Criteria->GetValueByName(i, "Value").ToDouble(),
      r.Criteria->GetValueByName(i, "Target").ToDouble(),
      r.Criteria->GetValueByName(i, "Computed").ToInt(),
      r.Criteria->GetValueByName(i, "Note").ToString(),
      r.Criteria->GetValueByName(i, "Count").ToLongLong() };
  }
  return r;
}

const char* const Seven[7] = { "Region consistency", "Interest point preservation",
  "Cell convexity", "Surface arrangement", "Triangle quality", "Size homogeneity",
  "Mesh lightness" };

TestMesh ThreeRhombi(double h)
{
  std::vector<std::array<double, 2>> xy = { { 0, 0 } };
  for (int i = 0; i < 6; ++i)
    xy.push_back({ { std::cos(i * Pi / 3), std::sin(i * Pi / 3) } });
  return PrismTissue(xy, { { 0, 1, 2, 3 }, { 0, 3, 4, 5 }, { 0, 5, 6, 1 } }, { 2, 3, 4 }, h);
}

// Three cells with irregular boundaries (cell 5 touches itself along voxel edges), exterior
// around; spacing not 1.
vtkSmartPointer<vtkImageData> ThreeCellImage()
{
  return LabelImage(12, 9, 8, [](int i, int j, int k) {
    if (i < 2 || j < 1 || k < 1 || i > 10 || j > 7 || k > 6)
      return 1;
    return (i + (j + k) % 3 < 7) ? 5 : (j < 4 ? 9 : 12);
  }, { { 0.5, 0.5, 0.8 } }, { { 10, 20, 30 } });
}

// Brute-force reference of the interest point criterion: image corners to mesh vertices of
// CellCount >= 4, in voxels of size h.
double PointReference(vtkPolyData* mesh, vtkPolyData* corners, double h)
{
  vtkDataArray* count = mesh->GetPointData()->GetArray("CellCount");
  double sum = 0;
  for (vtkIdType i = 0; i < corners->GetNumberOfPoints(); ++i)
  {
    double c[3], best = 1e300;
    corners->GetPoint(i, c);
    for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
    {
      if (count->GetComponent(v, 0) < 4)
        continue;
      double p[3];
      mesh->GetPoint(v, p);
      best = std::min(best, std::sqrt(vtkMath::Distance2BetweenPoints(p, c)));
    }
    sum += best / h;
  }
  return std::min(1.0, std::sqrt(3.0) / (sum / corners->GetNumberOfPoints()));
}
} // namespace

TEST(TissueQualityMetrics, RowsAndColumns)
{
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, ToPolyData(CubeCell(1.0)));
  ASSERT_GE(r.Names.size(), 7u);
  for (int i = 0; i < 7; ++i)
  {
    EXPECT_EQ(r.Names[i], Seven[i]);
    EXPECT_STREQ(TissueQualityMetrics::CriterionName(i), Seven[i]);
  }
  EXPECT_EQ(static_cast<int>(r.Names.size()), TissueQualityMetrics::NumberOfCriteria());
  for (const char* c : { "Criterion", "Value", "Target", "Computed", "Count", "Note" })
    EXPECT_NE(r.Criteria->GetColumnByName(c), nullptr) << c;
  for (const char* c : { "Label", "MeshVolume", "ImageVolume", "HullVolume", "Convexity",
         "Triangles", "Neighbors", "SurfaceArea", "ExteriorArea", "OnSurface", "Closed",
         "InImage", "Dice" })
    EXPECT_NE(r.Cells->GetColumnByName(c), nullptr) << c;
  for (const auto& kv : r.Rows)
    EXPECT_DOUBLE_EQ(kv.second.Target, 0.8);
}

TEST(TissueQualityMetrics, CubeWithoutImageOrCorners)
{
  const double s = 3.0;
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, ToPolyData(CubeCell(s)));
  // Image and corner criteria are marked as not computed, with NaN and a reason.
  for (const char* name : { "Region consistency", "Interest point preservation",
         "Region consistency (Dice)", "Interest point preservation (same labels)", "Cell coverage" })
  {
    EXPECT_EQ(r[name].Computed, 0) << name;
    EXPECT_TRUE(std::isnan(r[name].Value)) << name;
    EXPECT_FALSE(r[name].Note.empty()) << name;
  }
  EXPECT_EQ(r["Cell convexity"].Computed, 1);
  EXPECT_NEAR(r["Cell convexity"].Value, 1.0, 1e-12);
  EXPECT_NEAR(r["Triangle quality"].Value, (1 + std::sqrt(2.0)) * 2 / (3 * std::sqrt(3.0)), 1e-12);
  EXPECT_NEAR(r["Size homogeneity"].Value, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(r["Mesh lightness"].Value, 1.0);
  // One cell, no surface corner: the angle criterion is not computed.
  EXPECT_EQ(r["Surface arrangement"].Computed, 0);
  ASSERT_EQ(r.Cells->GetNumberOfRows(), 1);
  EXPECT_NEAR(r.Cell("MeshVolume", 2), s * s * s, 1e-12);
  EXPECT_NEAR(r.Cell("HullVolume", 2), s * s * s, 1e-12);
  EXPECT_NEAR(r.Cell("Convexity", 2), 1.0, 1e-12);
  EXPECT_NEAR(r.Cell("SurfaceArea", 2), 6 * s * s, 1e-12);
  EXPECT_NEAR(r.Cell("ExteriorArea", 2), 6 * s * s, 1e-12);
  EXPECT_EQ(r.Cell("Triangles", 2), 24);
  EXPECT_EQ(r.Cell("Neighbors", 2), 0);
  EXPECT_EQ(r.Cell("OnSurface", 2), 1);
  EXPECT_EQ(r.Cell("Closed", 2), 1);
  EXPECT_TRUE(std::isnan(r.Cell("ImageVolume", 2)));
}

TEST(TissueQualityMetrics, VoxelMeshAgainstItsImage)
{
  auto image = ThreeCellImage();
  auto mesh = ToPolyData(VoxelFaceMesh(image));
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  auto corners = ImageCorners(image);
  ASSERT_GT(corners->GetNumberOfPoints(), 0);
  const Result r = Score(f, mesh, image, corners);
  EXPECT_TRUE(messages.Errors.empty()) << messages.Errors;
  EXPECT_TRUE(messages.Warnings.empty()) << messages.Warnings;
  // The voxel-face mesh encloses exactly the voxels: volumes and overlap are exact.
  EXPECT_EQ(r["Region consistency"].Computed, 1);
  EXPECT_NEAR(r["Region consistency"].Value, 1.0, 1e-12);
  EXPECT_NEAR(r["Region consistency (Dice)"].Value, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(r["Cell coverage"].Value, 1.0);
  const auto* labels = static_cast<unsigned short*>(image->GetScalarPointer());
  int64_t n5 = 0, n9 = 0;
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
  {
    n5 += labels[i] == 5;
    n9 += labels[i] == 9;
  }
  const double voxel = 0.5 * 0.5 * 0.8;
  EXPECT_NEAR(r.Cell("ImageVolume", 5), n5 * voxel, 1e-12);
  EXPECT_NEAR(r.Cell("ImageVolume", 9), n9 * voxel, 1e-12);
  EXPECT_NEAR(r.Cell("MeshVolume", 5), n5 * voxel, 1e-9);
  EXPECT_EQ(r.Cell("Neighbors", 5), 2);
  EXPECT_EQ(r.Cell("Neighbors", 9), 2);
  EXPECT_EQ(r.Cell("Closed", 5), 1);
  EXPECT_DOUBLE_EQ(r.Cell("Dice", 9), 1.0);
  EXPECT_DOUBLE_EQ(r.Cell("Dice", 5), 1.0);
  EXPECT_EQ(r["Interest point preservation"].Computed, 1);
  EXPECT_NEAR(r["Interest point preservation"].Value, PointReference(mesh, corners, 0.5), 1e-12);
  for (int i = 0; i < 7; ++i)
  {
    if (r[Seven[i]].Computed)
    {
      EXPECT_GE(r[Seven[i]].Value, 0.0) << Seven[i];
      EXPECT_LE(r[Seven[i]].Value, 1.0) << Seven[i];
    }
  }
}

TEST(TissueQualityMetrics, NoSurfaceCornerInABlockWithoutExterior)
{
  // Three columns of cells filling a 16 x 16 x 16 block (labels 2..4), and a mesh of the same
  // cells with an exterior pocket where the three meet, well inside the box: the junction line
  // of the three pierces the pocket at two surface corners. Scored against the block, which has no exterior voxel, they are no tissue
  // surface (in a block Mesh_3's box faces can lie a few voxels inside the box); scored
  // against the pocketed image they count.
  auto column = [](int i, int j) { return i < 8 ? 2 : (j < 8 ? 3 : 4); };
  auto block = LabelImage(16, 16, 16, [&](int i, int j, int) { return column(i, j); });
  auto pocketed = LabelImage(16, 16, 16, [&](int i, int j, int k) {
    return (i >= 6 && i < 10 && j >= 6 && j < 10 && k >= 6 && k < 10) ? 1 : column(i, j);
  });
  auto mesh = ToPolyData(VoxelFaceMesh(pocketed));
  for (vtkImageData* image : { block.GetPointer(), pocketed.GetPointer() })
  {
    vtkNew<TissueQualityMetrics> f;
    Messages messages(f);
    const Result r = Score(f, mesh, image);
    EXPECT_TRUE(messages.Errors.empty()) << messages.Errors;
    if (image == block.GetPointer())
    {
      EXPECT_EQ(r["Surface arrangement"].Computed, 0);
      EXPECT_NE(r["Surface arrangement"].Note.find("no exterior voxel"), std::string::npos)
        << r["Surface arrangement"].Note;
    }
    else
    {
      EXPECT_EQ(r["Surface arrangement"].Computed, 1) << r["Surface arrangement"].Note;
      EXPECT_GT(r["Surface arrangement"].Count, 0);
    }
  }
}

TEST(TissueQualityMetrics, CornersDisplacedInVoxelsOfTheImage)
{
  // The three rhombi (mesh corners at the centre, z = 0 and z = 20) with image corners 1.0 and
  // 5.0 away; the image's smallest spacing is 0.5, so 2 and 10 voxels: q = sqrt 3 / 6.
  auto mesh = ToPolyData(ThreeRhombi(20.0));
  // (One voxel of exterior: an image without any is a block with no tissue surface at all.)
  auto image = LabelImage(4, 4, 4, [](int i, int j, int k) { return i + j + k == 0 ? 1 : 2; },
    { { 0.5, 0.7, 0.9 } }, { { -1, -1, 0 } });
  vtkNew<vtkPolyData> corners;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->InsertNextPoint(0.6, 0.8, 0.0);
  pts->InsertNextPoint(0.0, 0.0, 25.0);
  corners->SetPoints(pts);
  vtkNew<vtkTypeInt64Array> tuples;
  tuples->SetName("CornerLabels");
  tuples->SetNumberOfComponents(4);
  const vtkTypeInt64 t0[4] = { 1, 2, 3, 4 }, t1[4] = { 1, 2, 3, 7 };
  tuples->InsertNextTypedTuple(t0);
  tuples->InsertNextTypedTuple(t1);
  corners->GetPointData()->AddArray(tuples);
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, mesh, image, corners);
  EXPECT_EQ(r["Interest point preservation"].Computed, 1);
  EXPECT_NEAR(r["Interest point preservation"].Value, std::sqrt(3.0) / 6.0, 1e-12);
  // Same labels: only the first corner (2 voxels away) is matched: min(1, sqrt 3 / 2).
  EXPECT_NEAR(r["Interest point preservation (same labels)"].Value, std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NE(r["Interest point preservation (same labels)"].Note.find("1 of 2"), std::string::npos);
  // Without an image the distances are in mesh units (voxel size 1): 1 and 5, mean 3.
  vtkNew<TissueQualityMetrics> g;
  const Result r1 = Score(g, mesh, nullptr, corners);
  EXPECT_NEAR(r1["Interest point preservation"].Value, std::sqrt(3.0) / 3.0, 1e-12);
  // The angle criterion on these prisms: 120 degrees at both surface corners.
  EXPECT_DOUBLE_EQ(r1["Surface arrangement"].Value, 1.0);
  // With the small image, both corners lie at (or beyond) its border: left out, and said so.
  EXPECT_EQ(r["Surface arrangement"].Computed, 0);
  EXPECT_NE(r["Surface arrangement"].Note.find("2 corners at the image border"), std::string::npos)
    << r["Surface arrangement"].Note;
  // An image that holds the tissue with room to spare keeps them.
  vtkNew<TissueQualityMetrics> h;
  auto big = LabelImage(12, 12, 40, [](int i, int j, int k) { return i + j + k == 0 ? 1 : 2; },
    { { 1, 1, 1 } }, { { -6, -6, -10 } });
  const Result r2 = Score(h, mesh, big, corners);
  EXPECT_EQ(r2["Surface arrangement"].Count, 2);
  EXPECT_DOUBLE_EQ(r2["Surface arrangement"].Value, 1.0);
}

TEST(TissueQualityMetrics, MeshAndImageDoNotOverlap)
{
  auto image = ThreeCellImage();
  auto mesh = ToPolyData(VoxelFaceMesh(image));
  image->SetOrigin(500, 500, 500);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, mesh, image);
  EXPECT_NE(messages.Errors.find("do not overlap"), std::string::npos) << messages.Errors;
  EXPECT_EQ(r["Region consistency"].Computed, 0);
  EXPECT_NE(r["Region consistency"].Note.find("do not overlap"), std::string::npos);
  EXPECT_EQ(r["Cell convexity"].Computed, 1);
  EXPECT_EQ(r["Triangle quality"].Computed, 1);
}

TEST(TissueQualityMetrics, MeshWithoutCellLabels)
{
  auto mesh = ToPolyData(OctahedronCell(2.0));
  mesh->GetCellData()->RemoveArray("CellLabels");
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, mesh, ThreeCellImage());
  EXPECT_NE(messages.Errors.find("CellLabels"), std::string::npos) << messages.Errors;
  ASSERT_EQ(r.Names.size(), static_cast<size_t>(TissueQualityMetrics::NumberOfCriteria()));
  EXPECT_EQ(r["Triangle quality"].Computed, 1);
  EXPECT_NEAR(r["Triangle quality"].Value, 1.0, 1e-12);
  EXPECT_EQ(r["Size homogeneity"].Computed, 1);
  for (const char* name : { "Region consistency", "Cell convexity", "Mesh lightness",
         "Surface arrangement", "Interest point preservation" })
  {
    EXPECT_EQ(r[name].Computed, 0) << name;
    EXPECT_NE(r[name].Note.find("CellLabels"), std::string::npos) << name;
  }
  EXPECT_EQ(r.Cells->GetNumberOfRows(), 0);
}

TEST(TissueQualityMetrics, MeshLabelsAbsentFromTheImage)
{
  auto image = ThreeCellImage();
  auto mesh = ToPolyData(VoxelFaceMesh(image));
  // Relabel cell 9 of the image as 7: the mesh's 9 is absent, the image's 7 is not meshed.
  auto* labels = static_cast<unsigned short*>(image->GetScalarPointer());
  for (vtkIdType i = 0; i < image->GetNumberOfPoints(); ++i)
    labels[i] = labels[i] == 9 ? 7 : labels[i];
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, mesh, image);
  EXPECT_NE(messages.Warnings.find("absent from the image (9)"), std::string::npos) << messages.Warnings;
  EXPECT_EQ(r.Cell("InImage", 9), 0);
  EXPECT_EQ(r.Cell("InImage", 5), 1);
  EXPECT_EQ(r["Region consistency"].Computed, 1);
  EXPECT_NEAR(r["Region consistency"].Value, 1.0, 1e-12); // cells 5 and 12, exact
  EXPECT_EQ(r.Criteria->GetValueByName(0, "Count").ToInt(), 2);
  EXPECT_NE(r["Region consistency"].Note.find("absent"), std::string::npos);
  EXPECT_DOUBLE_EQ(r["Cell coverage"].Value, 2.0 / 3.0);
}

TEST(TissueQualityMetrics, OpenCellsAreReportedAndLeftOut)
{
  // Two cubes apart; one loses a triangle.
  TestMesh a = CubeCell(2.0, 2), b = CubeCell(1.0, 3);
  const int64_t offset = static_cast<int64_t>(a.Points.size());
  for (auto p : b.Points)
    a.AddPoint(p[0] + 5, p[1], p[2]);
  for (size_t t = 1; t < b.Triangles.size(); ++t) // triangle 0 dropped
    a.AddTriangle(b.Triangles[t][0] + offset, b.Triangles[t][1] + offset,
      b.Triangles[t][2] + offset, b.Labels[t][0], b.Labels[t][1]);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, ToPolyData(a));
  EXPECT_NE(messages.Warnings.find("1 of 2 cells are not closed"), std::string::npos)
    << messages.Warnings;
  EXPECT_EQ(r.Cell("Closed", 3), 0);
  EXPECT_TRUE(std::isnan(r.Cell("MeshVolume", 3)));
  EXPECT_EQ(r.Cell("Closed", 2), 1);
  EXPECT_NEAR(r.Cell("MeshVolume", 2), 8.0, 1e-12);
  EXPECT_NEAR(r["Cell convexity"].Value, 1.0, 1e-12);
  EXPECT_NE(r["Cell convexity"].Note.find("1 open cells"), std::string::npos);
  EXPECT_EQ(r.Criteria->GetValueByName(2, "Count").ToInt(), 1);
}

TEST(TissueQualityMetrics, NonIntegerImageIsAClearError)
{
  auto image = ThreeCellImage();
  vtkNew<vtkDoubleArray> d;
  d->SetName("Floats");
  d->SetNumberOfValues(image->GetNumberOfPoints());
  d->Fill(2.0);
  image->GetPointData()->SetScalars(d);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, ToPolyData(CubeCell(1.0)), image);
  EXPECT_NE(messages.Errors.find("not one integer component"), std::string::npos) << messages.Errors;
  EXPECT_EQ(r["Region consistency"].Computed, 0);
}

TEST(TissueQualityMetrics, EmptyAndDegenerateInputDoNotCrash)
{
  vtkNew<vtkPolyData> empty;
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, empty);
  EXPECT_EQ(r.Names.size(), static_cast<size_t>(TissueQualityMetrics::NumberOfCriteria()));
  EXPECT_EQ(r["Triangle quality"].Computed, 0);

  // A triangle with an out-of-range point id and one with the same label on both sides.
  TestMesh bad = CubeCell(1.0);
  bad.Labels[3] = { { 2, 2 } };
  vtkNew<TissueQualityMetrics> g;
  Messages m2(g);
  const Result r2 = Score(g, ToPolyData(bad));
  EXPECT_NE(m2.Errors.find("both sides"), std::string::npos) << m2.Errors;
  EXPECT_EQ(r2["Triangle quality"].Computed, 1);
}

TEST(TissueQualityMetrics, PointIdsOutOfRangeAreAClearError)
{
  // The adapter shared with EnergyMeshOptimizer checks the ids before any criterion runs.
  vtkSmartPointer<vtkPolyData> mesh = ToPolyData(CubeCell(1.0));
  const vtkIdType bad[3] = { 0, 1, mesh->GetNumberOfPoints() + 5 };
  mesh->GetPolys()->ReplaceCellAtId(2, 3, bad);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, mesh);
  EXPECT_NE(messages.Errors.find("uses point id"), std::string::npos) << messages.Errors;
  EXPECT_TRUE(r.Names.empty());
}

TEST(TissueQualityMetrics, TwoTrianglesOnTheSamePointsAreAClearError)
{
  // The second copy turned round, with other labels (3 on one side, the exterior on the other).
  TestMesh bad = CubeCell(1.0);
  const auto t = bad.Triangles[0];
  bad.AddTriangle(t[2], t[1], t[0], 3, 1);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, ToPolyData(bad));
  EXPECT_NE(messages.Errors.find("same three points"), std::string::npos) << messages.Errors;
  EXPECT_TRUE(r.Names.empty());
}

TEST(TissueQualityMetrics, NonFinitePointsDoNotCrash)
{
  auto image = ThreeCellImage();
  TestMesh m = VoxelFaceMesh(image);
  m.Points[3][1] = std::nan("");
  m.Points[7][0] = std::numeric_limits<double>::infinity();
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, ToPolyData(m), image, ImageCorners(image));
  ASSERT_EQ(r.Names.size(), static_cast<size_t>(TissueQualityMetrics::NumberOfCriteria()));
  EXPECT_NE(messages.Warnings.find("convex hull failed"), std::string::npos) << messages.Warnings;
}

TEST(TissueQualityMetrics, SameResultWithOneAndTwoThreads)
{
  auto image = LabelImage(20, 18, 16, [](int i, int j, int k) {
    if (i < 1 || j < 1 || k < 1 || i > 18 || j > 16 || k > 14)
      return 1;
    return 2 + (i / 5) + 4 * (j / 6) + 12 * ((k + i % 2) / 7);
  });
  auto mesh = ToPolyData(VoxelFaceMesh(image));
  auto corners = ImageCorners(image);
  std::vector<std::vector<double>> results;
  vtkSMPTools::SetBackend("STDThread"); // this test program's choice: threads, then a count
  for (int threads : { 1, 2 })
  {
    vtkSMPTools::Initialize(threads);
    EXPECT_EQ(vtkSMPTools::GetEstimatedNumberOfThreads(), threads);
    vtkNew<TissueQualityMetrics> f;
    const Result r = Score(f, mesh, image, corners);
    std::vector<double> all;
    for (vtkIdType c = 0; c < r.Cells->GetNumberOfColumns(); ++c)
      for (vtkIdType i = 0; i < r.Cells->GetNumberOfRows(); ++i)
        all.push_back(r.Cells->GetValue(i, c).ToDouble());
    for (vtkIdType i = 0; i < r.Criteria->GetNumberOfRows(); ++i)
      all.push_back(r.Criteria->GetValueByName(i, "Value").ToDouble());
    results.push_back(all);
  }
  vtkSMPTools::Initialize(0);
  ASSERT_EQ(results[0].size(), results[1].size());
  ASSERT_GT(results[0].size(), 100u);
  for (size_t i = 0; i < results[0].size(); ++i)
  {
    // Bit for bit (NaN included).
    EXPECT_EQ(std::memcmp(&results[0][i], &results[1][i], sizeof(double)), 0)
      << "value " << i << ": " << results[0][i] << " vs " << results[1][i];
  }
}

namespace
{
// The mesh of a label image: CellComplexMesher's default output when it is in the build, the
// voxel-face mesh otherwise.
vtkSmartPointer<vtkPolyData> MeshOf(vtkImageData* image, std::string& how)
{
#ifdef TISSUEMESH_HAVE_MESHER
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->Update();
  how = "CellComplexMesher";
  return vtkPolyData::SafeDownCast(mesher->GetOutputDataObject(0));
#else
  how = "voxel-face mesh (no CellComplexMesher in this build)";
  return ToPolyData(VoxelFaceMesh(image));
#endif
}

// Checks that hold on any tissue mesh: a cell's volume never exceeds its hull's, the per-cell
// exterior areas add up to the area of the exterior triangles.
void CheckInvariants(const Result& r, vtkPolyData* mesh)
{
  for (vtkIdType i = 0; i < r.Cells->GetNumberOfRows(); ++i)
  {
    if (r.Cells->GetValueByName(i, "Closed").ToInt())
    {
      const double v = r.Cells->GetValueByName(i, "MeshVolume").ToDouble();
      const double h = r.Cells->GetValueByName(i, "HullVolume").ToDouble();
      EXPECT_LE(v, h * (1 + 1e-9)) << "cell " << r.Cells->GetValueByName(i, "Label").ToString();
      EXPECT_GT(v, 0.0);
    }
  }
  double exterior = 0, sum = 0;
  vtkDataArray* labels = mesh->GetCellData()->GetArray("CellLabels");
  for (vtkIdType t = 0; t < mesh->GetNumberOfCells(); ++t)
  {
    if (labels->GetComponent(t, 0) == 1 || labels->GetComponent(t, 1) == 1)
    {
      double p[3][3];
      vtkIdType n;
      const vtkIdType* ids;
      mesh->GetCellPoints(t, n, ids);
      for (int k = 0; k < 3; ++k)
        mesh->GetPoint(ids[k], p[k]);
      double u[3], w[3], c[3];
      vtkMath::Subtract(p[1], p[0], u);
      vtkMath::Subtract(p[2], p[0], w);
      vtkMath::Cross(u, w, c);
      exterior += 0.5 * vtkMath::Norm(c);
    }
  }
  for (vtkIdType i = 0; i < r.Cells->GetNumberOfRows(); ++i)
    sum += r.Cells->GetValueByName(i, "ExteriorArea").ToDouble();
  EXPECT_NEAR(sum, exterior, 1e-9 * exterior);
}
} // namespace

TEST(TissueQualityMetrics, RealCrop)
{
  vtkSmartPointer<vtkImageData> image = ReadSharedImage("sam-crop-114cells.mha");
  if (!image)
  {
    GTEST_SKIP() << "shared data file 'sam-crop-114cells.mha' is absent: test skipped";
  }
  std::string how;
  vtkSmartPointer<vtkPolyData> mesh = MeshOf(image, how);
  ASSERT_TRUE(mesh && mesh->GetNumberOfCells() > 0);
  vtkSmartPointer<vtkPolyData> corners = ImageCorners(image);
  vtkNew<TissueQualityMetrics> f;
  Messages messages(f);
  const Result r = Score(f, mesh, image, corners);
  EXPECT_TRUE(messages.Errors.empty()) << messages.Errors;
  std::cout << "sam-crop-114cells, " << how << ": " << mesh->GetNumberOfCells() << " triangles, "
            << r.Cells->GetNumberOfRows() << " cells, " << corners->GetNumberOfPoints()
            << " image corners\n";
  for (size_t i = 0; i < r.Names.size(); ++i)
  {
    std::cout << "  " << r.Names[i] << ": " << r[r.Names[i]].Value << " ("
              << r.Criteria->GetValueByName(i, "Count").ToString() << ") " << r[r.Names[i]].Note
              << "\n";
  }
  for (const char* name : Seven)
  {
    EXPECT_EQ(r[name].Computed, 1) << name << ": " << r[name].Note;
    EXPECT_GE(r[name].Value, 0.0) << name;
    EXPECT_LE(r[name].Value, 1.0) << name;
  }
  EXPECT_GE(r.Cells->GetNumberOfRows(), 100);
  CheckInvariants(r, mesh);
  // A usable mesh of the crop: most cells meshed, mean volume error and overlap within 40 %.
  EXPECT_GT(r["Cell coverage"].Value, 0.9);
  EXPECT_GT(r["Region consistency"].Value, 0.6);
  EXPECT_GT(r["Region consistency (Dice)"].Value, 0.6);
}

#ifdef TISSUEMESH_HAVE_SYNTHETIC_SOURCE
TEST(TissueQualityMetrics, SyntheticTissueVolumes)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetNumberOfCells(40);
  source->Update();
  auto* image = vtkImageData::SafeDownCast(source->GetOutputDataObject(0));
  auto* corners = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  auto* truth = vtkTable::SafeDownCast(source->GetOutputDataObject(2));
  ASSERT_TRUE(image && corners && truth);
  ASSERT_EQ(truth->GetNumberOfRows(), 40);
  auto truthOf = [&](const char* column, int64_t label) {
    for (vtkIdType i = 0; i < truth->GetNumberOfRows(); ++i)
      if (truth->GetValueByName(i, "Label").ToLongLong() == label)
        return truth->GetValueByName(i, column).ToDouble();
    ADD_FAILURE() << "label " << label << " not in the source's table";
    return std::nan("");
  };

  // The voxel-face mesh: image and mesh volumes are the source's voxel volumes, exactly.
  {
    auto mesh = ToPolyData(VoxelFaceMesh(image));
    vtkNew<TissueQualityMetrics> f;
    const Result r = Score(f, mesh, image, corners);
    ASSERT_EQ(r.Cells->GetNumberOfRows(), 40);
    for (vtkIdType i = 0; i < 40; ++i)
    {
      const int64_t label = r.Cells->GetValueByName(i, "Label").ToLongLong();
      const double voxels = truthOf("VoxelVolume", label);
      EXPECT_DOUBLE_EQ(r.Cell("ImageVolume", label), voxels) << label;
      EXPECT_NEAR(r.Cell("MeshVolume", label), voxels, 1e-9 * voxels) << label;
      EXPECT_DOUBLE_EQ(r.Cell("Dice", label), 1.0) << label;
      EXPECT_EQ(r.Cell("OnSurface", label), truthOf("OnSurface", label)) << label;
    }
    EXPECT_NEAR(r["Region consistency"].Value, 1.0, 1e-9);
  }

  // The mesher's mesh against the exact (convex) cells.
#ifdef TISSUEMESH_HAVE_MESHER
  std::string how;
  auto mesh = MeshOf(image, how);
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, mesh, image, corners);
  double sumError = 0, sumVoxelError = 0;
  int n = 0;
  for (vtkIdType i = 0; i < r.Cells->GetNumberOfRows(); ++i)
  {
    if (!r.Cells->GetValueByName(i, "Closed").ToInt())
      continue;
    const int64_t label = r.Cells->GetValueByName(i, "Label").ToLongLong();
    const double exact = truthOf("ExactVolume", label);
    const double mv = r.Cell("MeshVolume", label);
    sumError += std::abs(mv - exact) / exact;
    sumVoxelError += std::abs(truthOf("VoxelVolume", label) - exact) / exact;
    ++n;
  }
  ASSERT_GE(n, 36) << "most cells meshed and closed";
  std::cout << "synthetic, " << how << ": " << n << " closed cells, mean |V_mesh - V_exact| / "
            << "V_exact = " << sumError / n << " (voxels vs exact: " << sumVoxelError / n
            << "); convexity " << r["Cell convexity"].Value << ", region "
            << r["Region consistency"].Value << ", points " << r["Interest point preservation"].Value
            << ", angles " << r["Surface arrangement"].Value << "\n";
  EXPECT_LT(sumError / n, 0.15);
  // The exact cells are convex; the mesh of their voxels is less so (about 0.77 here): vertices
  // follow the voxel staircase.
  EXPECT_GT(r["Cell convexity"].Value, 0.6);
  CheckInvariants(r, mesh);
  for (const char* name : Seven)
  {
    EXPECT_EQ(r[name].Computed, 1) << name << ": " << r[name].Note;
  }
#endif
}
#endif

TEST(TissueQualityMetrics, VoxelMeshReachesTheImageReference)
{
  // The voxel-face mesh is the segmentation itself: its convexity is the voxel cells' (the hull
  // of its vertices is the hull of the voxels' corners), cell by cell and in the reference.
  auto image = ThreeCellImage();
  auto mesh = ToPolyData(VoxelFaceMesh(image));
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, mesh, image, ImageCorners(image));
  vtkAbstractArray* reference = r.Criteria->GetColumnByName("ImageReference");
  ASSERT_NE(reference, nullptr);
  const double convexity = r.Criteria->GetValueByName(2, "ImageReference").ToDouble();
  EXPECT_NEAR(convexity, r["Cell convexity"].Value, 1e-9);
  EXPECT_LT(convexity, 1.0);
  for (int64_t label : { 5, 9 })
  {
    EXPECT_NEAR(r.Cell("VoxelConvexity", label), r.Cell("Convexity", label), 1e-9) << label;
  }
  for (int row : { 0, 1, 7, 8, 11 })
  {
    EXPECT_DOUBLE_EQ(r.Criteria->GetValueByName(row, "ImageReference").ToDouble(), 1.0) << row;
  }
  for (int row : { 4, 5, 6, 9, 10 })
  {
    EXPECT_TRUE(std::isnan(r.Criteria->GetValueByName(row, "ImageReference").ToDouble())) << row;
  }
  // Without it, the column is NaN throughout and the criteria are the same.
  vtkNew<TissueQualityMetrics> g;
  g->SetComputeImageReference(false);
  const Result s = Score(g, mesh, image, ImageCorners(image));
  EXPECT_TRUE(std::isnan(s.Criteria->GetValueByName(2, "ImageReference").ToDouble()));
  EXPECT_EQ(s["Cell convexity"].Value, r["Cell convexity"].Value);
}

TEST(TissueQualityMetrics, RefinementRoundsAreNoted)
{
  auto mesh = ToPolyData(CubeCell(1.0));
  vtkNew<TissueQualityMetrics> plain;
  const Result before = Score(plain, mesh);
  EXPECT_EQ(before["Mesh lightness"].Note.find("refinement"), std::string::npos);
  vtkNew<vtkTypeInt64Array> rounds, added;
  rounds->SetName("RefinementRounds");
  rounds->InsertNextValue(3);
  added->SetName("RefinementTriangles");
  added->InsertNextValue(1234);
  mesh->GetFieldData()->AddArray(rounds);
  mesh->GetFieldData()->AddArray(added);
  vtkNew<TissueQualityMetrics> f;
  const Result r = Score(f, mesh);
  for (const char* row : { "Mesh lightness", "Size homogeneity" })
  {
    EXPECT_NE(r[row].Note.find("3 extra refinement round(s) of the mesher added 1234 triangles"),
      std::string::npos)
      << row << ": " << r[row].Note;
  }
  EXPECT_EQ(r["Mesh lightness"].Value, before["Mesh lightness"].Value);
}
