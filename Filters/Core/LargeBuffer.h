// SPDX-License-Identifier: BSD-3-Clause
// LargeBuffer: allocation of the big per-voxel arrays, without VTK.
//
// The per-voxel arrays of the stages (the gradient's outputs, up to 16 bytes per voxel, the
// mesher's compact image) are written once. Faulting them in as 4 KiB
// pages costs about as much as computing them, so on Linux the buffers are 2 MiB-aligned and
// marked MADV_HUGEPAGE (transparent huge pages, where the kernel offers them, for these buffers
// alone). Memory comes from std::aligned_alloc and is released with std::free.
#ifndef LargeBuffer_h
#define LargeBuffer_h

#include <cstddef>
#include <cstdlib>
#include <memory>

namespace tissuemesh
{

/// `bytes` of uninitialised memory (null on failure); release with std::free.
void* AllocateLarge(std::size_t bytes);

struct FreeDeleter
{
  void operator()(void* p) const { std::free(p); }
};
template <typename T>
using LargeArray = std::unique_ptr<T[], FreeDeleter>;

/// An uninitialised array of `count` T (empty on failure).
template <typename T>
LargeArray<T> MakeLargeArray(std::size_t count)
{
  return LargeArray<T>(static_cast<T*>(AllocateLarge(count * sizeof(T))));
}

} // namespace tissuemesh

#endif
