// SPDX-License-Identifier: BSD-3-Clause
// CornerWindows: image cell corners from 2x2x2 voxel windows, without VTK.
//
// A corner is the centre of a 2x2x2 window of voxels holding exactly 4 distinct labels, the
// exterior (0 and Background) counted as one label and written as Background. Windows with the
// same sorted label tuple are averaged into one corner.
//
// Windows with 5 or more labels (several corners closer than a voxel): each of their 4-label
// subsets that is also found as a 4-label window somewhere else receives the window's centre as
// one more sample of its average; subsets found nowhere else are not produced (most of them are
// not corners at all: 5 labels a..e around two corners abcd and bcde also give abce, abde...).
// So 5+ windows refine existing corners and never add new tuples; how many there were is reported
// (ManyLabelWindows).
#ifndef CornerWindows_h
#define CornerWindows_h

#include "LabelImageView.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

using LabelTuple = std::array<int64_t, 4>;

struct LabelTupleHash
{
  std::size_t operator()(const LabelTuple& t) const
  {
    uint64_t h = 1469598103934665603ull;
    for (const int64_t v : t)
    {
      h = (h ^ static_cast<uint64_t>(v)) * 1099511628211ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};

/// Sum of window centres (in voxel index units, exact: half-integers) and their number.
struct CornerSum
{
  std::array<double, 3> Sum{ 0.0, 0.0, 0.0 };
  int64_t Windows = 0;
};

/// What a scan of some z slices found.
struct CornerScan
{
  std::unordered_map<LabelTuple, CornerSum, LabelTupleHash> FourLabel;
  /// Windows with 5 or more labels: their sorted labels and centre (index units).
  std::vector<std::pair<std::vector<int64_t>, std::array<double, 3>>> ManyLabel;
  int64_t FourLabelWindows = 0;
  /// Windows holding at least 2 labels (0 means that the image holds a single label).
  int64_t MixedWindows = 0;
};

/// Scans the windows whose lowest voxel has z in [zBegin, zEnd) (zEnd <= nz - 1).
template <typename T>
void ScanCornerWindows(const LabelImageView<T>& image, int64_t zBegin, int64_t zEnd, CornerScan& scan);

struct Corner
{
  LabelTuple Labels;
  /// Mean window centre, in continuous voxel index coordinates.
  std::array<double, 3> Index;
  /// Windows averaged (4-label ones and 5+ ones that contributed).
  int64_t Windows = 0;
};

struct CornerResult
{
  /// Sorted by label tuple.
  std::vector<Corner> Corners;
  int64_t FourLabelWindows = 0;
  int64_t ManyLabelWindows = 0;
  int64_t MixedWindows = 0;
};

/// Merges scans (in any order: sums are exact) and applies the 5+ rule above.
CornerResult MergeCornerScans(const std::vector<CornerScan>& scans);

/// Scan and merge over the whole image, sequentially.
template <typename T>
CornerResult FindImageCorners(const LabelImageView<T>& image);

} // namespace gradient
} // namespace tissuemesh

#endif
