// SPDX-License-Identifier: BSD-3-Clause
#include "CornerRefinement.h"

#include "CornerWallFit.h"

namespace tissuemesh
{
namespace gradient
{

template <typename T>
int64_t RefineCorners(const LabelImageView<T>& image, std::vector<Corner>& corners, size_t begin,
  size_t end, const CornerRefinementOptions& options)
{
  CornerWallFitOptions fit;
  fit.Reach = options.Reach;
  fit.MaximumShift = options.MaximumShift;
  int64_t moved = 0;
  for (size_t c = begin; c < end; ++c)
  {
    moved += FitCornerToWalls(image, corners[c].Labels, corners[c].Index, fit);
  }
  return moved;
}

#define TISSUEMESH_INSTANTIATE_REFINE(T)                                                           \
  template int64_t RefineCorners<T>(const LabelImageView<T>&, std::vector<Corner>&, size_t,        \
    size_t, const CornerRefinementOptions&);

TISSUEMESH_INSTANTIATE_REFINE(char)
TISSUEMESH_INSTANTIATE_REFINE(signed char)
TISSUEMESH_INSTANTIATE_REFINE(unsigned char)
TISSUEMESH_INSTANTIATE_REFINE(short)
TISSUEMESH_INSTANTIATE_REFINE(unsigned short)
TISSUEMESH_INSTANTIATE_REFINE(int)
TISSUEMESH_INSTANTIATE_REFINE(unsigned int)
TISSUEMESH_INSTANTIATE_REFINE(long)
TISSUEMESH_INSTANTIATE_REFINE(unsigned long)
TISSUEMESH_INSTANTIATE_REFINE(long long)
TISSUEMESH_INSTANTIATE_REFINE(unsigned long long)

} // namespace gradient
} // namespace tissuemesh
