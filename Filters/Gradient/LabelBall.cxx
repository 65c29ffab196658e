// SPDX-License-Identifier: BSD-3-Clause
#include "LabelBall.h"

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
namespace gradient
{

std::array<double, 3> SpacingRatios(const double spacing[3])
{
  const double s[3] = { std::abs(spacing[0]), std::abs(spacing[1]), std::abs(spacing[2]) };
  const double smallest = std::min({ s[0], s[1], s[2] });
  return { s[0] / smallest, s[1] / smallest, s[2] / smallest };
}

bool InBall(int dx, int dy, int dz, double radius, const std::array<double, 3>& ratios)
{
  const double x = dx * ratios[0], y = dy * ratios[1], z = dz * ratios[2];
  return x * x + y * y + z * z <= radius * radius * (1.0 + 1e-9);
}

Ball MakeBall(double radius, const std::array<double, 3>& ratios)
{
  Ball ball;
  for (int a = 0; a < 3; ++a)
  {
    ball.HalfWidth[a] = static_cast<int>(std::floor(radius / ratios[a] * (1.0 + 1e-9)));
  }
  ball.Offsets.push_back({ 0, 0, 0 });
  const auto& h = ball.HalfWidth;
  for (int dz = -h[2]; dz <= h[2]; ++dz)
  {
    for (int dy = -h[1]; dy <= h[1]; ++dy)
    {
      for (int dx = -h[0]; dx <= h[0]; ++dx)
      {
        if ((dx != 0 || dy != 0 || dz != 0) && InBall(dx, dy, dz, radius, ratios))
        {
          ball.Offsets.push_back({ dx, dy, dz });
        }
      }
    }
  }
  return ball;
}

GaussianKernel MakeGaussianKernel(double sigma)
{
  GaussianKernel kernel;
  kernel.HalfWidth = std::max(1, static_cast<int>(std::ceil(GaussianTruncation * sigma)));
  std::vector<double> w(2 * kernel.HalfWidth + 1);
  double sum = 0.0;
  for (int k = -kernel.HalfWidth; k <= kernel.HalfWidth; ++k)
  {
    w[k + kernel.HalfWidth] = std::exp(-0.5 * k * k / (sigma * sigma));
    sum += w[k + kernel.HalfWidth];
  }
  kernel.Weights.resize(w.size());
  for (size_t i = 0; i < w.size(); ++i)
  {
    kernel.Weights[i] = static_cast<float>(w[i] / sum);
  }
  return kernel;
}

} // namespace gradient
} // namespace tissuemesh
