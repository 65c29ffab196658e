// SPDX-License-Identifier: BSD-3-Clause
// CornerRefinement: sub-voxel positions for image cell corners, without VTK.
//
// The centre of the 2x2x2 windows holding 4 labels (CornerWindows.h) is only known to about a
// voxel (Filters/Gradient/README.md has the distances measured on exact synthetic tissues).
// Near a corner the walls between its 4 labels are (nearly) planar, and the corner is where they
// meet. So, for each corner, the voxel faces that separate two of its 4 labels
// within `Reach` voxels of the window estimate are collected per label pair (the midpoint of each
// face), a plane is fitted to each pair's faces (least squares, principal axes), and the corner
// moves to the point closest to all these planes (least squares, each plane weighted by its
// number of faces, with a weak pull towards the window estimate that only matters when the planes
// are nearly parallel). At least 3 planes are needed, and the refined point is kept when it stays
// within MaximumShift voxels of the window estimate; otherwise the estimate is kept.
// Curved walls (the tissue surface) and very short junctions keep a few corners beyond half a
// voxel. The fit itself is Core's FitCornerToWalls (CornerWallFit.h), shared with the image cell
// complex.
#ifndef CornerRefinement_h
#define CornerRefinement_h

#include "CornerWindows.h"
#include "LabelImageView.h"

#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

struct CornerRefinementOptions
{
  /// Half-width of the box around the window estimate where wall faces are collected (voxels).
  double Reach = 4.0;
  /// Largest move from the window estimate (voxels); farther results are rejected.
  double MaximumShift = 1.5;
};

/// Refines corners [begin, end) in place (Index; Labels and Windows are kept). Returns how many
/// moved. Index coordinates are voxel indices, so that anisotropic spacing needs no care here.
template <typename T>
int64_t RefineCorners(const LabelImageView<T>& image, std::vector<Corner>& corners, size_t begin,
  size_t end, const CornerRefinementOptions& options = CornerRefinementOptions());

} // namespace gradient
} // namespace tissuemesh

#endif
