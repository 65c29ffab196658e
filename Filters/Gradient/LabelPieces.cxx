// SPDX-License-Identifier: BSD-3-Clause
#include "LabelPieces.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <type_traits>

namespace tissuemesh
{
namespace gradient
{
namespace
{
struct Run
{
  int64_t Label;
  int32_t First, Last; // x range, inclusive
};

int64_t Root(std::vector<int64_t>& parent, int64_t r)
{
  while (parent[r] != r)
  {
    parent[r] = parent[parent[r]];
    r = parent[r];
  }
  return r;
}

void Join(std::vector<int64_t>& parent, int64_t a, int64_t b)
{
  a = Root(parent, a);
  b = Root(parent, b);
  if (a != b)
  {
    parent[std::max(a, b)] = std::min(a, b);
  }
}

// Joins the runs of row `a` with those of row `b` that carry the same label and overlap in x.
void JoinRows(const std::vector<Run>& runs, const std::vector<int64_t>& offsets, int64_t a,
  int64_t b, std::vector<int64_t>& parent)
{
  int64_t i = offsets[a], j = offsets[b];
  const int64_t iEnd = offsets[a + 1], jEnd = offsets[b + 1];
  while (i < iEnd && j < jEnd)
  {
    const Run& p = runs[i];
    const Run& q = runs[j];
    if (p.Label == q.Label && p.First <= q.Last && q.First <= p.Last)
    {
      Join(parent, i, j);
    }
    if (p.Last < q.Last)
    {
      ++i;
    }
    else
    {
      ++j;
    }
  }
}
} // namespace

template <typename T>
LabelPieceReport FindLabelPieces(const LabelImageView<T>& image)
{
  LabelPieceReport report;
  const int64_t nx = image.Dims[0], ny = image.Dims[1], nz = image.Dims[2];
  const int64_t rows = ny * nz;
  if (nx <= 0 || rows <= 0)
  {
    return report;
  }
  T lo = image.Values[0], hi = image.Values[0];
  std::vector<Run> runs;
  std::vector<int64_t> offsets(static_cast<size_t>(rows) + 1, 0);
  for (int64_t r = 0; r < rows; ++r)
  {
    const T* row = image.Values + r * nx;
    for (int64_t x = 0; x < nx;)
    {
      const T v = row[x];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      int64_t end = x + 1;
      while (end < nx && row[end] == v)
      {
        ++end;
      }
      if (!image.IsExterior(v))
      {
        runs.push_back({ static_cast<int64_t>(v), static_cast<int32_t>(x),
          static_cast<int32_t>(end - 1) });
      }
      x = end;
    }
    offsets[static_cast<size_t>(r) + 1] = static_cast<int64_t>(runs.size());
  }
  report.Minimum = static_cast<int64_t>(lo);
  if (std::is_unsigned<T>::value && sizeof(T) == 8 &&
    static_cast<unsigned long long>(hi) > static_cast<unsigned long long>(INT64_MAX))
  {
    report.AboveInt64 = true;
    report.Maximum = INT64_MAX;
  }
  else
  {
    report.Maximum = static_cast<int64_t>(hi);
  }

  std::vector<int64_t> parent(runs.size());
  std::iota(parent.begin(), parent.end(), int64_t(0));
  for (int64_t z = 0; z < nz; ++z)
  {
    for (int64_t y = 0; y < ny; ++y)
    {
      const int64_t r = y + ny * z;
      if (y > 0)
      {
        JoinRows(runs, offsets, r, r - 1, parent);
      }
      if (z > 0)
      {
        JoinRows(runs, offsets, r, r - ny, parent);
      }
    }
  }
  // One (label, root) per piece; pieces counted per label.
  std::vector<std::pair<int64_t, int64_t>> pieces;
  for (int64_t i = 0; i < static_cast<int64_t>(runs.size()); ++i)
  {
    if (Root(parent, i) == i)
    {
      pieces.emplace_back(runs[i].Label, i);
    }
  }
  std::sort(pieces.begin(), pieces.end());
  for (size_t i = 0; i < pieces.size();)
  {
    size_t j = i + 1;
    while (j < pieces.size() && pieces[j].first == pieces[i].first)
    {
      ++j;
    }
    if (j - i > 1)
    {
      report.Split.push_back({ pieces[i].first, static_cast<int64_t>(j - i) });
    }
    i = j;
  }
  return report;
}

#define TISSUEMESH_LABEL_PIECES(T) template LabelPieceReport FindLabelPieces<T>(const LabelImageView<T>&);
TISSUEMESH_LABEL_PIECES(char)
TISSUEMESH_LABEL_PIECES(signed char)
TISSUEMESH_LABEL_PIECES(unsigned char)
TISSUEMESH_LABEL_PIECES(short)
TISSUEMESH_LABEL_PIECES(unsigned short)
TISSUEMESH_LABEL_PIECES(int)
TISSUEMESH_LABEL_PIECES(unsigned int)
TISSUEMESH_LABEL_PIECES(long)
TISSUEMESH_LABEL_PIECES(unsigned long)
TISSUEMESH_LABEL_PIECES(long long)
TISSUEMESH_LABEL_PIECES(unsigned long long)
#undef TISSUEMESH_LABEL_PIECES

} // namespace gradient
} // namespace tissuemesh
