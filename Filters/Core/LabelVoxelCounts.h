// SPDX-License-Identifier: BSD-3-Clause
// Number of voxels of each label of a label image: the image volume of each cell, which the
// quality criteria compare with the mesh (region consistency) and the optimiser's volume term
// pulls the mesh towards.
#ifndef LabelVoxelCounts_h
#define LabelVoxelCounts_h

#include <cstdint>
#include <unordered_map>

namespace tissuemesh
{
/// Adds the voxel count of each label of `data` (n values) to `counts`.
template <typename T>
void CountLabels(const T* data, int64_t n, std::unordered_map<int64_t, int64_t>& counts)
{
  int64_t i = 0;
  while (i < n)
  {
    const T v = data[i];
    int64_t j = i + 1;
    while (j < n && data[j] == v)
    {
      ++j; // runs of one label are long in a segmentation: count them at once
    }
    counts[static_cast<int64_t>(v)] += j - i;
    i = j;
  }
}
} // namespace tissuemesh

#endif
