// SPDX-License-Identifier: BSD-3-Clause
#include "Measure.h"
#include "TissueMeshTesting.h"

#include "vtkImageData.h"

#include <sys/resource.h>

#include <fstream>
#include <iostream>

namespace tissuemesh
{
namespace bench
{
double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
    .count();
}

double CpuSeconds()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
    1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double PeakMemoryMiB()
{
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key)
  {
    if (key == "VmHWM:")
    {
      double kb = 0;
      status >> kb;
      return kb / 1024.0;
    }
  }
  return -1.0;
}

void ResetPeakMemory()
{
  std::ofstream("/proc/self/clear_refs") << "5";
}

vtkSmartPointer<vtkImageData> ReadSharedImage(const std::string& name)
{
  vtkSmartPointer<vtkImageData> image = testing::ReadSharedImage(name);
  if (!image)
  {
    std::cerr << "shared data file " << name
              << " is absent (set TISSUEMESH_SHARED_DATA to the folder that holds it)\n";
  }
  return image;
}
}
}
