// SPDX-License-Identifier: BSD-3-Clause
// What the VTK-free code of every stage takes from its VTK filter besides its data: the parallel
// loop, progress and abort. One type for all stages, so that a filter wires them the same way.
#ifndef StageCallbacks_h
#define StageCallbacks_h

#include "ParallelRange.h"

#include <functional>

namespace tissuemesh
{
/// Progress takes a fraction (0..1) and the name of the phase; Abort returns true to stop. Both
/// are called from the calling thread only; For may run its body on several threads, and Tasks
/// its tasks at the same time (tasks call neither Progress nor Abort).
struct StageCallbacks
{
  ParallelFor For = SequentialFor;
  ParallelTasks Tasks = SequentialTasks;
  std::function<void(double fraction, const char* phase)> Progress;
  std::function<bool()> Abort;

  void Report(double fraction, const char* phase) const
  {
    if (this->Progress)
    {
      this->Progress(fraction, phase);
    }
  }
  bool Aborted() const { return this->Abort && this->Abort(); }
};
} // namespace tissuemesh

#endif
