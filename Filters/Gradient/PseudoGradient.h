// SPDX-License-Identifier: BSD-3-Clause
// The whole computation of the gradient stage on one label image, without VTK: the image's cell
// corners (refined to where their walls meet), optionally its cell complex, the paper's label
// count in a ball and its Gaussian smoothing, and optionally the gradient of the result.
#ifndef PseudoGradient_h
#define PseudoGradient_h

#include "CornerWindows.h"
#include "ImageCellComplex.h"
#include "LabelImageView.h"
#include "LabelScalar.h"
#include "StageCallbacks.h"

#include <cstdint>
#include <string>

namespace tissuemesh
{
namespace gradient
{
/// What one run computes from, and into.
struct PseudoGradientJob
{
  // Input.
  Dimensions Dims{ { 0, 0, 0 } };
  double Spacing[3] = { 1.0, 1.0, 1.0 };
  double Radius = 1.5;         ///< ball radius and Gaussian sigma, voxels of the smallest spacing
  int64_t Background = DefaultBackgroundLabel; ///< the exterior's label (0 is exterior too)
  const double* WorldFromAxes = nullptr; ///< the image's direction matrix; null: identity
  bool RefineCorners = true;
  bool ComputeJunctionLines = false;
  ImageCellComplexParameters ComplexParameters;
  // Output (Field and Vectors are the caller's buffers of one and three floats a voxel).
  float* Field = nullptr;
  float* Vectors = nullptr; ///< null: no gradient
  CornerResult Corners;
  ImageCellComplex Complex;
  std::string ComplexError; ///< why the complex could not be extracted (the rest is valid)
};

/// Runs the job on the voxels at `values` (x fastest) of the given type. Progress goes from 0 to
/// 1 through the phases; returns false when aborted. Throws std::bad_alloc when memory runs out.
bool ComputePseudoGradient(
  LabelScalar type, const void* values, PseudoGradientJob& job, const StageCallbacks& callbacks);
} // namespace gradient
} // namespace tissuemesh

#endif
