// SPDX-License-Identifier: BSD-3-Clause
// PhysicalGradient: the spatial gradient of a float volume in physical units, without VTK.
//
// Central differences (f[i+1] - f[i-1]) / (2 s) inside, one-sided differences (f[1] - f[0]) / s
// at the border (so a linear field has its exact gradient everywhere), 0 along an axis of one
// voxel. With a direction matrix D (physical point = origin + D (index x spacing)), the vector
// is mapped to world axes by the inverse transpose of D.
#ifndef PhysicalGradient_h
#define PhysicalGradient_h

#include "LabelImageView.h"

#include <cstdint>

namespace tissuemesh
{
namespace gradient
{

/// Writes 3 floats per voxel into `gradient` for the z slices [zBegin, zEnd). `spacing` is
/// signed; `worldFromAxes` is the row-major 3x3 inverse transpose of the direction matrix, or
/// null for the identity.
void ComputePhysicalGradient(const float* values, const Dimensions& dims, const double spacing[3],
  const double* worldFromAxes, float* gradient, int64_t zBegin, int64_t zEnd);

} // namespace gradient
} // namespace tissuemesh

#endif
