// SPDX-License-Identifier: BSD-3-Clause
#include "ThreadedFor.h"

#include "TissueMeshSMP.h"

#include "vtkSMPTools.h"

#ifdef TISSUEMESH_HAVE_TBB
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>
#endif

#include <algorithm>
#include <memory>

namespace tissuemesh
{
namespace
{
int NumberOfThreads()
{
  UseThreadedSMPBackend();
  return std::max(1, vtkSMPTools::GetEstimatedNumberOfThreads());
}

#ifdef TISSUEMESH_HAVE_TBB
// An arena of the chosen size: TBB alone would use every core.
std::shared_ptr<tbb::task_arena> Arena(int threads)
{
  return std::make_shared<tbb::task_arena>(threads);
}
#endif
}

ParallelFor ThreadedFor()
{
  const int threads = NumberOfThreads();
  if (threads == 1)
  {
    return SequentialFor;
  }
#ifdef TISSUEMESH_HAVE_TBB
  const auto grain = [threads](int64_t n) { return std::max<int64_t>(1, n / (8 * threads)); };
  return [arena = Arena(threads), grain](int64_t n, const RangeBody& body) {
    if (n < 2)
    {
      SequentialFor(n, body);
      return;
    }
    arena->execute([&] {
      tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, static_cast<size_t>(grain(n))),
        [&body](const tbb::blocked_range<int64_t>& r) { body(r.begin(), r.end()); },
        tbb::simple_partitioner());
    });
  };
#else
  const auto grain = [threads](int64_t n) { return std::max<int64_t>(16, n / (8 * threads)); };
  return [grain](int64_t n, const RangeBody& body) {
    if (n < 64)
    {
      SequentialFor(n, body);
      return;
    }
    vtkSMPTools::For(0, static_cast<vtkIdType>(n), static_cast<vtkIdType>(grain(n)),
      [&body](vtkIdType begin, vtkIdType end) { body(begin, end); });
  };
#endif
}

ParallelTasks ThreadedTasks()
{
  const int threads = NumberOfThreads();
  if (threads == 1)
  {
    return SequentialTasks;
  }
#ifdef TISSUEMESH_HAVE_TBB
  return [arena = Arena(threads)](const std::vector<Task>& tasks) {
    arena->execute([&] {
      tbb::task_group group;
      for (const Task& task : tasks)
      {
        group.run([&task] { task(); });
      }
      group.wait();
    });
  };
#else
  return [](const std::vector<Task>& tasks) {
    vtkSMPTools::For(0, static_cast<vtkIdType>(tasks.size()), 1, [&tasks](vtkIdType begin, vtkIdType end) {
      for (vtkIdType i = begin; i < end; ++i)
      {
        tasks[i]();
      }
    });
  };
#endif
}
}
