// SPDX-License-Identifier: BSD-3-Clause
#include "CornerWallFit.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
template <typename T>
bool FitCornerToWalls(const LabelImageView<T>& image, const std::array<int64_t, 4>& labels,
  std::array<double, 3>& index, const CornerWallFitOptions& options)
{
  const Dimensions& d = image.Dims;
  const Eigen::Vector3d start(index[0], index[1], index[2]);
  int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(start[a] - options.Reach)));
    hi[a] = std::min<int64_t>(d[a] - 1, static_cast<int64_t>(std::ceil(start[a] + options.Reach)));
  }
  auto which = [&](int64_t label) -> int {
    for (int k = 0; k < 4; ++k)
    {
      if (labels[k] == label)
      {
        return k;
      }
    }
    return -1;
  };
  // Per label pair (6 of them): sum of face midpoints, sum of outer products, count.
  std::array<Eigen::Vector3d, 6> sum;
  std::array<Eigen::Matrix3d, 6> outer;
  std::array<int, 6> count{};
  for (int p = 0; p < 6; ++p)
  {
    sum[p].setZero();
    outer[p].setZero();
  }
  static const int pairIndex[4][4] = { { -1, 0, 1, 2 }, { 0, -1, 3, 4 }, { 1, 3, -1, 5 },
    { 2, 4, 5, -1 } };
  for (int64_t z = lo[2]; z <= hi[2]; ++z)
    for (int64_t y = lo[1]; y <= hi[1]; ++y)
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
      {
        const int64_t index = x + d[0] * (y + d[1] * z);
        const int here = which(image.Canonical(image.Values[index]));
        if (here < 0)
        {
          continue;
        }
        const int64_t position[3] = { x, y, z };
        const int64_t stride[3] = { 1, d[0], d[0] * d[1] };
        for (int a = 0; a < 3; ++a)
        {
          if (position[a] + 1 > hi[a])
          {
            continue;
          }
          const int there = which(image.Canonical(image.Values[index + stride[a]]));
          if (there < 0 || there == here)
          {
            continue;
          }
          Eigen::Vector3d m(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z));
          m[a] += 0.5;
          const int p = pairIndex[here][there];
          sum[p] += m;
          outer[p] += m * m.transpose();
          ++count[p];
        }
      }
  // The point closest to the fitted walls: (sum n n^T + eps I) x = sum n n^T c + eps start.
  Eigen::Matrix3d A = 1e-2 * Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = 1e-2 * start;
  int planes = 0;
  for (int p = 0; p < 6; ++p)
  {
    if (count[p] < 3)
    {
      continue;
    }
    const Eigen::Vector3d centroid = sum[p] / count[p];
    const Eigen::Matrix3d covariance = outer[p] / count[p] - centroid * centroid.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    const Eigen::Vector3d values = solver.eigenvalues();
    // A wall needs a 2-D spread of faces; a line of faces gives no plane.
    if (!(values[1] > 1e-6) || values[0] > 0.5 * values[1])
    {
      continue;
    }
    const Eigen::Vector3d normal = solver.eigenvectors().col(0);
    const Eigen::Matrix3d nn = normal * normal.transpose();
    // Walls with more faces are better known: weight by their number of faces.
    const double w = static_cast<double>(count[p]);
    A += w * nn;
    b += w * nn * centroid;
    ++planes;
  }
  if (planes < 3)
  {
    return false;
  }
  const Eigen::Vector3d refined = A.ldlt().solve(b);
  if (!refined.allFinite() || (refined - start).norm() > options.MaximumShift)
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    index[a] = refined[a];
  }
  return true;
}

#define TISSUEMESH_INSTANTIATE_WALL_FIT(T)                                                         \
  template bool FitCornerToWalls<T>(const LabelImageView<T>&, const std::array<int64_t, 4>&,       \
    std::array<double, 3>&, const CornerWallFitOptions&);

TISSUEMESH_INSTANTIATE_WALL_FIT(char)
TISSUEMESH_INSTANTIATE_WALL_FIT(signed char)
TISSUEMESH_INSTANTIATE_WALL_FIT(unsigned char)
TISSUEMESH_INSTANTIATE_WALL_FIT(short)
TISSUEMESH_INSTANTIATE_WALL_FIT(unsigned short)
TISSUEMESH_INSTANTIATE_WALL_FIT(int)
TISSUEMESH_INSTANTIATE_WALL_FIT(unsigned int)
TISSUEMESH_INSTANTIATE_WALL_FIT(long)
TISSUEMESH_INSTANTIATE_WALL_FIT(unsigned long)
TISSUEMESH_INSTANTIATE_WALL_FIT(long long)
TISSUEMESH_INSTANTIATE_WALL_FIT(unsigned long long)
} // namespace tissuemesh
