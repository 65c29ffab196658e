// SPDX-License-Identifier: BSD-3-Clause
#include "ThreadedFor.h"

#include "vtkAlgorithm.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <exception>
#include <mutex>

namespace tissuemesh
{
namespace
{
int NumberOfThreads()
{
  return std::max(1, vtkSMPTools::GetEstimatedNumberOfThreads());
}

// Each piece of work runs under a catch; the first exception is thrown again on the calling
// thread.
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
}

ParallelFor ThreadedFor()
{
  const int threads = NumberOfThreads();
  if (threads == 1)
  {
    return SequentialFor;
  }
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
}

ParallelTasks ThreadedTasks()
{
  const int threads = NumberOfThreads();
  if (threads == 1)
  {
    return SequentialTasks;
  }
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
}

StageCallbacks AlgorithmCallbacks(vtkAlgorithm* algorithm, double from, double to)
{
  StageCallbacks callbacks;
  callbacks.For = ThreadedFor();
  callbacks.Tasks = ThreadedTasks();
  callbacks.Progress = [algorithm, from, to](double fraction, const char* phase) {
    algorithm->SetProgressText(phase);
    algorithm->UpdateProgress(from + (to - from) * fraction);
  };
  callbacks.Abort = [algorithm]() { return algorithm->CheckAbort() != 0; };
  return callbacks;
}
}
