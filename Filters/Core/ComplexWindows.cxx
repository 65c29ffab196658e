// SPDX-License-Identifier: BSD-3-Clause
#include "ComplexWindows.h"

#include <cstring>

namespace tissuemesh
{
namespace complex
{
namespace
{
int Distinct4(int64_t a, int64_t b, int64_t c, int64_t d)
{
  int n = 1;
  n += b != a;
  n += c != a && c != b;
  n += d != a && d != b && d != c;
  return n;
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
    // Windows x .. x + per - 1 are uniform when the 4 rows hold one value over x .. x + per:
    // compared a 64-bit word (per voxels) at a time.
    constexpr int64_t per = sizeof(T) >= 8 ? 1 : static_cast<int64_t>(8 / sizeof(T));
    auto word = [](const T* p) {
      uint64_t w = 0;
      std::memcpy(&w, p, per * sizeof(T));
      return w;
    };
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
      for (int64_t x = 0; x + 1 < nx;)
      {
        if (x + per < nx)
        {
          const uint64_t w = word(r00 + x);
          if (w == word(r00 + x + 1) && w == word(r01 + x) && w == word(r01 + x + 1) &&
            w == word(r10 + x) && w == word(r10 + x + 1) && w == word(r11 + x) && w == word(r11 + x + 1))
          {
            x += per;
            continue;
          }
        }
        const int64_t end = std::min(x + per, nx - 1);
        for (; x < end; ++x)
        {
          // Most mixed windows lie on a wall and hold 2 raw values: they cannot hold 3 labels.
          const T raw[8] = { r00[x], r00[x + 1], r01[x], r01[x + 1], r10[x], r10[x + 1], r11[x],
            r11[x + 1] };
          int k = 1;
          while (k < 8 && raw[k] == raw[0])
          {
            ++k;
          }
          if (k == 8)
          {
            continue; // uniform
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
      }
      if (pad)
      {
        fill(nx - 1);
        this->Classify(nx - 1, y, z, v, out, mixed);
      }
    }
  }
};

} // namespace

template <typename T>
void ScanWindowPlane(const LabelImageView<T>& image, const Grid& grid, int64_t z, std::vector<Window>& out, int64_t& mixed)
{
  const std::vector<T> zeros(static_cast<size_t>(image.Dims[0]), T(0));
  const Scanner<T> scanner{ image, grid, zeros };
  scanner.ScanPlane(z, out, mixed);
}

template <typename T>
void ScanBoxEdges(const LabelImageView<T>& image, const Grid& g, bool wantCreases,
  const std::function<bool(int64_t, int64_t, int64_t)>& listed, std::vector<NodeWindow>& extraNodes,
  std::vector<CreaseRun>& creases)
{
  const std::vector<T> zeros(static_cast<size_t>(image.Dims[0]), T(0));
  const Scanner<T> scanner{ image, g, zeros };
  const int64_t exterior = image.Background;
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
        if (labels[i].size() >= 3 || listed(c[0], c[1], c[2]))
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
}

#define TISSUEMESH_INSTANTIATE_WINDOWS(T)                                                          \
  template void ScanWindowPlane<T>(const LabelImageView<T>&, const Grid&, int64_t, std::vector<Window>&, int64_t&); \
  template void ScanBoxEdges<T>(const LabelImageView<T>&, const Grid&, bool,                       \
    const std::function<bool(int64_t, int64_t, int64_t)>&, std::vector<NodeWindow>&, std::vector<CreaseRun>&);

TISSUEMESH_INSTANTIATE_WINDOWS(char)
TISSUEMESH_INSTANTIATE_WINDOWS(signed char)
TISSUEMESH_INSTANTIATE_WINDOWS(unsigned char)
TISSUEMESH_INSTANTIATE_WINDOWS(short)
TISSUEMESH_INSTANTIATE_WINDOWS(unsigned short)
TISSUEMESH_INSTANTIATE_WINDOWS(int)
TISSUEMESH_INSTANTIATE_WINDOWS(unsigned int)
TISSUEMESH_INSTANTIATE_WINDOWS(long)
TISSUEMESH_INSTANTIATE_WINDOWS(unsigned long)
TISSUEMESH_INSTANTIATE_WINDOWS(long long)
TISSUEMESH_INSTANTIATE_WINDOWS(unsigned long long)
} // namespace complex
} // namespace tissuemesh
