// SPDX-License-Identifier: BSD-3-Clause
#include "PhysicalGradient.h"

#include <vector>

namespace tissuemesh
{
namespace gradient
{

namespace
{
// Derivative along a line sampled at `stride`, at position i of n.
inline float Derivative(const float* f, int64_t i, int64_t n, int64_t stride, float half, float full)
{
  if (n < 2)
  {
    return 0.0f;
  }
  if (i == 0)
  {
    return (f[stride] - f[0]) * full;
  }
  if (i == n - 1)
  {
    return (f[0] - f[-stride]) * full;
  }
  return (f[stride] - f[-stride]) * half;
}
} // namespace

void ComputePhysicalGradient(const float* values, const Dimensions& dims, const double spacing[3],
  const double* worldFromAxes, float* gradient, int64_t zBegin, int64_t zEnd)
{
  const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const int64_t slice = nx * ny;
  float half[3], full[3];
  for (int a = 0; a < 3; ++a)
  {
    half[a] = static_cast<float>(0.5 / spacing[a]);
    full[a] = static_cast<float>(1.0 / spacing[a]);
  }
  float m[9];
  if (worldFromAxes)
  {
    for (int i = 0; i < 9; ++i)
    {
      m[i] = static_cast<float>(worldFromAxes[i]);
    }
  }
  for (int64_t z = zBegin; z < zEnd; ++z)
  {
    for (int64_t y = 0; y < ny; ++y)
    {
      const int64_t rowStart = z * slice + y * nx;
      const float* row = values + rowStart;
      float* out = gradient + 3 * rowStart;
      for (int64_t x = 0; x < nx; ++x)
      {
        const float gx = Derivative(row + x, x, nx, 1, half[0], full[0]);
        const float gy = Derivative(row + x, y, ny, nx, half[1], full[1]);
        const float gz = Derivative(row + x, z, nz, slice, half[2], full[2]);
        if (worldFromAxes)
        {
          out[3 * x + 0] = m[0] * gx + m[1] * gy + m[2] * gz;
          out[3 * x + 1] = m[3] * gx + m[4] * gy + m[5] * gz;
          out[3 * x + 2] = m[6] * gx + m[7] * gy + m[8] * gz;
        }
        else
        {
          out[3 * x + 0] = gx;
          out[3 * x + 1] = gy;
          out[3 * x + 2] = gz;
        }
      }
    }
  }
}

} // namespace gradient
} // namespace tissuemesh
