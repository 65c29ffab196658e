// SPDX-License-Identifier: BSD-3-Clause
// What the benchmark programs share: wall clock, peak memory, and the real meristem image.
#ifndef Measure_h
#define Measure_h

#include "vtkSmartPointer.h"

#include <chrono>
#include <string>

class vtkImageData;

namespace tissuemesh
{
namespace bench
{
/// Seconds since an arbitrary origin (steady clock).
double Now();
/// CPU seconds of this process so far (user + system, all threads): beside the wall time it
/// shows whether other processes took the cores.
double CpuSeconds();
/// Peak resident memory of this process so far, in MiB (VmHWM).
double PeakMemoryMiB();
/// Resets the peak so that the next PeakMemoryMiB() measures from now (Linux clear_refs).
void ResetPeakMemory();
/// Reads a .mha label image from the shared data; prints why and returns null when absent.
vtkSmartPointer<vtkImageData> ReadSharedImage(const std::string& name);
}
}

#endif
