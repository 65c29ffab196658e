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
#include <exception>
#include <map>
#include <memory>
#include <mutex>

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
// An arena of the chosen size (TBB alone would use every core), one per size at a time, shared by
// the loops and the tasks: a task's loops then use the task's threads, not an arena of their own.
std::shared_ptr<tbb::task_arena> Arena(int threads)
{
  static std::mutex lock;
  static std::map<int, std::weak_ptr<tbb::task_arena>> arenas;
  std::lock_guard<std::mutex> guard(lock);
  std::shared_ptr<tbb::task_arena> arena = arenas[threads].lock();
  if (!arena)
  {
    arena = std::make_shared<tbb::task_arena>(threads);
    arenas[threads] = arena;
  }
  return arena;
}
#else
// vtkSMPTools' worker threads end the process on an exception: each piece of work is run under
// a catch, and the first exception is thrown again on the calling thread, as TBB does.
class FirstException
{
public:
  template <typename Work>
  void Run(const Work& work) noexcept
  {
    try
    {
      work();
    }
    catch (...)
    {
      std::lock_guard<std::mutex> guard(this->Lock);
      if (!this->Exception)
      {
        this->Exception = std::current_exception();
      }
    }
  }
  void Rethrow() const
  {
    if (this->Exception)
    {
      std::rethrow_exception(this->Exception);
    }
  }

private:
  std::mutex Lock;
  std::exception_ptr Exception;
};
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
    FirstException first;
    vtkSMPTools::For(0, static_cast<vtkIdType>(n), static_cast<vtkIdType>(grain(n)),
      [&](vtkIdType begin, vtkIdType end) { first.Run([&] { body(begin, end); }); });
    first.Rethrow();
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
    FirstException first;
    const vtkIdType n = static_cast<vtkIdType>(tasks.size());
    vtkSMPTools::For(0, n, 1, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType i = begin; i < end; ++i)
      {
        first.Run(tasks[i]);
      }
    });
    first.Rethrow();
  };
#endif
}
}
