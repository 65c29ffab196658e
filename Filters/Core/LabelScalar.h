// SPDX-License-Identifier: BSD-3-Clause
// The stored type of a label image, without VTK, and the one dispatch from it to the C++ type
// that every VTK-free stage uses (ScalarTypes.h maps VTK's types onto it).
#ifndef LabelScalar_h
#define LabelScalar_h

#include <cstdint>

namespace tissuemesh
{
enum class LabelScalar
{
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64
};

/// Calls f(static_cast<const T*>(data)) with T the C++ type of `type`.
template <typename F>
void WithLabelScalar(LabelScalar type, const void* data, F&& f)
{
  switch (type)
  {
    case LabelScalar::Int8: f(static_cast<const int8_t*>(data)); break;
    case LabelScalar::UInt8: f(static_cast<const uint8_t*>(data)); break;
    case LabelScalar::Int16: f(static_cast<const int16_t*>(data)); break;
    case LabelScalar::UInt16: f(static_cast<const uint16_t*>(data)); break;
    case LabelScalar::Int32: f(static_cast<const int32_t*>(data)); break;
    case LabelScalar::UInt32: f(static_cast<const uint32_t*>(data)); break;
    case LabelScalar::Int64: f(static_cast<const int64_t*>(data)); break;
    case LabelScalar::UInt64: f(static_cast<const uint64_t*>(data)); break;
  }
}
} // namespace tissuemesh

#endif
