// SPDX-License-Identifier: BSD-3-Clause
// EnergyMeshOptimizer as a VTK filter on a hand-built conformal tissue: output arrays, topology
// unchanged, no folded triangle, corners reaching their image twins, 1 vs 2 threads bit for
// bit, progress and abort, and every bad input giving a clear error (or documented clamping).
#include "EnergyMeshOptimizer.h"
#include "TestMeshOptimizationGrid.h"
#include "TissueMeshTesting.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>

using tissuemesh::testing::GridTissue;
using tissuemesh::testing::MakeGridTissue;
using tissuemesh::testing::Messages;
using tissuemesh::testing::Perturb;

namespace
{
vtkSmartPointer<vtkPolyData> ToPolyData(const GridTissue& g, const std::vector<double>& points)
{
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  const vtkIdType n = static_cast<vtkIdType>(points.size() / 3);
  pts->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    pts->SetPoint(i, points.data() + 3 * i);
  }
  mesh->SetPoints(pts);
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("CellLabels");
  labels->SetNumberOfComponents(2);
  std::vector<std::set<int64_t>> cells(n);
  for (size_t t = 0; t < g.Triangles.size(); ++t)
  {
    const vtkIdType ids[3] = { g.Triangles[t][0], g.Triangles[t][1], g.Triangles[t][2] };
    polys->InsertNextCell(3, ids);
    const vtkTypeInt64 l[2] = { g.Labels[t][0], g.Labels[t][1] };
    labels->InsertNextTypedTuple(l);
    for (vtkIdType id : ids)
    {
      cells[id].insert(g.Labels[t][0]);
      cells[id].insert(g.Labels[t][1]);
    }
  }
  mesh->SetPolys(polys);
  mesh->GetCellData()->AddArray(labels);
  vtkNew<vtkUnsignedCharArray> count;
  count->SetName("CellCount");
  count->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    count->SetValue(i, static_cast<unsigned char>(cells[i].size()));
  }
  mesh->GetPointData()->AddArray(count);
  return mesh;
}

// A pseudo-gradient-like image with maxima on the grid's walls, anisotropic spacing.
vtkSmartPointer<vtkImageData> WallImage(const GridTissue& g, double margin)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  const double spacing[3] = { 0.5, 0.5, 0.75 };
  const double period = g.M * g.Step;
  int dims[3];
  for (int a = 0; a < 3; ++a)
  {
    dims[a] = static_cast<int>(std::ceil((g.N[a] * period + 2 * margin) / spacing[a])) + 1;
  }
  image->SetDimensions(dims);
  image->SetSpacing(spacing);
  image->SetOrigin(-margin, -margin, -margin);
  vtkNew<vtkFloatArray> values;
  values->SetName("LabelGradient");
  values->SetNumberOfTuples(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2]);
  vtkIdType n = 0;
  const double k = 2 * M_PI / period;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        const double p[3] = { -margin + x * spacing[0], -margin + y * spacing[1],
          -margin + z * spacing[2] };
        values->SetValue(n++,
          static_cast<float>(3 + std::cos(k * p[0]) + std::cos(k * p[1]) + std::cos(k * p[2])));
      }
  image->GetPointData()->AddArray(values);
  // The cells' image volumes, as LabelGradientFilter writes them: cubes of side M * Step.
  vtkNew<vtkTypeInt64Array> ids;
  ids->SetName("CellVolumeLabels");
  vtkNew<vtkDoubleArray> volumes;
  volumes->SetName("CellVolumes");
  for (int c = 0; c < g.N[0] * g.N[1] * g.N[2]; ++c)
  {
    ids->InsertNextValue(2 + c);
    volumes->InsertNextValue(period * period * period);
  }
  image->GetFieldData()->AddArray(ids);
  image->GetFieldData()->AddArray(volumes);
  return image;
}

// Image corners: for each label tuple of the vertices touched by exactly 4 cells, the unperturbed
// position of the first such vertex (in a grid of cubes 4 cells meet along whole lines, so a
// tuple is shared by several vertices; the nearest mesh vertex is the one matched).
vtkSmartPointer<vtkPolyData> ExactCorners(const GridTissue& g, vtkPolyData* mesh)
{
  std::vector<std::set<int64_t>> cells(g.NumberOfPoints());
  for (size_t t = 0; t < g.Triangles.size(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      cells[g.Triangles[t][k]].insert(g.Labels[t][0]);
      cells[g.Triangles[t][k]].insert(g.Labels[t][1]);
    }
  }
  (void)mesh;
  auto corners = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> pts;
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("CornerLabels");
  labels->SetNumberOfComponents(4);
  vtkNew<vtkCellArray> verts;
  std::set<std::set<int64_t>> seen;
  for (int64_t v = 0; v < g.NumberOfPoints(); ++v)
  {
    if (cells[v].size() == 4 && seen.insert(cells[v]).second)
    {
      const vtkIdType id = pts->InsertNextPoint(g.Points.data() + 3 * v);
      verts->InsertNextCell(1, &id);
      vtkTypeInt64 t[4];
      std::copy(cells[v].begin(), cells[v].end(), t);
      labels->InsertNextTypedTuple(t);
    }
  }
  corners->SetPoints(pts);
  corners->SetVerts(verts);
  corners->GetPointData()->AddArray(labels);
  return corners;
}

struct Scene
{
  GridTissue Grid;
  std::vector<double> Initial;
  vtkSmartPointer<vtkPolyData> Mesh;
  vtkSmartPointer<vtkImageData> Gradient;
  vtkSmartPointer<vtkPolyData> Corners;
};

Scene MakeScene(double noise = 0.5, int n = 3)
{
  Scene s;
  s.Grid = MakeGridTissue(n, n, n - 1, 4, 1.5); // cells of 6 units, lattice step 1.5
  s.Initial = s.Grid.Points;
  Perturb(s.Initial, noise, 21);
  s.Mesh = ToPolyData(s.Grid, s.Initial);
  s.Gradient = WallImage(s.Grid, 3.0);
  s.Corners = ExactCorners(s.Grid, s.Mesh);
  return s;
}

vtkDataArray* Field(vtkPolyData* p, const char* name)
{
  return p->GetFieldData()->GetArray(name);
}
} // namespace

TEST(EnergyMeshOptimizer, DefaultsAreThePapers)
{
  vtkNew<EnergyMeshOptimizer> o;
  EXPECT_EQ(o->GetIterations(), 20);
  EXPECT_EQ(o->GetMaximumStep(), 1.0);
  EXPECT_EQ(o->GetGradientWeight(), 0.17);
  EXPECT_EQ(o->GetPlanarityWeight(), 0.47);
  EXPECT_EQ(o->GetLineWeight(), 1.3);
  EXPECT_EQ(o->GetQualityWeight(), 2.0);
  EXPECT_EQ(o->GetSizeWeight(), 0.005);
  EXPECT_EQ(o->GetBackgroundLabel(), 1);
  EXPECT_TRUE(o->GetPreventFoldOvers());
  EXPECT_EQ(o->GetNumberOfInputPorts(), 3);
  // Beyond the paper: the image volumes are held (0 gives the paper's free descent).
  EXPECT_EQ(o->GetVolumeConstraint(), 1.0);
  EXPECT_TRUE(o->GetAdaptiveStep());
}

TEST(EnergyMeshOptimizer, FullEnergyOnAPerturbedTissue)
{
  Scene s = MakeScene();
  vtkNew<EnergyMeshOptimizer> o;
  o->SetInputData(0, s.Mesh);
  o->SetInputData(1, s.Gradient);
  o->SetInputData(2, s.Corners);
  Messages m(o);
  o->Update();
  ASSERT_TRUE(m.Errors.empty()) << m.Errors;
  EXPECT_TRUE(m.Warnings.empty()) << m.Warnings;
  vtkPolyData* out = o->GetOutput();

  // Topology unchanged: same triangles, same labels, same arrays.
  ASSERT_EQ(out->GetNumberOfPoints(), s.Mesh->GetNumberOfPoints());
  ASSERT_EQ(out->GetNumberOfPolys(), s.Mesh->GetNumberOfPolys());
  vtkIdType n1, n2;
  const vtkIdType *a, *b;
  for (vtkIdType c = 0; c < out->GetNumberOfPolys(); ++c)
  {
    out->GetPolys()->GetCellAtId(c, n1, a);
    s.Mesh->GetPolys()->GetCellAtId(c, n2, b);
    ASSERT_EQ(n1, 3);
    ASSERT_EQ(n2, 3);
    ASSERT_TRUE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) << "triangle " << c;
  }
  EXPECT_EQ(out->GetCellData()->GetArray("CellLabels"), s.Mesh->GetCellData()->GetArray("CellLabels"));
  EXPECT_NE(out->GetPointData()->GetArray("CellCount"), nullptr);

  // Displacement = output - input.
  vtkDataArray* disp = out->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  EXPECT_EQ(disp->GetDataType(), VTK_DOUBLE);
  ASSERT_EQ(disp->GetNumberOfComponents(), 3);
  double maxDisp = 0;
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i)
  {
    double p[3];
    out->GetPoint(i, p);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(disp->GetComponent(i, k), p[k] - s.Initial[3 * i + k], 1e-12);
      maxDisp = std::max(maxDisp, std::fabs(disp->GetComponent(i, k)));
    }
  }
  EXPECT_GT(maxDisp, 0.01);

  // Energy history: 21 values per term, total = weighted sum, total decreasing overall.
  const char* names[6] = { "EnergyGradient", "EnergyPlanarity", "EnergyLine", "EnergyQuality",
    "EnergySize", "EnergyTotal" };
  for (const char* name : names)
  {
    ASSERT_NE(Field(out, name), nullptr) << name;
    EXPECT_EQ(Field(out, name)->GetNumberOfTuples(), 21) << name;
  }
  const double w[5] = { 0.17, 0.47, 1.3, 2.0, 0.005 };
  for (vtkIdType i = 0; i < 21; ++i)
  {
    double total = 0;
    for (int t = 0; t < 5; ++t)
    {
      total += w[t] * Field(out, names[t])->GetTuple1(i);
    }
    EXPECT_NEAR(total, Field(out, "EnergyTotal")->GetTuple1(i), 1e-9 * std::fabs(total));
  }
  for (const char* name : names)
  {
    std::printf("%-16s", name);
    for (vtkIdType i = 0; i < 21; i += 2)
    {
      std::printf(" %9.4g", Field(out, name)->GetTuple1(i));
    }
    std::printf("\n");
  }
  std::printf("VolumeError     ");
  for (vtkIdType i = 0; i < 21; i += 2)
  {
    std::printf(" %9.4g", Field(out, "VolumeError")->GetTuple1(i));
  }
  std::printf("\n");
  std::printf("RejectedMoves   ");
  for (vtkIdType i = 0; i < 20; i += 2)
  {
    std::printf(" %9.4g", Field(out, "RejectedMoves")->GetTuple1(i));
  }
  std::printf("\n");
  const double e0 = Field(out, "EnergyTotal")->GetTuple1(0), e20 = Field(out, "EnergyTotal")->GetTuple1(20);
  EXPECT_LT(e20, e0);
  // The image attachment improves. Planarity need not here: on these very noisy faces (noise a
  // third of an edge) the triangle quality term, at the paper's weight four times planarity's,
  // moves vertices out of the faces' planes (with QualityWeight 0 planarity falls). The real
  // meshes' planarity residual is asserted in TestMeshOptimizerIntegration.
  EXPECT_LT(Field(out, "EnergyGradient")->GetTuple1(20), Field(out, "EnergyGradient")->GetTuple1(0));

  // The cells keep their image volumes (the perturbed input is off by a few per cent).
  ASSERT_NE(Field(out, "VolumeError"), nullptr);
  ASSERT_EQ(Field(out, "VolumeError")->GetNumberOfTuples(), 21);
  EXPECT_EQ(Field(out, "VolumeTargets")->GetTuple1(0), 3 * 3 * 2);
  std::printf("VolumeError %.4f -> %.2e\n", Field(out, "VolumeError")->GetTuple1(0),
    Field(out, "VolumeError")->GetTuple1(20));
  // (The fold-over guard holds back some vertices each iteration, whose moves the correction
  // then cannot use; the error ends at 0.1-0.3 % here and on the real meshes.)
  EXPECT_GT(Field(out, "VolumeError")->GetTuple1(0), 0.02);
  EXPECT_LT(Field(out, "VolumeError")->GetTuple1(20), 0.01);
  EXPECT_LT(Field(out, "VolumeError")->GetTuple1(20), Field(out, "VolumeError")->GetTuple1(0) / 3);

  // No folded triangle, and the counts are reported.
  ASSERT_NE(Field(out, "InvertedTriangles"), nullptr);
  EXPECT_EQ(Field(out, "InvertedTriangles")->GetTuple1(0), 0);
  EXPECT_EQ(Field(out, "DegenerateTriangles")->GetTuple1(0), 0);
  EXPECT_EQ(Field(out, "RejectedMoves")->GetNumberOfTuples(), 20);

  // Every image corner has a mesh twin here; each travelled exactly to it.
  const vtkIdType matched = static_cast<vtkIdType>(Field(out, "MatchedCorners")->GetTuple1(0));
  EXPECT_EQ(matched, s.Corners->GetNumberOfPoints());
  EXPECT_GT(matched, 10);
  std::map<vtkIdType, vtkIdType> cornerOf; // mesh vertex -> corner id, by position of the grid
  vtkIdType atTarget = 0;
  for (vtkIdType c = 0; c < s.Corners->GetNumberOfPoints(); ++c)
  {
    double target[3];
    s.Corners->GetPoint(c, target);
    double best = 1e300;
    for (vtkIdType v = 0; v < out->GetNumberOfPoints(); ++v)
    {
      double p[3];
      out->GetPoint(v, p);
      best = std::min(best, std::hypot(p[0] - target[0], p[1] - target[1], p[2] - target[2]));
    }
    atTarget += best < 1e-9 ? 1 : 0;
  }
  // The fold-over guard may hold a corner back in the last iterations; nearly all arrive.
  EXPECT_GE(atTarget, matched * 9 / 10);
  std::printf("%lld of %lld matched corners exactly at their image corner\n",
    static_cast<long long>(atTarget), static_cast<long long>(matched));
}

TEST(EnergyMeshOptimizer, WithoutImageInputsTheImageTermIsOff)
{
  Scene s = MakeScene();
  vtkNew<EnergyMeshOptimizer> o;
  o->SetInputData(0, s.Mesh);
  Messages m(o);
  o->Update();
  ASSERT_TRUE(m.Errors.empty()) << m.Errors;
  vtkPolyData* out = o->GetOutput();
  EXPECT_EQ(Field(out, "EnergyGradient")->GetTuple1(0), 0.0);
  EXPECT_EQ(Field(out, "EnergyGradient")->GetTuple1(20), 0.0);
  EXPECT_EQ(Field(out, "MatchedCorners")->GetTuple1(0), 0.0);
  // Lengths are measured in the mean edge length of the input (LengthUnit 0), steps in physical
  // units (no voxel without a gradient image).
  {
    double sum = 0;
    int n = 0;
    std::set<std::pair<vtkIdType, vtkIdType>> edges;
    vtkIdType npts;
    const vtkIdType* ids;
    for (s.Mesh->GetPolys()->InitTraversal(); s.Mesh->GetPolys()->GetNextCell(npts, ids);)
    {
      for (int k = 0; k < 3; ++k)
      {
        const vtkIdType a = std::min(ids[k], ids[(k + 1) % 3]), b = std::max(ids[k], ids[(k + 1) % 3]);
        if (edges.insert({ a, b }).second)
        {
          double pa[3], pb[3];
          s.Mesh->GetPoint(a, pa);
          s.Mesh->GetPoint(b, pb);
          sum += std::sqrt(vtkMath::Distance2BetweenPoints(pa, pb));
          ++n;
        }
      }
    }
    EXPECT_NEAR(Field(out, "OptimizerLengthUnit")->GetTuple1(0), sum / n, 1e-12 * sum / n);
    EXPECT_EQ(Field(out, "OptimizerVoxelSize")->GetTuple1(0), 1.0);
  }
  EXPECT_LT(Field(out, "EnergyTotal")->GetTuple1(20), Field(out, "EnergyTotal")->GetTuple1(0));
  EXPECT_EQ(Field(out, "InvertedTriangles")->GetTuple1(0), 0);
  EXPECT_EQ(Field(out, "DegenerateTriangles")->GetTuple1(0), 0);
}

namespace
{
// The optimiser on the scene's mesh, its gradient image carrying `fields` instead of its own
// field data: the output's field data and the messages.
struct FieldRun
{
  vtkSmartPointer<vtkFieldData> Output;
  std::string Errors, Warnings;
};

FieldRun RunWithGradientFields(const Scene& s, vtkFieldData* fields, double volumeConstraint = 1)
{
  vtkNew<vtkImageData> gradient;
  gradient->ShallowCopy(s.Gradient);
  gradient->SetFieldData(fields);
  vtkNew<EnergyMeshOptimizer> o;
  o->SetInputData(0, s.Mesh);
  o->SetInputData(1, gradient);
  o->SetVolumeConstraint(volumeConstraint);
  Messages m(o);
  o->Update();
  return { o->GetOutput()->GetFieldData(), m.Errors, m.Warnings };
}
} // namespace

TEST(EnergyMeshOptimizer, OutputArraysCanBeReallocatedAndFreedByVTK)
{
  // The output points and Displacement live in memory the filter keeps for reuse, freed by VTK
  // through a free function of the filter's; VTK keeps that function when it replaces the memory
  // with its own (Allocate, Initialize and Insert...), which must then go to free().
  Scene s = MakeScene();
  vtkNew<EnergyMeshOptimizer> o;
  o->SetInputData(0, s.Mesh);
  o->SetIterations(2);
  for (int run = 0; run < 2; ++run) // the second run takes the first run's blocks
  {
    o->Modified();
    o->Update();
  }
  vtkNew<vtkPolyData> kept;
  kept->ShallowCopy(o->GetOutput());
  const vtkIdType n = kept->GetNumberOfPoints();
  ASSERT_GT(n, 0);
  vtkDataArray* points = kept->GetPoints()->GetData();
  const double last = points->GetComponent(n - 1, 2);
  points->Allocate(6 * n); // new memory from VTK's malloc, the free function kept
  points->SetNumberOfTuples(2 * n);
  points->SetComponent(2 * n - 1, 2, last);
  vtkDataArray* displacement = kept->GetPointData()->GetArray("Displacement");
  ASSERT_NE(displacement, nullptr);
  displacement->Initialize();
  const double d[3] = { 1, 2, 3 };
  for (vtkIdType i = 0; i < n + 5; ++i)
  {
    displacement->InsertNextTuple(d);
  }
  o->SetInputData(0, nullptr); // the filter's output no longer shares the arrays
  o->GetOutput()->Initialize();
  EXPECT_EQ(points->GetComponent(2 * n - 1, 2), last);
  EXPECT_EQ(displacement->GetNumberOfTuples(), n + 5);
  EXPECT_EQ(displacement->GetComponent(n + 4, 2), 3.0);
  kept->Initialize(); // frees both arrays
}

TEST(EnergyMeshOptimizer, WithoutCellVolumesTheVolumesAreFree)
{
  Scene s = MakeScene();
  vtkFieldData* own = s.Gradient->GetFieldData();
  for (int variant = 0; variant < 3; ++variant)
  {
    vtkNew<vtkFieldData> fields;
    if (variant == 1) // one array only
    {
      fields->AddArray(own->GetArray("CellVolumes"));
    }
    else if (variant == 2) // lengths that do not match
    {
      fields->AddArray(own->GetArray("CellVolumes"));
      vtkNew<vtkTypeInt64Array> ids;
      ids->SetName("CellVolumeLabels");
      ids->InsertNextValue(2);
      fields->AddArray(ids);
    }
    const FieldRun r = RunWithGradientFields(s, fields);
    EXPECT_TRUE(r.Errors.empty()) << r.Errors;
    EXPECT_NE(r.Warnings.find("the cell volumes are left free"), std::string::npos)
      << "variant " << variant << ": " << r.Warnings;
    EXPECT_EQ(r.Output->GetArray("VolumeTargets")->GetTuple1(0), 0);
    EXPECT_EQ(r.Output->GetArray("VolumeError")->GetTuple1(20), 0);
  }
  // Image volumes twice the mesh's: the Gradient input is not of this mesh's image, and the
  // user is told.
  {
    vtkNew<vtkFieldData> fields;
    fields->AddArray(own->GetArray("CellVolumeLabels"));
    vtkNew<vtkDoubleArray> doubled;
    doubled->DeepCopy(own->GetArray("CellVolumes"));
    for (vtkIdType i = 0; i < doubled->GetNumberOfTuples(); ++i)
    {
      doubled->SetValue(i, 2 * doubled->GetValue(i));
    }
    fields->AddArray(doubled);
    const FieldRun r = RunWithGradientFields(s, fields);
    EXPECT_TRUE(r.Errors.empty()) << r.Errors;
    EXPECT_NE(r.Warnings.find("was the Gradient computed from the label image"), std::string::npos)
      << r.Warnings;
  }
  // VolumeConstraint 0: the arrays are not needed and nothing is said.
  vtkNew<vtkFieldData> none;
  const FieldRun bare = RunWithGradientFields(s, none, 0);
  EXPECT_TRUE(bare.Warnings.empty()) << bare.Warnings;
}

TEST(EnergyMeshOptimizer, OneAndTwoThreadsGiveTheSameBits)
{
  // Large enough (about 8 k vertices, 20 k triangles) for the loops to be split across threads.
  Scene s = MakeScene(0.5, 6);
  ASSERT_GT(s.Mesh->GetNumberOfPoints(), 2 * 4096); // loops of 4096 or more run in parallel
  std::vector<double> results[2];
  for (int threads = 1; threads <= 2; ++threads)
  {
    vtkSMPTools::Initialize(threads);
    vtkNew<EnergyMeshOptimizer> o;
    o->SetInputData(0, s.Mesh);
    o->SetInputData(1, s.Gradient);
    o->SetInputData(2, s.Corners);
    o->Update();
    vtkPolyData* out = o->GetOutput();
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i)
    {
      double p[3];
      out->GetPoint(i, p);
      results[threads - 1].insert(results[threads - 1].end(), p, p + 3);
    }
    results[threads - 1].push_back(Field(out, "EnergyTotal")->GetTuple1(20));
  }
  std::printf("SMP backend %s, threads now %d\n", vtkSMPTools::GetBackend(),
    vtkSMPTools::GetEstimatedNumberOfThreads());
  ASSERT_EQ(results[0].size(), results[1].size());
  EXPECT_EQ(0, std::memcmp(results[0].data(), results[1].data(), results[0].size() * sizeof(double)));
  vtkSMPTools::Initialize(0);
}

TEST(EnergyMeshOptimizer, WithoutSafeguardCountsAreReported)
{
  // The paper's plain descent with a large step on a strongly perturbed tissue: the counts are
  // reported (whatever they are), and the safeguard brings them to 0.
  Scene s = MakeScene(0.7);
  for (bool guard : { false, true })
  {
    vtkNew<EnergyMeshOptimizer> o;
    o->SetInputData(0, s.Mesh);
    o->SetInputData(1, s.Gradient);
    o->SetMaximumStep(3.0);
    o->SetGradientWeight(2.0);
    o->SetPreventFoldOvers(guard);
    Messages m(o);
    o->Update();
    const double inverted = Field(o->GetOutput(), "InvertedTriangles")->GetTuple1(0);
    const double degenerate = Field(o->GetOutput(), "DegenerateTriangles")->GetTuple1(0);
    std::printf("PreventFoldOvers %d: %g inverted, %g degenerate\n", guard, inverted, degenerate);
    if (guard)
    {
      EXPECT_EQ(inverted, 0);
      EXPECT_EQ(degenerate, 0);
    }
    else
    {
      EXPECT_EQ(m.Warnings.empty(), inverted + degenerate == 0);
    }
  }
}

TEST(EnergyMeshOptimizer, ProgressAndAbort)
{
  Scene s = MakeScene();
  vtkNew<EnergyMeshOptimizer> o;
  o->SetInputData(0, s.Mesh);
  int events = 0;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetClientData(&events);
  progress->SetCallback([](vtkObject* caller, unsigned long, void* client, void* data) {
    int& n = *static_cast<int*>(client);
    ++n;
    const double value = *static_cast<double*>(data);
    if (value > 0.2 && value < 1.0)
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
    }
  });
  o->AddObserver(vtkCommand::ProgressEvent, progress);
  Messages m(o);
  o->Update();
  EXPECT_GE(events, 3);
  std::printf("%d progress events before the abort took effect: %s\n", events, m.Warnings.c_str());
  // The filter stops after the iteration in progress (the executive then empties the output).
  EXPECT_NE(m.Warnings.find("aborted after"), std::string::npos) << m.Warnings;
  EXPECT_LT(events, 12) << "abort must stop the iterations (one progress event per iteration)";
}

TEST(EnergyMeshOptimizer, NegativeParametersAreClampedToZero)
{
  Scene s = MakeScene();
  vtkNew<EnergyMeshOptimizer> o;
  o->SetGradientWeight(-1);
  o->SetPlanarityWeight(-1);
  o->SetLineWeight(-1);
  o->SetQualityWeight(-1);
  o->SetSizeWeight(-1);
  o->SetMaximumStep(-2);
  o->SetIterations(-5);
  o->SetVolumeConstraint(-1);
  EXPECT_EQ(o->GetVolumeConstraint(), 0);
  o->SetVolumeConstraint(3); // a fraction: at most 1
  EXPECT_EQ(o->GetVolumeConstraint(), 1);
  EXPECT_EQ(o->GetGradientWeight(), 0);
  EXPECT_EQ(o->GetPlanarityWeight(), 0);
  EXPECT_EQ(o->GetLineWeight(), 0);
  EXPECT_EQ(o->GetQualityWeight(), 0);
  EXPECT_EQ(o->GetSizeWeight(), 0);
  EXPECT_EQ(o->GetMaximumStep(), 0);
  EXPECT_EQ(o->GetIterations(), 0);
  // A zero step: nothing moves.
  o->SetIterations(5);
  o->SetQualityWeight(2);
  o->SetInputData(0, s.Mesh);
  o->Update();
  vtkDataArray* disp = o->GetOutput()->GetPointData()->GetArray("Displacement");
  ASSERT_NE(disp, nullptr);
  EXPECT_EQ(disp->GetRange(0)[0], 0.0);
  EXPECT_EQ(disp->GetRange(0)[1], 0.0);
}

class BadInput : public ::testing::Test
{
protected:
  Scene S = MakeScene();
  std::string Run(vtkPolyData* mesh, vtkImageData* gradient = nullptr, vtkPolyData* corners = nullptr,
    std::string* warnings = nullptr)
  {
    vtkNew<EnergyMeshOptimizer> o;
    o->SetInputData(0, mesh);
    if (gradient)
    {
      o->SetInputData(1, gradient);
    }
    if (corners)
    {
      o->SetInputData(2, corners);
    }
    Messages m(o);
    vtkNew<vtkCallbackCommand> quiet; // the executive reports the failure too
    o->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, quiet);
    o->Update();
    if (warnings)
    {
      *warnings = m.Warnings;
    }
    if (!m.Errors.empty())
    {
      EXPECT_EQ(o->GetOutput()->GetNumberOfPoints(), 0);
    }
    return m.Errors;
  }
};

TEST_F(BadInput, MeshWithoutCellLabels)
{
  vtkNew<vtkPolyData> mesh;
  mesh->ShallowCopy(S.Mesh);
  mesh->GetCellData()->RemoveArray("CellLabels");
  EXPECT_NE(Run(mesh).find("CellLabels"), std::string::npos);
}

TEST_F(BadInput, CellLabelsOfTheWrongShape)
{
  vtkNew<vtkPolyData> mesh;
  mesh->DeepCopy(S.Mesh);
  vtkNew<vtkDoubleArray> bad;
  bad->SetName("CellLabels");
  bad->SetNumberOfComponents(2);
  bad->SetNumberOfTuples(mesh->GetNumberOfCells());
  bad->Fill(2.5);
  mesh->GetCellData()->AddArray(bad);
  EXPECT_NE(Run(mesh).find("integer"), std::string::npos);
}

TEST_F(BadInput, NonTriangleCells)
{
  vtkNew<vtkPolyData> mesh;
  mesh->DeepCopy(S.Mesh);
  const vtkIdType quad[4] = { 0, 1, 2, 3 };
  mesh->GetPolys()->InsertNextCell(4, quad);
  vtkTypeInt64 l[2] = { 2, 3 };
  vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"))->InsertNextTypedTuple(l);
  EXPECT_NE(Run(mesh).find("triangles only"), std::string::npos);

  vtkNew<vtkPolyData> withLines;
  withLines->DeepCopy(S.Mesh);
  vtkNew<vtkCellArray> lines;
  const vtkIdType line[2] = { 0, 1 };
  lines->InsertNextCell(2, line);
  withLines->SetLines(lines);
  EXPECT_NE(Run(withLines).find("triangles only"), std::string::npos);
}

TEST_F(BadInput, NaNCoordinates)
{
  vtkNew<vtkPolyData> mesh;
  mesh->DeepCopy(S.Mesh);
  mesh->GetPoints()->SetPoint(7, std::nan(""), 0, 0);
  EXPECT_NE(Run(mesh).find("non-finite"), std::string::npos);
}

TEST_F(BadInput, LabelsEqualOnBothSides)
{
  vtkNew<vtkPolyData> mesh;
  mesh->DeepCopy(S.Mesh);
  mesh->GetCellData()->GetArray("CellLabels")->SetComponent(3, 1, mesh->GetCellData()->GetArray("CellLabels")->GetComponent(3, 0));
  EXPECT_NE(Run(mesh).find("both sides"), std::string::npos);
}

TEST_F(BadInput, GradientImageNotCoveringTheMesh)
{
  // Entirely elsewhere: an error.
  vtkNew<vtkImageData> far;
  far->DeepCopy(S.Gradient);
  far->SetOrigin(1000, 1000, 1000);
  EXPECT_NE(Run(S.Mesh, far).find("does not cover"), std::string::npos);
  // Partly covering: clamped sampling and a warning saying how many vertices are outside.
  vtkNew<vtkImageData> part;
  part->DeepCopy(S.Gradient);
  part->SetOrigin(5, -3, -3);
  std::string warnings;
  EXPECT_EQ(Run(S.Mesh, part, nullptr, &warnings), "");
  EXPECT_NE(warnings.find("outside the Gradient image"), std::string::npos) << warnings;
}

TEST_F(BadInput, GradientImageWithoutLabelGradient)
{
  vtkNew<vtkImageData> image;
  image->DeepCopy(S.Gradient);
  image->GetPointData()->RemoveArray("LabelGradient");
  EXPECT_NE(Run(S.Mesh, image).find("LabelGradient"), std::string::npos);
}

TEST_F(BadInput, CornersWithoutCornerLabels)
{
  vtkNew<vtkPolyData> corners;
  corners->DeepCopy(S.Corners);
  corners->GetPointData()->RemoveArray("CornerLabels");
  EXPECT_NE(Run(S.Mesh, nullptr, corners).find("CornerLabels"), std::string::npos);
}

TEST_F(BadInput, EmptyMeshIsFine)
{
  vtkNew<vtkPolyData> mesh;
  vtkNew<vtkPoints> pts;
  mesh->SetPoints(pts);
  vtkNew<vtkCellArray> polys;
  mesh->SetPolys(polys);
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("CellLabels");
  labels->SetNumberOfComponents(2);
  mesh->GetCellData()->AddArray(labels);
  EXPECT_EQ(Run(mesh), "");
}
