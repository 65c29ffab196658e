// SPDX-License-Identifier: BSD-3-Clause
#include "LabelCount.h"
#include "UniformRuns.h"

#include <algorithm>
#include <cstring>

namespace tissuemesh
{
namespace gradient
{

template <typename T>
void ComputeUniformBoxFlags(const LabelImageView<T>& image, const std::array<int, 3>& halfWidth,
  uint8_t* flags, int64_t zBegin, int64_t zEnd)
{
  const int64_t nx = image.Dims[0], ny = image.Dims[1];
  const int64_t hx = halfWidth[0], hy = halfWidth[1];
  std::vector<uint8_t> runs(static_cast<size_t>(nx * ny));
  for (int64_t z = zBegin; z < zEnd; ++z)
  {
    const T* slice = image.Values + z * nx * ny;
    // Along x: the window [x - hx, x + hx] lies inside the run of equal values holding x.
    for (int64_t y = 0; y < ny; ++y)
    {
      const T* row = slice + y * nx;
      uint8_t* out = runs.data() + y * nx;
      int64_t start = 0;
      while (start < nx)
      {
        int64_t end = start;
        while (end + 1 < nx && row[end + 1] == row[start])
        {
          ++end;
        }
        for (int64_t x = start; x <= end; ++x)
        {
          out[x] = (start <= std::max<int64_t>(0, x - hx)) && (end >= std::min(nx - 1, x + hx));
        }
        start = end + 1;
      }
    }
    // Along y: the rows y - hy .. y + hy are uniform along x and carry the same value.
    uint8_t* sliceFlags = flags + z * nx * ny;
    for (int64_t y = 0; y < ny; ++y)
    {
      uint8_t* out = sliceFlags + y * nx;
      const T* row = slice + y * nx;
      std::memcpy(out, runs.data() + y * nx, static_cast<size_t>(nx));
      for (int64_t dy = -hy; dy <= hy; ++dy)
      {
        if (dy == 0 || y + dy < 0 || y + dy >= ny)
        {
          continue;
        }
        const T* other = row + dy * nx;
        const uint8_t* otherRuns = runs.data() + (y + dy) * nx;
        for (int64_t x = 0; x < nx; ++x)
        {
          out[x] &= otherRuns[x] & static_cast<uint8_t>(other[x] == row[x]);
        }
      }
    }
  }
}

template <typename T>
void CountLabelsInBall(const LabelImageView<T>& image, const Ball& ball, const uint8_t* flags,
  float* counts, int64_t zBegin, int64_t zEnd)
{
  const int64_t nx = image.Dims[0], ny = image.Dims[1], nz = image.Dims[2];
  const int64_t sliceSize = nx * ny;
  const int64_t hx = ball.HalfWidth[0], hy = ball.HalfWidth[1], hz = ball.HalfWidth[2];
  std::vector<int64_t> linear(ball.Offsets.size());
  for (size_t i = 0; i < ball.Offsets.size(); ++i)
  {
    const auto& o = ball.Offsets[i];
    linear[i] = o[0] + nx * (o[1] + ny * static_cast<int64_t>(o[2]));
  }
  std::vector<uint8_t> uniform(static_cast<size_t>(nx));
  std::vector<T> seen(ball.Offsets.size());

  for (int64_t z = zBegin; z < zEnd; ++z)
  {
    for (int64_t y = 0; y < ny; ++y)
    {
      const int64_t rowStart = z * sliceSize + y * nx;
      const T* row = image.Values + rowStart;
      // A voxel whose whole box holds its own value: its x-y box is uniform in every slice
      // z - hz .. z + hz, with the same value.
      std::memcpy(uniform.data(), flags + rowStart, static_cast<size_t>(nx));
      for (int64_t dz = -hz; dz <= hz; ++dz)
      {
        if (dz == 0 || z + dz < 0 || z + dz >= nz)
        {
          continue;
        }
        const T* other = row + dz * sliceSize;
        const uint8_t* otherFlags = flags + rowStart + dz * sliceSize;
        for (int64_t x = 0; x < nx; ++x)
        {
          uniform[x] &= otherFlags[x] & static_cast<uint8_t>(other[x] == row[x]);
        }
      }

      float* out = counts + rowStart;
      const bool innerYZ = y >= hy && y < ny - hy && z >= hz && z < nz - hz;
      // Every voxel first as if its ball were uniform (vectorised), then the others.
      for (int64_t x = 0; x < nx; ++x)
      {
        out[x] = image.IsExterior(row[x]) ? 2.0f : 1.0f;
      }
      for (int64_t x = 0; x < nx; ++x)
      {
        if (SkipUniform(uniform.data(), x, nx))
        {
          continue;
        }
        // Distinct labels seen so far, in a buffer as large as the ball; the centre's own label
        // first, as most ball voxels carry it.
        bool exterior = false;
        size_t distinct = 0;
        T* seenData = seen.data();
        auto add = [&](T v) {
          if (image.IsExterior(v))
          {
            exterior = true;
            return;
          }
          for (size_t j = 0; j < distinct; ++j)
          {
            if (seenData[j] == v)
            {
              return;
            }
          }
          seenData[distinct++] = v;
        };
        const T* centre = row + x;
        if (innerYZ && x >= hx && x < nx - hx)
        {
          for (const int64_t offset : linear)
          {
            add(centre[offset]);
          }
        }
        else
        {
          for (size_t i = 0; i < ball.Offsets.size(); ++i)
          {
            const auto& o = ball.Offsets[i];
            if (x + o[0] >= 0 && x + o[0] < nx && y + o[1] >= 0 && y + o[1] < ny && z + o[2] >= 0 &&
              z + o[2] < nz)
            {
              add(centre[linear[i]]);
            }
          }
        }
        const size_t count = distinct + (exterior ? 1 : 0);
        out[x] = static_cast<float>(exterior ? 2 * count : count);
      }
    }
  }
}

template <typename T>
std::vector<float> ComputeLabelCount(
  const LabelImageView<T>& image, const double spacing[3], double radius)
{
  const Ball ball = MakeBall(radius, SpacingRatios(spacing));
  const int64_t n = image.Dims[0] * image.Dims[1] * image.Dims[2];
  std::vector<uint8_t> flags(static_cast<size_t>(n));
  std::vector<float> counts(static_cast<size_t>(n));
  ComputeUniformBoxFlags(image, ball.HalfWidth, flags.data(), 0, image.Dims[2]);
  CountLabelsInBall(image, ball, flags.data(), counts.data(), 0, image.Dims[2]);
  return counts;
}

#define TISSUEMESH_INSTANTIATE_COUNT(T)                                                            \
  template void ComputeUniformBoxFlags<T>(                                                         \
    const LabelImageView<T>&, const std::array<int, 3>&, uint8_t*, int64_t, int64_t);             \
  template void CountLabelsInBall<T>(                                                              \
    const LabelImageView<T>&, const Ball&, const uint8_t*, float*, int64_t, int64_t);             \
  template std::vector<float> ComputeLabelCount<T>(const LabelImageView<T>&, const double[3], double);

TISSUEMESH_INSTANTIATE_COUNT(char)
TISSUEMESH_INSTANTIATE_COUNT(signed char)
TISSUEMESH_INSTANTIATE_COUNT(unsigned char)
TISSUEMESH_INSTANTIATE_COUNT(short)
TISSUEMESH_INSTANTIATE_COUNT(unsigned short)
TISSUEMESH_INSTANTIATE_COUNT(int)
TISSUEMESH_INSTANTIATE_COUNT(unsigned int)
TISSUEMESH_INSTANTIATE_COUNT(long)
TISSUEMESH_INSTANTIATE_COUNT(unsigned long)
TISSUEMESH_INSTANTIATE_COUNT(long long)
TISSUEMESH_INSTANTIATE_COUNT(unsigned long long)

} // namespace gradient
} // namespace tissuemesh
