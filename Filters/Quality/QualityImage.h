// SPDX-License-Identifier: BSD-3-Clause
// The label image as the quality criteria read it, without VTK: a typed buffer (x fastest) with
// its grid, and one dispatch from the stored type to the C++ type.
#ifndef QualityImage_h
#define QualityImage_h

#include "LabelScalar.h"

#include <array>
#include <cstdint>

namespace tissuemesh
{
namespace quality
{

/// Voxel (i, j, k) has the value Data[i + nx (j + ny k)] and its centre at Origin + (i, j, k) *
/// Spacing.
struct QualityImage
{
  const void* Data = nullptr;
  LabelScalar Type = LabelScalar::UInt16;
  std::array<int64_t, 3> Dimensions{ { 0, 0, 0 } };
  std::array<double, 3> Origin{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1, 1, 1 } };

  int64_t NumberOfVoxels() const { return this->Dimensions[0] * this->Dimensions[1] * this->Dimensions[2]; }
};

/// Calls f(const T* data) with the image's values as their own type.
template <typename F>
void WithLabels(const QualityImage& image, F&& f)
{
  WithLabelScalar(image.Type, image.Data, f);
}

} // namespace quality
} // namespace tissuemesh

#endif
