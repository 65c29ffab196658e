// SPDX-License-Identifier: BSD-3-Clause
// Matching of mesh cell corners to image cell corners by their label tuple (paper section 4.3,
// Documentation/design.md).
//
// A mesh corner is a vertex touched by exactly 4 cells, the exterior counted as one (4 cells
// inside the tissue, or 3 cells and the exterior on its surface): the same definition as an image
// corner (a 2x2x2 window with exactly 4 labels). Both are keyed by their sorted label tuple, the
// exterior written as the exterior label (label 0 is read as exterior too). Image corners that
// share a tuple are averaged into one target. When several mesh corners share a tuple, only the
// one nearest to the target is matched (ties: lowest vertex id), so that two vertices never
// travel to the same point; the others, like corners without an image twin and vertices touched
// by 5 or more cells, are unmatched and follow the energy forces.
#ifndef CornerMatching_h
#define CornerMatching_h

#include "TissueMeshFiltersModule.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
class TissueTopology;

struct CornerMatch
{
  int32_t Vertex;
  double Target[3];
};

/// Matches mesh corners to image corners. `points` is x, y, z per mesh vertex, `imageLabels` 4
/// labels per image corner (any order), `imagePositions` x, y, z per image corner, in the same
/// coordinates as `points`. The result is sorted by vertex id.
TISSUEMESHFILTERS_EXPORT std::vector<CornerMatch> MatchCorners(const TissueTopology& topology,
  const double* points, const std::vector<std::array<int64_t, 4>>& imageLabels,
  const std::vector<double>& imagePositions, int64_t exteriorLabel);
} // namespace tissuemesh

#endif
