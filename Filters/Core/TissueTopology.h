// SPDX-License-Identifier: BSD-3-Clause
// TissueTopology: the combinatorial structure of a tissue mesh (paper section 4.1), without VTK.
//
// A tissue mesh is a conformal set of triangles, each separating two cells; the exterior is one
// more "cell" (its label is given). From the triangles and their two labels this class derives
// what every stage needs: the cells touching each vertex, the unique edges and the cells around
// them, the interfaces (cell pairs), junction edges (3 or more cells) and corners (4 or more
// cells), and the triangles bounding each cell with the side they face.
// Everything is stored in flat CSR arrays of 32-bit indices so that loops stay cache-friendly.
#ifndef TissueTopology_h
#define TissueTopology_h

#include "ParallelRange.h"

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tissuemesh
{

/// Compressed sparse rows: the items of row r are Items[Offsets[r] .. Offsets[r+1]).
struct CSR
{
  std::vector<int32_t> Offsets{ 0 };
  std::vector<int32_t> Items;

  int32_t Rows() const { return static_cast<int32_t>(this->Offsets.size()) - 1; }
  int32_t Size(int32_t r) const { return this->Offsets[r + 1] - this->Offsets[r]; }
  const int32_t* Begin(int32_t r) const { return this->Items.data() + this->Offsets[r]; }
  const int32_t* End(int32_t r) const { return this->Items.data() + this->Offsets[r + 1]; }
};

/// (row, item) pairs, from which FillCSR builds a CSR.
using IndexPairs = std::vector<std::pair<int32_t, int32_t>>;
/// Fills `csr` from (row, item) pairs, rows in [0, rows); items keep their order of arrival.
void FillCSR(CSR& csr, int32_t rows, const IndexPairs& pairs);
/// Sorts [first, last) ascending by insertion: for the short rows of a vertex (its cells, its
/// planes).
void InsertionSort(int32_t* first, int32_t* last);

/// Fills `csr` with, for each row r in [0, rows), the distinct values in [0, range) that
/// candidates(r, add) gives to add(value), ascending; `maxItems` bounds the number of candidates
/// of all rows. Each value keeps the last row that listed it, so a repeat is told without a
/// search, and each candidate is written without a branch (a repeat is overwritten by the next);
/// a row's few values are then sorted by insertion.
template <typename Candidates>
void FillDistinctRows(
  CSR& csr, int32_t rows, int32_t range, size_t maxItems, const Candidates& candidates)
{
  csr.Offsets.assign(static_cast<size_t>(rows) + 1, 0);
  csr.Items.resize(maxItems);
  std::vector<int32_t> listedFor(static_cast<size_t>(range), -1);
  int32_t* items = csr.Items.data();
  int32_t n = 0;
  for (int32_t r = 0; r < rows; ++r)
  {
    const int32_t first = n;
    candidates(r, [&](int32_t value) {
      items[n] = value;
      n += listedFor[value] != r ? 1 : 0;
      listedFor[value] = r;
    });
    InsertionSort(items + first, items + n);
    csr.Offsets[r + 1] = n;
  }
  csr.Items.resize(n);
}

class TissueTopology
{
public:
  /// Builds the topology. `triangles` holds 3 vertex ids per triangle, `labels` 2 cell labels
  /// per triangle (any int64 values), `exteriorLabel` the label that stands for the outside.
  /// Returns false and fills `error` when a vertex id is out of range, a triangle repeats a
  /// vertex, two triangles have the same three vertices, or a triangle has the same label on
  /// both sides.
  bool Build(int64_t numberOfPoints, const std::vector<std::array<int64_t, 3>>& triangles,
    const std::vector<std::array<int64_t, 2>>& labels, int64_t exteriorLabel, std::string& error)
  {
    if (labels.size() != triangles.size())
    {
      *this = TissueTopology();
      error = "there must be two labels for each triangle";
      return false;
    }
    return this->Build(numberOfPoints, triangles.data(), labels.data(), triangles.size(),
      exteriorLabel, error);
  }
  /// The same from arrays of `count` triangles and label pairs; its independent parts run
  /// through `tasks`.
  bool Build(int64_t numberOfPoints, const std::array<int64_t, 3>* triangles,
    const std::array<int64_t, 2>* labels, size_t count, int64_t exteriorLabel, std::string& error,
    const ParallelTasks& tasks = SequentialTasks);

  int32_t NumberOfPoints = 0;
  int32_t NumberOfTriangles = 0;

  /// Triangle vertex ids and the two compact cell indices (into Labels) of each triangle.
  std::vector<std::array<int32_t, 3>> Triangles;
  std::vector<std::array<int32_t, 2>> TriangleCells;

  /// Sorted distinct labels found in the mesh (the exterior included when present), and the
  /// compact index of the exterior in it (-1 when no triangle touches the exterior).
  std::vector<int64_t> Labels;
  int32_t Exterior = -1;
  /// Compact index of a label, or -1.
  int32_t CellIndex(int64_t label) const;

  /// Per vertex: the sorted compact indices of the cells that touch it (exterior included).
  CSR VertexCells;
  /// Per vertex: the triangles that use it.
  CSR VertexTriangles;

  /// Unique edges (Edges[e][0] < Edges[e][1]); per edge the triangles that use it, and the number
  /// of distinct cells around it (2 inside an interface, 3 or more on a junction line).
  std::vector<std::array<int32_t, 2>> Edges;
  CSR EdgeTriangles;
  std::vector<uint8_t> EdgeCellCount;
  /// Per triangle, its three edge ids (edge k joins vertices k and k+1 mod 3).
  std::vector<std::array<int32_t, 3>> TriangleEdges;

  /// Interfaces: distinct cell pairs (lower compact index first) and each triangle's interface.
  std::vector<std::array<int32_t, 2>> Interfaces;
  std::vector<int32_t> TriangleInterface;

  /// Per cell (compact index, exterior included): signed triangle references. Entry t+1 means
  /// triangle t faces outward from the cell as wound, -(t+1) means it must be flipped.
  CSR CellTriangles;

  /// Number of cells touching a vertex (exterior included), as the CellCount array stores it.
  int32_t CellCount(int32_t v) const { return this->VertexCells.Size(v); }
  bool IsJunctionEdge(int32_t e) const { return this->EdgeCellCount[e] >= 3; }
  bool IsCorner(int32_t v) const { return this->VertexCells.Size(v) >= 4; }
  bool TouchesExterior(int32_t v) const;

  /// A cell is closed when each of its edges is used by exactly two of its triangles, once in
  /// each direction (so the surface is closed and consistently oriented).
  bool IsCellClosed(int32_t cell) const;
  /// IsCellClosed for every cell at once (1 = closed), found with the edges: a cell is closed
  /// when it has triangles and, on each edge it uses, one of its triangles runs the edge forward
  /// and one backward (as the cell faces outward), and no other does.
  const std::vector<uint8_t>& ClosedCells() const { return this->Closed; }

private:
  void BuildVertexCells();
  void BuildCellTriangles();
  void BuildInterfaces();
  void BuildEdges();
  std::vector<uint8_t> Closed; // per cell, see ClosedCells
};

/// Volume enclosed by each cell's surface (divergence theorem, orientation taken from
/// CellTriangles), indexed like TissueTopology::Labels. `points` is x,y,z per vertex. The
/// exterior's entry is the negative of the total volume, and is of no use.
std::vector<double> CellVolumes(const TissueTopology& topology, const double* points);

/// Area of each cell's surface, indexed like TissueTopology::Labels.
std::vector<double> CellSurfaceAreas(const TissueTopology& topology, const double* points);

} // namespace tissuemesh

#endif
