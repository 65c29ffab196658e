// SPDX-License-Identifier: BSD-3-Clause
// How the VTK-free code runs its loops and tasks in parallel without depending on VTK: the
// caller hands it a function that splits [0, n) into chunks and calls the body on each chunk,
// and one that runs independent tasks (the VTK filters pass those of ThreadedFor.h). Every loop
// body writes only to its own indices, and every task to its own data, so the result never
// depends on the split.
#ifndef ParallelRange_h
#define ParallelRange_h

#include <cstdint>
#include <functional>
#include <vector>

namespace tissuemesh
{
using RangeBody = std::function<void(int64_t begin, int64_t end)>;
using ParallelFor = std::function<void(int64_t n, const RangeBody& body)>;

/// The sequential ParallelFor: one chunk.
inline void SequentialFor(int64_t n, const RangeBody& body)
{
  if (n > 0)
  {
    body(0, n);
  }
}

using Task = std::function<void()>;
/// Runs the tasks, possibly at the same time, and returns when all are done.
using ParallelTasks = std::function<void(const std::vector<Task>& tasks)>;

/// The sequential ParallelTasks: the tasks in order.
inline void SequentialTasks(const std::vector<Task>& tasks)
{
  for (const Task& task : tasks)
  {
    task();
  }
}
} // namespace tissuemesh

#endif
