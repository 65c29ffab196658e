// SPDX-License-Identifier: BSD-3-Clause
#include "TissueMeshSMP.h"

#include "vtkSMPTools.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

namespace tissuemesh
{
void UseThreadedSMPBackend()
{
  static std::once_flag once;
  std::call_once(once, [] {
    const char* chosen = std::getenv("VTK_SMP_BACKEND_IN_USE");
    if ((chosen == nullptr || *chosen == '\0') && vtkSMPTools::GetBackend() != nullptr &&
      std::strcmp(vtkSMPTools::GetBackend(), "Sequential") == 0)
    {
      vtkSMPTools::SetBackend("STDThread");
    }
  });
}
}
