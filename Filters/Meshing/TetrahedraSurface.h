// SPDX-License-Identifier: BSD-3-Clause
// TetrahedraSurface: the surface of Mesh_3's labelled tetrahedra, without VTK.
//
// The triangles between tetrahedra of different labels form the tissue's surface. Before the
// cells are checked, each tetrahedron takes the label of the voxel nearest to its centroid, and
// every edge where a cell's tetrahedra form two or more fans (a non-manifold edge of that cell)
// is mended by giving the smallest fan to its neighbours' label. Once the cells are checked,
// stray pieces of one or two tetrahedra apart from the rest of their cell, and small bubbles of
// exterior inside the tissue, can go to the label around them.
#ifndef TetrahedraSurface_h
#define TetrahedraSurface_h

#include "CellComplexMeshingCGAL.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
class TissueTopology;

namespace detail
{

/// The tetrahedron across each face (face f opposite vertex f), or -1 outside the complex; it
/// does not depend on the labels, so it is computed once per refinement.
std::vector<std::array<int64_t, 4>> FaceNeighbours(const TetrahedralMesh& mesh);

/// Triangles between tetrahedra of different labels (label 0 or no tetrahedron = exterior), each
/// once, wound so that the normal points from cells[t][0] to cells[t][1] (emitted from the side
/// of the lower label, or of the cell when the other side is the exterior).
void BoundaryTriangles(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, const std::vector<int32_t>& labels,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int32_t, 2>>& cells);

/// Removes non-manifold edges of cells: where a cell's tetrahedra around an edge form two or
/// more fans (connected through faces on the edge), the smallest fan is given to one of the
/// labels beside it in the ring around the edge, the most frequent around the edge of those (a
/// label beside the fan only grows its own fan, so no label gains one); of equal fans, one that
/// holds no tetrahedron relabelled in an earlier round (which would undo the repair of another
/// edge); at most 8 rounds.
/// Returns the number of tetrahedra relabelled, and the boundary triangles of the final labels.
int64_t RepairNonManifoldEdges(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, std::vector<int32_t>& labels,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int32_t, 2>>& cells);

/// Relabels each tetrahedron with the label of the voxel nearest to its centroid (CGAL labels it
/// by its circumcentre, which for the flat tetrahedra along junction lines can lie in a
/// neighbour); a tetrahedron whose centroid is in the exterior leaves the complex. Returns the
/// number changed.
int64_t RelabelByCentroid(
  const CompactImage& image, const TetrahedralMesh& mesh, std::vector<int32_t>& labels);

/// A stray piece holds at most this many tetrahedra, and a cell gives away at most this share
/// of its volume in stray pieces (see AbsorbStrayPieces).
constexpr size_t MaximumStrayTetrahedra = 2;
constexpr double MaximumStrayShare = 0.05;

/// Gives stray pieces of a label to the label around them. Pieces are tetrahedra of one label
/// joined through faces. A stray piece holds at most MaximumStrayTetrahedra tetrahedra, and is
/// either a piece of a cell other than its largest, or a piece of exterior (label 0) that does
/// not reach the complex's hull. Labelling by centroid leaves such pieces (one tetrahedron of a
/// cell inside its neighbour, sharing no face with the rest of its cell) where the image's cell
/// is one piece. Each goes to the label across most of its faces (a cell before the exterior on
/// a tie), smallest first, as long as its cell gives away at most MaximumStrayShare of its
/// volume: a small cell meshed with few large tetrahedra keeps them. Pieces that hold a
/// tetrahedron flagged in `keepTetrahedra`, and the labels flagged in `keepLabels` (by compact
/// label), give nothing and take nothing. Returns the number of tetrahedra relabelled.
int64_t AbsorbStrayPieces(const TetrahedralMesh& mesh,
  const std::vector<std::array<int64_t, 4>>& neighbours, std::vector<int32_t>& labels,
  const std::vector<char>& keepTetrahedra = {}, const std::vector<char>& keepLabels = {});

/// Cells (compact labels 1..K) that have no tetrahedron or whose surface is not closed. `built`
/// is false, with `error`, when the triangles do not form a tissue mesh at all.
std::vector<int32_t> FailingCells(int32_t K, const std::vector<double>& points,
  const std::vector<std::array<int64_t, 3>>& triangles,
  const std::vector<std::array<int32_t, 2>>& cells, TissueTopology& topology, bool& built,
  std::string& error);

} // namespace detail
} // namespace tissuemesh

#endif
