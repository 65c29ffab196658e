// SPDX-License-Identifier: BSD-3-Clause
#include "ImageCellComplex.h"

#include "ComplexLineGeometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <new>
#include <numeric>
#include <sstream>
#include <tuple>

namespace tissuemesh
{
namespace
{
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since)
{
  return std::chrono::duration<double>(Clock::now() - since).count();
}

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

int Distinct4(int64_t a, int64_t b, int64_t c, int64_t d)
{
  int n = 1;
  n += b != a;
  n += c != a && c != b;
  n += d != a && d != b && d != c;
  return n;
}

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

int BitCount(uint8_t bits)
{
  return (bits & 1) + ((bits >> 1) & 1) + ((bits >> 2) & 1);
}

template <typename T>
struct Scanner
{
  const LabelImageView<T>& Image;
  const Grid& G;
  const std::vector<T>& Zeros; // a row of exterior for the padding

  const T* Row(int64_t y, int64_t z) const
  {
    const Dimensions& d = this->Image.Dims;
    if (y < 0 || z < 0 || y >= d[1] || z >= d[2])
    {
      return this->Zeros.data();
    }
    return this->Image.Values + (z * d[1] + y) * d[0];
  }
  int64_t At(const T* row, int64_t x) const
  {
    return x < 0 || x >= this->Image.Dims[0] ? this->Image.Background : this->Image.Canonical(row[x]);
  }

  /// Sorted distinct labels of window (x, y, z); returns their number.
  int Labels(int64_t x, int64_t y, int64_t z, int64_t v[8], int64_t sorted[8]) const
  {
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
      {
        const T* row = this->Row(y + dy, z + dz);
        for (int dx = 0; dx < 2; ++dx)
        {
          v[dx + 2 * dy + 4 * dz] = this->At(row, x + dx);
        }
      }
    std::copy(v, v + 8, sorted);
    std::sort(sorted, sorted + 8);
    return static_cast<int>(std::unique(sorted, sorted + 8) - sorted);
  }

  void Classify(int64_t x, int64_t y, int64_t z, const int64_t v[8], std::vector<Window>& out,
    int64_t& mixed) const
  {
    int64_t s[8];
    std::copy(v, v + 8, s);
    std::sort(s, s + 8);
    const int n = static_cast<int>(std::unique(s, s + 8) - s);
    mixed += n >= 2;
    if (n < 3)
    {
      return;
    }
    Window w;
    w.Key = this->G.Key(x, y, z);
    w.X = static_cast<int32_t>(x);
    w.Y = static_cast<int32_t>(y);
    w.Z = static_cast<int32_t>(z);
    w.Count = static_cast<uint8_t>(n);
    w.Faces = 0;
    w.Faces |= static_cast<uint8_t>(Distinct4(v[1], v[3], v[5], v[7]) == 3);
    w.Faces |= static_cast<uint8_t>((Distinct4(v[2], v[3], v[6], v[7]) == 3) << 1);
    w.Faces |= static_cast<uint8_t>((Distinct4(v[4], v[5], v[6], v[7]) == 3) << 2);
    w.Box = this->G.Box(x, y, z);
    std::copy(s, s + 8, w.Labels);
    out.push_back(w);
  }

  /// The windows of plane z (lowest voxel z): the few mixed ones are classified.
  void ScanPlane(int64_t z, std::vector<Window>& out, int64_t& mixed) const
  {
    const int64_t nx = this->Image.Dims[0];
    const int64_t pad = this->G.Pad;
    std::vector<uint8_t> column(static_cast<size_t>(nx)), uniform(static_cast<size_t>(nx));
    int64_t v[8];
    for (int64_t y = -pad; y + pad < this->G.W[1]; ++y)
    {
      const T* r00 = this->Row(y, z);
      const T* r01 = this->Row(y + 1, z);
      const T* r10 = this->Row(y, z + 1);
      const T* r11 = this->Row(y + 1, z + 1);
      auto fill = [&](int64_t x) {
        v[0] = this->At(r00, x), v[1] = this->At(r00, x + 1), v[2] = this->At(r01, x),
        v[3] = this->At(r01, x + 1), v[4] = this->At(r10, x), v[5] = this->At(r10, x + 1),
        v[6] = this->At(r11, x), v[7] = this->At(r11, x + 1);
      };
      if (pad)
      {
        fill(-1);
        this->Classify(-1, y, z, v, out, mixed);
      }
      // As in CornerWindows: a window is uniform when its two columns of 4 voxels are.
      for (int64_t x = 0; x < nx; ++x)
      {
        column[x] = static_cast<uint8_t>(r00[x] == r01[x]) & static_cast<uint8_t>(r00[x] == r10[x]) &
          static_cast<uint8_t>(r00[x] == r11[x]);
      }
      for (int64_t x = 0; x + 1 < nx; ++x)
      {
        uniform[x] = column[x] & column[x + 1] & static_cast<uint8_t>(r00[x] == r00[x + 1]);
      }
      for (int64_t x = 0; x + 1 < nx; ++x)
      {
        if (x + 8 < nx)
        {
          uint64_t word;
          std::copy(uniform.data() + x, uniform.data() + x + 8, reinterpret_cast<uint8_t*>(&word));
          if (word == 0x0101010101010101ull)
          {
            x += 7;
            continue;
          }
        }
        if (uniform[x])
        {
          continue;
        }
        // Most mixed windows lie on a wall and hold 2 raw values: they cannot hold 3 labels.
        const T raw[8] = { r00[x], r00[x + 1], r01[x], r01[x + 1], r10[x], r10[x + 1], r11[x],
          r11[x + 1] };
        int k = 1;
        while (raw[k] == raw[0])
        {
          ++k; // a mixed window has 2 raw values at least, so k < 8
        }
        const T other = raw[k];
        while (k < 8 && (raw[k] == raw[0] || raw[k] == other))
        {
          ++k;
        }
        if (k == 8)
        {
          mixed += !(this->Image.IsExterior(raw[0]) && this->Image.IsExterior(other));
          continue;
        }
        fill(x);
        this->Classify(x, y, z, v, out, mixed);
      }
      if (pad)
      {
        fill(nx - 1);
        this->Classify(nx - 1, y, z, v, out, mixed);
      }
    }
  }
};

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
  int64_t FirstKey = 0;
};

struct Builder
{
  const Grid& G;
  const ImageCellComplexParameters& P;
  std::vector<Window>& Windows;
  std::vector<NodeWindow> Nodes;       // sorted by key
  std::vector<int64_t> NodeOfWindow;   // index in Nodes, or -1
  std::vector<int64_t> ClusterOfNode;  // corner index of each node window
  std::vector<ComplexCorner> Corners;  // positions in voxel index coordinates until the end
  std::vector<double> CornerSums;      // window counts (for merging)
  std::vector<RawLine> Lines;
  ImageCellComplexStatistics& Stats;
  std::vector<int64_t> WindowRows, NodeRows;

  int64_t FindWindow(int64_t x, int64_t y, int64_t z) const
  {
    return this->G.Inside(x, y, z)
      ? FindInRow(this->Windows, this->WindowRows, this->G.Key(x, y, z), this->G.W[0])
      : -1;
  }
  int64_t FindNode(int64_t x, int64_t y, int64_t z) const
  {
    return this->G.Inside(x, y, z)
      ? FindInRow(this->Nodes, this->NodeRows, this->G.Key(x, y, z), this->G.W[0])
      : -1;
  }
  static std::array<double, 3> Centre(int64_t x, int64_t y, int64_t z)
  {
    return { x + 0.5, y + 0.5, z + 0.5 };
  }
};

/// Labels of the windows along each of the 12 box edges; node windows of 2 labels (box corners in
/// tissue, ends of creases) and the crease runs.
struct CreaseRun
{
  std::vector<std::array<int32_t, 3>> Windows; // interior windows, in order
  std::array<int32_t, 3> Start, End;           // node windows at both ends
  int64_t Cell;
};

template <typename T>
void ScanBoxEdges(const Scanner<T>& scanner, const Grid& g, int64_t exterior,
  std::vector<NodeWindow>& extraNodes, std::vector<CreaseRun>& creases, bool wantCreases,
  const std::vector<Window>& windows, const std::function<int64_t(int64_t, int64_t, int64_t)>& find)
{
  const int64_t lo = -g.Pad;
  for (int axis = 0; axis < 3; ++axis)
  {
    const int b1 = (axis + 1) % 3, b2 = (axis + 2) % 3;
    for (int e = 0; e < 4; ++e)
    {
      int64_t c[3];
      c[b1] = (e & 1) ? g.W[b1] - 1 - g.Pad : lo;
      c[b2] = (e & 2) ? g.W[b2] - 1 - g.Pad : lo;
      const int64_t n = g.W[axis];
      // state: 0 nothing, 1 crease window {exterior, cell}, 2 node
      std::vector<int> state(static_cast<size_t>(n), 0);
      std::vector<int64_t> cell(static_cast<size_t>(n), 0);
      std::vector<std::vector<int64_t>> labels(static_cast<size_t>(n));
      for (int64_t i = 0; i < n; ++i)
      {
        c[axis] = i + lo;
        int64_t v[8], s[8];
        const int count = scanner.Labels(c[0], c[1], c[2], v, s);
        labels[i].assign(s, s + count);
        const bool boxCorner = i == 0 || i == n - 1;
        if (count >= 3)
        {
          state[i] = 2; // classified as a node with the other windows (it is in the list)
        }
        else if (count == 2 && std::binary_search(s, s + count, exterior))
        {
          state[i] = boxCorner ? 2 : 1;
          cell[i] = s[0] == exterior ? s[1] : s[0];
        }
      }
      auto addNode = [&](int64_t i) {
        c[axis] = i + lo;
        if (labels[i].size() >= 3 || find(c[0], c[1], c[2]) >= 0)
        {
          return;
        }
        NodeWindow w{ g.Key(c[0], c[1], c[2]), static_cast<int32_t>(c[0]), static_cast<int32_t>(c[1]),
          static_cast<int32_t>(c[2]), -1, labels[i], g.Box(c[0], c[1], c[2]) };
        extraNodes.push_back(w);
      };
      for (int64_t i = 0; i < n; ++i)
      {
        if (state[i] == 2 && labels[i].size() == 2)
        {
          addNode(i); // a box corner inside a cell
        }
      }
      if (!wantCreases)
      {
        continue;
      }
      for (int64_t i = 0; i < n;)
      {
        if (state[i] != 1)
        {
          ++i;
          continue;
        }
        int64_t j = i;
        while (j + 1 < n && state[j + 1] == 1 && cell[j + 1] == cell[i])
        {
          ++j;
        }
        // Run [i, j]; its ends are the neighbouring nodes, or its own end windows.
        const bool nodeBefore = i > 0 && state[i - 1] == 2;
        const bool nodeAfter = j + 1 < n && state[j + 1] == 2;
        const int64_t start = nodeBefore ? i - 1 : i, end = nodeAfter ? j + 1 : j;
        if (end != start)
        {
          if (!nodeBefore)
          {
            addNode(start);
          }
          if (!nodeAfter)
          {
            addNode(end);
          }
          CreaseRun run;
          auto at = [&](int64_t k) {
            std::array<int32_t, 3> w;
            c[axis] = k + lo;
            for (int a = 0; a < 3; ++a)
            {
              w[a] = static_cast<int32_t>(c[a]);
            }
            return w;
          };
          run.Start = at(start);
          run.End = at(end);
          for (int64_t k = nodeBefore ? i : i + 1; k <= (nodeAfter ? j : j - 1); ++k)
          {
            run.Windows.push_back(at(k));
          }
          run.Cell = cell[i];
          creases.push_back(run);
        }
        i = j + 1;
      }
    }
  }
  (void)windows;
}

/// Breadth-first search over the 3-label windows of one component.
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
} // namespace

std::string ValidateImageCellComplexParameters(const ImageCellComplexParameters& p)
{
  std::ostringstream msg;
  for (int a = 0; a < 3; ++a)
  {
    if (!(std::fabs(p.Spacing[a]) > 0.0) || !std::isfinite(p.Spacing[a]) || !std::isfinite(p.Origin[a]))
    {
      msg << "the spacing " << p.Spacing[0] << " " << p.Spacing[1] << " " << p.Spacing[2]
          << " or the origin has a zero or invalid value";
      return msg.str();
    }
  }
  if (p.SmoothingHalfWidth < 0 || p.SmoothingHalfWidth > 20 || p.SmoothingPasses < 0 || p.SmoothingPasses > 20)
  {
    msg << "the smoothing half-width " << p.SmoothingHalfWidth << " and passes " << p.SmoothingPasses
        << " must lie in [0, 20]";
    return msg.str();
  }
  if (!(p.SimplificationTolerance >= 0.0) || p.SimplificationTolerance > 10.0)
  {
    msg << "the simplification tolerance " << p.SimplificationTolerance << " must lie in [0, 10] voxels";
    return msg.str();
  }
  if (!(p.MergeDistance >= 0.0) || p.MergeDistance > 10.0)
  {
    msg << "the corner merge distance " << p.MergeDistance << " must lie in [0, 10] voxels";
    return msg.str();
  }
  if (!(p.ValidityDistance >= 0.0) || p.ValidityDistance > 1.0)
  {
    msg << "the validity distance " << p.ValidityDistance << " must lie in [0, 1] voxel";
    return msg.str();
  }
  if (p.MaximumComplexWindows < 1)
  {
    return "the maximum number of complex windows must be at least 1";
  }
  return "";
}

namespace
{
template <typename T>
bool Extract(const LabelImageView<T>& image, const ImageCellComplexParameters& p,
  ImageCellComplex& out, std::string& error, const ImageCellComplexCallbacks& callbacks)
{
  ImageCellComplexStatistics& stats = out.Statistics;
  auto progress = [&](double f, const char* what) {
    if (callbacks.Progress)
    {
      callbacks.Progress(f, what);
    }
  };
  auto aborted = [&]() {
    if (callbacks.Abort && callbacks.Abort())
    {
      error = "aborted";
      return true;
    }
    return false;
  };
  const ParallelFor& parallelFor = callbacks.For ? callbacks.For : ParallelFor(SequentialFor);

  Grid g;
  g.Voxels = image.Dims;
  g.Pad = p.PadWithExterior ? 1 : 0;
  for (int a = 0; a < 3; ++a)
  {
    g.W[a] = image.Dims[a] - 1 + 2 * g.Pad;
  }
  const double unit = std::min({ std::fabs(p.Spacing[0]), std::fabs(p.Spacing[1]), std::fabs(p.Spacing[2]) });

  // 1. Scan: the windows of 3 or more labels, plane by plane in parallel, in a few blocks.
  auto start = Clock::now();
  const std::vector<T> zeros(static_cast<size_t>(image.Dims[0]), T(0));
  const Scanner<T> scanner{ image, g, zeros };
  const int64_t planes = g.W[2];
  std::vector<std::vector<Window>> found(static_cast<size_t>(planes));
  std::vector<int64_t> mixed(static_cast<size_t>(planes), 0);
  const int64_t blocks = std::min<int64_t>(planes, 8);
  for (int64_t b = 0; b < blocks; ++b)
  {
    const int64_t first = planes * b / blocks, last = planes * (b + 1) / blocks;
    parallelFor(last - first, [&](int64_t s, int64_t e) {
      for (int64_t k = first + s; k < first + e; ++k)
      {
        scanner.ScanPlane(k - g.Pad, found[k], mixed[k]);
      }
    });
    progress(0.6 * static_cast<double>(b + 1) / blocks, "Image cell complex: scan");
    if (aborted())
    {
      return false;
    }
  }
  std::vector<Window> windows;
  {
    size_t total = 0;
    for (int64_t k = 0; k < planes; ++k)
    {
      total += found[k].size();
      stats.MixedWindows += mixed[k];
    }
    stats.ComplexWindows = static_cast<int64_t>(total);
    if (stats.ComplexWindows > p.MaximumComplexWindows)
    {
      std::ostringstream msg;
      msg << "the image has " << stats.ComplexWindows << " windows of 2x2x2 voxels where 3 or more "
          << "labels meet (more than " << p.MaximumComplexWindows << "): it is made of countless "
          << "tiny cells, and its junction lines are not extracted";
      error = msg.str();
      return false;
    }
    windows.reserve(total);
    for (auto& plane : found)
    {
      windows.insert(windows.end(), plane.begin(), plane.end());
      std::vector<Window>().swap(plane);
    }
  }
  stats.TimeScan = Seconds(start);
  start = Clock::now();

  Builder B{ g, p, windows, {}, {}, {}, {}, {}, {}, stats, {}, {} };
  B.WindowRows = RowStarts(windows, g.W[1] * g.W[2], g.W[0]);
  const int64_t nw = static_cast<int64_t>(windows.size());
  const int64_t exterior = image.Background;
  static const int64_t step[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };

  // 2. Node windows: 4+ labels; on a box edge 3+ labels; 3 labels on the box with at most one
  // 3-label face (a line ending at an image border that is not padded); 2-label box windows.
  // up[i][a]: the window across window i's high face along axis a when that face holds 3 labels
  // (such a neighbour holds 3 labels too, so it is in the list), else -1.
  std::vector<std::array<int64_t, 3>> up(static_cast<size_t>(nw));
  std::vector<int> degree(static_cast<size_t>(nw), 0);
  for (int64_t i = 0; i < nw; ++i)
  {
    const Window& w = windows[i];
    for (int a = 0; a < 3; ++a)
    {
      int64_t j = -1;
      if ((w.Faces >> a) & 1)
      {
        j = a == 0 && i + 1 < nw && windows[i + 1].Key == w.Key + 1
          ? i + 1
          : B.FindWindow(w.X + step[a][0], w.Y + step[a][1], w.Z + step[a][2]);
      }
      up[i][a] = j;
      if (j >= 0)
      {
        ++degree[i];
        ++degree[j];
      }
    }
  }
  for (int64_t i = 0; i < nw; ++i)
  {
    const Window& w = windows[i];
    const bool node = w.Count >= 4 || (BitCount(w.Box) >= 2) || (w.Box && degree[i] <= 1);
    if (node)
    {
      B.Nodes.push_back(NodeWindow{ w.Key, w.X, w.Y, w.Z, i, std::vector<int64_t>(w.Labels, w.Labels + w.Count), w.Box });
    }
  }
  std::vector<CreaseRun> creases;
  {
    std::vector<NodeWindow> extra;
    ScanBoxEdges(scanner, g, exterior, extra, creases, p.BoxCreases, windows,
      [&](int64_t x, int64_t y, int64_t z) { return B.FindWindow(x, y, z); });
    std::sort(extra.begin(), extra.end(), [](const NodeWindow& a, const NodeWindow& b) { return a.Key < b.Key; });
    extra.erase(std::unique(extra.begin(), extra.end(),
                  [](const NodeWindow& a, const NodeWindow& b) { return a.Key == b.Key; }),
      extra.end());
    B.Nodes.insert(B.Nodes.end(), extra.begin(), extra.end());
    std::sort(B.Nodes.begin(), B.Nodes.end(), [](const NodeWindow& a, const NodeWindow& b) { return a.Key < b.Key; });
  }
  const int64_t nn = static_cast<int64_t>(B.Nodes.size());
  stats.NodeWindows = nn;
  B.NodeRows = RowStarts(B.Nodes, g.W[1] * g.W[2], g.W[0]);
  B.NodeOfWindow.assign(static_cast<size_t>(nw), -1);
  for (int64_t k = 0; k < nn; ++k)
  {
    if (B.Nodes[k].Window >= 0)
    {
      B.NodeOfWindow[B.Nodes[k].Window] = k;
    }
  }

  // 3. Corner nodes: clusters of node windows (26-neighbourhood).
  {
    UnionFind clusters(static_cast<size_t>(nn));
    for (int64_t k = 0; k < nn; ++k)
    {
      const NodeWindow& w = B.Nodes[k];
      for (int dz = 0; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
          {
            if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0)))
            {
              continue;
            }
            const int64_t j = B.FindNode(w.X + dx, w.Y + dy, w.Z + dz);
            if (j >= 0)
            {
              clusters.Join(k, j);
            }
          }
    }
    std::vector<int64_t> corner(static_cast<size_t>(nn), -1);
    B.ClusterOfNode.assign(static_cast<size_t>(nn), -1);
    for (int64_t k = 0; k < nn; ++k)
    {
      const int64_t root = clusters.Find(k);
      if (corner[root] < 0)
      {
        corner[root] = static_cast<int64_t>(B.Corners.size());
        B.Corners.emplace_back();
      }
      const int64_t c = corner[root];
      B.ClusterOfNode[k] = c;
      ComplexCorner& cc = B.Corners[c];
      const auto centre = Builder::Centre(B.Nodes[k].X, B.Nodes[k].Y, B.Nodes[k].Z);
      for (int a = 0; a < 3; ++a)
      {
        cc.Position[a] += centre[a];
      }
      ++cc.Windows;
      cc.Labels.insert(cc.Labels.end(), B.Nodes[k].Labels.begin(), B.Nodes[k].Labels.end());
      cc.OnImageBox = cc.OnImageBox || B.Nodes[k].Box != 0;
    }
    for (ComplexCorner& cc : B.Corners)
    {
      for (int a = 0; a < 3; ++a)
      {
        cc.Position[a] /= static_cast<double>(cc.Windows);
      }
      std::sort(cc.Labels.begin(), cc.Labels.end());
      cc.Labels.erase(std::unique(cc.Labels.begin(), cc.Labels.end()), cc.Labels.end());
    }
  }
  if (aborted())
  {
    return false;
  }

  // 4. The graph of 3-label windows: neighbours through 3-label faces and the corners they touch.
  Adjacency neighbours, attachments;
  std::vector<std::vector<int64_t>> members; // windows of each component, ascending
  {
    std::vector<std::pair<int64_t, int64_t>> edges, touches;
    UnionFind components(static_cast<size_t>(nw));
    for (int64_t i = 0; i < nw; ++i)
    {
      const Window& w = windows[i];
      for (int a = 0; a < 3; ++a)
      {
        const int64_t j = up[i][a];
        if (j < 0)
        {
          continue;
        }
        const int64_t ni = B.NodeOfWindow[i], nj = B.NodeOfWindow[j];
        if (ni < 0 && nj < 0)
        {
          edges.emplace_back(i, j);
          edges.emplace_back(j, i);
          components.Join(i, j);
        }
        else if (ni < 0)
        {
          touches.emplace_back(i, B.ClusterOfNode[nj]);
        }
        else if (nj < 0)
        {
          touches.emplace_back(j, B.ClusterOfNode[ni]);
        }
      }
    }
    std::sort(touches.begin(), touches.end());
    touches.erase(std::unique(touches.begin(), touches.end()), touches.end());
    neighbours.Build(static_cast<size_t>(nw), edges);
    attachments.Build(static_cast<size_t>(nw), touches);
    std::vector<std::pair<int64_t, int64_t>> byRoot;
    for (int64_t i = 0; i < nw; ++i)
    {
      if (B.NodeOfWindow[i] < 0 && windows[i].Count == 3)
      {
        byRoot.emplace_back(components.Find(i), i);
      }
    }
    std::sort(byRoot.begin(), byRoot.end());
    for (size_t k = 0; k < byRoot.size(); ++k)
    {
      if (k == 0 || byRoot[k].first != byRoot[k - 1].first)
      {
        members.emplace_back();
      }
      members.back().push_back(byRoot[k].second);
    }
  }

  std::vector<int64_t> distance(static_cast<size_t>(nw), -1), parent(static_cast<size_t>(nw), -1);
  std::vector<uint8_t> blocked(static_cast<size_t>(nw), 0);
  ComponentSearch search{ neighbours, attachments, distance, parent, blocked };
  auto centreOf = [&](int64_t i) { return Builder::Centre(windows[i].X, windows[i].Y, windows[i].Z); };
  auto newLine = [&](int64_t i) {
    RawLine line;
    line.Labels = { windows[i].Labels[0], windows[i].Labels[1], windows[i].Labels[2] };
    return line;
  };
  auto addWindow = [&](RawLine& line, int64_t i) {
    line.Centres.push_back(centreOf(i));
    line.OnImageBox = line.OnImageBox && windows[i].Box != 0;
  };
  for (const std::vector<int64_t>& comp : members)
  {
    std::vector<int64_t> terminals;
    for (const int64_t w : comp)
    {
      terminals.insert(terminals.end(), attachments.Targets.begin() + attachments.Offsets[w],
        attachments.Targets.begin() + attachments.Offsets[w + 1]);
    }
    std::sort(terminals.begin(), terminals.end());
    terminals.erase(std::unique(terminals.begin(), terminals.end()), terminals.end());
    int64_t used = 0;
    if (terminals.size() >= 2)
    {
      // Shortest chains from the first corner to every other one, split where they branch.
      std::map<int64_t, int64_t> reached;
      search.Run(terminals[0], -1, comp, reached);
      std::map<int64_t, int64_t> children; // window -> corners and windows hanging below it
      std::vector<int64_t> tips;
      for (const auto& r : reached)
      {
        ++children[r.second];
        tips.push_back(r.first);
      }
      // Each window's edge up the search tree is counted once.
      std::vector<int64_t> counted;
      for (const auto& r : reached)
      {
        for (int64_t w = r.second; w >= 0 && !blocked[w];)
        {
          blocked[w] = 1; // marks "counted" (reset with the component)
          counted.push_back(w);
          const int64_t up = parent[w];
          if (up >= 0)
          {
            ++children[up];
          }
          w = up;
        }
      }
      for (const int64_t w : counted)
      {
        blocked[w] = 0;
      }
      // A branch window becomes a node of 3 labels.
      std::map<int64_t, int64_t> branchCorner;
      for (const auto& c : children)
      {
        if (c.second >= 2)
        {
          const int64_t corner = static_cast<int64_t>(B.Corners.size());
          ComplexCorner cc;
          cc.Position = centreOf(c.first);
          cc.Labels.assign(windows[c.first].Labels, windows[c.first].Labels + 3);
          cc.Windows = 1;
          cc.OnImageBox = windows[c.first].Box != 0;
          B.Corners.push_back(cc);
          branchCorner[c.first] = corner;
          ++stats.BranchNodes;
        }
      }
      auto walk = [&](int64_t fromCorner, int64_t w) {
        RawLine line = newLine(w);
        line.First = fromCorner;
        line.FirstKey = windows[w].Key;
        while (true)
        {
          auto b = branchCorner.find(w);
          if (b != branchCorner.end())
          {
            line.Last = b->second;
            break;
          }
          addWindow(line, w);
          ++used;
          const int64_t up = parent[w];
          if (up < 0)
          {
            line.Last = -up - 2;
            break;
          }
          w = up;
        }
        B.Lines.push_back(line);
      };
      for (const auto& r : reached)
      {
        walk(r.first, r.second);
      }
      for (const auto& b : branchCorner)
      {
        const int64_t up = parent[b.first];
        if (up >= 0)
        {
          walk(b.second, up);
        }
        else
        {
          RawLine line = newLine(b.first);
          line.First = b.second;
          line.Last = -up - 2;
          line.FirstKey = windows[b.first].Key;
          B.Lines.push_back(line);
        }
      }
      used += static_cast<int64_t>(branchCorner.size());
    }
    else
    {
      // A loop through one corner, or a ring without any.
      const int64_t corner = terminals.empty() ? -1 : terminals[0];
      std::map<int64_t, int64_t> reached;
      const std::vector<int64_t> order = search.Run(corner, corner < 0 ? comp[0] : -1, comp, reached);
      bool made = false;
      if (!order.empty())
      {
        int64_t far = order[0];
        for (const int64_t w : order)
        {
          if (distance[w] > distance[far] || (distance[w] == distance[far] && w < far))
          {
            far = w;
          }
        }
        std::vector<int64_t> path1; // from `far` back to the start
        for (int64_t w = far; w >= 0; w = parent[w])
        {
          path1.push_back(w);
        }
        search.Reset(comp);
        for (size_t k = 1; k < path1.size(); ++k)
        {
          blocked[path1[k]] = 1;
        }
        const int64_t startWindow = corner < 0 ? path1.back() : -1;
        if (startWindow >= 0)
        {
          blocked[startWindow] = 0;
          // The second chain must leave the start by another neighbour than the first one.
          if (path1.size() >= 2)
          {
            blocked[path1[path1.size() - 2]] = 1;
          }
        }
        std::map<int64_t, int64_t> unused;
        search.Run(corner, startWindow, comp, unused);
        if (distance[far] >= 0 && path1.size() >= 2 && far != startWindow)
        {
          std::vector<int64_t> path2;
          for (int64_t w = far; w >= 0; w = parent[w])
          {
            path2.push_back(w);
          }
          // start ... far (path2 reversed, without far), far ... start (path1).
          RawLine line = newLine(far);
          line.Closed = true;
          line.First = line.Last = corner;
          std::vector<int64_t> chain(path2.rbegin(), path2.rend());
          chain.insert(chain.end(), path1.begin() + 1, path1.end());
          if (corner < 0)
          {
            chain.pop_back(); // the start window is both ends: once here, repeated as the end
          }
          line.FirstKey = windows[chain[0]].Key;
          for (const int64_t w : chain)
          {
            addWindow(line, w);
          }
          used += static_cast<int64_t>(chain.size());
          B.Lines.push_back(line);
          made = true;
        }
      }
      if (!made)
      {
        ++stats.DroppedComponents;
      }
    }
    stats.UnusedLineWindows += static_cast<int64_t>(comp.size()) - used;
    search.Reset(comp);
  }

  // 5. Box creases.
  for (const CreaseRun& run : creases)
  {
    const int64_t s = B.FindNode(run.Start[0], run.Start[1], run.Start[2]);
    const int64_t e = B.FindNode(run.End[0], run.End[1], run.End[2]);
    if (s < 0 || e < 0)
    {
      continue;
    }
    RawLine line;
    line.Kind = ComplexLineKind::BoxCrease;
    line.Labels = { std::min(exterior, run.Cell), std::max(exterior, run.Cell), std::max(exterior, run.Cell) };
    line.First = B.ClusterOfNode[s];
    line.Last = B.ClusterOfNode[e];
    if (line.First == line.Last)
    {
      continue; // a crease inside one corner node
    }
    for (const auto& w : run.Windows)
    {
      line.Centres.push_back(Builder::Centre(w[0], w[1], w[2]));
    }
    line.FirstKey = g.Key(run.Start[0], run.Start[1], run.Start[2]);
    B.Lines.push_back(line);
  }
  progress(0.75, "Image cell complex: lines");
  if (aborted())
  {
    return false;
  }

  // Everything below works in physical coordinates.
  auto physical = [&](const std::array<double, 3>& index) {
    return std::array<double, 3>{ p.Origin[0] + p.Spacing[0] * index[0],
      p.Origin[1] + p.Spacing[1] * index[1], p.Origin[2] + p.Spacing[2] * index[2] };
  };
  for (ComplexCorner& cc : B.Corners)
  {
    cc.Position = physical(cc.Position);
  }
  for (RawLine& line : B.Lines)
  {
    for (auto& c : line.Centres)
    {
      c = physical(c);
    }
  }

  // 6. Merging corner nodes joined by a short line.
  std::vector<int64_t> newIndex(B.Corners.size());
  std::iota(newIndex.begin(), newIndex.end(), int64_t(0));
  std::vector<uint8_t> dropLine(B.Lines.size(), 0);
  if (p.MergeDistance > 0.0)
  {
    UnionFind merge(B.Corners.size());
    for (size_t l = 0; l < B.Lines.size(); ++l)
    {
      const RawLine& line = B.Lines[l];
      if (line.First >= 0 && line.Last >= 0 && line.First != line.Last)
      {
        const auto& a = B.Corners[line.First].Position;
        const auto& b = B.Corners[line.Last].Position;
        const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
          (a[2] - b[2]) * (a[2] - b[2]));
        if (d < p.MergeDistance * unit)
        {
          merge.Join(line.First, line.Last);
          dropLine[l] = 1;
          ++stats.DroppedLines;
        }
      }
    }
    std::vector<ComplexCorner> merged;
    std::vector<int64_t> slot(B.Corners.size(), -1);
    for (size_t c = 0; c < B.Corners.size(); ++c)
    {
      const int64_t root = merge.Find(static_cast<int64_t>(c));
      if (slot[root] < 0)
      {
        slot[root] = static_cast<int64_t>(merged.size());
        merged.emplace_back();
        merged.back().Position = { 0.0, 0.0, 0.0 };
      }
      ComplexCorner& m = merged[slot[root]];
      const ComplexCorner& o = B.Corners[c];
      for (int a = 0; a < 3; ++a)
      {
        m.Position[a] += o.Position[a] * static_cast<double>(o.Windows);
      }
      m.Windows += o.Windows;
      m.Labels.insert(m.Labels.end(), o.Labels.begin(), o.Labels.end());
      m.OnImageBox = m.OnImageBox || o.OnImageBox;
      newIndex[c] = slot[root];
    }
    for (ComplexCorner& m : merged)
    {
      for (int a = 0; a < 3; ++a)
      {
        m.Position[a] /= static_cast<double>(m.Windows);
      }
      std::sort(m.Labels.begin(), m.Labels.end());
      m.Labels.erase(std::unique(m.Labels.begin(), m.Labels.end()), m.Labels.end());
    }
    stats.MergedCorners = static_cast<int64_t>(B.Corners.size() - merged.size());
    B.Corners.swap(merged);
  }
  stats.TimeGraph = Seconds(start);
  start = Clock::now();

  // 7. Geometry: smoothed and simplified chains from end node to end node, in a deterministic
  // order (junctions, then creases; by labels, then by end corners).
  std::vector<RawLine> kept;
  for (size_t l = 0; l < B.Lines.size(); ++l)
  {
    if (dropLine[l])
    {
      continue;
    }
    RawLine raw = std::move(B.Lines[l]);
    raw.First = raw.First >= 0 ? newIndex[raw.First] : -1;
    raw.Last = raw.Last >= 0 ? newIndex[raw.Last] : -1;
    raw.Closed = raw.Closed || (raw.First >= 0 && raw.First == raw.Last);
    if (raw.First > raw.Last && !raw.Closed)
    {
      std::swap(raw.First, raw.Last);
      std::reverse(raw.Centres.begin(), raw.Centres.end());
    }
    kept.push_back(std::move(raw));
  }
  std::stable_sort(kept.begin(), kept.end(), [](const RawLine& p1, const RawLine& p2) {
    return std::tie(p1.Kind, p1.Labels, p1.First, p1.Last) < std::tie(p2.Kind, p2.Labels, p2.First, p2.Last);
  });
  out.Corners = std::move(B.Corners);
  std::vector<ComplexLine>& lines = out.Lines;
  lines.resize(kept.size());
  std::vector<std::vector<Point3>> chains(kept.size());
  for (size_t l = 0; l < kept.size(); ++l)
  {
    const RawLine& raw = kept[l];
    ComplexLine& line = lines[l];
    line.Kind = raw.Kind;
    line.Labels = raw.Labels;
    line.First = raw.First;
    line.Last = raw.Last;
    line.Closed = raw.Closed;
    line.OnImageBox = raw.OnImageBox;
    line.Windows = static_cast<int64_t>(raw.Centres.size());
    chains[l] = raw.Centres;
  }
  LineShape shape{ p.SmoothingHalfWidth, p.SmoothingPasses, p.SimplificationTolerance, unit };
  for (size_t l = 0; l < lines.size(); ++l)
  {
    ShapeLine(lines[l], chains[l], out.Corners, shape, 0);
  }
  stats.TimeGeometry = Seconds(start);
  start = Clock::now();
  progress(0.9, "Image cell complex: validity");
  if (aborted())
  {
    return false;
  }

  // 8. Validity: lines that come too close are shaped again, with less smoothing and a smaller
  // tolerance, down to their staircase (whose segments join distinct windows of one triple and
  // cannot meet those of another line); what still fails is reported.
  out.Violations = FindLineViolations(lines, p.ValidityDistance * unit, unit);
  std::vector<int> level(lines.size(), 0);
  for (int round = 1; round <= MaximumRepairLevel && !out.Violations.empty(); ++round)
  {
    std::vector<uint8_t> changed(lines.size(), 0);
    for (const ComplexViolation& v : out.Violations)
    {
      for (const int64_t l : { v.LineA, v.LineB })
      {
        if (!changed[l] && level[l] < MaximumRepairLevel)
        {
          changed[l] = 1;
          ShapeLine(lines[l], chains[l], out.Corners, shape, ++level[l]);
        }
      }
    }
    if (std::find(changed.begin(), changed.end(), 1) == changed.end())
    {
      break;
    }
    out.Violations = FindLineViolations(lines, p.ValidityDistance * unit, unit, &changed);
  }
  stats.RepairedLines = static_cast<int64_t>(lines.size() - std::count(level.begin(), level.end(), 0));
  stats.TimeValidity = Seconds(start);
  int64_t junctions = 0, vertices = 0, deviationCount = 0;
  double deviationSum = 0.0;
  stats.ShortestLine = stats.ShortestCornerDistance = HUGE_VAL;
  for (const ComplexLine& line : lines)
  {
    if (line.Kind != ComplexLineKind::Junction)
    {
      continue;
    }
    ++junctions;
    vertices += static_cast<int64_t>(line.Points.size());
    stats.ShortestLine = std::min(stats.ShortestLine, line.Length);
    stats.MaximumDeviation = std::max(stats.MaximumDeviation, line.MaximumDeviation);
    deviationSum += line.MeanDeviation * static_cast<double>(line.Windows);
    deviationCount += line.Windows;
    if (line.First >= 0 && line.Last >= 0 && line.First != line.Last)
    {
      const auto& a = out.Corners[line.First].Position;
      const auto& b = out.Corners[line.Last].Position;
      stats.ShortestCornerDistance = std::min(stats.ShortestCornerDistance,
        std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])) / unit);
    }
  }
  if (stats.ShortestLine == HUGE_VAL)
  {
    stats.ShortestLine = 0.0;
  }
  if (stats.ShortestCornerDistance == HUGE_VAL)
  {
    stats.ShortestCornerDistance = 0.0;
  }
  stats.MeanVerticesPerLine = junctions ? static_cast<double>(vertices) / static_cast<double>(junctions) : 0.0;
  stats.MeanDeviation = deviationCount ? deviationSum / static_cast<double>(deviationCount) : 0.0;
  if (junctions == 0)
  {
    out.Warnings.push_back(stats.MixedWindows == 0
        ? "The label image holds a single label (the exterior counted as one): it has no junction line."
        : "No three labels meet anywhere in the label image (the exterior counted as one): it has no "
          "junction line.");
  }
  progress(1.0, "Image cell complex");
  return true;
}
} // namespace

template <typename T>
bool ExtractImageCellComplex(const LabelImageView<T>& image,
  const ImageCellComplexParameters& parameters, ImageCellComplex& out, std::string& error,
  const ImageCellComplexCallbacks& callbacks)
{
  out = ImageCellComplex();
  error.clear();
  const std::string invalid = ValidateImageCellComplexParameters(parameters);
  if (!invalid.empty())
  {
    error = "Image cell complex: " + invalid + ".";
    return false;
  }
  const int64_t minimum = parameters.PadWithExterior ? 1 : 2;
  if (!image.Values || image.Dims[0] < minimum || image.Dims[1] < minimum || image.Dims[2] < minimum)
  {
    std::ostringstream msg;
    msg << "Image cell complex: the image is " << image.Dims[0] << " x " << image.Dims[1] << " x "
        << image.Dims[2] << " voxels; it needs at least " << minimum << " along each axis.";
    error = msg.str();
    return false;
  }
  if (image.Dims[0] > INT32_MAX - 2 || image.Dims[1] > INT32_MAX - 2 || image.Dims[2] > INT32_MAX - 2)
  {
    error = "Image cell complex: the image is too large.";
    return false;
  }
  try
  {
    if (!Extract(image, parameters, out, error, callbacks))
    {
      out = ImageCellComplex();
      if (error != "aborted")
      {
        error = "Image cell complex: " + error + ".";
      }
      return false;
    }
    return true;
  }
  catch (const std::bad_alloc&)
  {
    error = "Image cell complex: not enough memory.";
  }
  catch (const std::exception& e)
  {
    error = std::string("Image cell complex: ") + e.what();
  }
  catch (...)
  {
    error = "Image cell complex: unknown failure.";
  }
  out = ImageCellComplex();
  return false;
}

#define TISSUEMESH_INSTANTIATE_COMPLEX(T)                                                          \
  template bool ExtractImageCellComplex<T>(const LabelImageView<T>&,                               \
    const ImageCellComplexParameters&, ImageCellComplex&, std::string&,                            \
    const ImageCellComplexCallbacks&);

TISSUEMESH_INSTANTIATE_COMPLEX(char)
TISSUEMESH_INSTANTIATE_COMPLEX(signed char)
TISSUEMESH_INSTANTIATE_COMPLEX(unsigned char)
TISSUEMESH_INSTANTIATE_COMPLEX(short)
TISSUEMESH_INSTANTIATE_COMPLEX(unsigned short)
TISSUEMESH_INSTANTIATE_COMPLEX(int)
TISSUEMESH_INSTANTIATE_COMPLEX(unsigned int)
TISSUEMESH_INSTANTIATE_COMPLEX(long)
TISSUEMESH_INSTANTIATE_COMPLEX(unsigned long)
TISSUEMESH_INSTANTIATE_COMPLEX(long long)
TISSUEMESH_INSTANTIATE_COMPLEX(unsigned long long)

} // namespace tissuemesh
