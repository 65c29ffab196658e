// SPDX-License-Identifier: BSD-3-Clause
// A tissue mesh (vtkPolyData of triangles with the two cell labels of each in `CellLabels`) read
// into plain arrays for the VTK-free code: the one adapter of every filter that takes such a
// mesh (EnergyMeshOptimizer, TissueQualityMetrics), so that they check the same things.
#ifndef TissueMeshInput_h
#define TissueMeshInput_h

#include "vtkType.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

class vtkPoints;
class vtkPolyData;

namespace tissuemesh
{
struct TissueMeshArrays
{
  std::vector<double> Points;                    ///< x, y, z of each point
  std::vector<std::array<int64_t, 3>> Triangles; ///< the triangles of the polys, in order
  std::vector<vtkIdType> TriangleCells;          ///< the polydata cell id of each triangle
  /// CellLabels of each triangle as stored (empty when LabelProblem is set).
  std::vector<std::array<int64_t, 2>> Labels;
  vtkIdType OtherCells = 0; ///< cells that are not triangles (left out of Triangles)
  /// The first point with a non-finite coordinate, -1 if none: the optimiser refuses such a
  /// mesh, the quality criteria leave out the cells it spoils.
  vtkIdType NonFinitePoint = -1;
  std::string LabelProblem; ///< why CellLabels cannot be used, "" when it can
};

/// Reads the mesh. Returns false, with `error` saying why, when a triangle uses a point id that
/// does not exist; a missing or malformed `CellLabels` (not an integer array of 2 components with
/// one tuple per cell) only sets LabelProblem.
bool ReadTissueMesh(vtkPolyData* mesh, TissueMeshArrays& out, std::string& error);

/// x, y, z of every point, read in the array's own type (3 values a point; empty for none).
std::vector<double> ReadPointCoordinates(vtkPoints* points);
} // namespace tissuemesh

#endif
