// SPDX-License-Identifier: BSD-3-Clause
// How the VTK-free optimiser code runs its loops in parallel without depending on VTK: the
// caller hands it a function that splits [0, n) into chunks and calls the body on each chunk
// (the VTK filter passes one built on vtkSMPTools::For). Every loop body writes only to its own
// indices, so the result never depends on the split.
#ifndef TissueMeshParallelRange_h
#define TissueMeshParallelRange_h

#include <cstdint>
#include <functional>

namespace tissuemesh
{
using RangeBody = std::function<void(int64_t begin, int64_t end)>;
using ParallelFor = std::function<void(int64_t n, const RangeBody& body)>;

/// The sequential ParallelFor: one chunk.
inline void SequentialFor(int64_t n, const RangeBody& body)
{
  if (n > 0)
  {
    body(0, n);
  }
}
} // namespace tissuemesh

#endif
