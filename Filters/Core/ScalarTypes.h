// SPDX-License-Identifier: BSD-3-Clause
// Which VTK scalar types hold labels: the label image of every stage must be an integer array.
#ifndef ScalarTypes_h
#define ScalarTypes_h

#include "LabelScalar.h"

#include "vtkDataArray.h"
#include "vtkSmartPointer.h"
#include "vtkType.h"

#include <type_traits>

namespace tissuemesh
{
/// The label type of a VTK integer type (false for other types). VTK_CHAR is char, whose
/// signedness is the platform's.
inline bool ToLabelScalar(int vtkType, LabelScalar& type)
{
  switch (vtkType)
  {
    case VTK_CHAR:
      type = std::is_signed<char>::value ? LabelScalar::Int8 : LabelScalar::UInt8;
      return true;
    case VTK_SIGNED_CHAR:
      type = LabelScalar::Int8;
      return true;
    case VTK_UNSIGNED_CHAR:
      type = LabelScalar::UInt8;
      return true;
    case VTK_SHORT:
      type = LabelScalar::Int16;
      return true;
    case VTK_UNSIGNED_SHORT:
      type = LabelScalar::UInt16;
      return true;
    case VTK_INT:
      type = LabelScalar::Int32;
      return true;
    case VTK_UNSIGNED_INT:
      type = LabelScalar::UInt32;
      return true;
    case VTK_LONG:
      type = sizeof(long) == 8 ? LabelScalar::Int64 : LabelScalar::Int32;
      return true;
    case VTK_UNSIGNED_LONG:
      type = sizeof(long) == 8 ? LabelScalar::UInt64 : LabelScalar::UInt32;
      return true;
    case VTK_LONG_LONG:
    case VTK_ID_TYPE:
      type = sizeof(vtkIdType) == 8 || vtkType == VTK_LONG_LONG ? LabelScalar::Int64 : LabelScalar::Int32;
      return true;
    case VTK_UNSIGNED_LONG_LONG:
      type = LabelScalar::UInt64;
      return true;
    default:
      return false;
  }
}

/// True for the VTK integer types (8 to 64 bits, signed or not), the types a label image may have.
inline bool IsIntegerScalarType(int vtkType)
{
  LabelScalar type;
  return ToLabelScalar(vtkType, type);
}

/// The array itself when its values lie in VTK's usual layout (one block, tuples interleaved),
/// else a copy in that layout: what WithLabelArray reads.
inline vtkSmartPointer<vtkDataArray> ContiguousArray(vtkDataArray* array)
{
  if (array == nullptr || array->HasStandardMemoryLayout())
  {
    return array;
  }
  auto copy = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(array->GetDataType()));
  copy->DeepCopy(array);
  return copy;
}

/// Calls f(const T* values) with the array's values in their own integer type (the one label
/// dispatch of the filters, for label images and label tuples alike; the array must be in VTK's
/// usual layout, see ContiguousArray); false, without calling f, for a non-integer array.
template <typename F>
bool WithLabelArray(vtkDataArray* labels, F&& f)
{
  LabelScalar type;
  if (!labels || !ToLabelScalar(labels->GetDataType(), type))
  {
    return false;
  }
  WithLabelScalar(type, labels->GetVoidPointer(0), f);
  return true;
}
}

#endif
