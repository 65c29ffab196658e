// SPDX-License-Identifier: BSD-3-Clause
// LabelCount: the raw label count of the pseudo-gradient (paper section 4.2.1), without VTK.
//
// For every voxel: the number of distinct labels in the physical ball of LabelBall.h around it
// (clipped to the image: voxels outside the image are not looked at, the image border is not
// exterior), the exterior (0 and Background) counted as one label, and the number doubled when
// the ball holds exterior. Deep in a cell the count is 1, deep in the exterior 2, on a cell
// surface 4, on an interface between two cells 2.
//
// Speed: most voxels lie deep inside one label. A first pass flags, per z slice, the voxels whose
// x-y box (the ball's bounding box) holds one label only (runs along x, then an AND along y);
// the count pass ANDs these flags along z and gives flagged voxels 1 or 2 at once, scanning the
// whole ball only near label changes. Both passes work on ranges of z slices, so that the caller
// can run slabs in parallel; the result does not depend on how the slices are split.
#ifndef LabelCount_h
#define LabelCount_h

#include "LabelBall.h"
#include "LabelImageView.h"

#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

/// Pass 1, slices [zBegin, zEnd): flags[v] = 1 when every voxel of the slice's box
/// [x +- h0] x [y +- h1] (clipped) carries the same value as v, else 0.
template <typename T>
void ComputeUniformBoxFlags(const LabelImageView<T>& image, const std::array<int, 3>& halfWidth,
  uint8_t* flags, int64_t zBegin, int64_t zEnd);

/// Pass 2, slices [zBegin, zEnd): counts[v] = the (doubled) label count of v. Reads the flags of
/// slices zBegin - h2 .. zEnd + h2, which pass 1 must have computed.
template <typename T>
void CountLabelsInBall(const LabelImageView<T>& image, const Ball& ball, const uint8_t* flags,
  float* counts, int64_t zBegin, int64_t zEnd);

/// Both passes over the whole image, sequentially: the raw (unsmoothed) count image.
template <typename T>
std::vector<float> ComputeLabelCount(
  const LabelImageView<T>& image, const double spacing[3], double radius);

} // namespace gradient
} // namespace tissuemesh

#endif
