// SPDX-License-Identifier: BSD-3-Clause
#include "SeparableGaussian.h"

#include <algorithm>
#include <cstring>

namespace tissuemesh
{
namespace gradient
{

std::vector<float> BorderNormalisation(const GaussianKernel& kernel, int64_t length)
{
  const int64_t h = kernel.HalfWidth;
  std::vector<float> result(static_cast<size_t>(length));
  for (int64_t i = 0; i < length; ++i)
  {
    double sum = 0.0;
    for (int64_t k = -h; k <= h; ++k)
    {
      if (i + k >= 0 && i + k < length)
      {
        sum += kernel.Weights[k + h];
      }
    }
    result[i] = static_cast<float>(1.0 / sum);
  }
  return result;
}

namespace
{
// out[i] = norm * sum_k w[k] * padded[i + k] over `width` contiguous lanes: `padded` holds the
// line rows with h zero rows on each side (a zero term adds nothing, which truncates the kernel).
inline void ConvolveRows(const float* padded, int64_t stride, int64_t width,
  const GaussianKernel& kernel, float norm, float* accumulator, float* out)
{
  const int64_t taps = static_cast<int64_t>(kernel.Weights.size());
  std::fill(accumulator, accumulator + width, 0.0f);
  for (int64_t k = 0; k < taps; ++k)
  {
    const float w = kernel.Weights[k];
    const float* in = padded + k * stride;
    for (int64_t x = 0; x < width; ++x)
    {
      accumulator[x] += w * in[x];
    }
  }
  for (int64_t x = 0; x < width; ++x)
  {
    out[x] = accumulator[x] * norm;
  }
}
} // namespace

void GaussianPass(float* values, const Dimensions& dims, int axis, const GaussianKernel& kernel,
  const std::vector<float>& normalisation, int64_t begin, int64_t end)
{
  const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const int64_t h = kernel.HalfWidth;
  const int64_t slice = nx * ny;
  if (axis == 0)
  {
    // Lines along x: convolve one row at a time; the padded row is read at shifts 0 .. 2h.
    std::vector<float> padded(static_cast<size_t>(nx + 2 * h), 0.0f);
    std::vector<float> acc(static_cast<size_t>(nx));
    const int64_t taps = 2 * h + 1;
    for (int64_t z = begin; z < end; ++z)
    {
      for (int64_t y = 0; y < ny; ++y)
      {
        float* row = values + z * slice + y * nx;
        std::memcpy(padded.data() + h, row, static_cast<size_t>(nx) * sizeof(float));
        std::fill(acc.begin(), acc.end(), 0.0f);
        for (int64_t k = 0; k < taps; ++k)
        {
          const float w = kernel.Weights[k];
          const float* in = padded.data() + k;
          for (int64_t x = 0; x < nx; ++x)
          {
            acc[x] += w * in[x];
          }
        }
        for (int64_t x = 0; x < nx; ++x)
        {
          row[x] = acc[x] * normalisation[x];
        }
      }
    }
  }
  else if (axis == 1)
  {
    // Lines along y, a slice at a time: whole rows are combined, which vectorises along x.
    std::vector<float> padded(static_cast<size_t>((ny + 2 * h) * nx), 0.0f);
    std::vector<float> acc(static_cast<size_t>(nx));
    for (int64_t z = begin; z < end; ++z)
    {
      float* s = values + z * slice;
      std::memcpy(padded.data() + h * nx, s, static_cast<size_t>(slice) * sizeof(float));
      for (int64_t y = 0; y < ny; ++y)
      {
        ConvolveRows(padded.data() + y * nx, nx, nx, kernel, normalisation[y], acc.data(), s + y * nx);
      }
    }
  }
  else
  {
    // Lines along z, an x-z plane (fixed y) at a time, gathered into a padded buffer.
    std::vector<float> padded(static_cast<size_t>((nz + 2 * h) * nx), 0.0f);
    std::vector<float> acc(static_cast<size_t>(nx));
    for (int64_t y = begin; y < end; ++y)
    {
      for (int64_t z = 0; z < nz; ++z)
      {
        std::memcpy(padded.data() + (z + h) * nx, values + z * slice + y * nx,
          static_cast<size_t>(nx) * sizeof(float));
      }
      for (int64_t z = 0; z < nz; ++z)
      {
        ConvolveRows(padded.data() + z * nx, nx, nx, kernel, normalisation[z], acc.data(),
          values + z * slice + y * nx);
      }
    }
  }
}

void GaussianSmooth(float* values, const Dimensions& dims, const std::array<double, 3>& sigma)
{
  for (int axis = 0; axis < 3; ++axis)
  {
    const GaussianKernel kernel = MakeGaussianKernel(sigma[axis]);
    const std::vector<float> norm = BorderNormalisation(kernel, dims[axis]);
    GaussianPass(values, dims, axis, kernel, norm, 0, axis == 2 ? dims[1] : dims[2]);
  }
}

} // namespace gradient
} // namespace tissuemesh
