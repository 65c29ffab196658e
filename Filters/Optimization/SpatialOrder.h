// SPDX-License-Identifier: BSD-3-Clause
// A cache-friendly order for mesh vertices: sorted along a Morton (Z-order) curve of their
// positions, so that vertices close in space are close in memory. The optimiser renumbers the mesh
// this way before its loops: the per-vertex gathers then read neighbouring triangles and
// vertices, and the trilinear samples of the gradient image, from memory that is already cached.
// The mesher's vertex order carries no such locality.
#ifndef SpatialOrder_h
#define SpatialOrder_h

#include "TissueMeshFiltersModule.h"

#include <cstdint>
#include <vector>

namespace tissuemesh
{
/// The permutation new -> old of `n` points (x, y, z each) along a Morton curve of their bounding
/// box (21 bits per axis); ties keep the input order, so the result is deterministic.
TISSUEMESHFILTERS_EXPORT std::vector<int64_t> MortonOrder(const double* points, int64_t n);
}

#endif
