// SPDX-License-Identifier: BSD-3-Clause
// What several C++ tests share: where the data is, a clear skip when it is absent, the mesh
// corners of a tissue topology by label tuple, and a recorder of an object's messages.
#ifndef TissueMeshTesting_h
#define TissueMeshTesting_h

#include <gtest/gtest.h>

#include "TissueTopology.h"
#include "vtkCallbackCommand.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

class vtkImageData;
class vtkObject;

namespace tissuemesh
{
namespace testing
{
/// Path of a file in the shared meristem data folder (TISSUEMESH_SHARED_DATA in the environment
/// overrides the folder configured at build time), or "" when the file is absent.
std::string SharedDataFile(const std::string& name);
/// Reads a .mha image of the shared data folder (vtkMetaImageReader), or null when absent.
vtkSmartPointer<vtkImageData> ReadSharedImage(const std::string& name);
/// Path of a file in the project's own Data/ folder, or "" when absent.
std::string SampleDataFile(const std::string& name);
/// The vertices touched by exactly 4 cells (exterior included), by sorted label tuple.
std::map<std::array<int64_t, 4>, std::vector<int32_t>> MeshCornersByLabels(
  const TissueTopology& topology);

/// Records the error and warning messages of an object (each followed by a newline) instead
/// of printing them.
struct Messages
{
  std::string Errors, Warnings;
  vtkNew<vtkCallbackCommand> Command;
  explicit Messages(vtkObject* object);
};
} // namespace testing
} // namespace tissuemesh

/// Skips the current test, saying which shared file is missing, when it is absent.
#define TISSUEMESH_REQUIRE_SHARED_DATA(var, name)                                                 \
  const std::string var = tissuemesh::testing::SharedDataFile(name);                             \
  if (var.empty())                                                                               \
  {                                                                                              \
    GTEST_SKIP() << "shared data file '" << name << "' is absent (looked in "                    \
                 << "TISSUEMESH_SHARED_DATA or ../shared/data): test skipped";                  \
  }

#endif
