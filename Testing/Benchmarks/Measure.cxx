// SPDX-License-Identifier: BSD-3-Clause
#include "Measure.h"

#include "vtkImageData.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"

#include <cstdio>
#include <cstdlib>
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

std::string SharedDataFile(const std::string& name)
{
  const char* env = std::getenv("TISSUEMESH_SHARED_DATA");
  const std::string path = std::string(env && *env ? env : TISSUEMESH_SHARED_DATA) + "/" + name;
  return std::ifstream(path).good() ? path : std::string();
}

vtkSmartPointer<vtkImageData> ReadSharedImage(const std::string& name)
{
  const std::string path = SharedDataFile(name);
  if (path.empty())
  {
    std::cerr << "shared data file " << name
              << " is absent (set TISSUEMESH_SHARED_DATA to the folder that holds it)\n";
    return nullptr;
  }
  vtkNew<vtkMetaImageReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkSmartPointer<vtkImageData> image = reader->GetOutput();
  return image;
}
}
}
