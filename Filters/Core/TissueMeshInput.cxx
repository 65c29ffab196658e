// SPDX-License-Identifier: BSD-3-Clause
#include "TissueMeshInput.h"
#include "ScalarTypes.h"

#include "vtkArrayDispatch.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataArrayRange.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tissuemesh
{
namespace
{
// The triangles of a cell array in its own offset and connectivity types; the first point id
// out of range is kept to be reported.
struct ReadTriangles
{
  vtkIdType BadCell = -1, BadId = 0;
  template <typename CellState>
  void operator()(CellState& state, vtkIdType nPoints, vtkIdType firstCell, TissueMeshArrays& out)
  {
    const auto* offsets = state.GetOffsets()->GetPointer(0);
    const auto* ids = state.GetConnectivity()->GetPointer(0);
    const vtkIdType n = state.GetNumberOfCells();
    for (vtkIdType t = 0; t < n; ++t)
    {
      if (offsets[t + 1] - offsets[t] != 3)
      {
        ++out.OtherCells;
        continue;
      }
      std::array<int64_t, 3> tri;
      for (int k = 0; k < 3; ++k)
      {
        tri[k] = static_cast<int64_t>(ids[offsets[t] + k]);
        if (tri[k] < 0 || tri[k] >= nPoints)
        {
          this->BadCell = firstCell + t;
          this->BadId = static_cast<vtkIdType>(tri[k]);
          return;
        }
      }
      out.Triangles.push_back(tri);
      out.TriangleCells.push_back(firstCell + t);
    }
  }
};

// The points, in the array's own type.
struct ReadPoints
{
  std::vector<double>* Values;
  template <typename Array>
  void operator()(Array* array)
  {
    const auto values = vtk::DataArrayValueRange<3>(array);
    std::copy(values.begin(), values.end(), this->Values->begin());
  }
};
} // namespace

std::vector<double> ReadPointCoordinates(vtkPoints* points)
{
  std::vector<double> xyz;
  if (points != nullptr && points->GetNumberOfPoints() > 0)
  {
    xyz.assign(3 * static_cast<size_t>(points->GetNumberOfPoints()), 0.0);
    ReadPoints readPoints{ &xyz };
    vtkDataArray* data = points->GetData();
    if (!vtkArrayDispatch::DispatchByValueType<vtkArrayDispatch::Reals>::Execute(data, readPoints))
    {
      readPoints(data);
    }
  }
  return xyz;
}

bool ReadTissueMesh(vtkPolyData* mesh, TissueMeshArrays& out, std::string& error)
{
  out = TissueMeshArrays();
  const vtkIdType nPoints = mesh->GetNumberOfPoints();
  out.Points = ReadPointCoordinates(mesh->GetPoints());
  for (size_t i = 0; i < out.Points.size(); ++i)
  {
    if (!std::isfinite(out.Points[i]))
    {
      out.NonFinitePoint = static_cast<vtkIdType>(i / 3);
      break;
    }
  }
  // Cell ids run over verts, lines, polys, strips in that order (vtkPolyData's numbering).
  const vtkIdType firstPoly = mesh->GetNumberOfVerts() + mesh->GetNumberOfLines();
  out.OtherCells = firstPoly + mesh->GetNumberOfStrips();
  vtkCellArray* polys = mesh->GetPolys();
  if (polys != nullptr)
  {
    out.Triangles.reserve(static_cast<size_t>(polys->GetNumberOfCells()));
    out.TriangleCells.reserve(static_cast<size_t>(polys->GetNumberOfCells()));
    ReadTriangles read;
    polys->Visit(read, nPoints, firstPoly, out);
    if (read.BadCell >= 0)
    {
      std::ostringstream s;
      s << "triangle " << read.BadCell << " uses point id " << read.BadId << ", outside [0, "
        << nPoints << ")";
      error = s.str();
      return false;
    }
  }
  vtkDataArray* labels = mesh->GetCellData()->GetArray("CellLabels");
  const vtkIdType nCells = mesh->GetNumberOfCells();
  std::ostringstream problem;
  if (labels == nullptr)
  {
    problem << "the mesh has no cell array 'CellLabels' (the two cell labels of each triangle, "
               "as CellComplexMesher writes them)";
  }
  else if (labels->GetNumberOfComponents() != 2 || !IsIntegerScalarType(labels->GetDataType()) ||
    labels->GetNumberOfTuples() != nCells)
  {
    problem << "'CellLabels' must be an integer array with 2 components and one tuple per cell "
               "(it has "
            << labels->GetNumberOfComponents() << " components of type "
            << labels->GetDataTypeAsString() << " and " << labels->GetNumberOfTuples()
            << " tuples for " << nCells << " cells)";
  }
  else
  {
    out.Labels.resize(out.Triangles.size());
    WithLabelArray(ContiguousArray(labels), [&](const auto* values) {
      for (size_t i = 0; i < out.TriangleCells.size(); ++i)
      {
        const vtkIdType c = out.TriangleCells[i];
        out.Labels[i] = { { static_cast<int64_t>(values[2 * c]),
          static_cast<int64_t>(values[2 * c + 1]) } };
      }
    });
  }
  out.LabelProblem = problem.str();
  return true;
}
} // namespace tissuemesh
