// SPDX-License-Identifier: BSD-3-Clause
// Sums of per-item values into groups (the triangles' normals, barycentres and volumes into their
// planes), taken inside a parallel pass over the items instead of a pass of their own, with the
// same bits for any number of threads.
//
// The items are split into fixed chunks. Each chunk has one slot per group it holds, and its
// items add into its own slots, in item order, as the pass that computes them reaches them; a
// group's sum is then its slots added in chunk order (SumGroup). A thread thus writes only the
// slots of its own chunks. A sequential pass over every item, after the parallel one, would read
// what both threads have just written, and on the next parallel pass each thread's stores to
// those cache lines wait for the other core to give them up, several times as long as a store to
// a line of its own.
#ifndef ChunkGroupSums_h
#define ChunkGroupSums_h

#include "TissueTopology.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
/// `Width` values per slot.
template <int Width>
class ChunkGroupSums
{
public:
  /// Items [0, items) in chunks of `chunkSize`, item i in group group(i), in [0, groups).
  template <typename GroupOf>
  void Build(int64_t items, int64_t chunkSize, int32_t groups, const GroupOf& group)
  {
    const int64_t chunks = chunkSize > 0 ? (items + chunkSize - 1) / chunkSize : 0;
    this->ItemSlot.resize(static_cast<size_t>(items));
    this->ChunkSlots.assign(static_cast<size_t>(chunks) + 1, 0);
    this->Count.assign(static_cast<size_t>(groups), 0);
    std::vector<int64_t> lastChunk(static_cast<size_t>(groups), -1);
    std::vector<int32_t> slotOf(static_cast<size_t>(groups), 0);
    IndexPairs pairs; // (group, slot), in slot order
    int32_t slots = 0;
    for (int64_t c = 0; c < chunks; ++c)
    {
      this->ChunkSlots[c] = slots;
      const int64_t end = std::min(items, (c + 1) * chunkSize);
      for (int64_t i = c * chunkSize; i < end; ++i)
      {
        const int32_t g = group(i);
        if (lastChunk[g] != c)
        {
          lastChunk[g] = c;
          slotOf[g] = slots;
          pairs.emplace_back(g, slots);
          ++slots;
        }
        this->ItemSlot[i] = slotOf[g];
        ++this->Count[g];
      }
    }
    this->ChunkSlots[chunks] = slots;
    FillCSR(this->GroupSlots, groups, pairs); // each group's slots ascending: in chunk order
    this->Values.assign(static_cast<size_t>(slots) * Width, 0.0);
  }

  /// The values of item i's slot (Width of them), to add into.
  double* ItemValues(int64_t i)
  {
    return this->Values.data() + static_cast<int64_t>(this->ItemSlot[i]) * Width;
  }
  /// Zeroes the slots of chunk c: call before its first item adds.
  void ClearChunk(int64_t c)
  {
    std::fill(this->Values.data() + static_cast<int64_t>(this->ChunkSlots[c]) * Width,
      this->Values.data() + static_cast<int64_t>(this->ChunkSlots[c + 1]) * Width, 0.0);
  }
  /// The sums of group g (Width values, its slots in chunk order) into `out`.
  void SumGroup(int32_t g, double* out) const
  {
    for (int k = 0; k < Width; ++k)
    {
      out[k] = 0.0;
    }
    for (const int32_t* s = this->GroupSlots.Begin(g); s != this->GroupSlots.End(g); ++s)
    {
      const double* v = this->Values.data() + static_cast<int64_t>(*s) * Width;
      for (int k = 0; k < Width; ++k)
      {
        out[k] += v[k];
      }
    }
  }
  /// Number of items in group g.
  int32_t GroupSize(int32_t g) const { return this->Count[g]; }
  int32_t NumberOfGroups() const { return this->GroupSlots.Rows(); }
  int64_t NumberOfSlots() const
  {
    return this->ChunkSlots.empty() ? 0 : this->ChunkSlots.back();
  }

private:
  std::vector<int32_t> ItemSlot;   // per item, its slot (of its chunk and group)
  std::vector<int32_t> ChunkSlots; // per chunk, its first slot; one more entry at the end
  std::vector<int32_t> Count;      // per group, its items
  CSR GroupSlots;                  // per group, its slots in chunk order
  std::vector<double> Values;      // Width per slot
};
} // namespace tissuemesh

#endif
