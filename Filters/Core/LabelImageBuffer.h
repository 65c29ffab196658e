// SPDX-License-Identifier: BSD-3-Clause
// A label image as the VTK-free stages take it: the voxels of one of the label types (x
// fastest, then y, then z: VTK's point order) with their grid, and the one dispatch from the
// stored type to the C++ type (LabelImageView<T> is the typed view).
#ifndef LabelImageBuffer_h
#define LabelImageBuffer_h

#include "LabelScalar.h"

#include <array>
#include <cstdint>

namespace tissuemesh
{
/// Voxel (i, j, k) has the value Data[i + nx (j + ny k)] and its centre at Origin + (i, j, k) *
/// Spacing.
struct LabelImageBuffer
{
  const void* Data = nullptr;
  LabelScalar Type = LabelScalar::UInt16;
  std::array<int64_t, 3> Dimensions{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1, 1, 1 } };
  std::array<double, 3> Origin{ { 0, 0, 0 } };

  int64_t NumberOfVoxels() const { return this->Dimensions[0] * this->Dimensions[1] * this->Dimensions[2]; }
};

/// Calls f(const T* data) with the image's values as their own type.
template <typename F>
void WithLabels(const LabelImageBuffer& image, F&& f)
{
  WithLabelScalar(image.Type, image.Data, f);
}
} // namespace tissuemesh

#endif
