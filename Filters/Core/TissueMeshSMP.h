// SPDX-License-Identifier: BSD-3-Clause
// Thread selection for the module's parallel loops (vtkSMPTools).
//
// ParaView 5.11 as built by Debian starts vtkSMPTools on its Sequential backend although the
// STDThread backend is compiled in. The filters call UseThreadedSMPBackend() before their
// parallel loops so that they use every core unless the user chose a backend explicitly
// (VTK_SMP_BACKEND_IN_USE) or a thread count (VTK_SMP_MAX_THREADS, vtkSMPTools::Initialize).
#ifndef TissueMeshSMP_h
#define TissueMeshSMP_h

#include "TissueMeshFiltersModule.h"

namespace tissuemesh
{
/// Switches vtkSMPTools from Sequential to STDThread once, unless VTK_SMP_BACKEND_IN_USE is set.
TISSUEMESHFILTERS_EXPORT void UseThreadedSMPBackend();
}

#endif
