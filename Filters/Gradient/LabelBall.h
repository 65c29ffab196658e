// SPDX-License-Identifier: BSD-3-Clause
// LabelBall: the voxel neighbourhood of the label pseudo-gradient (paper section 4.2.1), without VTK.
//
// The ball is physical: a voxel offset (dx, dy, dz) belongs to it when its physical length is at
// most Radius x the smallest spacing, i.e. (dx rx)^2 + (dy ry)^2 + (dz rz)^2 <= Radius^2 with
// r = spacing / smallest spacing. A relative tolerance of 1e-9 keeps offsets that lie exactly on
// the sphere (Radius 1 holds the 6 face neighbours, Radius 1.5 the 18 face and edge neighbours).
#ifndef LabelBall_h
#define LabelBall_h

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

/// Largest Radius (voxels of the smallest spacing) the stage accepts.
constexpr double MaximumRadius = 50.0;
/// The Gaussian kernel is cut at this many standard deviations (and renormalised).
constexpr double GaussianTruncation = 3.0;

/// Per axis: spacing divided by the smallest spacing (all >= 1). Spacing signs are ignored.
std::array<double, 3> SpacingRatios(const double spacing[3]);

/// True when the offset lies in the ball of `radius` (voxels of the smallest spacing).
bool InBall(int dx, int dy, int dz, double radius, const std::array<double, 3>& ratios);

struct Ball
{
  /// Half-widths of the bounding box of the ball, per axis (the ball fits in [-h, h]^3).
  std::array<int, 3> HalfWidth{ 0, 0, 0 };
  /// Every offset of the ball, the centre (0, 0, 0) first, then in z, y, x order.
  std::vector<std::array<int, 3>> Offsets;
};

/// The ball of `radius` voxels of the smallest spacing; radius must be > 0.
Ball MakeBall(double radius, const std::array<double, 3>& ratios);

/// A 1-D Gaussian of standard deviation `sigma` voxels, cut at GaussianTruncation sigma:
/// Weights[k + HalfWidth] for k in [-HalfWidth, HalfWidth], normalised to sum 1.
struct GaussianKernel
{
  int HalfWidth = 0;
  std::vector<float> Weights;
};
GaussianKernel MakeGaussianKernel(double sigma);

} // namespace gradient
} // namespace tissuemesh

#endif
