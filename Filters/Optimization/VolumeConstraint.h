// SPDX-License-Identifier: BSD-3-Clause
// Holding each cell at its image volume while the energy is descended (beyond the paper).
//
// The paper's image term, -|grad S| at the vertices, attaches the mesh to the image only where a
// vertex is more than about a voxel off a wall: its field is the smoothed count of labels in a
// ball of radius sigma, nearly flat within a voxel of a two-cell wall. The initial mesh is
// already that close, so the shape and regularity terms move the walls freely and the cells'
// volumes drift from the image's (region consistency falls). The constraint V(c) = V_image(c)
// restores what the image term is meant to keep, without stiffening the energy. After the energy
// step moves the vertices from P to Q, a correction D is added so that, to first order, the
// volumes move the fraction f of the way to their targets. J is the Jacobian of the constrained
// cells' volumes at P (d V(c) / d P(v) = 1/3 sum of A n over the triangles of c around v, n
// pointing out of c), M the vertex areas (a third of the area of each vertex's triangles):
//
//   J (Q + D - P) = -f (V(P) - V_image),  D = M^-1 J^T mu,
//   (J M^-1 J^T) mu = -f (V - V_image) - J (Q - P).
//
// D is the smallest such move in the surface's own measure (sum over vertices of area times
// |D|^2), so a wall moves by the same distance all over, as a pressure would move it; the plain
// least-squares move J^T mu is proportional to each vertex's area, so a wall of uneven triangles
// would not move as a whole.
// With f = 1 the volumes reach their targets up to second-order terms, which the next iteration
// corrects.
//
// J M^-1 J^T is a sparse cells x cells matrix (cells sharing a vertex), factorised at the first
// step by Eigen's sparse LDLT; refactorising at every step would cost about a quarter of a
// step. Later steps solve with that factor F, rescaled by how
// each cell's diagonal has changed: (J M^-1 J^T)^-1 ~ S F^-1 S, S = sqrt(diag F / diag J M^-1 J^T).
// Each right side is built from the actual volumes, so the small error of this quasi-Newton step is
// removed by the next one. For the same reason J itself may be kept for a few steps (the caller
// says when to refresh it): its pass over every vertex's triangles is the constraint's largest
// cost, and a J a few steps old changes neither the volumes reached nor the criteria
// (Filters/Optimization/README.md). The rescaling matters for a cell far from its target (a
// fragment that the image border cuts, or that the mesher made far too small): its J grows a lot as
// it grows, and with F alone it overshot (small cells ended far too large).
//
// No vertex is moved by more than `maximumStep`. Vertices may be held on some axes (box faces,
// matched corners, moves the fold-over guard cancelled): their columns of J are zero on those
// axes, so D never moves them there.
#ifndef VolumeConstraint_h
#define VolumeConstraint_h

#include "ParallelRange.h"
#include "TissueTopology.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace tissuemesh
{
class CellVolumeConstraint
{
public:
  CellVolumeConstraint();
  ~CellVolumeConstraint();
  CellVolumeConstraint(const CellVolumeConstraint&) = delete;
  CellVolumeConstraint& operator=(const CellVolumeConstraint&) = delete;

  /// Targets by compact cell index (TissueTopology::Labels); entries that are not positive and
  /// finite, the exterior and cells whose surface is not closed are left free. Returns the
  /// number of constrained cells. `topology` must outlive this object.
  int64_t SetTargets(const TissueTopology& topology, const std::vector<double>& targets,
    const ParallelFor& parallelFor = SequentialFor);
  int64_t NumberOfConstrainedCells() const { return static_cast<int64_t>(this->Cells.size()); }

  /// Corrects the planned positions `next` (x, y, z per vertex) from `current` as described above.
  /// `triNormal` (unit, 3 per triangle) and `triArea` are those of `current`, `volumes` the cells'
  /// volumes there (compact index). `heldAxes` has per vertex the axes (bit a for axis a) along
  /// which it must not move. No vertex is moved by more than `maximumStep`: small cells far from
  /// their target (fragments cut by the image border) then reach it over several steps instead of
  /// overshooting it. With `refreshJacobian` false, J is the one of the last refresh, with that
  /// refresh's holds (this call's holds still stop the correction), and `triNormal` and `triArea`
  /// are not read; the first call computes J unless PrepareJacobian did. Returns false if the
  /// system could not be solved (then `next` is unchanged).
  /// With `movesSummed`, SumMoves has taken J (Q - P) of every block already (ignored when J is
  /// refreshed).
  bool Project(const double* current, double* next, const double* triNormal,
    const double* triArea, const std::vector<double>& volumes, const uint8_t* heldAxes,
    double fraction, double maximumStep, bool refreshJacobian, const ParallelFor& parallelFor,
    bool movesSummed = false);

  /// J (Q - P) is summed over fixed blocks of this many vertices (block b: its vertices
  /// [b size, (b + 1) size)). A caller that computes the planned positions block by block may
  /// take each block's part with SumMoves as soon as the block is done, while its positions are
  /// in the caches, when a J is held (HasJacobian) and no refresh is due; then Project with
  /// `movesSummed`.
  int64_t VertexBlockSize() const;
  int64_t NumberOfVertexBlocks() const; // every one must be summed (an empty one too)
  bool HasJacobian() const;
  void SumMoves(int64_t block, const double* current, const double* next);

  /// J at the positions whose triangles have `triNormal` and `triArea`, with the holds
  /// `heldAxes`, and the factorisation, as the first Project computes them: a caller may compute
  /// them beside other work that does not move the vertices, and the next Project, asked for no
  /// refresh, then starts from them with the same result. Returns false if the system could not
  /// be factorised (Project then tries again).
  bool PrepareJacobian(const double* triNormal, const double* triArea, const uint8_t* heldAxes,
    const ParallelFor& parallelFor);

  /// Mean of |V(c) - V_image(c)| / V_image(c) over the constrained cells (0 without any).
  double MeanRelativeError(const std::vector<double>& volumes) const;

private:
  struct Solver;
  // Fixed blocks of vertices, each with its own partial sums of the right side and of the
  // diagonal, summed in block order: the bits do not depend on the threads.
  struct VertexBlocks
  {
    int64_t Count = 1, PerBlock = 0, Rows = 1; // Rows: per block and sum
  };
  VertexBlocks Blocks() const;
  // Per block into PartialSums: with `next`, its part of J (Q - P); with `triNormal`, J at its
  // vertices first (CellGradient, InverseArea) and its part of the diagonal of J M^-1 J^T.
  void SumBlocks(const double* current, const double* next, const double* triNormal,
    const double* triArea, const uint8_t* heldAxes, const ParallelFor& parallelFor);
  void SumBlock(int64_t b, const double* current, const double* next, const double* triNormal,
    const double* triArea, const uint8_t* heldAxes); // one block of SumBlocks
  void SumDiagonal(); // the blocks' parts of the diagonal into Solver::JacobianDiagonal
  bool Factorize();   // J M^-1 J^T from CellGradient, and its factor
  double VertexJacobian(int32_t v, const double* triNormal, const double* triArea,
    uint8_t heldAxes, double* g) const;
  const TissueTopology* Topology = nullptr;
  std::vector<int32_t> Cells;        // constrained cells (compact index), ascending
  std::vector<int32_t> Constraint;   // per compact cell: its row among Cells, or -1
  std::vector<double> Targets;       // per row
  // Per vertex entry of topology.VertexCells: d V(cell) / d P(v) (3 doubles; zero for a free
  // cell), and the cell's row among Cells, or Cells.size() for a free cell: the passes over the
  // entries add a free cell's (zero) terms into one more row instead of testing each entry.
  std::vector<double> CellGradient;
  std::vector<int32_t> EntryRow;
  std::vector<double> InverseArea; // per vertex, 1 / (1/3 of the area of its triangles)
  // Per block of vertices (SumBlocks), its partial sums of the right side and of the diagonal.
  std::vector<double> PartialSums;
  // Per entry of topology.VertexTriangles: the places of the triangle's two cells among the
  // vertex's cells (VertexCells), 255 for a cell left free.
  std::vector<std::array<uint8_t, 2>> TriangleCellSlots;
  std::unique_ptr<Solver> System;
};
} // namespace tissuemesh

#endif
