// SPDX-License-Identifier: BSD-3-Clause
#include "TissueMeshTesting.h"

#include "vtkCommand.h"
#include "vtkImageData.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkObject.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace tissuemesh
{
namespace testing
{
namespace
{
std::string Existing(const std::string& folder, const std::string& name)
{
  const std::string path = folder + "/" + name;
  std::ifstream f(path, std::ios::binary);
  return f.good() ? path : std::string();
}
} // namespace

std::string SharedDataFile(const std::string& name)
{
  const char* env = std::getenv("TISSUEMESH_SHARED_DATA");
  return Existing(env && *env ? env : TISSUEMESH_SHARED_DATA, name);
}

vtkSmartPointer<vtkImageData> ReadSharedImage(const std::string& name)
{
  const std::string path = SharedDataFile(name);
  if (path.empty())
  {
    return nullptr;
  }
  vtkNew<vtkMetaImageReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkSmartPointer<vtkImageData> image = reader->GetOutput();
  return image;
}

std::string SampleDataFile(const std::string& name)
{
  const char* env = std::getenv("TISSUEMESH_SAMPLE_DATA");
  return Existing(env && *env ? env : TISSUEMESH_SAMPLE_DATA, name);
}

std::map<std::array<int64_t, 4>, std::vector<int32_t>> MeshCornersByLabels(
  const TissueTopology& topology)
{
  std::map<std::array<int64_t, 4>, std::vector<int32_t>> corners;
  for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
  {
    if (topology.CellCount(v) == 4)
    {
      std::array<int64_t, 4> key;
      for (int k = 0; k < 4; ++k)
      {
        key[k] = topology.Labels[topology.VertexCells.Begin(v)[k]];
      }
      std::sort(key.begin(), key.end());
      corners[key].push_back(v);
    }
  }
  return corners;
}

Messages::Messages(vtkObject* object)
{
  this->Command->SetClientData(this);
  this->Command->SetCallback([](vtkObject*, unsigned long event, void* self, void* data) {
    auto* m = static_cast<Messages*>(self);
    (event == vtkCommand::ErrorEvent ? m->Errors : m->Warnings) +=
      std::string(static_cast<const char*>(data)) + "\n";
  });
  object->AddObserver(vtkCommand::ErrorEvent, this->Command);
  object->AddObserver(vtkCommand::WarningEvent, this->Command);
}
} // namespace testing
} // namespace tissuemesh
