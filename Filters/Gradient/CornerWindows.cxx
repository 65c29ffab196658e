// SPDX-License-Identifier: BSD-3-Clause
#include "CornerWindows.h"
#include "UniformRuns.h"

#include <algorithm>

namespace tissuemesh
{
namespace gradient
{

template <typename T>
void ScanCornerWindows(const LabelImageView<T>& image, int64_t zBegin, int64_t zEnd, CornerScan& scan)
{
  const int64_t nx = image.Dims[0], ny = image.Dims[1];
  const int64_t slice = nx * ny;
  std::vector<uint8_t> column(static_cast<size_t>(nx)), uniform(static_cast<size_t>(nx));
  for (int64_t z = zBegin; z < zEnd; ++z)
  {
    for (int64_t y = 0; y + 1 < ny; ++y)
    {
      const T* r00 = image.Values + z * slice + y * nx;
      const T* r01 = r00 + nx;
      const T* r10 = r00 + slice;
      const T* r11 = r10 + nx;
      // column[x]: the 4 voxels (x, y..y+1, z..z+1) are equal; a window is uniform when two
      // neighbouring columns are, with the same value. Most windows end here.
      for (int64_t x = 0; x < nx; ++x)
      {
        column[x] = static_cast<uint8_t>(r00[x] == r01[x]) & static_cast<uint8_t>(r00[x] == r10[x]) &
          static_cast<uint8_t>(r00[x] == r11[x]);
      }
      for (int64_t x = 0; x + 1 < nx; ++x)
      {
        uniform[x] = column[x] & column[x + 1] & static_cast<uint8_t>(r00[x] == r00[x + 1]);
      }
      uniform[nx - 1] = 1;
      for (int64_t x = 0; x + 1 < nx; ++x)
      {
        if (SkipUniform(uniform.data(), x, nx))
        {
          continue;
        }
        int64_t v[8] = { image.Canonical(r00[x]), image.Canonical(r00[x + 1]),
          image.Canonical(r01[x]), image.Canonical(r01[x + 1]), image.Canonical(r10[x]),
          image.Canonical(r10[x + 1]), image.Canonical(r11[x]), image.Canonical(r11[x + 1]) };
        std::sort(v, v + 8);
        const int n = static_cast<int>(std::unique(v, v + 8) - v);
        if (n < 2)
        {
          continue;
        }
        ++scan.MixedWindows;
        const std::array<double, 3> centre{ x + 0.5, y + 0.5, z + 0.5 };
        if (n == 4)
        {
          CornerSum& sum = scan.FourLabel[LabelTuple{ v[0], v[1], v[2], v[3] }];
          for (int a = 0; a < 3; ++a)
          {
            sum.Sum[a] += centre[a];
          }
          ++sum.Windows;
          ++scan.FourLabelWindows;
        }
        else if (n > 4)
        {
          scan.ManyLabel.emplace_back(std::vector<int64_t>(v, v + n), centre);
        }
      }
    }
  }
}

CornerResult MergeCornerScans(const std::vector<CornerScan>& scans)
{
  CornerResult result;
  std::unordered_map<LabelTuple, CornerSum, LabelTupleHash> all;
  for (const CornerScan& scan : scans)
  {
    for (const auto& item : scan.FourLabel)
    {
      CornerSum& sum = all[item.first];
      for (int a = 0; a < 3; ++a)
      {
        sum.Sum[a] += item.second.Sum[a];
      }
      sum.Windows += item.second.Windows;
    }
    result.FourLabelWindows += scan.FourLabelWindows;
    result.MixedWindows += scan.MixedWindows;
  }
  // 5+ windows: every 4-subset already seen as a 4-label window gets the centre. Added after all
  // 4-label windows are known, to a separate sum, so that the order of the scans does not matter.
  std::unordered_map<LabelTuple, CornerSum, LabelTupleHash> extra;
  for (const CornerScan& scan : scans)
  {
    for (const auto& window : scan.ManyLabel)
    {
      ++result.ManyLabelWindows;
      const std::vector<int64_t>& l = window.first;
      const int n = static_cast<int>(l.size());
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
          for (int c = b + 1; c < n; ++c)
            for (int d = c + 1; d < n; ++d)
            {
              const LabelTuple tuple{ l[a], l[b], l[c], l[d] };
              if (all.count(tuple))
              {
                CornerSum& sum = extra[tuple];
                for (int k = 0; k < 3; ++k)
                {
                  sum.Sum[k] += window.second[k];
                }
                ++sum.Windows;
              }
            }
    }
  }
  for (const auto& item : extra)
  {
    CornerSum& sum = all[item.first];
    for (int a = 0; a < 3; ++a)
    {
      sum.Sum[a] += item.second.Sum[a];
    }
    sum.Windows += item.second.Windows;
  }
  result.Corners.reserve(all.size());
  for (const auto& item : all)
  {
    Corner corner;
    corner.Labels = item.first;
    corner.Windows = item.second.Windows;
    for (int a = 0; a < 3; ++a)
    {
      corner.Index[a] = item.second.Sum[a] / static_cast<double>(item.second.Windows);
    }
    result.Corners.push_back(corner);
  }
  std::sort(result.Corners.begin(), result.Corners.end(),
    [](const Corner& p, const Corner& q) { return p.Labels < q.Labels; });
  return result;
}

template <typename T>
CornerResult FindImageCorners(const LabelImageView<T>& image)
{
  std::vector<CornerScan> scans(1);
  if (image.Dims[0] >= 2 && image.Dims[1] >= 2 && image.Dims[2] >= 2)
  {
    ScanCornerWindows(image, 0, image.Dims[2] - 1, scans[0]);
  }
  return MergeCornerScans(scans);
}

#define TISSUEMESH_INSTANTIATE_CORNERS(T)                                                          \
  template void ScanCornerWindows<T>(const LabelImageView<T>&, int64_t, int64_t, CornerScan&);     \
  template CornerResult FindImageCorners<T>(const LabelImageView<T>&);

TISSUEMESH_INSTANTIATE_CORNERS(char)
TISSUEMESH_INSTANTIATE_CORNERS(signed char)
TISSUEMESH_INSTANTIATE_CORNERS(unsigned char)
TISSUEMESH_INSTANTIATE_CORNERS(short)
TISSUEMESH_INSTANTIATE_CORNERS(unsigned short)
TISSUEMESH_INSTANTIATE_CORNERS(int)
TISSUEMESH_INSTANTIATE_CORNERS(unsigned int)
TISSUEMESH_INSTANTIATE_CORNERS(long)
TISSUEMESH_INSTANTIATE_CORNERS(unsigned long)
TISSUEMESH_INSTANTIATE_CORNERS(long long)
TISSUEMESH_INSTANTIATE_CORNERS(unsigned long long)

} // namespace gradient
} // namespace tissuemesh
