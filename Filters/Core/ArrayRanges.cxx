// SPDX-License-Identifier: BSD-3-Clause
#include "ArrayRanges.h"

#include "vtkDataArray.h"
#include "vtkInformation.h"
#include "vtkInformationDoubleVectorKey.h"
#include "vtkInformationInformationVectorKey.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace tissuemesh
{
namespace
{
// Ranges of a run of tuples: per component min and max, then min and max of the squared norm.
struct Ranges
{
  std::vector<double> Values;
  bool Finite = true;

  explicit Ranges(int components)
    : Values(2 * static_cast<size_t>(components) + 2)
  {
    for (size_t i = 0; i < this->Values.size(); i += 2)
    {
      this->Values[i] = std::numeric_limits<double>::max();
      this->Values[i + 1] = std::numeric_limits<double>::lowest();
    }
  }
  void Merge(const Ranges& other)
  {
    this->Finite = this->Finite && other.Finite;
    for (size_t i = 0; i < this->Values.size(); i += 2)
    {
      this->Values[i] = std::min(this->Values[i], other.Values[i]);
      this->Values[i + 1] = std::max(this->Values[i + 1], other.Values[i + 1]);
    }
  }
};

template <typename T>
void Scan(const T* values, int components, int64_t begin, int64_t end, Ranges& r)
{
  double* v = r.Values.data();
  const int c2 = 2 * components;
  for (int64_t t = begin; t < end; ++t)
  {
    const T* tuple = values + t * components;
    double squared = 0.0; // as VTK: the sum of the squares in double, component by component
    for (int c = 0; c < components; ++c)
    {
      const double x = static_cast<double>(tuple[c]);
      v[2 * c] = std::min(v[2 * c], x);
      v[2 * c + 1] = std::max(v[2 * c + 1], x);
      squared += x * x;
    }
    v[c2] = std::min(v[c2], squared);
    v[c2 + 1] = std::max(v[c2 + 1], squared);
  }
  if (!std::numeric_limits<T>::is_integer)
  {
    // A NaN or an infinity leaves a non-finite sum of squares (NaN compares false in min/max).
    for (int64_t t = begin; t < end && r.Finite; ++t)
    {
      for (int c = 0; c < components; ++c)
      {
        if (!std::isfinite(static_cast<double>(values[t * components + c])))
        {
          r.Finite = false;
        }
      }
    }
  }
}

// N components known to the compiler (1: the label images and the field; 3: the gradient
// vectors): the extremes in T, a NaN flagged, an infinity showing in the extremes; for N > 1 the
// squared norm in double as VTK sums it (one component has no norm to store). The same numbers
// as Scan, in a loop the compiler vectorises for one component (Scan's general loop does not
// vectorise).
template <typename T, int N>
void ScanFixed(const T* values, int64_t begin, int64_t end, Ranges& r)
{
  T lo[N], hi[N];
  for (int c = 0; c < N; ++c)
  {
    lo[c] = hi[c] = values[begin * N + c];
  }
  double low = r.Values[2 * N], high = r.Values[2 * N + 1];
  int nan = 0;
  for (int64_t t = begin; t < end; ++t)
  {
    const T* tuple = values + t * N;
    [[maybe_unused]] double squared = 0.0;
    for (int c = 0; c < N; ++c)
    {
      const T x = tuple[c];
      lo[c] = x < lo[c] ? x : lo[c];
      hi[c] = hi[c] < x ? x : hi[c];
      nan |= (x != x); // NOLINT: true for a NaN only
      if constexpr (N > 1)
      {
        squared += static_cast<double>(x) * static_cast<double>(x);
      }
    }
    if constexpr (N > 1)
    {
      low = squared < low ? squared : low;
      high = high < squared ? squared : high;
    }
  }
  for (int c = 0; c < N; ++c)
  {
    r.Values[2 * c] = std::min(r.Values[2 * c], static_cast<double>(lo[c]));
    r.Values[2 * c + 1] = std::max(r.Values[2 * c + 1], static_cast<double>(hi[c]));
    if (!std::numeric_limits<T>::is_integer)
    {
      r.Finite = r.Finite && std::isfinite(static_cast<double>(lo[c])) &&
        std::isfinite(static_cast<double>(hi[c]));
    }
  }
  r.Values[2 * N] = low;
  r.Values[2 * N + 1] = high;
  r.Finite = r.Finite && nan == 0;
}

template <typename T>
bool Compute(const T* values, int components, int64_t tuples, Ranges& result)
{
  const int64_t chunks = std::max<int64_t>(1, std::min<int64_t>(64, tuples / 65536));
  std::vector<Ranges> parts(static_cast<size_t>(chunks), Ranges(components));
  vtkSMPTools::For(0, chunks, 1, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType k = b; k < e; ++k)
    {
      const int64_t first = tuples * k / chunks, last = tuples * (k + 1) / chunks;
      switch (components)
      {
        case 1:
          ScanFixed<T, 1>(values, first, last, parts[k]);
          break;
        case 2:
          ScanFixed<T, 2>(values, first, last, parts[k]);
          break;
        case 3:
          ScanFixed<T, 3>(values, first, last, parts[k]);
          break;
        default:
          Scan(values, components, first, last, parts[k]);
      }
    }
  });
  for (const Ranges& part : parts)
  {
    result.Merge(part);
  }
  return result.Finite;
}

// One information object per component, each holding COMPONENT_RANGE, under `key`.
void SetPerComponent(vtkInformation* info, vtkInformationInformationVectorKey* key,
  const std::vector<double>& values, int components)
{
  vtkNew<vtkInformationVector> perComponent;
  perComponent->SetNumberOfInformationObjects(components);
  for (int c = 0; c < components; ++c)
  {
    perComponent->GetInformationObject(c)->Set(
      vtkDataArray::COMPONENT_RANGE(), values.data() + 2 * c, 2);
  }
  info->Set(key, perComponent);
}
}

void CacheArrayRanges(vtkDataArray* array)
{
  if (array == nullptr || !array->HasStandardMemoryLayout() || array->GetNumberOfTuples() == 0)
  {
    return;
  }
  const int components = array->GetNumberOfComponents();
  const int64_t tuples = array->GetNumberOfTuples();
  Ranges ranges(components);
  bool finite = false;
  switch (array->GetDataType())
  {
    vtkTemplateMacro(finite = Compute(
                       static_cast<const VTK_TT*>(array->GetVoidPointer(0)), components, tuples, ranges));
    default:
      return;
  }
  if (!finite)
  {
    return;
  }
  // Finite values: the finite ranges are the ranges. VTK checks these keys against the array's
  // modification time, so they are set last.
  vtkInformation* info = array->GetInformation();
  SetPerComponent(info, vtkAbstractArray::PER_COMPONENT(), ranges.Values, components);
  SetPerComponent(info, vtkAbstractArray::PER_FINITE_COMPONENT(), ranges.Values, components);
  if (components > 1)
  {
    const double norm[2] = { std::sqrt(ranges.Values[2 * components]),
      std::sqrt(ranges.Values[2 * components + 1]) };
    info->Set(vtkDataArray::L2_NORM_RANGE(), norm, 2);
    info->Set(vtkDataArray::L2_NORM_FINITE_RANGE(), norm, 2);
  }
}
}
