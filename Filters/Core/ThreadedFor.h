// SPDX-License-Identifier: BSD-3-Clause
// The ParallelFor and ParallelTasks (ParallelRange.h) that the VTK filters hand to the VTK-free
// code: its loops and tasks on the number of threads vtkSMPTools is set to
// (vtkSMPTools::Initialize, VTK_SMP_MAX_THREADS, or every core once UseThreadedSMPBackend chose
// STDThread).
//
// The optimiser runs about 17 loops per iteration, of 30-300 microseconds each on a mesh of
// 30 000 vertices. vtkSMPTools::For on the STDThread backend of ParaView 5.11 (built without
// optimisation) costs 120-150 microseconds per call on 2 threads, even for an empty body: as
// much as the loop itself, so 2 threads ran no faster than 1. With TBB (when the module is built
// with it) a call costs about 10 microseconds: its worker threads wait busily for a moment
// between loops instead of being woken from sleep. Without TBB, vtkSMPTools is used. The loops
// and tasks of one thread count share one TBB arena, so a task's loops run on the same threads.
// An exception in a loop body or a task reaches the caller (the first one, when several throw).
#ifndef TissueMeshThreadedFor_h
#define TissueMeshThreadedFor_h

#include "ParallelRange.h"

namespace tissuemesh
{
/// [0, n) is split into about 8 chunks per thread; with one thread it runs in place, in one
/// chunk. With TBB a loop of a few heavy items (blocks of a mesh's vertices) is split into single
/// items. Without TBB, loops of fewer than 64 items run in place and chunks have at least 16
/// items, for the cost of each call.
ParallelFor ThreadedFor();

/// Runs the tasks on the same threads (in order with one thread). A task may run loops of
/// ThreadedFor itself.
ParallelTasks ThreadedTasks();
}

#endif
