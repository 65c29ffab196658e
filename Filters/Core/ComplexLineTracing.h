// SPDX-License-Identifier: BSD-3-Clause
// ComplexLineTracing: the junction lines of one set of 3-label windows of one triple (connected
// through 3-label faces), from the corner nodes it touches, by the staircase rule of
// ImageCellComplex.h, without VTK.
#ifndef ComplexLineTracing_h
#define ComplexLineTracing_h

#include "ComplexWindows.h"

#include <map>
#include <vector>

namespace tissuemesh
{
namespace complex
{
/// Breadth-first searches over the windows of one set. The arrays are indexed by window and
/// shared by all sets: sets have disjoint windows, so they can be traced at the same time.
struct ComponentSearch
{
  const Adjacency& Neighbours;   // per window: window neighbours
  const Adjacency& Attachments;  // per window: corner nodes it touches
  std::vector<int64_t>& Distance;                        // per window, -1 = unseen
  std::vector<int64_t>& Parent;                          // window, or -(corner + 2)
  std::vector<uint8_t>& Blocked;

  /// From a corner (its attached windows in `members`) or from one window. Returns the windows in
  /// the order reached; `reached[corner]` = the window from which a corner was first reached.
  std::vector<int64_t> Run(int64_t fromCorner, int64_t fromWindow, const std::vector<int64_t>& members,
    std::map<int64_t, int64_t>& reached)
  {
    std::vector<int64_t> order;
    if (fromCorner >= 0)
    {
      for (const int64_t w : members)
      {
        if (this->Blocked[w])
        {
          continue;
        }
        for (int64_t k = this->Attachments.Offsets[w]; k < this->Attachments.Offsets[w + 1]; ++k)
        {
          if (this->Attachments.Targets[k] == fromCorner && this->Distance[w] < 0)
          {
            this->Distance[w] = 1;
            this->Parent[w] = -(fromCorner + 2);
            order.push_back(w);
          }
        }
      }
    }
    else
    {
      this->Distance[fromWindow] = 0;
      this->Parent[fromWindow] = -1;
      order.push_back(fromWindow);
    }
    for (size_t head = 0; head < order.size(); ++head)
    {
      const int64_t w = order[head];
      for (int64_t k = this->Attachments.Offsets[w]; k < this->Attachments.Offsets[w + 1]; ++k)
      {
        const int64_t c = this->Attachments.Targets[k];
        if (c != fromCorner && !reached.count(c))
        {
          reached[c] = w;
        }
      }
      for (int64_t k = this->Neighbours.Offsets[w]; k < this->Neighbours.Offsets[w + 1]; ++k)
      {
        const int64_t u = this->Neighbours.Targets[k];
        if (this->Distance[u] < 0 && !this->Blocked[u])
        {
          this->Distance[u] = this->Distance[w] + 1;
          this->Parent[u] = w;
          order.push_back(u);
        }
      }
    }
    return order;
  }
  void Reset(const std::vector<int64_t>& members)
  {
    for (const int64_t w : members)
    {
      this->Distance[w] = -1;
      this->Parent[w] = -1;
      this->Blocked[w] = 0;
    }
  }
};

/// The lines of one set. Their ends are corner indices, or -(k + 2) for the k-th of Branches
/// (windows where the chains branch, which become corner nodes of 3 labels).
struct ComponentLines
{
  std::vector<RawLine> Lines;
  std::vector<ComplexCorner> Branches;
  int64_t Unused = 0;    ///< windows of the set on no line
  bool Dropped = false;  ///< the set gave no line (a spur)
};

/// Traces the set `comp` (window indices, ascending). Centres are in voxel index coordinates.
ComponentLines TraceComponent(
  const std::vector<int64_t>& comp, const std::vector<Window>& windows, ComponentSearch& search);
} // namespace complex
} // namespace tissuemesh

#endif
