// SPDX-License-Identifier: BSD-3-Clause
// ThreadedFor and ThreadedTasks: every index of a loop visited once, in chunks that do not
// overlap, every task run once, loops inside tasks, exceptions passed on, on 1, 2 and 3 threads.
#include "ThreadedFor.h"

#include "vtkSMPTools.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <new>
#include <stdexcept>
#include <utility>
#include <vector>

namespace
{
using namespace tissuemesh;

class Threads : public ::testing::TestWithParam<int>
{
protected:
  void SetUp() override
  {
    vtkSMPTools::SetBackend("STDThread"); // the library itself uses the host's backend
    vtkSMPTools::Initialize(GetParam());
  }
};

TEST_P(Threads, ForVisitsEachIndexOnceInDisjointChunks)
{
  const ParallelFor parallelFor = ThreadedFor();
  for (const int64_t n : { 0, 1, 2, 5, 63, 64, 65, 1000, 100003 })
  {
    std::vector<std::atomic<int>> visits(static_cast<size_t>(n));
    std::mutex mutex;
    std::vector<std::pair<int64_t, int64_t>> chunks;
    parallelFor(n, [&](int64_t begin, int64_t end) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        chunks.emplace_back(begin, end);
      }
      for (int64_t i = begin; i < end; ++i)
      {
        ++visits[i];
      }
    });
    for (int64_t i = 0; i < n; ++i)
    {
      ASSERT_EQ(visits[i].load(), 1) << "index " << i << " of " << n;
    }
    std::sort(chunks.begin(), chunks.end());
    int64_t next = 0;
    for (const auto& c : chunks)
    {
      EXPECT_EQ(c.first, next) << "n " << n;
      EXPECT_LT(c.first, c.second) << "an empty chunk, n " << n;
      next = c.second;
    }
    EXPECT_EQ(next, n);
    if (GetParam() == 1 && n > 0)
    {
      EXPECT_EQ(chunks.size(), 1u) << "one thread runs the loop in one chunk";
    }
    if (GetParam() > 1 && n >= 1000)
    {
      EXPECT_GT(chunks.size(), 1u) << "the loop is split for several threads";
    }
  }
}

TEST_P(Threads, TasksRunOnceAndMayRunLoops)
{
  const ParallelFor parallelFor = ThreadedFor();
  const ParallelTasks tasks = ThreadedTasks();
  std::vector<int> ran(5, 0);
  std::vector<int64_t> sums(5, 0);
  std::vector<Task> list;
  for (int k = 0; k < 5; ++k)
  {
    list.emplace_back([&, k] {
      ++ran[k];
      std::vector<int64_t> values(10000 * (k + 1));
      parallelFor(static_cast<int64_t>(values.size()), [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i)
        {
          values[i] = i;
        }
      });
      for (int64_t v : values)
      {
        sums[k] += v;
      }
    });
  }
  tasks(list);
  for (int k = 0; k < 5; ++k)
  {
    const int64_t n = 10000 * (k + 1);
    EXPECT_EQ(ran[k], 1) << "task " << k;
    EXPECT_EQ(sums[k], n * (n - 1) / 2) << "task " << k;
  }
  tasks({}); // no task: returns
}

// An exception in a loop body or a task reaches the caller (the filters catch it there), and the
// threads stay usable.
TEST_P(Threads, ExceptionsReachTheCaller)
{
  const ParallelFor parallelFor = ThreadedFor();
  const ParallelTasks tasks = ThreadedTasks();
  EXPECT_THROW(parallelFor(10000,
                 [](int64_t begin, int64_t end) {
                   if (begin <= 5000 && 5000 < end)
                   {
                     throw std::runtime_error("loop");
                   }
                 }),
    std::runtime_error);
  EXPECT_THROW(tasks({ [] {}, [] { throw std::bad_alloc(); }, [] {} }), std::bad_alloc);
  std::atomic<int64_t> count(0);
  parallelFor(10000, [&](int64_t begin, int64_t end) { count += end - begin; });
  EXPECT_EQ(count.load(), 10000);
}

INSTANTIATE_TEST_SUITE_P(OneTwoThree, Threads, ::testing::Values(1, 2, 3));
} // namespace
