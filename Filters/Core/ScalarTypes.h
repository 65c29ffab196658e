// SPDX-License-Identifier: BSD-3-Clause
// Which VTK scalar types hold labels: the label image of every stage must be an integer array.
#ifndef ScalarTypes_h
#define ScalarTypes_h

#include "vtkType.h"

namespace tissuemesh
{
/// True for the VTK integer types (8 to 64 bits, signed or not), the types a label image may have.
inline bool IsIntegerScalarType(int vtkType)
{
  switch (vtkType)
  {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}
}

#endif
