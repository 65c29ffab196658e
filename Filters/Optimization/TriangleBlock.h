// SPDX-License-Identifier: BSD-3-Clause
// The per-triangle terms of the optimiser (TriangleQualityEnergy, the size term's parts, the
// normal and volume) for a block of triangles at once, laid out one array per
// quantity so that the compiler runs the lanes of a vector register on different triangles.
// The scalar TriangleQualityEnergy spends most of its time on 4 square roots and 2 divisions in
// a chain and spills registers; across triangles they fill the vector units.
//
// The block kernel computes exactly the same operations in the same order as the scalar
// functions, without fused multiply-add: its results are bit for bit those of
// TriangleQualityEnergy compiled without contraction, as on the x86-64 baseline (no FMA), and
// the same in each of its vector builds (TestEnergyTerms checks it).
#ifndef TriangleBlock_h
#define TriangleBlock_h

#include "TissueMeshFiltersModule.h"

namespace tissuemesh
{
struct TriangleBlock
{
  static constexpr int Size = 16;
  // Input: corner k (0 = a, 1 = b, 2 = c), axis j at Corner[3 k + j]; lanes past the block's
  // count may hold anything finite (their output is not used).
  double Corner[9][Size];
  // The area: output of ComputeTriangleBlockAreas, input of ComputeTriangleBlock.
  double Area[Size];
  // Output.
  double EnergyQ[Size];   // E_qual
  double Normal[3][Size]; // unit normal (0 for a degenerate triangle)
  double Volume[Size];    // signed volume of the tetrahedron (origin, a, b, c)
  // Per corner k, axis j: at [3 k + j] the regularity gradient at that corner,
  // wQ/3 dE_qual + wS/3 2 (A - mean A) dA.
  double Regularity[9][Size];
};

/// Fills the outputs of `block` from its corners and areas (those of ComputeTriangleBlockAreas),
/// with wq3 = wQ / 3, ws3 = wS / 3, the mean triangle area of the mesh, and the volumes taken
/// against `origin`.
TISSUEMESHFILTERS_EXPORT void ComputeTriangleBlock(
  TriangleBlock& block, double wq3, double ws3, double meanArea, const double origin[3]);
/// Fills only the areas of `block` (the same bits as ComputeTriangleBlock's), and in Normal the
/// cross product (b - a) x (c - a), twice the area along the normal (not a unit vector).
TISSUEMESHFILTERS_EXPORT void ComputeTriangleBlockAreas(TriangleBlock& block);
} // namespace tissuemesh

#endif
