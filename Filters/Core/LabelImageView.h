// SPDX-License-Identifier: BSD-3-Clause
// LabelImageView: a read-only view of a 3-D label volume (x fastest), without VTK, shared by the
// stages that scan label images.
#ifndef LabelImageView_h
#define LabelImageView_h

#include <array>
#include <cstdint>

namespace tissuemesh
{

/// The exterior's label unless the user names another (BackgroundLabel of every stage): MARS and
/// timagetk write the exterior as 1. Label 0 is exterior too, whatever the background is.
constexpr int64_t DefaultBackgroundLabel = 1;

/// Voxel counts along x, y, z; voxel (x, y, z) is at x + nx (y + ny z).
using Dimensions = std::array<int64_t, 3>;

template <typename T>
struct LabelImageView
{
  const T* Values = nullptr;
  Dimensions Dims{ 0, 0, 0 };
  /// BackgroundLabel: this value and 0 are the exterior (one label).
  int64_t Background = DefaultBackgroundLabel;

  bool IsExterior(T v) const { return v == T(0) || static_cast<int64_t>(v) == this->Background; }
  /// The label as int64 with every exterior value written as Background.
  int64_t Canonical(T v) const
  {
    return this->IsExterior(v) ? this->Background : static_cast<int64_t>(v);
  }
};

} // namespace tissuemesh

#endif
