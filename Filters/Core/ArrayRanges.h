// SPDX-License-Identifier: BSD-3-Clause
// The value ranges of a large output array, computed once in this module's optimised code and
// stored where VTK caches them (the array's information: the keys that GetRange and
// GetFiniteRange read), so that neither ParaView's data information nor a colour map scans the
// array again in ParaView's own VTK, which Debian builds without optimisation.
#ifndef ArrayRanges_h
#define ArrayRanges_h

#include "TissueMeshFiltersModule.h"

class vtkDataArray;

namespace tissuemesh
{
/// Computes the range of each component of `array` (and of its tuples' L2 norm when it has
/// several components), exactly as vtkDataArray::GetRange does, and caches them in the array's
/// information. Call it after the last change to the array: a change (Modified) discards them.
/// An array with values that are not finite, no values, or not in VTK's usual memory layout is
/// left alone (VTK then computes its ranges itself).
TISSUEMESHFILTERS_EXPORT void CacheArrayRanges(vtkDataArray* array);
}

#endif
