// SPDX-License-Identifier: BSD-3-Clause
#include "PhysicalGradient.h"

#include <cstddef>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

void ComputePhysicalGradient(const float* values, const Dimensions& dims, const double spacing[3],
  const double* worldFromAxes, float* gradient, int64_t zBegin, int64_t zEnd)
{
  const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const int64_t slice = nx * ny;
  float m[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  if (worldFromAxes)
  {
    for (int i = 0; i < 9; ++i)
    {
      m[i] = static_cast<float>(worldFromAxes[i]);
    }
  }
  // Per row: the rows before and after along y and z and the factors (1 / 2s inside, 1 / s at
  // the border, 0 along an axis of one voxel), so that the inner loop has no branch.
  auto neighbours = [](int64_t i, int64_t n, int64_t stride, double s, int64_t& before,
                      int64_t& after, float& factor) {
    before = i > 0 ? -stride : 0;
    after = i < n - 1 ? stride : 0;
    const int64_t steps = (before != 0) + (after != 0);
    factor = steps == 0 ? 0.0f : static_cast<float>(1.0 / (steps * s));
  };
  std::vector<float> gx(static_cast<std::size_t>(nx)), gy(static_cast<std::size_t>(nx)), gz(static_cast<std::size_t>(nx));
  for (int64_t z = zBegin; z < zEnd; ++z)
  {
    int64_t zBefore, zAfter;
    float fz;
    neighbours(z, nz, slice, spacing[2], zBefore, zAfter, fz);
    for (int64_t y = 0; y < ny; ++y)
    {
      int64_t yBefore, yAfter;
      float fy;
      neighbours(y, ny, nx, spacing[1], yBefore, yAfter, fy);
      const int64_t rowStart = z * slice + y * nx;
      const float* row = values + rowStart;
      float* out = gradient + 3 * rowStart;
      const float fx = static_cast<float>(0.5 / spacing[0]);
      for (int64_t x = 1; x + 1 < nx; ++x)
      {
        gx[x] = (row[x + 1] - row[x - 1]) * fx;
      }
      if (nx > 1)
      {
        gx[0] = (row[1] - row[0]) * static_cast<float>(1.0 / spacing[0]);
        gx[nx - 1] = (row[nx - 1] - row[nx - 2]) * static_cast<float>(1.0 / spacing[0]);
      }
      else
      {
        gx[0] = 0.0f;
      }
      const float* ya = row + yAfter;
      const float* yb = row + yBefore;
      const float* za = row + zAfter;
      const float* zb = row + zBefore;
      for (int64_t x = 0; x < nx; ++x)
      {
        gy[x] = (ya[x] - yb[x]) * fy;
        gz[x] = (za[x] - zb[x]) * fz;
      }
      if (worldFromAxes)
      {
        for (int64_t x = 0; x < nx; ++x)
        {
          out[3 * x + 0] = m[0] * gx[x] + m[1] * gy[x] + m[2] * gz[x];
          out[3 * x + 1] = m[3] * gx[x] + m[4] * gy[x] + m[5] * gz[x];
          out[3 * x + 2] = m[6] * gx[x] + m[7] * gy[x] + m[8] * gz[x];
        }
      }
      else
      {
        for (int64_t x = 0; x < nx; ++x)
        {
          out[3 * x + 0] = gx[x];
          out[3 * x + 1] = gy[x];
          out[3 * x + 2] = gz[x];
        }
      }
    }
  }
}

} // namespace gradient
} // namespace tissuemesh
