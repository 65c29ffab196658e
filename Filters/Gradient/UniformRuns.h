// SPDX-License-Identifier: BSD-3-Clause
// UniformRuns: the scan past voxels (or windows) whose neighbourhood holds one label, shared by
// the label count and the corner windows, where most of an image is uniform.
#ifndef UniformRuns_h
#define UniformRuns_h

#include <cstdint>
#include <cstring>

namespace tissuemesh
{
namespace gradient
{
/// Whether item `x` of a row of `n` flags (0 or 1 each) is flagged uniform. Eight flagged items
/// in a row are passed at once: `x` then moves to the last of them, so that the caller's `++x`
/// goes on after the run.
inline bool SkipUniform(const uint8_t* flags, int64_t& x, int64_t n)
{
  if (x + 8 <= n)
  {
    uint64_t word;
    std::memcpy(&word, flags + x, 8);
    if (word == 0x0101010101010101ull)
    {
      x += 7;
      return true;
    }
  }
  return flags[x] != 0;
}
} // namespace gradient
} // namespace tissuemesh

#endif
