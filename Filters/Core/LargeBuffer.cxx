// SPDX-License-Identifier: BSD-3-Clause
#include "LargeBuffer.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace tissuemesh
{

void* AllocateLarge(std::size_t bytes)
{
  constexpr std::size_t hugePage = std::size_t(2) << 20;
  if (bytes < hugePage)
  {
    return std::malloc(bytes > 0 ? bytes : 1);
  }
  const std::size_t rounded = (bytes + hugePage - 1) / hugePage * hugePage;
  void* p = std::aligned_alloc(hugePage, rounded);
#ifdef __linux__
  if (p)
  {
    madvise(p, rounded, MADV_HUGEPAGE); // a hint: failure only costs speed
  }
#endif
  return p;
}

} // namespace tissuemesh
