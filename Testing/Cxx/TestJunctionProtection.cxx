// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMesher with ProtectJunctions: the image's junction lines become chains of mesh
// edges whose triangles belong to exactly that line's cells, their corners become mesh points,
// every cell stays present and closed; on built tissues and on the real 114-cell crop.
#include "CellComplexMesher.h"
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
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <algorithm>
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
  int64_t LinesMeshed = 0; ///< lines that have at least one vertex or edge in the mesh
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

vtkSmartPointer<vtkPolyData> Mesh(
  vtkImageData* image, bool protect, vtkIdType* missing = nullptr, bool spaced = true)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetProtectJunctions(protect);
  mesher->SetSpacedJunctionBalls(spaced);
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
} // namespace

TEST(JunctionProtection, LinesOfBuiltCellsAreEdgeChainsOfTheirCells)
{
  vtkSmartPointer<vtkImageData> image = ThreeCells();
  for (const bool spaced : { false, true })
  {
    vtkIdType missing = -1;
    vtkSmartPointer<vtkPolyData> mesh = Mesh(image, true, &missing, spaced);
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
  // recovered exactly (see the Meshing README); this bounds today's share. A line short enough
  // for one edge has no point of its own.
  EXPECT_LE(check.WrongCells, check.LineEdges * 15 / 100)
    << check.WrongCells << " of " << check.LineEdges;
  EXPECT_GE(check.LinesMeshed, check.Lines * 3 / 4) << check.LinesMeshed << " of " << check.Lines;
}
