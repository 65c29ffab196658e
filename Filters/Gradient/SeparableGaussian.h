// SPDX-License-Identifier: BSD-3-Clause
// SeparableGaussian: in-place 3-D Gaussian smoothing of a float volume as three 1-D passes,
// without VTK.
//
// Each pass convolves the lines of one axis with a GaussianKernel (LabelBall.h: cut at 3 sigma,
// normalised). At the image border the kernel is truncated and renormalised by the sum of the
// weights that fall inside, so a constant field stays constant. The x and y passes work on
// ranges of z slices, the z pass on ranges of y rows, so that a caller can run ranges in
// parallel; each value is computed in the same order whatever the split (bit-identical results).
#ifndef SeparableGaussian_h
#define SeparableGaussian_h

#include "LabelBall.h"
#include "LabelImageView.h"

#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

/// 1 / (sum of the kernel weights that land inside a line of `length` samples), per sample.
std::vector<float> BorderNormalisation(const GaussianKernel& kernel, int64_t length);

/// Smooths along `axis` (0 x, 1 y, 2 z). For axes 0 and 1, [begin, end) is a range of z slices;
/// for axis 2 a range of y rows. `normalisation` = BorderNormalisation(kernel, dims[axis]).
void GaussianPass(float* values, const Dimensions& dims, int axis, const GaussianKernel& kernel,
  const std::vector<float>& normalisation, int64_t begin, int64_t end);

/// The three passes over the whole volume, sequentially; sigma in voxels per axis.
void GaussianSmooth(float* values, const Dimensions& dims, const std::array<double, 3>& sigma);

} // namespace gradient
} // namespace tissuemesh

#endif
