// SPDX-License-Identifier: BSD-3-Clause
// ComplexWindows: the internal pieces of ImageCellComplex, without VTK: the window grid, the scan
// of the windows holding 3 or more labels, the image box's edges, and the small containers the
// graph of junction lines is built from.
#ifndef ComplexWindows_h
#define ComplexWindows_h

#include "ImageCellComplex.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <numeric>
#include <vector>

namespace tissuemesh
{
namespace complex
{
/// A window holding 3 or more labels. X, Y, Z: its lowest voxel (-1 on the padding).
struct Window
{
  int64_t Key;
  int32_t X, Y, Z;
  uint8_t Count;
  /// Bit a: the window's high face along axis a holds exactly 3 labels.
  uint8_t Faces;
  /// Bit a: the window holds the outermost voxel layer along axis a (it is on the image box).
  uint8_t Box;
  int64_t Labels[8];
};

/// The window grid: windows -P .. n-2+P along each axis (P = 1 when padded).
struct Grid
{
  Dimensions Voxels;
  int64_t Pad;
  int64_t W[3];

  bool Inside(int64_t x, int64_t y, int64_t z) const
  {
    return x >= -this->Pad && y >= -this->Pad && z >= -this->Pad && x + this->Pad < this->W[0] &&
      y + this->Pad < this->W[1] && z + this->Pad < this->W[2];
  }
  int64_t Key(int64_t x, int64_t y, int64_t z) const
  {
    return ((z + this->Pad) * this->W[1] + (y + this->Pad)) * this->W[0] + (x + this->Pad);
  }
  uint8_t Box(int64_t x, int64_t y, int64_t z) const
  {
    const int64_t c[3] = { x, y, z };
    uint8_t bits = 0;
    for (int a = 0; a < 3; ++a)
    {
      if (c[a] == -this->Pad || c[a] == this->W[a] - 1 - this->Pad)
      {
        bits |= static_cast<uint8_t>(1u << a);
      }
    }
    return bits;
  }
};

inline int BitCount(uint8_t bits)
{
  return (bits & 1) + ((bits >> 1) & 1) + ((bits >> 2) & 1);
}

struct UnionFind
{
  std::vector<int64_t> Parent;
  explicit UnionFind(size_t n)
    : Parent(n)
  {
    std::iota(this->Parent.begin(), this->Parent.end(), int64_t(0));
  }
  int64_t Find(int64_t i)
  {
    while (this->Parent[i] != i)
    {
      this->Parent[i] = this->Parent[this->Parent[i]];
      i = this->Parent[i];
    }
    return i;
  }
  void Join(int64_t a, int64_t b)
  {
    a = this->Find(a);
    b = this->Find(b);
    if (a != b)
    {
      this->Parent[std::max(a, b)] = std::min(a, b); // the smallest index is the root
    }
  }
};

/// Compressed adjacency lists: the targets of node i are Targets[Offsets[i] .. Offsets[i + 1]).
struct Adjacency
{
  std::vector<int64_t> Offsets, Targets;
  /// From (source, target) pairs; each source keeps its targets in the order of `pairs`.
  void Build(size_t n, const std::vector<std::pair<int64_t, int64_t>>& pairs)
  {
    this->Offsets.assign(n + 1, 0);
    for (const auto& pair : pairs)
    {
      ++this->Offsets[pair.first + 1];
    }
    for (size_t i = 0; i < n; ++i)
    {
      this->Offsets[i + 1] += this->Offsets[i];
    }
    this->Targets.resize(pairs.size());
    std::vector<int64_t> fill(this->Offsets.begin(), this->Offsets.end() - 1);
    for (const auto& pair : pairs)
    {
      this->Targets[fill[pair.first]++] = pair.second;
    }
  }
};

/// Start of each row (y, z) of windows in a list sorted by key, for lookups in one row.
template <typename V>
std::vector<int64_t> RowStarts(const std::vector<V>& items, int64_t rows, int64_t rowLength)
{
  std::vector<int64_t> start(static_cast<size_t>(rows + 1), 0);
  for (const V& item : items)
  {
    ++start[item.Key / rowLength + 1];
  }
  for (int64_t r = 0; r < rows; ++r)
  {
    start[r + 1] += start[r];
  }
  return start;
}

template <typename V>
int64_t FindInRow(const std::vector<V>& items, const std::vector<int64_t>& rowStart, int64_t key, int64_t rowLength)
{
  const int64_t row = key / rowLength;
  const auto first = items.begin() + rowStart[row], last = items.begin() + rowStart[row + 1];
  const auto it = std::lower_bound(first, last, key, [](const V& w, int64_t k) { return w.Key < k; });
  return it != last && it->Key == key ? it - items.begin() : -1;
}

/// A window of a corner node; Window = index in the window list, or -1 for a 2-label node window
/// of the image box (not in the list).
struct NodeWindow
{
  int64_t Key;
  int32_t X, Y, Z;
  int64_t Window;
  std::vector<int64_t> Labels;
  uint8_t Box;
};

/// A chain between two nodes before geometry: window centres (voxel index coordinates).
struct RawLine
{
  ComplexLineKind Kind = ComplexLineKind::Junction;
  std::array<int64_t, 3> Labels{ 0, 0, 0 };
  int64_t First = -1, Last = -1;
  bool Closed = false;
  bool OnImageBox = true;
  std::vector<std::array<double, 3>> Centres;
};

/// Labels of the windows along each of the 12 box edges; node windows of 2 labels (box corners in
/// tissue, ends of creases) and the crease runs.
struct CreaseRun
{
  std::vector<std::array<int32_t, 3>> Windows; // interior windows, in order
  std::array<int32_t, 3> Start, End;           // node windows at both ends
  int64_t Cell;
};

/// Scans the windows of plane z (lowest voxel z; -1 is the padding): appends those with 3 or more
/// labels to `out` in key order and counts the windows with 2 or more labels in `mixed`.
template <typename T>
void ScanWindowPlane(const LabelImageView<T>& image, const Grid& grid, int64_t z, std::vector<Window>& out, int64_t& mixed);

/// Along the 12 box edges: appends the node windows of 2 labels (box corners inside a cell, ends
/// of creases) that `listed` (a window with 3+ labels) does not hold, and the crease runs (when
/// `wantCreases`).
template <typename T>
void ScanBoxEdges(const LabelImageView<T>& image, const Grid& grid, bool wantCreases,
  const std::function<bool(int64_t, int64_t, int64_t)>& listed, std::vector<NodeWindow>& extraNodes,
  std::vector<CreaseRun>& creases);
} // namespace complex
} // namespace tissuemesh

#endif
