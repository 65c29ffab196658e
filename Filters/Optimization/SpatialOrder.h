// SPDX-License-Identifier: BSD-3-Clause
// A cache-friendly order for mesh vertices: sorted along a Morton (Z-order) curve of their
// positions, so that vertices close in space are close in memory. The optimiser renumbers the mesh
// this way before its loops: the per-vertex gathers then read neighbouring triangles and
// vertices, and the trilinear samples of the gradient image, from memory that is already cached.
// The mesher's vertex order carries no such locality.
#ifndef SpatialOrder_h
#define SpatialOrder_h

#include "TissueMeshFiltersModule.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
/// The permutation new -> old of `n` points (x, y, z each) along a Morton curve of their bounding
/// box (21 bits per axis); ties keep the input order, so the result is deterministic.
TISSUEMESHFILTERS_EXPORT std::vector<int64_t> MortonOrder(const double* points, int64_t n);

/// Renumbers the `n` vertices (x, y, z each in `points`) of a mesh along the Morton curve and
/// sorts its triangles (and their labels with them) by their smallest new vertex, equal keys in
/// the input order; the triangles' vertices become the new numbers. Fills both permutations.
TISSUEMESHFILTERS_EXPORT void RenumberForLocality(const std::vector<double>& points, int64_t n,
  std::vector<std::array<int64_t, 3>>& triangles, std::vector<std::array<int64_t, 2>>& labels,
  std::vector<int64_t>& newToOld, std::vector<int64_t>& oldToNew);

/// The x, y, z of the points (3 values each) in the order `newToOld` gives (new -> old).
TISSUEMESHFILTERS_EXPORT std::vector<double> PointsInOrder(
  const std::vector<double>& points, const std::vector<int64_t>& newToOld);
}

#endif
