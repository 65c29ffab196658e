// SPDX-License-Identifier: BSD-3-Clause
// Work arrays backed by transparent huge pages.
//
// The filters allocate their work arrays anew at every execution. The C library takes blocks of
// more than a few hundred KiB straight from the kernel, which maps and zeroes them one 4 KiB page
// at a time at first touch. On the virtual machines measured, each such page costs about 16 us:
// 64 MiB took 180 ms to touch, against 4 ms in 2 MiB huge pages; on the FacetDistance 1 mesh of
// sam-977cells the optimiser took 30 000 page faults in every execution (about half a second),
// more than its own work on those arrays. On Linux HugePageAllocator maps blocks of 256 KiB and
// more on their own, in huge pages (madvise) from 1 MiB on, whole small pages below: the kernel
// zeroes a 2 MiB page in one go at its first touch, which costs about what faulting in 1 MiB of
// small pages does (on the default sam-977cells mesh, whose arrays are mostly of 0.3-1 MB, the
// first execution in a process took 0.38-0.46 s with huge pages from 256 KiB on, 0.33-0.38 s
// now). Smaller blocks, and other systems, use operator new.
//
// The price is memory: a huge-page block is rounded up to whole 2 MiB pages.
//
// Freed blocks are kept for reuse, up to 1 GiB in all (the oldest are unmapped beyond that): a
// filter that executes again (a new parameter, a new time step) allocates the same arrays, and a
// kept block needs neither mapping nor zeroing by the kernel (on the FacetDistance 1 mesh:
// 1.44 s -> 1.32 s per execution). Only blocks of the very same rounded size are reused. They
// stay mapped until ReleaseLargeBlocks(), which the filters do not call themselves.
#ifndef TissueMeshLargeVector_h
#define TissueMeshLargeVector_h

#include "TissueMeshFiltersModule.h"

#include <cstddef>
#include <new>
#include <vector>

namespace tissuemesh
{
/// `bytes` aligned to `alignment`, mapped on its own when bytes >= 256 KiB, in huge pages from
/// 1 MiB on (Linux). Throws std::bad_alloc when the memory is not there.
TISSUEMESHFILTERS_EXPORT void* AllocateLarge(std::size_t bytes, std::size_t alignment);
/// Frees what AllocateLarge(bytes, alignment) returned (a block mapped on its own is kept for
/// reuse).
TISSUEMESHFILTERS_EXPORT void FreeLarge(void* p, std::size_t bytes, std::size_t alignment) noexcept;
/// Unmaps the blocks kept for reuse.
TISSUEMESHFILTERS_EXPORT void ReleaseLargeBlocks();
/// `bytes` (64-byte aligned) for an owner that frees memory with a plain `void (*)(void*)`, such
/// as a filter's output array in VTK (`VTK_DATA_ARRAY_USER_DEFINED` with
/// `SetArrayFreeFunction(FreeSized)`): an AllocateLarge block whose size is recorded, so that an
/// output array replaced at the filter's next execution comes back from the kept blocks instead
/// of fresh pages. Throws std::bad_alloc.
TISSUEMESHFILTERS_EXPORT void* AllocateSized(std::size_t bytes);
/// Frees what AllocateSized returned; any other pointer goes to std::free (VTK may have replaced
/// an array's memory by its own malloc and kept the array's free function). Null is ignored.
TISSUEMESHFILTERS_EXPORT void FreeSized(void* p) noexcept;

template <typename T>
struct HugePageAllocator
{
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept
  {
  }
  T* allocate(std::size_t n)
  {
    if (n > static_cast<std::size_t>(-1) / sizeof(T))
    {
      throw std::bad_alloc();
    }
    return static_cast<T*>(AllocateLarge(n * sizeof(T), alignof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { FreeLarge(p, n * sizeof(T), alignof(T)); }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept
  {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept
  {
    return false;
  }
};

/// A std::vector for large work arrays (see above).
template <typename T>
using LargeVector = std::vector<T, HugePageAllocator<T>>;
} // namespace tissuemesh

#endif
