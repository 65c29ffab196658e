// SPDX-License-Identifier: BSD-3-Clause
#include "PseudoGradient.h"

#include "CornerRefinement.h"
#include "LabelBall.h"
#include "LabelCount.h"
#include "LargeBuffer.h"
#include "PhysicalGradient.h"
#include "SeparableGaussian.h"

#include <new>
#include <vector>

namespace tissuemesh
{
namespace gradient
{
namespace
{
// One phase: its name and progress `begin`, `body` over [0, n) on the stage's loop, then progress
// `end` and the abort check (all but the body on the calling thread). False when aborted.
bool RunPhase(const StageCallbacks& callbacks, int64_t n, double begin, double end,
  const char* phase, const RangeBody& body)
{
  callbacks.Report(begin, phase);
  callbacks.For(n, body);
  callbacks.Report(end, phase);
  return !callbacks.Aborted();
}

template <typename T>
bool Compute(const T* values, PseudoGradientJob& job, const StageCallbacks& callbacks)
{
  const Dimensions& d = job.Dims;
  const int64_t n = d[0] * d[1] * d[2];
  const LabelImageView<T> image{ values, d, job.Background };
  const std::array<double, 3> ratios = SpacingRatios(job.Spacing);

  // Corners first: cheap, and they tell whether the image holds more than one label.
  std::vector<CornerScan> scans(static_cast<size_t>(d[2] - 1));
  if (!RunPhase(callbacks, d[2] - 1, 0.0, 0.1, "Image corners", [&](int64_t b, int64_t e) {
        for (int64_t z = b; z < e; ++z)
        {
          ScanCornerWindows(image, z, z + 1, scans[z]);
        }
      }))
  {
    return false;
  }
  job.Corners = MergeCornerScans(scans);
  scans.clear();
  if (job.RefineCorners && !job.Corners.Corners.empty())
  {
    std::vector<Corner>& corners = job.Corners.Corners;
    if (!RunPhase(callbacks, static_cast<int64_t>(corners.size()), 0.1, 0.12,
          "Image corners: sub-voxel refinement",
          [&](int64_t b, int64_t e) { RefineCorners(image, corners, b, e); }))
    {
      return false;
    }
  }

  // The cell complex (corners and junction lines) on the same image, its progress in 0.12-0.16.
  if (job.ComputeJunctionLines)
  {
    StageCallbacks complexCallbacks = callbacks;
    complexCallbacks.Progress = [&callbacks](double f, const char* phase) {
      callbacks.Report(0.12 + 0.04 * f, phase);
    };
    if (!ExtractImageCellComplex(
          image, job.ComplexParameters, job.Complex, job.ComplexError, complexCallbacks) &&
      job.ComplexError == "aborted")
    {
      return false;
    }
  }

  const Ball ball = MakeBall(job.Radius, ratios);
  {
    LargeArray<uint8_t> flags = MakeLargeArray<uint8_t>(static_cast<size_t>(n));
    if (!flags)
    {
      throw std::bad_alloc();
    }
    if (!RunPhase(callbacks, d[2], 0.16, 0.2, "Label count: uniform neighbourhoods",
          [&](int64_t b, int64_t e) { ComputeUniformBoxFlags(image, ball.HalfWidth, flags.get(), b, e); }) ||
      !RunPhase(callbacks, d[2], 0.2, 0.45, "Label count", [&](int64_t b, int64_t e) {
        CountLabelsInBall(image, ball, flags.get(), job.Field, b, e);
      }))
    {
      return false;
    }
  }

  static const char* const passNames[3] = { "Gaussian smoothing (x)", "Gaussian smoothing (y)",
    "Gaussian smoothing (z)" };
  for (int axis = 0; axis < 3; ++axis)
  {
    // sigma = Radius voxels of the smallest spacing, i.e. Radius / ratio voxels of this axis.
    const GaussianKernel kernel = MakeGaussianKernel(job.Radius / ratios[axis]);
    const std::vector<float> norm = BorderNormalisation(kernel, d[axis]);
    if (!RunPhase(callbacks, axis == 2 ? d[1] : d[2], 0.45 + 0.1 * axis, 0.55 + 0.1 * axis,
          passNames[axis],
          [&](int64_t b, int64_t e) { GaussianPass(job.Field, d, axis, kernel, norm, b, e); }))
    {
      return false;
    }
  }

  return job.Vectors == nullptr ||
    RunPhase(callbacks, d[2], 0.75, 1.0, "Gradient", [&](int64_t b, int64_t e) {
      ComputePhysicalGradient(job.Field, d, job.Spacing, job.WorldFromAxes, job.Vectors, b, e);
    });
}
} // namespace

bool ComputePseudoGradient(
  LabelScalar type, const void* values, PseudoGradientJob& job, const StageCallbacks& callbacks)
{
  bool completed = false;
  WithLabelScalar(type, values, [&](const auto* typed) { completed = Compute(typed, job, callbacks); });
  return completed;
}
} // namespace gradient
} // namespace tissuemesh
