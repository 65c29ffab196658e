// SPDX-License-Identifier: BSD-3-Clause
#include "ImageCellComplex.h"

#include "ComplexLineGeometry.h"
#include "ComplexLineTracing.h"
#include "ComplexWindows.h"
#include "CornerWallFit.h"

#include <algorithm>
#include <chrono>
#include <cstring>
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
using namespace complex;
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since)
{
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct Builder
{
  const Grid& G;
  const ImageCellComplexParameters& P;
  std::vector<Window>& Windows;
  std::vector<NodeWindow> Nodes;       // sorted by key
  std::vector<int64_t> NodeOfWindow;   // index in Nodes, or -1
  std::vector<int64_t> ClusterOfNode;  // corner index of each node window
  std::vector<ComplexCorner> Corners;  // in voxel index coordinates, then physical ones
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
/// Corner nodes: the 26-connected clusters of node windows, at their mean window centre (voxel
/// index coordinates), with the union of their labels.
void ClusterCornerNodes(Builder& B)
{
  const int64_t nn = static_cast<int64_t>(B.Nodes.size());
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

/// The box creases as lines between the corner nodes that hold their end windows.
void AddCreaseLines(Builder& B, const std::vector<CreaseRun>& creases, int64_t exterior)
{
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
    B.Lines.push_back(line);
  }
}

/// Corner positions and window centres from voxel index to physical coordinates.
void ToPhysical(Builder& B, const ImageCellComplexParameters& p)
{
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
}

/// Corner nodes of 4 or more labels inside the image: moved to where their lines, extended,
/// meet (the mean window centre lies about 0.4 voxel off).
template <typename T>
int64_t RefineCornerNodes(Builder& B, const LabelImageView<T>& image,
  const ImageCellComplexParameters& p, const ParallelFor& parallelFor, double unit)
{
  std::vector<std::vector<std::vector<Point3>>> pieces(B.Corners.size());
  for (size_t l = 0; l < B.Lines.size(); ++l)
  {
    const RawLine& line = B.Lines[l];
    if (line.Kind != ComplexLineKind::Junction)
    {
      continue;
    }
    if (line.First >= 0)
    {
      pieces[line.First].emplace_back(line.Centres.begin(), line.Centres.end());
    }
    if (line.Last >= 0)
    {
      pieces[line.Last].emplace_back(line.Centres.rbegin(), line.Centres.rend());
    }
  }
  // 4 labels: the walls between them (as LabelGradientFilter's image corners); 5 or more:
  // the lines, extended.
  std::vector<uint8_t> refined(B.Corners.size(), 0);
  parallelFor(static_cast<int64_t>(B.Corners.size()), [&](int64_t first, int64_t last) {
    for (int64_t c = first; c < last; ++c)
    {
      ComplexCorner& corner = B.Corners[c];
      if (corner.OnImageBox || corner.Labels.size() < 4)
      {
        continue;
      }
      if (corner.Labels.size() == 4)
      {
        std::array<double, 3> index;
        for (int a = 0; a < 3; ++a)
        {
          index[a] = (corner.Position[a] - p.Origin[a]) / p.Spacing[a];
        }
        const std::array<int64_t, 4> labels{ corner.Labels[0], corner.Labels[1], corner.Labels[2], corner.Labels[3] };
        refined[c] = FitCornerToWalls(image, labels, index);
        for (int a = 0; a < 3; ++a)
        {
          corner.Position[a] = p.Origin[a] + p.Spacing[a] * index[a];
        }
      }
      else
      {
        refined[c] = FitCornerToLines(pieces[c], 10, 1.5 * unit, corner.Position);
      }
    }
  });
  return std::count(refined.begin(), refined.end(), 1);
}

/// Corner nodes joined by a line and closer than `distance` (physical) become one node and the
/// line is dropped (dropLine); rings narrower than it are dropped. newIndex: old corner -> new.
void MergeCornerNodes(Builder& B, double distance, std::vector<int64_t>& newIndex,
  std::vector<uint8_t>& dropLine, ImageCellComplexStatistics& stats)
{
  UnionFind merge(B.Corners.size());
  for (size_t l = 0; l < B.Lines.size(); ++l)
  {
    const RawLine& line = B.Lines[l];
    if (line.First >= 0 && line.Last >= 0 && line.First != line.Last)
    {
      const auto& a = B.Corners[line.First].Position;
      const auto& b = B.Corners[line.Last].Position;
      if (Distance(a, b) < distance)
      {
        merge.Join(line.First, line.Last);
        dropLine[l] = 1;
        ++stats.DroppedLines;
      }
    }
  }
  // Rings narrower than the distance surround a contact too small to mesh: dropped too.
  for (size_t l = 0; l < B.Lines.size(); ++l)
  {
    const RawLine& line = B.Lines[l];
    if (line.First >= 0 || dropLine[l])
    {
      continue;
    }
    double wide = 0.0;
    for (const auto& a : line.Centres)
    {
      for (const auto& b : line.Centres)
      {
        wide = std::max(wide, (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      }
      if (wide >= distance * distance)
      {
        break;
      }
    }
    if (wide < distance * distance)
    {
      dropLine[l] = 1;
      ++stats.DroppedLines;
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

/// The violations of the lines; lines in one are shaped again at the next repair level, until
/// none is left or the staircase is reached. Returns how many lines were reshaped.
int64_t CheckAndRepair(ImageCellComplex& out, const std::vector<std::vector<Point3>>& chains,
  const LineShape& shape, double distance)
{
  std::vector<ComplexLine>& lines = out.Lines;
  out.Violations = FindLineViolations(lines, distance, shape.Unit);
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
    out.Violations = FindLineViolations(lines, distance, shape.Unit, &changed);
  }
  return static_cast<int64_t>(lines.size() - std::count(level.begin(), level.end(), 0));
}

/// The statistics over the junction lines, and the warning when there is none.
void Summarise(ImageCellComplex& out, double unit)
{
  ImageCellComplexStatistics& stats = out.Statistics;
  int64_t junctions = 0, vertices = 0, deviationCount = 0;
  double deviationSum = 0.0;
  stats.ShortestLine = stats.ShortestCornerDistance = HUGE_VAL;
  for (const ComplexLine& line : out.Lines)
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
      stats.ShortestCornerDistance = std::min(stats.ShortestCornerDistance, Distance(a, b) / unit);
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
}

template <typename T>
bool Extract(const LabelImageView<T>& image, const ImageCellComplexParameters& p,
  ImageCellComplex& out, std::string& error, const StageCallbacks& callbacks)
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
        ScanWindowPlane(image, g, k - g.Pad, found[k], mixed[k]);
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

  Builder B{ g, p, windows, {}, {}, {}, {}, {}, stats, {}, {} };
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
  parallelFor(nw, [&](int64_t first, int64_t last) {
    for (int64_t i = first; i < last; ++i)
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
        degree[i] += j >= 0;
        // The low face along a is the high face of the window below.
        const int64_t below = a == 0 && i > 0 && windows[i - 1].Key == w.Key - 1
          ? i - 1
          : B.FindWindow(w.X - step[a][0], w.Y - step[a][1], w.Z - step[a][2]);
        degree[i] += below >= 0 && ((windows[below].Faces >> a) & 1);
      }
    }
  });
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
    ScanBoxEdges(image, g, p.BoxCreases,
      [&](int64_t x, int64_t y, int64_t z) { return B.FindWindow(x, y, z) >= 0; }, extra, creases);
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
  ClusterCornerNodes(B);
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
  // Components are independent (disjoint windows): their lines are found in parallel, and
  // appended in component order.
  std::vector<ComponentLines> results(members.size());
  parallelFor(static_cast<int64_t>(members.size()), [&](int64_t first, int64_t last) {
    for (int64_t k = first; k < last; ++k)
    {
      results[k] = TraceComponent(members[k], windows, search);
    }
  });
  for (ComponentLines& result : results)
  {
    const int64_t base = static_cast<int64_t>(B.Corners.size());
    auto global = [&](int64_t corner) { return corner <= -2 ? base - corner - 2 : corner; };
    B.Corners.insert(B.Corners.end(), result.Branches.begin(), result.Branches.end());
    stats.BranchNodes += static_cast<int64_t>(result.Branches.size());
    for (RawLine& line : result.Lines)
    {
      line.First = global(line.First);
      line.Last = global(line.Last);
      B.Lines.push_back(std::move(line));
    }
    stats.UnusedLineWindows += result.Unused;
    stats.DroppedComponents += result.Dropped;
  }
  std::vector<ComponentLines>().swap(results);


  // 5. Box creases.
  AddCreaseLines(B, creases, exterior);
  progress(0.75, "Image cell complex: lines");
  if (aborted())
  {
    return false;
  }

  // Everything below works in physical coordinates.
  ToPhysical(B, p);

  if (p.RefineCorners)
  {
    stats.RefinedCorners = RefineCornerNodes(B, image, p, parallelFor, unit);
  }

  // 6. Merging corner nodes joined by a short line.
  std::vector<int64_t> newIndex(B.Corners.size());
  std::iota(newIndex.begin(), newIndex.end(), int64_t(0));
  std::vector<uint8_t> dropLine(B.Lines.size(), 0);
  if (p.MergeDistance > 0.0)
  {
    MergeCornerNodes(B, p.MergeDistance * unit, newIndex, dropLine, stats);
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
  parallelFor(static_cast<int64_t>(lines.size()), [&](int64_t first, int64_t last) {
    for (int64_t l = first; l < last; ++l)
    {
      ShapeLine(lines[l], chains[l], out.Corners, shape, 0);
    }
  });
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
  if (p.CheckValidity)
  {
    stats.RepairedLines = CheckAndRepair(out, chains, shape, p.ValidityDistance * unit);
  }
  stats.TimeValidity = Seconds(start);
  Summarise(out, unit);
  progress(1.0, "Image cell complex");
  return true;
}
} // namespace

template <typename T>
bool ExtractImageCellComplex(const LabelImageView<T>& image,
  const ImageCellComplexParameters& parameters, ImageCellComplex& out, std::string& error,
  const StageCallbacks& callbacks)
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
    const StageCallbacks&);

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
