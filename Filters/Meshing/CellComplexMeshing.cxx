// SPDX-License-Identifier: BSD-3-Clause
#include "CellComplexMeshing.h"

#include "CellComplexMeshingCGAL.h"
#include "JunctionFeatures.h"
#include "SurfaceCoarsening.h"
#include "TetrahedraSurface.h"
#include "TissueTopology.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <type_traits>
#include <vector>

namespace tissuemesh
{
namespace
{
using detail::CompactImage;
using detail::InteriorSeed;
using detail::SurfaceSeed;
using detail::TetrahedralMesh;
using detail::FaceNeighbours;
using detail::FailingCells;
using detail::RelabelByCentroid;
using detail::RepairNonManifoldEdges;

constexpr double Pi = 3.14159265358979323846;

double Seconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
    .count();
}

// ---------------------------------------------------------------------------------------------
// Labels: distinct values, voxel counts, compact padded image.

struct LabelCensus
{
  std::vector<int64_t> Cells;  // sorted cell labels (exterior excluded)
  std::vector<int64_t> Counts; // voxels of each
  int64_t ExteriorVoxels = 0;
  int64_t ZeroVoxels = 0;       // of them, those of value 0
};

/// Counts the voxels of every value. Chunks of the image are counted apart and merged: integer
/// sums, so the census does not depend on the split.
template <typename T>
bool TakeCensus(const T* data, int64_t n, int64_t background, LabelCensus& census,
  const ParallelFor& parallelFor, std::string& error)
{
  constexpr bool tooWide = std::is_unsigned<T>::value && sizeof(T) == 8;
  auto beyondInt64 = [](T v) {
    return tooWide &&
      static_cast<uint64_t>(v) > static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  };
  std::unordered_map<int64_t, int64_t> counts;
  std::mutex merge;
  bool beyond = false;
  if (sizeof(T) <= 2)
  {
    const int64_t offset =
      std::is_signed<T>::value ? -static_cast<int64_t>(std::numeric_limits<T>::min()) : 0;
    const size_t values = size_t(1) << (8 * sizeof(T));
    std::vector<int64_t> table(values, 0);
    parallelFor(n, [&](int64_t begin, int64_t end) {
      std::vector<int64_t> local(values, 0);
      for (int64_t i = begin; i < end; ++i)
      {
        ++local[static_cast<size_t>(static_cast<int64_t>(data[i]) + offset)];
      }
      std::lock_guard<std::mutex> lock(merge);
      for (size_t v = 0; v < values; ++v)
      {
        table[v] += local[v];
      }
    });
    for (size_t v = 0; v < table.size(); ++v)
    {
      if (table[v] != 0)
      {
        counts[static_cast<int64_t>(v) - offset] = table[v];
      }
    }
  }
  else
  {
    parallelFor(n, [&](int64_t begin, int64_t end) {
      // Runs of one value: cells are contiguous along x.
      std::unordered_map<int64_t, int64_t> local;
      bool localBeyond = false;
      T last = data[begin];
      int64_t run = 0;
      for (int64_t i = begin; i < end; ++i)
      {
        if (data[i] == last)
        {
          ++run;
          continue;
        }
        localBeyond = localBeyond || beyondInt64(last);
        local[static_cast<int64_t>(last)] += run;
        last = data[i];
        run = 1;
      }
      localBeyond = localBeyond || beyondInt64(last);
      local[static_cast<int64_t>(last)] += run;
      std::lock_guard<std::mutex> lock(merge);
      beyond = beyond || localBeyond;
      for (const auto& entry : local)
      {
        counts[entry.first] += entry.second;
      }
    });
  }
  if (beyond)
  {
    error = "label values above 2^63-1 cannot be written as int64 labels";
    return false;
  }
  std::vector<std::pair<int64_t, int64_t>> sorted(counts.begin(), counts.end());
  std::sort(sorted.begin(), sorted.end());
  for (const auto& entry : sorted)
  {
    if (entry.first == background || entry.first == 0)
    {
      census.ExteriorVoxels += entry.second;
      census.ZeroVoxels += entry.first == 0 ? entry.second : 0;
    }
    else
    {
      census.Cells.push_back(entry.first);
      census.Counts.push_back(entry.second);
    }
  }
  return true;
}

/// Writes the padded compact image, its one-voxel layer of exterior included, rows in
/// parallel. `compact[c]` is the compact index of census cell c (0 when the cell is not meshed).
template <typename T, typename Out>
void FillCompact(const T* data, const std::array<int64_t, 3>& dims, const LabelCensus& census,
  const std::vector<int32_t>& compact, int64_t background, const ParallelFor& parallelFor,
  Out* out)
{
  std::unordered_map<int64_t, int32_t> map;
  map.reserve(census.Cells.size() * 2);
  for (size_t c = 0; c < census.Cells.size(); ++c)
  {
    map.emplace(census.Cells[c], compact[c]);
  }
  const int64_t px = dims[0] + 2, py = dims[1] + 2, pz = dims[2] + 2;
  std::fill(out, out + px * py, Out(0));
  std::fill(out + (pz - 1) * px * py, out + pz * px * py, Out(0));
  parallelFor(dims[1] * dims[2], [&](int64_t r0, int64_t r1) {
    bool haveLast = false;
    T last = T();
    int32_t lastValue = 0;
    for (int64_t r = r0; r < r1; ++r)
    {
      const int64_t j = r % dims[1], k = r / dims[1];
      Out* slice = out + (k + 1) * px * py;
      if (j == 0)
      {
        std::fill(slice, slice + px, Out(0));
      }
      if (j + 1 == dims[1])
      {
        std::fill(slice + (py - 1) * px, slice + py * px, Out(0));
      }
      const T* row = data + r * dims[0];
      Out* target = slice + (j + 1) * px;
      target[0] = Out(0);
      target[px - 1] = Out(0);
      ++target;
      for (int64_t i = 0; i < dims[0]; ++i)
      {
        const T v = row[i];
        if (!haveLast || v != last)
        {
          const int64_t value = static_cast<int64_t>(v);
          if (value == background || value == 0)
          {
            lastValue = 0;
          }
          else
          {
            lastValue = map.find(value)->second;
          }
          last = v;
          haveLast = true;
        }
        target[i] = static_cast<Out>(lastValue);
      }
    }
  });
}

template <typename T>
bool BuildCompactImage(const LabelImageBuffer& view, const CellComplexMeshingParameters& parameters,
  const ParallelFor& parallelFor, LabelCensus& census, std::vector<int32_t>& compact,
  CompactImage& image, std::string& error)
{
  const T* data = static_cast<const T*>(view.Data);
  const auto& dims = view.Dimensions;
  const int64_t n = dims[0] * dims[1] * dims[2];
  if (!TakeCensus(data, n, parameters.BackgroundLabel, census, parallelFor, error))
  {
    return false;
  }
  if (census.Cells.empty())
  {
    std::ostringstream s;
    s << "the image holds only the exterior (label " << parameters.BackgroundLabel
      << " and/or 0): there is no cell to mesh";
    error = s.str();
    return false;
  }
  if (census.ExteriorVoxels == 0 && census.Cells.size() == 1)
  {
    // A block of tissue with no exterior is meshed (the image box closes its cells), but one
    // label and nothing else is no tissue.
    std::ostringstream s;
    s << "the image has no exterior voxel (BackgroundLabel = " << parameters.BackgroundLabel
      << ", or 0) and a single label (" << census.Cells[0]
      << "): set BackgroundLabel to the label of the space around the tissue";
    error = s.str();
    return false;
  }
  compact.assign(census.Cells.size(), 0);
  int32_t next = 0;
  for (size_t c = 0; c < census.Cells.size(); ++c)
  {
    if (census.Counts[c] >= parameters.MinimumCellVoxels)
    {
      compact[c] = ++next;
    }
  }
  if (next == 0)
  {
    error = "every cell has fewer voxels than MinimumCellVoxels: there is no cell to mesh";
    return false;
  }
  image.NumberOfCells = next;
  image.Dimensions = { dims[0] + 2, dims[1] + 2, dims[2] + 2 };
  image.Spacing = view.Spacing;
  for (int a = 0; a < 3; ++a)
  {
    image.Origin[a] = view.Origin[a] - view.Spacing[a];
  }
  const int64_t padded = image.Dimensions[0] * image.Dimensions[1] * image.Dimensions[2];
  auto fill = [&](auto& buffer) {
    using Out = typename std::decay_t<decltype(buffer)>::element_type;
    buffer = MakeLargeArray<Out>(static_cast<size_t>(padded));
    if (!buffer)
    {
      throw std::bad_alloc();
    }
    FillCompact(data, dims, census, compact, parameters.BackgroundLabel, parallelFor, buffer.get());
  };
  if (next < 65535)
  {
    fill(image.Data16);
  }
  else
  {
    fill(image.Data32);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Seeds from the voxels.

uint64_t InterfaceKey(int32_t a, int32_t b)
{
  return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
}

/// Calls f(from, to, labelFrom, labelTo, axis, ijk) for every pair of face neighbours with
/// different labels (each pair once, in a fixed order; ijk is the voxel index of `from`).
using Box = std::array<int64_t, 6>; // i0, i1, j0, j1, k0, k1 (inclusive)

template <typename T, typename F>
void ForEachBoundaryPairOf(const T* data, const std::array<int64_t, 3>& d, const Box& b, F& f)
{
  const int64_t strides[3] = { 1, d[0], d[0] * d[1] };
  std::array<int64_t, 3> ijk;
  for (int64_t k = b[4]; k <= b[5]; ++k)
  {
    for (int64_t j = b[2]; j <= b[3]; ++j)
    {
      const int64_t rowStart = (k * d[1] + j) * d[0];
      const T* row = data + rowStart;
      // Neighbours beyond the image are none: a null row is skipped.
      const T* next[3] = { row + 1, j + 1 < d[1] ? row + strides[1] : nullptr,
        k + 1 < d[2] ? row + strides[2] : nullptr };
      for (int64_t i = b[0]; i <= b[1]; ++i)
      {
        const T a = row[i];
        const bool differs[3] = { i + 1 < d[0] && next[0][i] != a, next[1] && next[1][i] != a,
          next[2] && next[2][i] != a };
        if (!(differs[0] || differs[1] || differs[2]))
        {
          continue; // most voxels: inside a cell
        }
        ijk = { i, j, k };
        for (int axis = 0; axis < 3; ++axis)
        {
          if (differs[axis])
          {
            f(rowStart + i, rowStart + i + strides[axis], static_cast<int32_t>(a),
              static_cast<int32_t>(next[axis][i]), axis, ijk);
          }
        }
      }
    }
  }
}

template <typename F>
void ForEachBoundaryPair(const CompactImage& image, F&& f, const Box* box = nullptr)
{
  const auto& d = image.Dimensions;
  const Box all = { 0, d[0] - 1, 0, d[1] - 1, 0, d[2] - 1 };
  const Box& b = box ? *box : all;
  if (image.Wide())
  {
    ForEachBoundaryPairOf(image.Data32.get(), d, b, f);
  }
  else
  {
    ForEachBoundaryPairOf(image.Data16.get(), d, b, f);
  }
}

std::array<int64_t, 3> VoxelIndex(const CompactImage& image, int64_t p)
{
  const auto& d = image.Dimensions;
  return { p % d[0], (p / d[0]) % d[1], p / (d[0] * d[1]) };
}

/// Bounding box of the voxels of each compact label (index 0, the exterior, unused).
std::vector<Box> CellBoxes(const CompactImage& image)
{
  const auto& d = image.Dimensions;
  std::vector<Box> boxes(static_cast<size_t>(image.NumberOfCells) + 1,
    Box{ d[0], -1, d[1], -1, d[2], -1 });
  int64_t p = 0;
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i, ++p)
      {
        const int32_t a = image.At(p);
        if (a > 0)
        {
          Box& b = boxes[static_cast<size_t>(a)];
          b[0] = std::min(b[0], i);
          b[1] = std::max(b[1], i);
          b[2] = std::min(b[2], j);
          b[3] = std::max(b[3], j);
          b[4] = std::min(b[4], k);
          b[5] = std::max(b[5], k);
        }
      }
  return boxes;
}

/// Drops the lines of `cells` (labels) from the protected set.
void LeaveCellsUnprotected(const std::vector<int64_t>& cells, const std::vector<int64_t>& compactToLabel,
  detail::JunctionFeatureSet& features)
{
  std::vector<char> drop(compactToLabel.size(), 0);
  for (size_t c = 1; c < compactToLabel.size(); ++c)
  {
    drop[c] = std::find(cells.begin(), cells.end(), compactToLabel[c]) != cells.end() ? 1 : 0;
  }
  size_t kept = 0;
  for (size_t i = 0; i < features.Lines.size(); ++i)
  {
    const auto& l = features.Labels[i];
    if (!drop[static_cast<size_t>(l[0])] && !drop[static_cast<size_t>(l[1])] &&
      !drop[static_cast<size_t>(l[2])])
    {
      features.Lines[kept] = std::move(features.Lines[i]);
      features.Labels[kept] = l;
      ++kept;
    }
  }
  features.Lines.resize(kept);
  features.Labels.resize(kept);
}

/// Round 0: the boundary pair nearest to the centre of every interface (exterior included).
std::vector<SurfaceSeed> InterfaceSeeds(const CompactImage& image)
{
  struct Accumulator
  {
    double Sum[3] = { 0, 0, 0 };
    int64_t Count = 0;
    double Best = std::numeric_limits<double>::max();
    SurfaceSeed Seed;
  };
  std::unordered_map<uint64_t, Accumulator> interfaces;
  const auto& s = image.Spacing;
  // Midpoints of the voxel pair (half-integers, exact), scaled by the spacing for distances.
  auto midpoint = [&](const std::array<int64_t, 3>& ijk, int axis, double m[3]) {
    for (int c = 0; c < 3; ++c)
    {
      m[c] = 0.5 * static_cast<double>(2 * ijk[c] + (c == axis ? 1 : 0)) * s[c];
    }
  };
  uint64_t lastKey = ~uint64_t(0);
  Accumulator* last = nullptr;
  ForEachBoundaryPair(image, [&](int64_t, int64_t, int32_t a, int32_t b, int axis,
                                const std::array<int64_t, 3>& ijk) {
    const uint64_t key = InterfaceKey(a, b);
    if (key != lastKey)
    {
      last = &interfaces[key];
      lastKey = key;
    }
    double m[3];
    midpoint(ijk, axis, m);
    for (int c = 0; c < 3; ++c)
    {
      last->Sum[c] += m[c];
    }
    ++last->Count;
  });
  lastKey = ~uint64_t(0);
  ForEachBoundaryPair(image, [&](int64_t p, int64_t q, int32_t a, int32_t b, int axis,
                                const std::array<int64_t, 3>& ijk) {
    const uint64_t key = InterfaceKey(a, b);
    if (key != lastKey)
    {
      last = &interfaces[key];
      lastKey = key;
    }
    double m[3];
    midpoint(ijk, axis, m);
    double d2 = 0;
    for (int c = 0; c < 3; ++c)
    {
      const double diff = m[c] - last->Sum[c] / static_cast<double>(last->Count);
      d2 += diff * diff;
    }
    if (d2 < last->Best)
    {
      last->Best = d2;
      last->Seed = { p, q };
    }
  });
  std::vector<std::pair<uint64_t, SurfaceSeed>> sorted;
  sorted.reserve(interfaces.size());
  for (const auto& entry : interfaces)
  {
    sorted.emplace_back(entry.first, entry.second.Seed);
  }
  std::sort(sorted.begin(), sorted.end(),
    [](const std::pair<uint64_t, SurfaceSeed>& x, const std::pair<uint64_t, SurfaceSeed>& y) {
      return x.first < y.first;
    });
  std::vector<SurfaceSeed> seeds;
  seeds.reserve(sorted.size());
  for (const auto& entry : sorted)
  {
    seeds.push_back(entry.second);
  }
  return seeds;
}

/// Later rounds, for the cells in `cells` (compact labels): the 6 extreme boundary points of each
/// cell, `samples` boundary pairs drawn uniformly (reservoir sampling, fixed seed), and the voxel
/// nearest to the cell's voxel centroid.
void ExtraSeeds(const CompactImage& image, const std::vector<Box>& boxes,
  const std::vector<int32_t>& cells, int samples, uint32_t seed, std::vector<SurfaceSeed>& surface,
  std::vector<InteriorSeed>& interior)
{
  const int32_t K = image.NumberOfCells;
  std::vector<int32_t> slot(static_cast<size_t>(K) + 1, -1);
  for (size_t c = 0; c < cells.size(); ++c)
  {
    slot[static_cast<size_t>(cells[c])] = static_cast<int32_t>(c);
  }
  struct PerCell
  {
    int64_t Extreme[6];
    SurfaceSeed ExtremeSeed[6];
    bool HaveExtreme[6] = { false, false, false, false, false, false };
    std::vector<SurfaceSeed> Reservoir;
    int64_t Seen = 0;
    double Sum[3] = { 0, 0, 0 };
    int64_t Voxels = 0;
    double Best = std::numeric_limits<double>::max();
    int64_t BestVoxel = -1;
  };
  std::vector<PerCell> per(cells.size());
  std::mt19937_64 random(seed);
  // Only the region of these cells (grown by one voxel) is scanned: usually a few small cells.
  const auto& dims = image.Dimensions;
  Box box = { dims[0], -1, dims[1], -1, dims[2], -1 };
  for (int32_t c : cells)
  {
    const Box& b = boxes[static_cast<size_t>(c)];
    for (int a = 0; a < 3; ++a)
    {
      box[2 * a] = std::min(box[2 * a], std::max<int64_t>(0, b[2 * a] - 1));
      box[2 * a + 1] = std::max(box[2 * a + 1], std::min<int64_t>(dims[a] - 1, b[2 * a + 1] + 1));
    }
  }
  if (box[1] < box[0])
  {
    return;
  }
  auto visit = [&](int32_t label, int64_t from, int64_t to) {
    if (label <= 0 || slot[static_cast<size_t>(label)] < 0)
    {
      return;
    }
    PerCell& cell = per[static_cast<size_t>(slot[static_cast<size_t>(label)])];
    const auto a = VoxelIndex(image, from);
    const auto b = VoxelIndex(image, to);
    for (int c = 0; c < 3; ++c)
    {
      const int64_t twice = a[c] + b[c];
      if (!cell.HaveExtreme[2 * c] || twice < cell.Extreme[2 * c])
      {
        cell.HaveExtreme[2 * c] = true;
        cell.Extreme[2 * c] = twice;
        cell.ExtremeSeed[2 * c] = { from, to };
      }
      if (!cell.HaveExtreme[2 * c + 1] || twice > cell.Extreme[2 * c + 1])
      {
        cell.HaveExtreme[2 * c + 1] = true;
        cell.Extreme[2 * c + 1] = twice;
        cell.ExtremeSeed[2 * c + 1] = { from, to };
      }
    }
    ++cell.Seen;
    if (static_cast<int>(cell.Reservoir.size()) < samples)
    {
      cell.Reservoir.push_back({ from, to });
    }
    else
    {
      const uint64_t r = random() % static_cast<uint64_t>(cell.Seen);
      if (r < static_cast<uint64_t>(samples))
      {
        cell.Reservoir[static_cast<size_t>(r)] = { from, to };
      }
    }
  };
  ForEachBoundaryPair(
    image,
    [&](int64_t p, int64_t q, int32_t a, int32_t b, int, const std::array<int64_t, 3>&) {
      visit(a, p, q);
      visit(b, q, p);
    },
    &box);
  std::vector<int64_t> voxels;
  for (int64_t k = box[4]; k <= box[5]; ++k)
    for (int64_t j = box[2]; j <= box[3]; ++j)
      for (int64_t i = box[0]; i <= box[1]; ++i)
      {
        voxels.push_back((k * dims[1] + j) * dims[0] + i);
      }
  for (int64_t p : voxels)
  {
    const int32_t a = image.At(p);
    if (a > 0 && slot[static_cast<size_t>(a)] >= 0)
    {
      PerCell& cell = per[static_cast<size_t>(slot[static_cast<size_t>(a)])];
      const auto v = VoxelIndex(image, p);
      for (int c = 0; c < 3; ++c)
      {
        cell.Sum[c] += static_cast<double>(v[c]);
      }
      ++cell.Voxels;
    }
  }
  for (int64_t p : voxels)
  {
    const int32_t a = image.At(p);
    if (a > 0 && slot[static_cast<size_t>(a)] >= 0)
    {
      PerCell& cell = per[static_cast<size_t>(slot[static_cast<size_t>(a)])];
      const auto v = VoxelIndex(image, p);
      double d2 = 0;
      for (int c = 0; c < 3; ++c)
      {
        const double diff =
          (static_cast<double>(v[c]) - cell.Sum[c] / static_cast<double>(cell.Voxels)) *
          image.Spacing[c];
        d2 += diff * diff;
      }
      if (d2 < cell.Best)
      {
        cell.Best = d2;
        cell.BestVoxel = p;
      }
    }
  }
  for (size_t c = 0; c < cells.size(); ++c)
  {
    const PerCell& cell = per[c];
    for (int e = 0; e < 6; ++e)
    {
      if (cell.HaveExtreme[e])
      {
        surface.push_back(cell.ExtremeSeed[e]);
      }
    }
    surface.insert(surface.end(), cell.Reservoir.begin(), cell.Reservoir.end());
    if (cell.BestVoxel >= 0)
    {
      interior.push_back({ cell.BestVoxel, cells[c] });
    }
  }
}

} // namespace

// -----------------------------------------------------------------------------------------------

std::string ValidateCellComplexMeshingParameters(const CellComplexMeshingParameters& p)
{
  std::ostringstream s;
  auto finite = [](double x) { return std::isfinite(x); };
  if (!finite(p.FacetDistance) || (p.FacetDistance != 0 && p.FacetDistance < 0.05))
  {
    s << "FacetDistance must be 0 (automatic) or at least 0.05 voxel (got " << p.FacetDistance
      << ")";
  }
  else if (p.FacetDistance > CellComplexMeshingParameters::FacetDistanceLimit)
  {
    s << "FacetDistance is absurdly large (" << p.FacetDistance << " voxels)";
  }
  else if (!finite(p.FacetSize) || (p.FacetSize != 0 && p.FacetSize < 0.5))
  {
    s << "FacetSize must be 0 (no bound) or at least 0.5 voxel (got " << p.FacetSize << ")";
  }
  else if (!finite(p.FacetAngle) || p.FacetAngle < 0 ||
    p.FacetAngle > CellComplexMeshingParameters::FacetAngleLimit)
  {
    s << "FacetAngle must be between 0 and " << CellComplexMeshingParameters::FacetAngleLimit
      << " degrees (CGAL guarantees termination up to 30; got "
      << p.FacetAngle << ")";
  }
  else if (!finite(p.CellRadiusEdgeRatio) ||
    (p.CellRadiusEdgeRatio != 0 && p.CellRadiusEdgeRatio < 2))
  {
    s << "CellRadiusEdgeRatio must be 0 (no bound) or at least 2 (got " << p.CellRadiusEdgeRatio
      << ")";
  }
  else if (!finite(p.TetrahedronSize) || (p.TetrahedronSize != 0 && p.TetrahedronSize < 0.5))
  {
    s << "TetrahedronSize must be 0 (no bound) or at least 0.5 voxel (got " << p.TetrahedronSize
      << ")";
  }
  else if (!finite(p.ExteriorFacetDistanceRatio) || p.ExteriorFacetDistanceRatio < 0.1 ||
    p.ExteriorFacetDistanceRatio > 10)
  {
    s << "ExteriorFacetDistanceRatio must be between 0.1 and 10 (got "
      << p.ExteriorFacetDistanceRatio << ")";
  }
  else if (p.FacetTopology < 0 || p.FacetTopology > 2)
  {
    s << "FacetTopology must be 0, 1 or 2 (got " << p.FacetTopology << ")";
  }
  else if (!finite(p.JunctionEdgeSize) || p.JunctionEdgeSize < 0.5 || p.JunctionEdgeSize > 1e4)
  {
    s << "JunctionEdgeSize must be between 0.5 and 10000 voxels (got " << p.JunctionEdgeSize << ")";
  }
  else if (!finite(p.JunctionBallRadius) || p.JunctionBallRadius < 0.5 ||
    p.JunctionBallRadius > p.JunctionEdgeSize)
  {
    // Without a lower bound CGAL shrinks the balls without limit where lines run close (and
    // crashes on real images); above the edge size the bound means nothing.
    s << "JunctionBallRadius must be at least 0.5 voxel and at most JunctionEdgeSize (got "
      << p.JunctionBallRadius << ")";
  }
  else if (!finite(p.JunctionMergeDistance) || p.JunctionMergeDistance < 0 ||
    p.JunctionMergeDistance > 20)
  {
    s << "JunctionMergeDistance must be between 0 and 20 voxels (got " << p.JunctionMergeDistance
      << ")";
  }
  else if (!finite(p.SurfaceEdgeLength) || p.SurfaceEdgeLength < 0 || p.SurfaceEdgeLength > 1e4)
  {
    s << "SurfaceEdgeLength must be between 0 (automatic) and 10000 voxels (got "
      << p.SurfaceEdgeLength << ")";
  }
  else if (!finite(p.CoarseningDistanceRatio) || p.CoarseningDistanceRatio < 0.01 ||
    p.CoarseningDistanceRatio > 10)
  {
    s << "CoarseningDistanceRatio must be between 0.01 and 10 (got " << p.CoarseningDistanceRatio
      << ")";
  }
  else if (p.MinimumCellVoxels < 1)
  {
    s << "MinimumCellVoxels must be at least 1 (got " << p.MinimumCellVoxels << ")";
  }
  else if (p.MaximumNumberOfVertices < 100)
  {
    s << "MaximumNumberOfVertices must be at least 100 (got " << p.MaximumNumberOfVertices << ")";
  }
  else if (p.MaximumSeedingRounds < 0 ||
    p.MaximumSeedingRounds > CellComplexMeshingParameters::MaximumSeedingRoundsLimit)
  {
    s << "MaximumSeedingRounds must be between 0 and "
      << CellComplexMeshingParameters::MaximumSeedingRoundsLimit << " (got "
      << p.MaximumSeedingRounds << ")";
  }
  return s.str();
}

namespace
{
/// What the phases of MeshCellComplexImpl hand each other.
struct MeshingState
{
  CompactImage Image;
  std::vector<int64_t> CompactToLabel; ///< compact index -> input label (0 -> BackgroundLabel)
  TetrahedralMesh Mesh;
  std::vector<std::array<int64_t, 4>> Neighbours;
  std::vector<int32_t> Labels;                   ///< compact label of each tetrahedron
  std::vector<std::array<int64_t, 3>> Triangles; ///< the cells' surface
  std::vector<std::array<int32_t, 2>> Cells;     ///< the two compact labels of each triangle
  TissueTopology Topology;
  std::vector<int32_t> Failing; ///< cells whose surface is not closed
  std::vector<char> Missing;    ///< per compact cell: left out of the output
  std::vector<char> LeftOut;    ///< per tetrahedron: of a cell left out (now exterior)

  /// The smallest voxel spacing: the unit of the parameters' distances.
  double MinimumSpacing() const
  {
    return std::min({ this->Image.Spacing[0], this->Image.Spacing[1], this->Image.Spacing[2] });
  }

  /// Gives the smaller fan of every non-manifold edge to its neighbours' label, takes the cells'
  /// surface and finds the cells whose surface is not closed (Failing). Returns the number of
  /// tetrahedra relabelled; false in `built` (with `error`) when the surface is no tissue mesh.
  int64_t RepairAndCheck(bool& built, std::string& error)
  {
    const int64_t repaired =
      RepairNonManifoldEdges(this->Mesh, this->Neighbours, this->Labels, this->Triangles, this->Cells);
    this->Failing = FailingCells(this->Image.NumberOfCells, this->Mesh.Points, this->Triangles,
      this->Cells, this->Topology, built, error);
    return repaired;
  }

  /// The last clean-up, once the cells that fail have left: gives the labels' stray pieces to
  /// the labels around them (AbsorbStrayPieces), except for the cells it would leave open, which
  /// keep theirs (and take none). The space of the cells left out stays exterior. It comes after
  /// the checks so that it decides nothing about which cells are meshed. Returns the number of
  /// tetrahedra relabelled.
  int64_t CleanStrayPieces()
  {
    const std::vector<int32_t> before = this->Labels;
    std::vector<char> keep(this->Missing.size(), 0);
    int64_t changed =
      AbsorbStrayPieces(this->Mesh, this->Neighbours, this->Labels, this->LeftOut, keep);
    if (changed == 0)
    {
      return 0;
    }
    const auto triangles = this->Triangles;
    const auto cells = this->Cells;
    const auto failing = this->Failing;
    TissueTopology topology = std::move(this->Topology);
    for (int attempt = 0; attempt < 4; ++attempt)
    {
      if (attempt > 0)
      {
        changed =
          AbsorbStrayPieces(this->Mesh, this->Neighbours, this->Labels, this->LeftOut, keep);
      }
      bool built = false;
      std::string error;
      this->RepairAndCheck(built, error);
      bool closed = built;
      for (int32_t c : this->Failing)
      {
        if (!this->Missing[static_cast<size_t>(c)])
        {
          keep[static_cast<size_t>(c)] = 1; // the cells that opened keep their pieces
          closed = false;
        }
      }
      if (closed)
      {
        return changed;
      }
      this->Labels = before;
      if (!built)
      {
        break;
      }
    }
    this->Triangles = triangles;
    this->Cells = cells;
    this->Failing = failing;
    this->Topology = std::move(topology);
    return 0;
  }
};

/// The image the mesher can take: voxels, at most 60000 along an axis, finite positive spacing.
bool CheckImage(const LabelImageBuffer& view, std::string& error)
{
  const auto& dims = view.Dimensions;
  if (view.Data == nullptr || dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
  {
    error = "the image is empty";
    return false;
  }
  if (dims[0] > 60000 || dims[1] > 60000 || dims[2] > 60000)
  {
    error = "the image is too large (more than 60000 voxels along an axis)";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(view.Spacing[a]) || view.Spacing[a] <= 0 || !std::isfinite(view.Origin[a]))
    {
      error = "the image spacing must be positive and finite, and its origin finite";
      return false;
    }
  }
  return true;
}

/// Labels: the census, the compact padded image and its labels, the facet distance.
bool MapLabels(const LabelImageBuffer& view, const CellComplexMeshingParameters& parameters,
  const StageCallbacks& callbacks, CellComplexMeshingResult& result,
  MeshingState& state, std::string& error)
{
  auto& stats = result.Statistics;
  const double t0 = Seconds();
  callbacks.Report(0.0, "Mapping labels");
  LabelCensus census;
  std::vector<int32_t> compact;
  CompactImage& image = state.Image;
  bool ok = false;
  WithLabelScalar(view.Type, view.Data, [&](const auto* data) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(data)>>;
    ok = BuildCompactImage<T>(view, parameters, callbacks.For, census, compact, image, error);
  });
  if (!ok)
  {
    return false;
  }
  result.Labels = census.Cells;
  if (census.ExteriorVoxels == 0)
  {
    std::ostringstream s;
    s << "the image has no exterior voxel (BackgroundLabel = " << parameters.BackgroundLabel
      << ", or 0): it is meshed as a block of tissue whose cells the image box closes; if the "
         "space around the tissue has a label, set BackgroundLabel to it";
    result.Warnings.push_back(s.str());
  }
  else if (parameters.BackgroundLabel != 0 && census.ZeroVoxels > 0 &&
    census.ZeroVoxels < census.ExteriorVoxels)
  {
    // Segmentations that write the exterior as 0 (PlantSeg's, for one) may have a cell 1, which
    // the default BackgroundLabel would take for exterior.
    std::ostringstream s;
    s << "the image holds both 0 (" << census.ZeroVoxels << " voxels) and BackgroundLabel "
      << parameters.BackgroundLabel << " (" << census.ExteriorVoxels - census.ZeroVoxels
      << " voxels), and both are meshed as the exterior; if " << parameters.BackgroundLabel
      << " is a cell, set BackgroundLabel to 0";
    result.Warnings.push_back(s.str());
  }
  std::vector<int64_t>& compactToLabel = state.CompactToLabel;
  compactToLabel.assign(static_cast<size_t>(image.NumberOfCells) + 1, parameters.BackgroundLabel);
  int64_t meshedVoxels = 0;
  for (size_t c = 0; c < census.Cells.size(); ++c)
  {
    if (compact[c] > 0)
    {
      compactToLabel[static_cast<size_t>(compact[c])] = census.Cells[c];
      meshedVoxels += census.Counts[c];
    }
    else
    {
      result.SmallLabels.push_back(census.Cells[c]);
      result.SmallLabelVoxels.push_back(census.Counts[c]);
    }
  }
  const int32_t K = image.NumberOfCells;
  stats.NumberOfCells = static_cast<int64_t>(census.Cells.size());
  stats.NumberOfMeshedCells = K;
  stats.MeanCellVoxels = static_cast<double>(meshedVoxels) / K;
  const double minSpacing = state.MinimumSpacing();
  const double voxelVolume = view.Spacing[0] * view.Spacing[1] * view.Spacing[2];
  // The paper's value, in voxels of the smallest spacing.
  const double automatic =
    std::cbrt(stats.MeanCellVoxels * voxelVolume) / (3.0 * Pi) / minSpacing;
  stats.FacetDistanceVoxels =
    parameters.FacetDistance > 0 ? parameters.FacetDistance : std::max(0.05, automatic);
  stats.TimeLabels = Seconds() - t0;
  if (callbacks.Aborted())
  {
    error = "aborted by the user";
    return false;
  }

  return true;
}

/// Mesh_3's criteria in physical units.
detail::PhysicalCriteria RefinementCriteria(const CellComplexMeshingParameters& parameters,
  const CellComplexMeshingStatistics& stats, double minSpacing)
{
  detail::PhysicalCriteria criteria;
  criteria.FacetAngle = parameters.FacetAngle;
  criteria.FacetSizeLength = parameters.FacetSize * minSpacing;
  criteria.FacetDistanceLength = stats.FacetDistanceVoxels * minSpacing;
  criteria.ExteriorFacetDistanceLength =
    criteria.FacetDistanceLength * parameters.ExteriorFacetDistanceRatio;
  criteria.FacetTopology = parameters.FacetTopology;
  criteria.CellRadiusEdgeRatio = parameters.CellRadiusEdgeRatio;
  criteria.TetrahedronSizeLength = parameters.TetrahedronSize * minSpacing;
  return criteria;
}

/// The junction lines' protecting balls (ProtectJunctions) and the interface seeds: the initial
/// points of the refinement.
bool ProtectAndSeed(detail::Mesh3Session& session, const CellComplexMeshingParameters& parameters,
  const StageCallbacks& callbacks, CellComplexMeshingResult& result,
  const MeshingState& state, std::string& error)
{
  auto& stats = result.Statistics;
  const CompactImage& image = state.Image;
  const std::vector<int64_t>& compactToLabel = state.CompactToLabel;
  const double minSpacing = state.MinimumSpacing();
  const int32_t K = image.NumberOfCells;
  std::vector<SurfaceSeed> seeds;
  if (parameters.ProtectJunctions)
  {
    // The image's junction lines become chains of mesh edges (CGAL's protecting balls), before
    // any seed, as make_mesh_3 protects features before its initial points.
    const double t1 = Seconds();
    callbacks.Report(0.06, "Finding the junction lines");
    ImageCellComplexParameters lineParameters;
    lineParameters.MergeDistance = parameters.JunctionMergeDistance;
    StageCallbacks lineCallbacks;
    lineCallbacks.For = callbacks.For;
    lineCallbacks.Abort = callbacks.Abort;
    detail::JunctionFeatureSet features;
    if (!detail::ExtractJunctionFeatures(image, lineParameters, lineCallbacks, features, error))
    {
      return false;
    }
    if (!parameters.UnprotectedCells.empty())
    {
      LeaveCellsUnprotected(parameters.UnprotectedCells, compactToLabel, features);
    }
    stats.NumberOfJunctionLines = static_cast<int64_t>(features.Lines.size());
    for (const auto& l : features.Labels)
    {
      result.JunctionLabels.push_back({ compactToLabel[static_cast<size_t>(l[0])],
        compactToLabel[static_cast<size_t>(l[1])], compactToLabel[static_cast<size_t>(l[2])] });
    }
    stats.NumberOfJunctionCorners = features.Corners;
    stats.NumberOfUnprotectedLines = features.InvalidLines;
    result.Warnings.insert(result.Warnings.end(), features.Warnings.begin(), features.Warnings.end());
    stats.TimeJunctions = Seconds() - t1;
    callbacks.Report(0.08, "Protecting the junction lines");
    const double t2 = Seconds();
    const double edgeSize = parameters.JunctionEdgeSize * minSpacing;
    const double minimalSize = parameters.JunctionBallRadius * minSpacing;
    const detail::JunctionBallPlan plan = parameters.SpacedJunctionBalls
      ? detail::PlanJunctionBalls(features.Lines, edgeSize, minimalSize, callbacks.For)
      : detail::JunctionBallPlan();
    // CGAL's protection runs on one thread: the interface seeds, which only read the image, are
    // found meanwhile.
    bool protectedLines = false;
    double protectedAt = t2;
    callbacks.Tasks({ [&] {
                       protectedLines = session.ProtectFeatures(features.Lines, plan, edgeSize,
                         minimalSize, parameters.SpacedJunctionBalls, error);
                       protectedAt = Seconds();
                     },
      [&] { seeds = InterfaceSeeds(image); } });
    if (!protectedLines)
    {
      return false;
    }
    stats.NumberOfProtectingVertices = session.NumberOfVertices();
    stats.TimeProtect = protectedAt - t2; // the plan and the balls, not the seeds beside them
  }
  else
  {
    seeds = InterfaceSeeds(image);
  }
  stats.NumberOfInitialPoints = session.InsertSurfaceSeeds(seeds);
  if (session.NumberOfVertices() < 8 || K < 4)
  {
    // Few interfaces: add the extremes of every cell so that the triangulation is 3-D.
    std::vector<int32_t> all(static_cast<size_t>(K));
    std::iota(all.begin(), all.end(), 1);
    std::vector<SurfaceSeed> more;
    std::vector<InteriorSeed> inner;
    ExtraSeeds(image, CellBoxes(image), all, 0, parameters.RandomSeed, more, inner);
    stats.NumberOfInitialPoints += session.InsertSurfaceSeeds(more);
  }
  return true;
}

/// Refinement rounds: each labels the tetrahedra, repairs non-manifold edges and checks every
/// cell; cells that fail are seeded again, up to MaximumSeedingRounds times.
bool RefineUntilClosed(detail::Mesh3Session& session,
  const CellComplexMeshingParameters& parameters, const StageCallbacks& callbacks,
  CellComplexMeshingStatistics& stats, MeshingState& state, std::string& error)
{
  const CompactImage& image = state.Image;
  const int32_t K = image.NumberOfCells;
  TetrahedralMesh& mesh = state.Mesh;
  auto& labels = state.Labels;
  const std::vector<int32_t>& failing = state.Failing;
  std::vector<Box> boxes;
  bool built = false;
  const int rounds = 1 + parameters.MaximumSeedingRounds;
  for (int round = 0; round < rounds; ++round)
  {
    if (callbacks.Aborted())
    {
      error = "aborted by the user";
      return false;
    }
    double t1 = Seconds();
    const double from = 0.1 + 0.8 * round / rounds;
    if (!session.Refine(callbacks, from, from + 0.8 / rounds, error))
    {
      return false;
    }
    stats.TimeRefine += Seconds() - t1;
    ++stats.NumberOfRounds;
    t1 = Seconds();
    callbacks.Report(from + 0.8 / rounds, "Checking every cell");
    session.Extract(mesh);
    labels = mesh.Labels;
    RelabelByCentroid(image, mesh, labels);
    state.Neighbours = FaceNeighbours(mesh);
    std::string topologyError;
    stats.NumberOfRepairedTetrahedra += state.RepairAndCheck(built, topologyError);
    if (built && !failing.empty())
    {
      // Cells the relabelling broke get CGAL's own labels back (theirs and their tetrahedra's).
      std::vector<char> revert(static_cast<size_t>(K) + 1, 0);
      for (int32_t c : failing)
      {
        revert[static_cast<size_t>(c)] = 1;
      }
      for (size_t t = 0; t < labels.size(); ++t)
      {
        if (revert[static_cast<size_t>(std::max(0, labels[t]))] ||
          revert[static_cast<size_t>(std::max(0, mesh.Labels[t]))])
        {
          labels[t] = mesh.Labels[t];
        }
      }
      stats.NumberOfRepairedTetrahedra += state.RepairAndCheck(built, topologyError);
    }
    stats.TimeExtract += Seconds() - t1;
    if (round == 0)
    {
      stats.NumberOfFirstRoundTriangles = static_cast<int64_t>(state.Triangles.size());
    }
    if (!built)
    {
      error = "internal error: the extracted surface is not a valid tissue mesh: " + topologyError;
      return false;
    }
    if (failing.empty() || round + 1 == rounds)
    {
      break;
    }
    t1 = Seconds();
    std::vector<SurfaceSeed> more;
    std::vector<InteriorSeed> inner;
    if (boxes.empty())
    {
      boxes = CellBoxes(image);
    }
    ExtraSeeds(image, boxes, failing, 24 * (round + 1), parameters.RandomSeed + 7919u * (round + 1),
      more, inner);
    stats.NumberOfAddedSeeds += session.InsertSurfaceSeeds(more);
    stats.NumberOfAddedSeeds += session.InsertInteriorSeeds(inner);
    stats.TimeSeeds += Seconds() - t1;
  }
  return true;
}

/// Cells still failing leave the complex (their space becomes exterior), so that every cell of
/// the output is closed; they are reported.
bool LeaveOutFailingCells(CellComplexMeshingStatistics& stats, MeshingState& state,
  std::string& error)
{
  const int32_t K = state.Image.NumberOfCells;
  auto& failing = state.Failing;
  bool built = false;
  std::vector<char>& missing = state.Missing;
  missing.assign(static_cast<size_t>(K) + 1, 0);
  state.LeftOut.assign(state.Labels.size(), 0);
  // A cell can open when a neighbour leaves, and fail in turn: 16 rounds bound the cascade (real
  // tissues need one).
  for (int attempt = 0; attempt < 16 && !failing.empty(); ++attempt)
  {
    for (int32_t c : failing)
    {
      missing[static_cast<size_t>(c)] = 1;
    }
    for (size_t t = 0; t < state.Labels.size(); ++t)
    {
      int32_t& label = state.Labels[t];
      if (label > 0 && missing[static_cast<size_t>(label)])
      {
        label = 0;
        state.LeftOut[t] = 1;
      }
    }
    std::string topologyError;
    stats.NumberOfRepairedTetrahedra += state.RepairAndCheck(built, topologyError);
    if (!built)
    {
      error = "internal error: the extracted surface is not a valid tissue mesh: " + topologyError;
      return false;
    }
    failing.erase(std::remove_if(failing.begin(), failing.end(),
                    [&](int32_t c) { return missing[static_cast<size_t>(c)] != 0; }),
      failing.end());
  }
  for (int32_t c : failing)
  {
    missing[static_cast<size_t>(c)] = 1;
  }
  return true;
}

/// The surface and the tetrahedra of the meshed cells, in input labels, with only the points
/// they use.
void WriteResult(const MeshingState& state, const CellComplexMeshingParameters& parameters,
  CellComplexMeshingResult& result)
{
  const auto& mesh = state.Mesh;
  const auto& labels = state.Labels;
  const auto& triangles = state.Triangles;
  const auto& cells = state.Cells;
  const auto& topology = state.Topology;
  const auto& compactToLabel = state.CompactToLabel;
  std::vector<int64_t> surfaceIndex(mesh.Points.size() / 3, -1);
  result.Triangles.reserve(triangles.size());
  result.TriangleLabels.reserve(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t)
  {
    std::array<int64_t, 3> tri;
    for (int k = 0; k < 3; ++k)
    {
      int64_t& s = surfaceIndex[static_cast<size_t>(triangles[t][k])];
      if (s < 0)
      {
        s = static_cast<int64_t>(result.SurfacePoints.size() / 3);
        for (int c = 0; c < 3; ++c)
        {
          result.SurfacePoints.push_back(mesh.Points[static_cast<size_t>(3 * triangles[t][k] + c)]);
        }
      }
      tri[k] = s;
    }
    result.Triangles.push_back(tri);
    result.TriangleLabels.push_back({ compactToLabel[static_cast<size_t>(cells[t][0])],
      compactToLabel[static_cast<size_t>(cells[t][1])] });
  }
  result.PointCellCount.assign(result.SurfacePoints.size() / 3, 0);
  if (parameters.ProtectJunctions)
  {
    result.PointJunction.assign(result.SurfacePoints.size() / 3, -1);
  }
  for (size_t v = 0; v < surfaceIndex.size(); ++v)
  {
    if (surfaceIndex[v] >= 0)
    {
      result.PointCellCount[static_cast<size_t>(surfaceIndex[v])] =
        static_cast<uint8_t>(std::min<int32_t>(255, topology.CellCount(static_cast<int32_t>(v))));
      if (!result.PointJunction.empty() && v < mesh.PointFeature.size())
      {
        result.PointJunction[static_cast<size_t>(surfaceIndex[v])] = mesh.PointFeature[v];
      }
    }
  }
  // Tetrahedra of the meshed cells, with only the points they use.
  std::vector<int64_t> volumeIndex(mesh.Points.size() / 3, -1);
  for (size_t t = 0; t < mesh.Tetrahedra.size(); ++t)
  {
    if (labels[t] <= 0)
    {
      continue;
    }
    std::array<int64_t, 4> tet;
    for (int k = 0; k < 4; ++k)
    {
      int64_t& s = volumeIndex[static_cast<size_t>(mesh.Tetrahedra[t][k])];
      if (s < 0)
      {
        s = static_cast<int64_t>(result.VolumePoints.size() / 3);
        for (int c = 0; c < 3; ++c)
        {
          result.VolumePoints.push_back(
            mesh.Points[static_cast<size_t>(3 * mesh.Tetrahedra[t][k] + c)]);
        }
      }
      tet[k] = s;
    }
    result.Tetrahedra.push_back(tet);
    result.TetrahedronLabels.push_back(compactToLabel[static_cast<size_t>(labels[t])]);
  }
}

/// The present cells, MissingLabels and the warnings that name the cells left out.
bool ReportCells(const CellComplexMeshingParameters& parameters, const MeshingState& state,
  CellComplexMeshingResult& result, std::string& error)
{
  auto& stats = result.Statistics;
  const int32_t K = state.Image.NumberOfCells;
  const auto& missing = state.Missing;
  const auto& topology = state.Topology;
  const auto& compactToLabel = state.CompactToLabel;
  int64_t present = 0;
  for (int32_t c = 1; c <= K; ++c)
  {
    if (!missing[static_cast<size_t>(c)] && topology.CellIndex(c) >= 0)
    {
      ++present;
    }
    else
    {
      result.MissingLabels.push_back(compactToLabel[static_cast<size_t>(c)]);
    }
  }
  stats.NumberOfPresentCells = present;
  if (!result.MissingLabels.empty())
  {
    std::ostringstream s;
    s << result.MissingLabels.size() << " cell(s) could not be meshed as closed surfaces after "
      << stats.NumberOfRounds << " refinement round(s) and are left out: labels";
    for (int64_t label : result.MissingLabels)
    {
      s << ' ' << label;
    }
    result.Warnings.push_back(s.str());
  }
  if (!result.SmallLabels.empty())
  {
    std::ostringstream s;
    s << result.SmallLabels.size() << " cell(s) below MinimumCellVoxels ("
      << parameters.MinimumCellVoxels << ") are not meshed (treated as exterior): label(voxels)";
    for (size_t i = 0; i < result.SmallLabels.size(); ++i)
    {
      s << ' ' << result.SmallLabels[i] << '(' << result.SmallLabelVoxels[i] << ')';
    }
    result.Warnings.push_back(s.str());
  }
  result.MissingLabels.insert(
    result.MissingLabels.end(), result.SmallLabels.begin(), result.SmallLabels.end());
  std::sort(result.MissingLabels.begin(), result.MissingLabels.end());
  if (present == 0)
  {
    error = "no cell could be meshed";
    return false;
  }
  return true;
}

bool MeshCellComplexImpl(const LabelImageBuffer& view, const CellComplexMeshingParameters& parameters,
  CellComplexMeshingResult& result, std::string& error,
  const StageCallbacks& callbacks)
{
  result = CellComplexMeshingResult();
  auto& stats = result.Statistics;
  error = ValidateCellComplexMeshingParameters(parameters);
  if (!error.empty() || !CheckImage(view, error))
  {
    return false;
  }
  MeshingState state;
  if (!MapLabels(view, parameters, callbacks, result, state, error))
  {
    return false;
  }

  // Seeds and the first refinement.
  const double t0 = Seconds();
  callbacks.Report(0.05, "Seeding every interface");
  const bool parallel = parameters.UseParallel && CellComplexMeshingHasParallel();
  detail::Mesh3Session session(state.Image,
    RefinementCriteria(parameters, stats, state.MinimumSpacing()), parameters.RandomSeed, parallel,
    parameters.MaximumNumberOfVertices);
  stats.Parallel = session.IsParallel();
  if (!ProtectAndSeed(session, parameters, callbacks, result, state, error))
  {
    return false;
  }
  stats.TimeSeeds = Seconds() - t0;
  if (!RefineUntilClosed(session, parameters, callbacks, stats, state, error))
  {
    return false;
  }
  stats.NumberOfVertices = session.NumberOfVertices();
  if (callbacks.Aborted())
  {
    error = "aborted by the user";
    return false;
  }
  if (!LeaveOutFailingCells(stats, state, error))
  {
    return false;
  }
  const double tClean = Seconds();
  stats.NumberOfRepairedTetrahedra += state.CleanStrayPieces();
  stats.TimeExtract += Seconds() - tClean;
  callbacks.Report(0.95, "Writing the mesh");
  WriteResult(state, parameters, result);
  if (!ReportCells(parameters, state, result, error))
  {
    return false;
  }
  callbacks.Report(1.0, "Done");
  return true;
}
} // namespace

namespace
{
bool MeshCellComplexGuarded(const LabelImageBuffer& image,
  const CellComplexMeshingParameters& parameters, CellComplexMeshingResult& result,
  std::string& error, const StageCallbacks& callbacks)
{
  try
  {
    return MeshCellComplexImpl(image, parameters, result, error, callbacks);
  }
  catch (const std::bad_alloc&)
  {
    error = "out of memory while meshing";
  }
  catch (const std::exception& e)
  {
    error = std::string("meshing failed: ") + e.what();
  }
  catch (...)
  {
    error = "meshing failed with an unknown exception";
  }
  result = CellComplexMeshingResult();
  return false;
}

// The automatic coarsening edge length, relative to cbrt(mean cell volume): 0.4 gives 150-170
// triangles per cell on whole meristems (the lightness criterion's reference is 152).
constexpr double AutomaticEdgeLengthRatio = 0.4;
constexpr double ExteriorCoarseningDistanceRatio = 0.35;

// Coarsens the surface of a finished mesh (SurfaceCoarsening.h) and updates its statistics; a
// coarsening that fails leaves Mesh_3's surface and says why.
void CoarsenSurface(const LabelImageBuffer& image, const CellComplexMeshingParameters& parameters,
  CellComplexMeshingResult& result, const StageCallbacks& callbacks)
{
  auto& stats = result.Statistics;
  stats.NumberOfMesh3Triangles = static_cast<int64_t>(result.Triangles.size());
  if (!parameters.CoarsenSurface)
  {
    return;
  }
  // The automatic length follows the mean cell's physical volume, so that a cell of N voxels is
  // coarsened to the same physical length whatever the voxels' shape; it is written in voxels of
  // the smallest spacing, as the property is. (The voxel's volume in those voxels is exactly 1
  // for cubic voxels, so their meshes do not depend on cbrt's rounding.)
  const double unit = std::min({ image.Spacing[0], image.Spacing[1], image.Spacing[2] });
  const double voxelVolume =
    (image.Spacing[0] / unit) * (image.Spacing[1] / unit) * (image.Spacing[2] / unit);
  const double length = parameters.SurfaceEdgeLength > 0.0
    ? parameters.SurfaceEdgeLength
    : AutomaticEdgeLengthRatio * std::cbrt(stats.MeanCellVoxels * voxelVolume);
  if (!(length > 0.0))
  {
    return;
  }
  stats.SurfaceEdgeLengthVoxels = length;
  callbacks.Report(0.97, "Coarsening the surface");
  const double t0 = Seconds();
  SurfaceCoarseningParameters p;
  p.TargetEdgeLength = length * unit;
  p.MaximumDistance = parameters.CoarseningDistanceRatio * stats.FacetDistanceVoxels * unit;
  // The outer surface is curved, and chords through it cut the cells: a tighter bound there than
  // Mesh_3's ExteriorFacetDistanceRatio keeps Dice (measured in Filters/Meshing/README.md).
  p.MaximumExteriorDistance = p.MaximumDistance * ExteriorCoarseningDistanceRatio;
  // Below Mesh_3's 20 degrees: at 20 the collapses next to the junction lines stall, at 12 they
  // go on and the triangle quality holds (Filters/Meshing/README.md, "Why 12 degrees").
  p.MinimumAngle = 12.0;
  p.ExteriorLabel = parameters.BackgroundLabel;
  // Within the quality criteria's margin (2.5 voxels from the outermost voxel centres), so that
  // the corners the optimiser moves near it are repaired too.
  for (int k = 0; k < 3; ++k)
  {
    p.ImageBox[2 * k] = image.Origin[k];
    p.ImageBox[2 * k + 1] =
      image.Origin[k] + static_cast<double>(image.Dimensions[k] - 1) * image.Spacing[k];
    p.RepairBoxMargin[k] = 2.0 * std::fabs(image.Spacing[k]);
  }
  // A box crease separates one cell from the exterior: its labels repeat the second.
  std::vector<uint8_t> creases(result.JunctionLabels.size(), 0);
  for (size_t i = 0; i < creases.size(); ++i)
  {
    creases[i] = result.JunctionLabels[i][1] == result.JunctionLabels[i][2] ? 1 : 0;
  }
  SurfaceCoarseningStatistics coarsening;
  std::string error;
  try
  {
    if (!CoarsenTissueSurface(result.SurfacePoints, result.Triangles, result.TriangleLabels,
          result.PointCellCount, result.PointJunction, creases, p, coarsening, error))
    {
      result.Warnings.push_back("the surface was not coarsened: " + error);
    }
  }
  catch (const std::bad_alloc&)
  {
    result.Warnings.push_back("the surface was not coarsened: out of memory");
  }
  stats.TimeCoarsen = Seconds() - t0;
  stats.NumberOfRepairedCorners = coarsening.MergedCorners + coarsening.SplitCorners;
  if (coarsening.FrozenCells > 0)
  {
    result.Warnings.push_back(std::to_string(coarsening.FrozenCells) +
      " cell(s) keep the finer surface of the refinement: coarsening them would have opened them");
  }
}

// Mean over the present cells of the triangles that bound them, on the final surface: each
// triangle bounds its two cells (one when the other is the exterior).
double MeanTrianglesPerCell(const CellComplexMeshingResult& result, int64_t background)
{
  if (result.Statistics.NumberOfPresentCells <= 0)
  {
    return 0.0;
  }
  int64_t sides = 0;
  for (const auto& l : result.TriangleLabels)
  {
    sides += (l[0] != background) + (l[1] != background);
  }
  return static_cast<double>(sides) / result.Statistics.NumberOfPresentCells;
}

bool MeshCellComplexProtected(const LabelImageBuffer& image,
  const CellComplexMeshingParameters& parameters, CellComplexMeshingResult& result,
  std::string& error, const StageCallbacks& callbacks)
{
  const bool ok = MeshCellComplexGuarded(image, parameters, result, error, callbacks);
  size_t lost = ok ? result.MissingLabels.size() - result.SmallLabels.size() : 0;
  const size_t lostProtected = lost;
  if (!parameters.ProtectJunctions || (ok && lost == 0) || error == "aborted by the user" ||
    (!ok && !ValidateCellComplexMeshingParameters(parameters).empty()))
  {
    return ok;
  }
  // No cell may be lost to the protection. Where the protected mesh leaves cells open, it is
  // meshed again with the lines of those cells unprotected, and kept when every cell closes.
  if (ok && lost > 0)
  {
    CellComplexMeshingParameters partial = parameters;
    for (int64_t label : result.MissingLabels)
    {
      if (std::find(result.SmallLabels.begin(), result.SmallLabels.end(), label) ==
        result.SmallLabels.end())
      {
        partial.UnprotectedCells.push_back(label);
      }
    }
    CellComplexMeshingResult retry;
    std::string retryError;
    if (MeshCellComplexGuarded(image, partial, retry, retryError, callbacks))
    {
      const size_t retryLost = retry.MissingLabels.size() - retry.SmallLabels.size();
      if (retryLost < lost)
      {
        // Kept when it loses fewer cells, even if not none: the unprotected mesh below must
        // then do better still.
        std::ostringstream s;
        s << "the junction-protected mesh left " << lost << " cell(s) open; their junction "
          << "lines were left unprotected:";
        for (size_t i = 0; i < partial.UnprotectedCells.size() && i < 20; ++i)
        {
          s << ' ' << partial.UnprotectedCells[i];
        }
        s << (partial.UnprotectedCells.size() > 20 ? " ..." : "");
        retry.Warnings.insert(retry.Warnings.begin(), s.str());
        result = std::move(retry);
        lost = retryLost;
        if (lost == 0)
        {
          return true;
        }
      }
    }
    else if (retryError == "aborted by the user")
    {
      error = retryError;
      return false;
    }
  }
  // Otherwise (or when the protected mesh fails) the tissue is meshed again without protection,
  // and that mesh is kept when it loses fewer cells (the warning says why).
  CellComplexMeshingParameters plain = parameters;
  plain.ProtectJunctions = false;
  CellComplexMeshingResult second;
  std::string secondError;
  if (!MeshCellComplexGuarded(image, plain, second, secondError, callbacks) ||
    (ok && second.MissingLabels.size() - second.SmallLabels.size() >= lost))
  {
    return ok; // the best protected result (or its error) stands: the other is no better
  }
  std::ostringstream s;
  s << "the junction-protected mesh ";
  if (ok)
  {
    s << "left " << lostProtected << " cell(s) open";
  }
  else
  {
    s << "failed (" << error << ")";
  }
  s << "; the tissue was meshed without junction protection";
  second.Warnings.insert(second.Warnings.begin(), s.str());
  result = std::move(second);
  error.clear();
  return true;
}
} // namespace

bool MeshCellComplex(const LabelImageBuffer& image, const CellComplexMeshingParameters& parameters,
  CellComplexMeshingResult& result, std::string& error,
  const StageCallbacks& callbacks)
{
  const bool ok = MeshCellComplexProtected(image, parameters, result, error, callbacks);
  if (ok)
  {
    CoarsenSurface(image, parameters, result, callbacks);
    result.Statistics.MeanTrianglesPerCell = MeanTrianglesPerCell(result, parameters.BackgroundLabel);
  }
  return ok;
}

} // namespace tissuemesh
