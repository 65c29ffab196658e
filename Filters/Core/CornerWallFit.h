// SPDX-License-Identifier: BSD-3-Clause
// CornerWallFit: the sub-voxel position of a corner where 4 labels meet, from the walls between
// them, without VTK. Shared by the image corners of LabelGradientFilter (CornerRefinement.h) and
// the corner nodes of the image cell complex.
//
// Near a corner the walls between its 4 labels are (nearly) planar, and the corner is where they
// meet. The voxel faces that separate two of its 4 labels within `Reach` voxels of the estimate
// are collected per label pair (the midpoint of each face), a plane is fitted to each pair's faces
// (least squares, principal axes), and the corner moves to the point closest to all these planes
// (least squares, each plane weighted by its number of faces, with a weak pull towards the
// estimate that only matters when the planes are nearly parallel). At least 3 planes are needed,
// and the result is kept when it stays within MaximumShift voxels of the estimate.
#ifndef CornerWallFit_h
#define CornerWallFit_h

#include "LabelImageView.h"

#include <array>
#include <cstdint>

namespace tissuemesh
{
struct CornerWallFitOptions
{
  /// Half-width of the box around the estimate where wall faces are collected (voxels).
  double Reach = 4.0;
  /// Largest move from the estimate (voxels); farther results are rejected.
  double MaximumShift = 1.5;
};

/// Moves `index` (continuous voxel index, the estimate) to the meeting point of the walls between
/// the 4 sorted `labels` (exterior written as the view's Background). Returns false, leaving
/// `index` unchanged, when the walls do not fix a point.
template <typename T>
bool FitCornerToWalls(const LabelImageView<T>& image, const std::array<int64_t, 4>& labels,
  std::array<double, 3>& index, const CornerWallFitOptions& options = CornerWallFitOptions());
}

#endif
