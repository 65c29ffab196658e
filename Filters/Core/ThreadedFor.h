// SPDX-License-Identifier: BSD-3-Clause
// The ParallelFor and ParallelTasks (ParallelRange.h), and the StageCallbacks, that the VTK
// filters hand to the VTK-free code: its loops and tasks on vtkSMPTools, with the backend and
// the number of threads the host chose (VTK_SMP_BACKEND_IN_USE, VTK_SMP_MAX_THREADS,
// vtkSMPTools::Initialize; the tissuemesh command picks STDThread). The module never changes
// that choice: it is the process's.
//
// A vtkSMPTools::For has a fixed cost per call on ParaView 5.11's STDThread backend (Core
// README), so loops of fewer than 64 items run in place and chunks have at least 16 items. An exception in a loop body or a task reaches the caller (the first
// one, when several throw): vtkSMPTools' worker threads would end the process.
#ifndef ThreadedFor_h
#define ThreadedFor_h

#include "ParallelRange.h"
#include "StageCallbacks.h"

class vtkAlgorithm;

namespace tissuemesh
{
/// [0, n) is split into about 8 chunks per thread (at least 16 items each); with one thread, or
/// fewer than 64 items, it runs in place, in one chunk.
ParallelFor ThreadedFor();

/// Runs the tasks on vtkSMPTools' threads (in order with one thread). A task may run loops of
/// ThreadedFor itself (they run in place unless the host enabled nested parallelism).
ParallelTasks ThreadedTasks();

/// What a filter hands to its VTK-free stage: ThreadedFor, ThreadedTasks, its progress (each
/// phase's name as the progress text, the fraction mapped onto [from, to]) and its abort flag.
StageCallbacks AlgorithmCallbacks(vtkAlgorithm* algorithm, double from = 0.0, double to = 1.0);
}

#endif
