// SPDX-License-Identifier: BSD-3-Clause
// The work arrays' allocator (LargeVector.h): blocks mapped on their own on Linux (huge pages
// from 1 MiB on), aligned, reused after they are freed, and plain blocks for small sizes and
// over-aligned types.
#include "LargeVector.h"

#include <gtest/gtest.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <new>
#include <numeric>
#include <sstream>
#include <string>

using tissuemesh::LargeVector;

namespace
{
struct alignas(64) Line
{
  float Values[16];
};

bool Aligned(const void* p, std::uintptr_t alignment)
{
  return reinterpret_cast<std::uintptr_t>(p) % alignment == 0;
}

#if defined(__linux__)
// Whether the mapping that holds `p` was advised for huge pages (its VmFlags in
// /proc/self/smaps have "hg"); false if it is not found.
bool AdvisedHugePages(const void* p)
{
  std::ifstream smaps("/proc/self/smaps");
  const std::uintptr_t address = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line))
  {
    std::uintptr_t start = 0, end = 0;
    char dash = 0;
    std::istringstream header(line);
    if (header >> std::hex >> start >> dash >> end && dash == '-')
    {
      inside = start <= address && address < end;
    }
    else if (inside && line.rfind("VmFlags:", 0) == 0)
    {
      return (line + " ").find(" hg ") != std::string::npos;
    }
  }
  return false;
}
#endif
} // namespace

TEST(LargeVector, HoldsWhatIsWrittenAtEverySize)
{
  for (size_t n : { size_t(0), size_t(1), size_t(1000), size_t(40000), size_t(300000), size_t(1) << 21 })
  {
    LargeVector<int64_t> v(n);
    std::iota(v.begin(), v.end(), int64_t(7));
    v.push_back(-1); // a reallocation to the next size
    ASSERT_EQ(v.size(), n + 1);
    for (size_t i = 0; i < n; ++i)
    {
      ASSERT_EQ(v[i], static_cast<int64_t>(i) + 7);
    }
    EXPECT_EQ(v.back(), -1);
  }
}

TEST(LargeVector, SizedBlocksAreFreedWithoutTheirSize)
{
  for (size_t bytes : { size_t(0), size_t(24), size_t(100000), size_t(720000), size_t(3) << 20 })
  {
    auto* p = static_cast<unsigned char*>(tissuemesh::AllocateSized(bytes));
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(Aligned(p, 64));
    for (size_t i = 0; i < bytes; ++i)
    {
      p[i] = static_cast<unsigned char>(i);
    }
    EXPECT_TRUE(bytes == 0 || p[bytes - 1] == static_cast<unsigned char>(bytes - 1));
    tissuemesh::FreeSized(p);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= (size_t(256) << 10))
    {
      // A block large enough to be kept comes back for the same size.
      void* q = tissuemesh::AllocateSized(bytes);
      EXPECT_EQ(q, p);
      tissuemesh::FreeSized(q);
    }
#endif
  }
  tissuemesh::FreeSized(nullptr);
  // Sizes whose rounding to whole pages would wrap around are refused.
  EXPECT_THROW(tissuemesh::AllocateSized(static_cast<size_t>(-1) - 10), std::bad_alloc);
  EXPECT_THROW(tissuemesh::AllocateLarge(static_cast<size_t>(-1) / 2 + 1, 8), std::bad_alloc);
  // Memory that VTK put in place of a block, with the block's free function kept, goes to free().
  tissuemesh::FreeSized(std::malloc(1000));
  tissuemesh::FreeSized(std::malloc(size_t(1) << 20));
}

TEST(LargeVector, OverAlignedTypesKeepTheirAlignment)
{
  for (size_t n : { size_t(3), size_t(100000) })
  {
    LargeVector<Line> lines(n);
    EXPECT_TRUE(Aligned(lines.data(), alignof(Line)));
  }
}

#if defined(__linux__) && defined(MADV_HUGEPAGE)
TEST(LargeVector, LargeBlocksStartOnHugePagesAndAreReused)
{
  const size_t n = size_t(3) << 17; // 3 MiB of doubles
  const double* first = nullptr;
  {
    LargeVector<double> a(n, 1.0);
    first = a.data();
    EXPECT_TRUE(Aligned(first, std::uintptr_t(2) << 20));
  }
  {
    // The block just freed comes back for the same size, and is fully usable.
    LargeVector<double> b(n, 2.0);
    EXPECT_EQ(b.data(), first);
    EXPECT_EQ(b[n - 1], 2.0);
  }
  tissuemesh::ReleaseLargeBlocks();
  LargeVector<double> c(n, 3.0);
  EXPECT_TRUE(Aligned(c.data(), std::uintptr_t(2) << 20));
  EXPECT_EQ(c[n / 2], 3.0);
}

TEST(LargeVector, MidSizeBlocksAreReusedInSmallPages)
{
  // 512 KiB: mapped on its own in small pages (not rounded up to a huge page), kept when freed.
  const size_t n = size_t(1) << 16;
  const double* first = nullptr;
  {
    LargeVector<double> a(n, 1.0);
    first = a.data();
    EXPECT_TRUE(Aligned(first, 4096));
    EXPECT_FALSE(AdvisedHugePages(first));
  }
  {
    LargeVector<double> b(n, 2.0);
    EXPECT_EQ(b.data(), first);
    EXPECT_EQ(b[n - 1], 2.0);
  }
  {
    // A huge-page block of another size does not take it, nor is it taken for one.
    LargeVector<double> huge(size_t(3) << 17, 4.0);
    EXPECT_NE(huge.data(), first);
    EXPECT_TRUE(Aligned(huge.data(), std::uintptr_t(2) << 20));
    LargeVector<double> again(n, 5.0);
    EXPECT_EQ(again.data(), first);
    EXPECT_EQ(again[n / 2], 5.0);
  }
  tissuemesh::ReleaseLargeBlocks();
}
#endif
