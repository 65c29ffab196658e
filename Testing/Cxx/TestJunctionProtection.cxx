// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMesher with ProtectJunctions: the image's junction lines become chains of mesh
// edges whose triangles belong to exactly that line's cells, their corners become mesh points,
// every cell stays present and closed; on built tissues and on the real 114-cell crop.
#include "CellComplexMesher.h"
#include "CellComplexMeshing.h"
#include "JunctionFeatures.h"
#include "LabelImageBuffer.h"
#include "ScalarTypes.h"
#include "TissueMeshTesting.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt64Array.h"
#include "vtkTypeUInt32Array.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <array>
#include <iostream>
#include <map>
#include <set>
#include <vector>

namespace
{
/// What the edges of the protected lines look like in a mesh.
struct LineCheck
{
  int64_t LineEdges = 0;   ///< edges whose two ends lie on the same line (or its corner)
  int64_t WrongCells = 0;  ///< of those, edges whose triangles' cells are not the line's
  int64_t Lines = 0;       ///< protected lines
  int64_t LinesMeshed = 0; ///< lines with a vertex, or a corner-to-corner edge of their cells
  int64_t Corners = 0;     ///< mesh points marked as corners
};

LineCheck CheckLines(vtkPolyData* mesh)
{
  LineCheck check;
  auto* line = vtkIntArray::SafeDownCast(mesh->GetPointData()->GetArray("JunctionLine"));
  auto* labels = vtkTypeInt64Array::SafeDownCast(mesh->GetFieldData()->GetArray("JunctionLabels"));
  auto* cells = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  EXPECT_NE(line, nullptr);
  EXPECT_NE(labels, nullptr);
  if (line == nullptr || labels == nullptr || cells == nullptr)
  {
    return check;
  }
  check.Lines = labels->GetNumberOfTuples();
  // The cells around each edge.
  std::map<std::pair<vtkIdType, vtkIdType>, std::set<int64_t>> around;
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  auto polys = mesh->GetPolys();
  polys->InitTraversal();
  for (vtkIdType t = 0; polys->GetNextCell(n, ids); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const vtkIdType a = std::min(ids[k], ids[(k + 1) % 3]);
      const vtkIdType b = std::max(ids[k], ids[(k + 1) % 3]);
      auto& s = around[{ a, b }];
      s.insert(cells->GetTypedComponent(t, 0));
      s.insert(cells->GetTypedComponent(t, 1));
    }
  }
  std::vector<char> meshed(static_cast<size_t>(check.Lines), 0);
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    const int l = line->GetValue(p);
    check.Corners += l == -2 ? 1 : 0;
    if (l >= 0 && l < check.Lines)
    {
      meshed[static_cast<size_t>(l)] = 1;
    }
  }
  // A line coarsened to one edge has no point of its own: an edge between two corners with
  // exactly that line's three cells stands for it.
  std::map<std::set<int64_t>, std::vector<vtkIdType>> byCells;
  for (vtkIdType l = 0; l < check.Lines; ++l)
  {
    std::set<int64_t> key;
    for (int k = 0; k < 3; ++k)
    {
      key.insert(labels->GetTypedComponent(l, k));
    }
    byCells[key].push_back(l);
  }
  for (const auto& entry : around)
  {
    if (line->GetValue(entry.first.first) == -2 && line->GetValue(entry.first.second) == -2)
    {
      auto it = byCells.find(entry.second);
      if (it != byCells.end())
      {
        for (vtkIdType l : it->second)
        {
          meshed[static_cast<size_t>(l)] = 1;
        }
      }
    }
  }
  for (const auto& entry : around)
  {
    const int la = line->GetValue(entry.first.first);
    const int lb = line->GetValue(entry.first.second);
    // An edge of line L: both ends on L, or one end on L and the other a corner.
    int l = -1;
    if (la >= 0 && (lb == la || lb == -2))
    {
      l = la;
    }
    else if (lb >= 0 && la == -2)
    {
      l = lb;
    }
    if (l < 0 || l >= check.Lines)
    {
      continue;
    }
    ++check.LineEdges;
    std::set<int64_t> expected;
    for (int k = 0; k < 3; ++k)
    {
      expected.insert(labels->GetTypedComponent(l, k));
    }
    if (entry.second != expected)
    {
      ++check.WrongCells;
    }
  }
  check.LinesMeshed = std::count(meshed.begin(), meshed.end(), 1);
  return check;
}

vtkSmartPointer<vtkPolyData> Mesh(vtkImageData* image, bool protect,
  vtkIdType* missing = nullptr, bool spaced = true, double facetAngle = 20.0)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetProtectJunctions(protect);
  mesher->SetSpacedJunctionBalls(spaced);
  mesher->SetFacetAngle(facetAngle);
  mesher->SetUseParallel(false);
  mesher->Update();
  vtkSmartPointer<vtkPolyData> out = mesher->GetOutput();
  if (missing != nullptr)
  {
    vtkDataArray* m = out->GetFieldData()->GetArray("MissingLabels");
    *missing = m ? m->GetNumberOfTuples() : -1;
  }
  return out;
}

/// Surface corners (points of exactly three cells and the exterior, more than 3 voxels inside
/// the image box) where one of the three cells has no triangle with the exterior: the cell
/// reaches the outer surface there only through its walls, so the corner is false.
int64_t FalseSurfaceCorners(vtkPolyData* mesh, vtkImageData* image, int64_t exterior)
{
  auto* cells = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  if (cells == nullptr)
  {
    return -1;
  }
  std::vector<std::set<int64_t>> around(static_cast<size_t>(mesh->GetNumberOfPoints()));
  std::vector<std::set<int64_t>> outer(around.size());
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  auto polys = mesh->GetPolys();
  polys->InitTraversal();
  for (vtkIdType t = 0; polys->GetNextCell(n, ids); ++t)
  {
    const int64_t a = cells->GetTypedComponent(t, 0), b = cells->GetTypedComponent(t, 1);
    for (int k = 0; k < 3; ++k)
    {
      around[static_cast<size_t>(ids[k])].insert({ a, b });
      if (a == exterior || b == exterior)
      {
        outer[static_cast<size_t>(ids[k])].insert(a == exterior ? b : a);
      }
    }
  }
  double bounds[6];
  image->GetBounds(bounds);
  const double* spacing = image->GetSpacing();
  int64_t count = 0;
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    const auto& c = around[static_cast<size_t>(p)];
    if (c.size() != 4 || c.count(exterior) == 0)
    {
      continue;
    }
    double x[3];
    mesh->GetPoint(p, x);
    bool inside = true;
    for (int i = 0; i < 3; ++i)
    {
      inside = inside && x[i] > bounds[2 * i] + 3 * spacing[i] && x[i] < bounds[2 * i + 1] - 3 * spacing[i];
    }
    count += inside && outer[static_cast<size_t>(p)].size() < 3 ? 1 : 0;
  }
  return count;
}

/// Three box cells inside an exterior: cell 2 the left half, cells 3 and 4 the right half, so
/// that every junction is generic: the line of cells 2, 3, 4 and three lines with the exterior,
/// meeting at two corners of 4 labels.
vtkSmartPointer<vtkImageData> ThreeCells()
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(40, 40, 30);
  vtkNew<vtkUnsignedShortArray> values;
  values->SetName("labels");
  values->SetNumberOfTuples(40 * 40 * 30);
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i)
      {
        const bool inside = i >= 4 && i < 36 && j >= 4 && j < 36 && k >= 4 && k < 26;
        unsigned short v = 1;
        if (inside)
        {
          v = static_cast<unsigned short>(i < 19 ? 2 : (j < 17 ? 3 : 4));
        }
        values->SetValue(i + 40 * (j + 40 * k), v);
      }
  image->GetPointData()->SetScalars(values);
  return image;
}
/// A generic tissue of `A` labels: Voronoi cells of jittered seeds on a grid in a box of n^3
/// voxels, inside an exterior margin unless `packed`; label(c) names cell c and `exterior` the
/// exterior.
template <typename A>
vtkSmartPointer<vtkImageData> VoronoiBlock(int n, bool packed, int64_t exterior,
  const std::function<int64_t(int)>& label, const std::array<double, 3>& spacing)
{
  std::vector<std::array<double, 3>> seeds;
  unsigned state = 12345u;
  auto jitter = [&state]() {
    state = state * 1103515245u + 12345u;
    return ((state >> 8) % 1000) / 1000.0 - 0.5;
  };
  const int g = 3;
  const double step = static_cast<double>(n) / g;
  for (int a = 0; a < g; ++a)
    for (int b = 0; b < g; ++b)
      for (int c = 0; c < g; ++c)
      {
        seeds.push_back({ (a + 0.5 + 0.6 * jitter()) * step, (b + 0.5 + 0.6 * jitter()) * step,
          (c + 0.5 + 0.6 * jitter()) * step });
      }
  const int margin = packed ? 0 : 3;
  const int N = n + 2 * margin;
  vtkNew<vtkImageData> image;
  image->SetDimensions(N, N, N);
  image->SetSpacing(spacing[0], spacing[1], spacing[2]);
  vtkNew<A> values;
  values->SetName("labels");
  values->SetNumberOfTuples(static_cast<vtkIdType>(N) * N * N);
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
      {
        const int x = i - margin, y = j - margin, z = k - margin;
        int64_t v = exterior;
        if (x >= 0 && y >= 0 && z >= 0 && x < n && y < n && z < n)
        {
          size_t best = 0;
          double bd = 1e300;
          for (size_t s = 0; s < seeds.size(); ++s)
          {
            const double d = (x + 0.5 - seeds[s][0]) * (x + 0.5 - seeds[s][0]) +
              (y + 0.5 - seeds[s][1]) * (y + 0.5 - seeds[s][1]) +
              (z + 0.5 - seeds[s][2]) * (z + 0.5 - seeds[s][2]);
            if (d < bd)
            {
              bd = d;
              best = s;
            }
          }
          v = label(static_cast<int>(best));
        }
        values->SetTypedComponent(i + static_cast<vtkIdType>(N) * (j + static_cast<vtkIdType>(N) * k), 0,
          static_cast<typename A::ValueType>(v));
      }
  image->GetPointData()->SetScalars(values);
  return image;
}

/// Meshes with protection; checks every cell present and the lines' edges between their cells.
void CheckProtectedBlock(vtkImageData* image, int64_t exterior, size_t cells, const char* what)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetBackgroundLabel(exterior);
  mesher->SetUseParallel(false);
  mesher->Update();
  vtkPolyData* mesh = mesher->GetOutput();
  ASSERT_GT(mesh->GetNumberOfCells(), 0) << what;
  vtkDataArray* missing = mesh->GetFieldData()->GetArray("MissingLabels");
  EXPECT_EQ(missing ? missing->GetNumberOfTuples() : -1, 0) << what;
  vtkDataArray* labels = mesh->GetFieldData()->GetArray("Labels");
  EXPECT_EQ(labels ? static_cast<size_t>(labels->GetNumberOfTuples()) : 0, cells) << what;
  const LineCheck check = CheckLines(mesh);
  EXPECT_GT(check.Lines, 10) << what;
  EXPECT_GT(check.Corners, 4) << what;
  // Cells of about 10 voxels across, 3 voxels the balls' lower bound: about 30 % of the line
  // edges come out between other cells (the real crop's cells: 17 %).
  EXPECT_LE(check.WrongCells, check.LineEdges * 2 / 5)
    << what << ": " << check.WrongCells << " of " << check.LineEdges;
}
} // namespace

TEST(JunctionProtection, LinesOfBuiltCellsAreEdgeChainsOfTheirCells)
{
  vtkSmartPointer<vtkImageData> image = ThreeCells();
  for (const bool spaced : { false, true })
  {
    vtkIdType missing = -1;
    // CGAL's refined balls are checked at the paper's FacetAngle 30, where they recover every
    // line exactly.
    vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true, &missing, spaced, spaced ? 20.0 : 30.0);
    ASSERT_GT(mesh->GetNumberOfCells(), 0);
    EXPECT_EQ(missing, 0);
    const LineCheck check = CheckLines(mesh);
    EXPECT_EQ(check.Lines, 4); // 2-3-4 inside, and 1-2-3, 1-2-4, 1-3-4 on the tissue surface
    EXPECT_EQ(check.LinesMeshed, check.Lines);
    EXPECT_GT(check.LineEdges, check.Lines);
    EXPECT_GE(check.Corners, 2); // where the line of 2, 3, 4 meets the exterior
    if (!spaced)
    {
      // CGAL's refined balls recover every line exactly.
      EXPECT_EQ(check.WrongCells, 0) << check.WrongCells << " of " << check.LineEdges;
    }
    else
    {
      // The spaced balls are larger; next to the box cells' unprotected right-angled creases a
      // few line edges take a wall's cells instead.
      EXPECT_LE(check.WrongCells, check.LineEdges / 5)
        << check.WrongCells << " of " << check.LineEdges;
    }
  }
}

TEST(JunctionProtection, WithoutTheSwitchTheMeshHasNoLineArrays)
{
  vtkSmartPointer<vtkPolyData> mesh = Mesh(ThreeCells(), false);
  EXPECT_EQ(mesh->GetPointData()->GetArray("JunctionLine"), nullptr);
  EXPECT_EQ(mesh->GetFieldData()->GetArray("JunctionLabels"), nullptr);
}

TEST(JunctionProtection, RealCropKeepsEveryCellAndItsLines)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  vtkIdType missing = -1;
  vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true, &missing);
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  EXPECT_EQ(missing, 3); // the crop's fragments of 1, 1 and 2 voxels, as without protection
  const LineCheck check = CheckLines(mesh);
  std::cout << "crop: " << check.Lines << " lines, " << check.LinesMeshed << " with a vertex, "
            << check.LineEdges << " line edges, " << check.WrongCells << " between other cells, "
            << check.Corners << " corners\n";
  EXPECT_GT(check.Lines, 500);
  // Most edges along a protected line separate exactly that line's cells. The others are where
  // the balls of lines that run close together overlap, so that the lines there are not
  // recovered exactly (see the Meshing README); this bounds today's share (21 % at the
  // defaults: the coarsening merges the exact edges into fewer, longer ones, and leaves the
  // others). A line short enough for one edge has no point of its own.
  EXPECT_LE(check.WrongCells, check.LineEdges / 4)
    << check.WrongCells << " of " << check.LineEdges;
  EXPECT_GE(check.LinesMeshed, check.Lines * 3 / 4) << check.LinesMeshed << " of " << check.Lines;
}

TEST(JunctionProtection, RealCropHasAlmostNoFalseSurfaceCorners)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true);
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  vtkDataArray* repaired = mesh->GetFieldData()->GetArray("RepairedSurfaceCorners");
  ASSERT_NE(repaired, nullptr);
  const int64_t falseCorners = FalseSurfaceCorners(mesh, image, 1);
  std::cout << "crop: " << falseCorners << " false surface corners, "
            << repaired->GetComponent(0, 0) << " repaired\n";
  // Without the repairs the coarsened crop keeps 5 inside the box margin; with the merges and
  // the vertex splits at the half-way point, 2; the edge split (a wall pinched along a whole
  // edge) and the vertex split moved into the inner cell where the half-way point is on the line
  // repair the rest (Meshing README).
  EXPECT_GE(repaired->GetComponent(0, 0), 8);
  EXPECT_EQ(falseCorners, 0);
}

TEST(JunctionProtection, StretchedCropKeepsEveryLineProtected)
{
  // The crop stretched to 1 x 1 x 4 voxels: every line stays protected and every cell closes. Two
  // edges of one tetrahedron need the repair of non-manifold edges there; undoing each other's
  // repair, they would leave a cell open and its lines unprotected.
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  image->SetSpacing(1.0, 1.0, 4.0);
  vtkIdType missing = -1;
  vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true, &missing);
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  EXPECT_EQ(missing, 3); // only the fragments of 1, 1 and 2 voxels
  vtkDataArray* lines = mesh->GetFieldData()->GetArray("JunctionLabels");
  ASSERT_NE(lines, nullptr) << "meshed without any protection";
  std::cout << "stretched crop: " << lines->GetNumberOfTuples() << " lines protected\n";
  EXPECT_GT(lines->GetNumberOfTuples(), 1030);
  const LineCheck check = CheckLines(mesh);
  EXPECT_GT(check.Corners, 300);
}

TEST(JunctionProtection, UnprotectedCellsLoseOnlyTheirOwnLines)
{
  // Where the protected mesh leaves cells open, MeshCellComplex meshes the tissue again with
  // those cells in UnprotectedCells: their lines, and only theirs, are left unprotected.
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  tissuemesh::LabelImageBuffer view;
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  ASSERT_TRUE(tissuemesh::ToLabelScalar(scalars->GetDataType(), view.Type));
  view.Data = scalars->GetVoidPointer(0);
  int d[3];
  image->GetDimensions(d);
  for (int a = 0; a < 3; ++a)
  {
    view.Dimensions[a] = d[a];
    view.Spacing[a] = image->GetSpacing()[a];
    view.Origin[a] = image->GetOrigin()[a];
  }
  tissuemesh::CellComplexMeshingParameters parameters;
  tissuemesh::CellComplexMeshingResult all, some;
  std::string error;
  ASSERT_TRUE(tissuemesh::MeshCellComplex(view, parameters, all, error)) << error;
  ASSERT_FALSE(all.JunctionLabels.empty());
  // Two cells of the first line between three cells (no exterior, no box crease).
  std::vector<int64_t> cells;
  for (const auto& l : all.JunctionLabels)
  {
    std::set<int64_t> three(l.begin(), l.end());
    if (three.size() == 3 && !three.count(parameters.BackgroundLabel))
    {
      cells.assign(l.begin(), l.begin() + 2);
      break;
    }
  }
  ASSERT_EQ(cells.size(), 2u) << "no line between three cells";
  auto holds = [&](const std::array<int64_t, 3>& l) {
    return std::any_of(l.begin(), l.end(), [&](int64_t c) {
      return std::find(cells.begin(), cells.end(), c) != cells.end();
    });
  };
  const auto theirs = std::count_if(all.JunctionLabels.begin(), all.JunctionLabels.end(), holds);
  EXPECT_GT(theirs, 10);
  parameters.UnprotectedCells = cells;
  ASSERT_TRUE(tissuemesh::MeshCellComplex(view, parameters, some, error)) << error;
  EXPECT_EQ(static_cast<std::ptrdiff_t>(some.JunctionLabels.size()),
    static_cast<std::ptrdiff_t>(all.JunctionLabels.size()) - theirs);
  EXPECT_EQ(std::count_if(some.JunctionLabels.begin(), some.JunctionLabels.end(), holds), 0);
  EXPECT_EQ(some.MissingLabels, all.MissingLabels);
}

/// The voxels of `image` in [lo, hi] (inclusive, per axis), one slice in zStride along z, at
/// their place in space.
vtkSmartPointer<vtkImageData> Block(
  vtkImageData* image, std::array<int, 3> lo, std::array<int, 3> hi, int zStride = 1)
{
  auto block = vtkSmartPointer<vtkImageData>::New();
  block->SetDimensions(hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, (hi[2] - lo[2]) / zStride + 1);
  const double* s = image->GetSpacing();
  block->SetSpacing(s[0], s[1], s[2] * zStride);
  double origin[3];
  for (int a = 0; a < 3; ++a)
  {
    origin[a] = image->GetOrigin()[a] + lo[a] * s[a];
  }
  block->SetOrigin(origin);
  vtkDataArray* from = image->GetPointData()->GetScalars();
  vtkSmartPointer<vtkDataArray> to = vtkSmartPointer<vtkDataArray>::Take(from->NewInstance());
  to->SetName(from->GetName());
  to->SetNumberOfTuples(block->GetNumberOfPoints());
  int d[3];
  image->GetDimensions(d);
  vtkIdType n = 0;
  for (int k = lo[2]; k <= hi[2]; k += zStride)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
      {
        to->SetTuple(n++, (static_cast<vtkIdType>(k) * d[1] + j) * d[0] + i, from);
      }
  block->GetPointData()->SetScalars(to);
  return block;
}

TEST(JunctionProtection, StretchedAndPackedCropsCloseInTheFirstRound)
{
  // The crop stretched to 1 x 1 x 2 and a packed block of its inner cells, where two cells'
  // tetrahedra alternate around some edges: the non-manifold repair must not hand a fan back and
  // forth between them, which would leave a cell open, to be seeded again in further rounds.
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  vtkSmartPointer<vtkImageData> crop = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(crop, nullptr);
  vtkSmartPointer<vtkImageData> stretched = vtkSmartPointer<vtkImageData>::New();
  stretched->ShallowCopy(crop);
  stretched->SetSpacing(1.0, 1.0, 2.0);
  const vtkSmartPointer<vtkImageData> packed = Block(crop, { 40, 40, 70 }, { 119, 119, 119 });
  for (vtkImageData* image : { stretched.Get(), packed.Get() })
  {
    vtkIdType missing = -1;
    vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true, &missing);
    ASSERT_GT(mesh->GetNumberOfCells(), 0);
    vtkDataArray* rounds = mesh->GetFieldData()->GetArray("RefinementRounds");
    ASSERT_NE(rounds, nullptr);
    EXPECT_EQ(rounds->GetTuple1(0), 0) << (image == packed ? "packed block" : "stretched crop");
    // Only fragments: the crop's of 1, 1 and 2 voxels, the block's cut ones of 3 and 1.
    EXPECT_EQ(missing, image == packed ? 2 : 3);
  }
}

TEST(JunctionProtection, ZCoarseMeristemInOneRoundEveryCellCoarsened)
{
  // sam-977cells with one slice in three, as a confocal stack of 1 x 1 x 3 voxels: every cell
  // closes in the first round (the non-manifold repair does not cycle), and every cell is
  // coarsened (on the box's crease the line of a cell and the exterior runs around a triangle of
  // a second cell: a collapse there must check the first cell's own link, which, unlike the whole
  // surface's, holds the triangle's third vertex).
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-977cells.mha");
  vtkSmartPointer<vtkImageData> meristem = tissuemesh::testing::ReadSharedImage("sam-977cells.mha");
  ASSERT_NE(meristem, nullptr);
  int d[3];
  meristem->GetDimensions(d);
  vtkSmartPointer<vtkImageData> image = Block(meristem, { 0, 0, 1 }, { d[0] - 1, d[1] - 1, d[2] - 1 }, 3);
  image->SetOrigin(0, 0, 0);
  meristem = nullptr;
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  tissuemesh::testing::Messages messages(mesher);
  mesher->Update();
  vtkPolyData* mesh = mesher->GetOutput();
  ASSERT_GT(mesh->GetNumberOfCells(), 0) << messages.Errors;
  vtkDataArray* rounds = mesh->GetFieldData()->GetArray("RefinementRounds");
  ASSERT_NE(rounds, nullptr);
  EXPECT_EQ(rounds->GetTuple1(0), 0);
  EXPECT_EQ(messages.Warnings.find("finer surface"), std::string::npos) << messages.Warnings;
  vtkDataArray* missing = mesh->GetFieldData()->GetArray("MissingLabels");
  EXPECT_TRUE(missing == nullptr || missing->GetNumberOfTuples() == 0);
  std::cout << "sam-977cells, 1 x 1 x 3: " << mesh->GetNumberOfCells() << " triangles\n";
}

TEST(JunctionProtection, AnisotropicExteriorZeroHugeIdsPiecesAndPackedBlocks)
{
  auto plain = [](int c) { return static_cast<int64_t>(2 + c); };
  // Anisotropic voxels (0.5 x 0.5 x 1).
  CheckProtectedBlock(VoronoiBlock<vtkUnsignedShortArray>(30, false, 1, plain, { 0.5, 0.5, 1.0 }),
    1, 27, "anisotropic");
  // The exterior labelled 0 (BackgroundLabel 1 is then no label of the image).
  CheckProtectedBlock(VoronoiBlock<vtkUnsignedShortArray>(30, false, 0, plain, { 1, 1, 1 }), 1,
    27, "exterior 0");
  // uint32 ids above 2^31.
  auto huge = [](int c) { return static_cast<int64_t>(4294967295LL - 7919LL * c); };
  CheckProtectedBlock(VoronoiBlock<vtkTypeUInt32Array>(30, false, 0, huge, { 1, 1, 1 }), 1, 27,
    "ids above 2^31");
  // A label in two pieces: cells 0 and 26 (opposite corners of the block) share a label.
  auto pieces = [](int c) { return static_cast<int64_t>(c == 26 ? 2 : 2 + c); };
  CheckProtectedBlock(VoronoiBlock<vtkUnsignedShortArray>(30, false, 1, pieces, { 1, 1, 1 }), 1,
    26, "label in two pieces");
  // A block of tissue with no exterior at all: every cell touches the image box.
  CheckProtectedBlock(VoronoiBlock<vtkUnsignedShortArray>(30, true, 1, plain, { 1, 1, 1 }), 1, 27,
    "packed block");
}

// The spaced balls follow their rule: each line's radius comes from its clearance to the lines
// that share no corner with it, a corner takes the smallest radius of its lines, closed lines
// and single points have no corner, and the plan does not depend on how the loop is split.
TEST(JunctionProtection, BallPlanFollowsEachLinesClearance)
{
  using tissuemesh::detail::FeaturePolyline;
  const std::vector<FeaturePolyline> lines = {
    { { 0, 0, 0 }, { 15, 0, 0 }, { 30, 0, 0 } },  // A
    { { 30, 0, 0 }, { 30, 30, 0 } },              // B: shares A's end
    { { 0, 0, 4 }, { 30, 0, 4 } },                // C: 4 from A and from B, no shared corner
    { { 0, 0, 100 }, { 20, 0, 100 }, { 20, 20, 100 }, { 0, 20, 100 }, { 0, 0, 100 } }, // closed
    { { 50, 50, 50 } },                           // a single point: not protected
  };
  const double edge = 15, minimal = 0.5;
  const tissuemesh::ParallelFor chunksOfOne = [](int64_t n, const tissuemesh::RangeBody& body) {
    for (int64_t i = n - 1; i >= 0; --i)
    {
      body(i, i + 1);
    }
  };
  const auto plan = tissuemesh::detail::PlanJunctionBalls(lines, edge, minimal, chunksOfOne);
  const auto same =
    tissuemesh::detail::PlanJunctionBalls(lines, edge, minimal, tissuemesh::SequentialFor);
  EXPECT_EQ(plan.Radius, same.Radius);
  EXPECT_EQ(plan.CornerRadius, same.CornerRadius);

  // radius = length / n / 1.5 with n = round(length / (1.5 t)), t = the clamped clearance.
  auto expected = [&](double length, double clearance) {
    const double t = std::max(minimal, std::min(0.5 * edge, 0.4 * clearance));
    return length / std::max(1.0, std::round(length / (1.5 * t))) / 1.5;
  };
  ASSERT_EQ(plan.Radius.size(), lines.size());
  EXPECT_DOUBLE_EQ(plan.Radius[0], expected(30, 4));
  EXPECT_DOUBLE_EQ(plan.Radius[1], expected(30, 4));
  EXPECT_DOUBLE_EQ(plan.Radius[2], expected(30, 4));
  EXPECT_DOUBLE_EQ(plan.Radius[3], expected(80, edge)); // nothing within the edge size
  EXPECT_EQ(plan.Radius[4], 0.0);
  EXPECT_DOUBLE_EQ(plan.Length[3], 80.0);
  EXPECT_EQ(plan.Intervals[3], 9); // 80 / (1.5 x 6) rounded
  EXPECT_EQ(plan.Intervals[4], 0);

  // Corners in increasing order of position: (0,0,0) (0,0,4) (30,0,0) (30,0,4) (30,30,0).
  const std::vector<std::array<double, 3>> corners = { { 0, 0, 0 }, { 0, 0, 4 }, { 30, 0, 0 },
    { 30, 0, 4 }, { 30, 30, 0 } };
  EXPECT_EQ(plan.CornerPositions, corners);
  EXPECT_EQ(plan.Ends[0], (std::array<int, 2>{ 0, 2 }));
  EXPECT_EQ(plan.Ends[1], (std::array<int, 2>{ 2, 4 }));
  EXPECT_EQ(plan.Ends[2], (std::array<int, 2>{ 1, 3 }));
  EXPECT_EQ(plan.Ends[3], (std::array<int, 2>{ -1, -1 }));
  EXPECT_EQ(plan.Ends[4], (std::array<int, 2>{ -1, -1 }));
  ASSERT_EQ(plan.CornerRadius.size(), 5u);
  EXPECT_DOUBLE_EQ(plan.CornerRadius[2], std::min(plan.Radius[0], plan.Radius[1]));
  EXPECT_DOUBLE_EQ(plan.CornerRadius[1], plan.Radius[2]);
}
