// SPDX-License-Identifier: BSD-3-Clause
// LabelPieces: the labels of a label volume that lie in several separate pieces, and the range
// of the labels, in one pass without VTK.
//
// Two voxels of a label are in the same piece when a path of face neighbours (6-connectivity)
// of that label joins them. The pass works on runs: the maximal stretches of one label along x
// in each row; runs of the same label that overlap in x in neighbouring rows (y - 1, or z - 1)
// are joined by union-find. Memory is one entry per run, not per voxel.
#ifndef LabelPieces_h
#define LabelPieces_h

#include "LabelImageView.h"

#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace gradient
{

struct SplitLabel
{
  int64_t Label = 0;
  int64_t Pieces = 0; // at least 2
};

struct LabelPieceReport
{
  /// Labels (exterior excepted) in two or more pieces, ascending.
  std::vector<SplitLabel> Split;
  /// Smallest and largest value in the volume, as stored (exterior values included).
  int64_t Minimum = 0, Maximum = 0;
  /// Whether a value lies above INT64_MAX (only possible for 64-bit unsigned labels).
  bool AboveInt64 = false;
};

template <typename T>
LabelPieceReport FindLabelPieces(const LabelImageView<T>& image);

} // namespace gradient
} // namespace tissuemesh

#endif
