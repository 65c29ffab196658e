// SPDX-License-Identifier: BSD-3-Clause
#include "LargeVector.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__linux__) && defined(MADV_HUGEPAGE)
#define TISSUEMESH_HUGE_PAGES 1
#endif

#include <cstdint>
#include <cstdlib>
#include <list>
#include <mutex>
#include <unordered_map>
#include <utility>

namespace tissuemesh
{
namespace
{
#if defined(TISSUEMESH_HUGE_PAGES)
constexpr std::size_t HugePage = std::size_t(2) << 20;
constexpr std::size_t SmallPage = std::size_t(4) << 10;
// From this size on a block is mapped on its own and kept for reuse (BlockPool): the C library
// would map blocks this large afresh at every execution.
constexpr std::size_t Threshold = std::size_t(256) << 10;
// From this size on such a block gets huge pages. The kernel zeroes a whole 2 MiB page at its
// first touch, which costs about as much as faulting in 1 MiB of small pages: a smaller block
// is cheaper in small pages.
constexpr std::size_t HugeThreshold = std::size_t(1) << 20;

bool InSmallPages(std::size_t bytes, std::size_t alignment)
{
  return bytes < HugeThreshold && alignment <= SmallPage;
}

// The mapped size of a block: whole pages of its kind.
std::size_t BlockSize(std::size_t bytes, std::size_t alignment)
{
  const std::size_t page = InSmallPages(bytes, alignment) ? SmallPage : HugePage;
  return (bytes + page - 1) / page * page;
}

// Freed blocks kept for reuse, newest first, at most KeptBytes in all (the oldest are unmapped
// beyond that). Never destroyed: a block may be freed during the static destruction at exit.
class BlockPool
{
public:
  static BlockPool& Get()
  {
    static BlockPool* pool = new BlockPool;
    return *pool;
  }
  void* Take(std::size_t size)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    for (auto it = this->Blocks.begin(); it != this->Blocks.end(); ++it)
    {
      if (it->first == size)
      {
        void* p = it->second;
        this->Kept -= size;
        this->Blocks.erase(it);
        return p;
      }
    }
    return nullptr;
  }
  void Keep(void* p, std::size_t size)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Blocks.emplace_front(size, p);
    this->Kept += size;
    while (this->Kept > KeptBytes && !this->Blocks.empty())
    {
      munmap(this->Blocks.back().second, this->Blocks.back().first);
      this->Kept -= this->Blocks.back().first;
      this->Blocks.pop_back();
    }
  }
  void Release()
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    for (const auto& b : this->Blocks)
    {
      munmap(b.second, b.first);
    }
    this->Blocks.clear();
    this->Kept = 0;
  }

private:
  static constexpr std::size_t KeptBytes = std::size_t(1) << 30;
  std::mutex Mutex;
  std::list<std::pair<std::size_t, void*>> Blocks;
  std::size_t Kept = 0;
};
#endif
} // namespace

void* AllocateLarge(std::size_t bytes, std::size_t alignment)
{
#if defined(TISSUEMESH_HUGE_PAGES)
  if (bytes >= Threshold && alignment <= HugePage)
  {
    if (bytes > static_cast<std::size_t>(-1) / 2)
    {
      throw std::bad_alloc(); // its rounding to whole pages would wrap around
    }
    const std::size_t size = BlockSize(bytes, alignment);
    if (void* kept = BlockPool::Get().Take(size))
    {
      return kept; // the sizes of small-page and huge-page blocks never coincide
    }
    if (InSmallPages(bytes, alignment))
    {
      void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED)
      {
        throw std::bad_alloc();
      }
      return p;
    }
    // Map one huge page more than needed, then unmap the ends so the block starts on a huge
    // page boundary (the kernel only backs aligned 2 MiB ranges with huge pages).
    void* raw = mmap(nullptr, size + HugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED)
    {
      throw std::bad_alloc();
    }
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (start + HugePage - 1) / HugePage * HugePage;
    if (aligned > start)
    {
      munmap(raw, aligned - start);
    }
    const std::uintptr_t end = start + size + HugePage;
    if (end > aligned + size)
    {
      munmap(reinterpret_cast<void*>(aligned + size), end - (aligned + size));
    }
    void* p = reinterpret_cast<void*>(aligned);
    madvise(p, size, MADV_HUGEPAGE); // a hint: without it the block works, in small pages
    return p;
  }
#endif
  if (alignment > __STDCPP_DEFAULT_NEW_ALIGNMENT__)
  {
    return ::operator new(bytes, std::align_val_t(alignment));
  }
  return ::operator new(bytes);
}

void FreeLarge(void* p, std::size_t bytes, std::size_t alignment) noexcept
{
  if (p == nullptr)
  {
    return;
  }
#if defined(TISSUEMESH_HUGE_PAGES)
  if (bytes >= Threshold && alignment <= HugePage)
  {
    try
    {
      BlockPool::Get().Keep(p, BlockSize(bytes, alignment));
    }
    catch (...)
    {
      // No memory for the pool's list: give the block back instead.
      munmap(p, BlockSize(bytes, alignment));
    }
    return;
  }
#endif
  if (alignment > __STDCPP_DEFAULT_NEW_ALIGNMENT__)
  {
    ::operator delete(p, std::align_val_t(alignment));
    return;
  }
  ::operator delete(p);
}

namespace
{
// The blocks AllocateSized handed out and their sizes. Never destroyed: an owner may free its
// block during the static destruction at exit.
class SizedBlocks
{
public:
  static SizedBlocks& Get()
  {
    static SizedBlocks* blocks = new SizedBlocks;
    return *blocks;
  }
  void Add(void* p, std::size_t bytes)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Live.emplace(p, bytes);
  }
  // The size of p, removed from the blocks; false if AllocateSized did not hand it out.
  bool Remove(void* p, std::size_t& bytes)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    const auto it = this->Live.find(p);
    if (it == this->Live.end())
    {
      return false;
    }
    bytes = it->second;
    this->Live.erase(it);
    return true;
  }

private:
  std::mutex Mutex;
  std::unordered_map<void*, std::size_t> Live;
};
constexpr std::size_t SizedAlignment = 64;
}

void* AllocateSized(std::size_t bytes)
{
  void* p = AllocateLarge(bytes, SizedAlignment);
  try
  {
    SizedBlocks::Get().Add(p, bytes);
  }
  catch (...)
  {
    FreeLarge(p, bytes, SizedAlignment);
    throw;
  }
  return p;
}

void FreeSized(void* p) noexcept
{
  if (p == nullptr)
  {
    return;
  }
  std::size_t bytes = 0;
  if (SizedBlocks::Get().Remove(p, bytes))
  {
    FreeLarge(p, bytes, SizedAlignment);
  }
  else
  {
    // Not one of ours: VTK's buffer keeps an array's free function when it replaces the memory
    // with its own malloc (vtkBuffer::Allocate, and Reallocate of an empty buffer).
    std::free(p);
  }
}

void ReleaseLargeBlocks()
{
#if defined(TISSUEMESH_HUGE_PAGES)
  BlockPool::Get().Release();
#endif
}
} // namespace tissuemesh
