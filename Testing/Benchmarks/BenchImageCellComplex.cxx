// SPDX-License-Identifier: BSD-3-Clause
// Benchmark of ExtractImageCellComplex (the image's corners and junction lines) on the real
// meristems: wall time of each phase on the threads of ThreadedFor (vtkSMPTools' count, 2 on the
// project's machine), against a yardstick measured in the same run (one plain pass counting the
// exterior voxels, a lower bound of any scan), and what comes out: corners, lines, vertices per
// line, deviation from the staircase, shortest lines and corner distances, violations, for a few
// settings of the simplification tolerance and of the corner merge distance.
// usage: BenchImageCellComplex [image.mha ...]   (default: sam-crop-114cells.mha sam-977cells.mha)
#include "CornerRefinement.h"
#include "CornerWindows.h"
#include "ImageCellComplex.h"
#include "Measure.h"
#include "SyntheticTissue.h"
#include "ThreadedFor.h"

#include "vtkImageData.h"

#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace
{
using tissuemesh::bench::CpuSeconds;
using tissuemesh::bench::Now;

struct Setting
{
  const char* Name;
  int HalfWidth;
  int Passes;
  double Tolerance;
  double Merge;
};

void Report(const char* name, const tissuemesh::ImageCellComplex& c, double seconds)
{
  const auto& s = c.Statistics;
  int64_t junctions = 0, creases = 0, closed = 0, onBox = 0, vertices = 0;
  std::vector<double> lengths, ends;
  for (const auto& line : c.Lines)
  {
    if (line.Kind == tissuemesh::ComplexLineKind::BoxCrease)
    {
      ++creases;
      continue;
    }
    ++junctions;
    closed += line.Closed;
    onBox += line.OnImageBox;
    vertices += static_cast<int64_t>(line.Points.size());
    lengths.push_back(line.Length);
    if (!line.Closed)
    {
      const auto& a = c.Corners[line.First].Position;
      const auto& b = c.Corners[line.Last].Position;
      ends.push_back(std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
        (a[2] - b[2]) * (a[2] - b[2])));
    }
  }
  std::sort(lengths.begin(), lengths.end());
  auto below = [](const std::vector<double>& v, double x) {
    return static_cast<long>(std::lower_bound(v.begin(), v.end(), x) - v.begin());
  };
  std::sort(ends.begin(), ends.end());
  std::printf("  %-22s %7.3f s | corners %5zu, lines %5ld (%ld closed, %ld on box), creases %ld | "
              "vertices/line %.2f (windows/line %.1f) | deviation mean %.2f max %.2f | "
              "violations %zu\n",
    name, seconds, c.Corners.size(), static_cast<long>(junctions), static_cast<long>(closed),
    static_cast<long>(onBox), static_cast<long>(creases), s.MeanVerticesPerLine,
    junctions ? static_cast<double>(s.ComplexWindows) / junctions : 0.0, s.MeanDeviation,
    s.MaximumDeviation, c.Violations.size());
  std::printf("  %-22s corner distance along a line: min %.2f, < 1: %ld, < 1.5: %ld, < 2: %ld, "
              "< 3: %ld | line length min %.2f, median %.2f | unused windows %ld, dropped sets "
              "%ld, branch nodes %ld, merged corners %ld, repaired lines %ld | mixed windows %ld, "
              "complex %ld | scan %.3f graph %.3f geometry %.3f validity %.3f s\n",
    "", s.ShortestCornerDistance, below(ends, 1.0), below(ends, 1.5), below(ends, 2.0),
    below(ends, 3.0), s.ShortestLine, lengths.empty() ? 0.0 : lengths[lengths.size() / 2],
    static_cast<long>(s.UnusedLineWindows), static_cast<long>(s.DroppedComponents),
    static_cast<long>(s.BranchNodes), static_cast<long>(s.MergedCorners),
    static_cast<long>(s.RepairedLines), static_cast<long>(s.MixedWindows),
    static_cast<long>(s.ComplexWindows), s.TimeScan, s.TimeGraph,
    s.TimeGeometry, s.TimeValidity);
}

// Distance from p to segment [a, b].
double SegmentDistance(const std::array<double, 3>& p, const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  double ab[3], ap[3], len2 = 0.0, t = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    ab[k] = b[k] - a[k];
    ap[k] = p[k] - a[k];
    len2 += ab[k] * ab[k];
    t += ab[k] * ap[k];
  }
  t = len2 > 0.0 ? std::min(1.0, std::max(0.0, t / len2)) : 0.0;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    const double e = ap[k] - t * ab[k];
    d2 += e * e;
  }
  return std::sqrt(d2);
}

// On a synthetic tissue (Voronoi cells in a dome), the junction lines between two interior
// corners are exactly the straight Voronoi edges between them: how far each setting's lines lie
// from the truth, sampled every 0.25 voxel along them.
void BenchAccuracy()
{
  tissuemesh::SyntheticTissue tissue;
  tissuemesh::SyntheticTissueParameters parameters;
  parameters.NumberOfCells = 300;
  std::string error;
  if (!tissue.Generate(parameters, error))
  {
    std::printf("synthetic tissue: %s\n", error.c_str());
    return;
  }
  // Exact interior corners by label triple: the Voronoi edge of a triple joins its two corners.
  std::map<std::array<int64_t, 3>, std::vector<std::array<double, 3>>> truth;
  for (const auto& corner : tissue.Corners)
  {
    if (corner.OnSurface || corner.Labels[0] == 1)
    {
      continue;
    }
    const auto& l = corner.Labels;
    for (int skip = 0; skip < 4; ++skip)
    {
      std::array<int64_t, 3> t;
      int k = 0;
      for (int i = 0; i < 4; ++i)
      {
        if (i != skip)
        {
          t[k++] = l[i];
        }
      }
      truth[t].push_back(corner.Position);
    }
  }
  const auto& d = tissue.Dimensions;
  const tissuemesh::LabelImageView<unsigned short> view{ tissue.Image.data(), { d[0], d[1], d[2] }, 1 };
  std::printf("synthetic tissue: %zu cells, %d x %d x %d voxels; distance of the lines between two "
              "interior corners from the exact Voronoi edge (voxels)\n",
    tissue.Cells.size(), d[0], d[1], d[2]);
  const Setting settings[] = {
    { "staircase (raw)", 0, 0, 0.0, 0.0 },
    { "simplify 0.5 only", 0, 0, 0.5, 0.0 },
    { "straight chord", 0, 0, 10.0, 0.0 },
    { "smooth 1x2, tol 0.5", 1, 2, 0.5, 0.0 },
    { "smooth 2x2 (default)", 2, 2, 0.5, 0.0 },
    { "smooth 2x2, tol 0.3", 2, 2, 0.3, 0.0 },
    { "smooth 2x2, tol 1.0", 2, 2, 1.0, 0.0 },
    { "smooth 3x3, tol 0.5", 3, 3, 0.5, 0.0 },
    { "smooth 4x4, tol 0.5", 4, 4, 0.5, 0.0 },
  };
  std::map<std::array<int64_t, 4>, std::array<double, 3>> exactCorners;
  for (const auto& corner : tissue.Corners)
  {
    exactCorners[corner.Labels] = corner.Position;
  }
  {
    // For comparison: the image corners of LabelGradientFilter port 1 (window means per label
    // tuple, then walls fitted by CornerRefinement).
    tissuemesh::gradient::CornerResult corners = tissuemesh::gradient::FindImageCorners(view);
    double plain = 0.0, refined = 0.0;
    long matched = 0;
    std::vector<tissuemesh::gradient::Corner> moved = corners.Corners;
    tissuemesh::gradient::RefineCorners(view, moved, 0, moved.size());
    for (size_t k = 0; k < corners.Corners.size(); ++k)
    {
      auto it = exactCorners.find(corners.Corners[k].Labels);
      if (it == exactCorners.end() || it->second[0] < 0)
      {
        continue;
      }
      plain += SegmentDistance(corners.Corners[k].Index, it->second, it->second);
      refined += SegmentDistance(moved[k].Index, it->second, it->second);
      ++matched;
    }
    std::printf("  port 1 corners (CornerWindows): %ld matched, %.3f from the exact ones; with "
                "CornerRefinement %.3f\n",
      matched, matched ? plain / matched : 0.0, matched ? refined / matched : 0.0);
  }
  for (int refine = 0; refine < 2; ++refine)
  {
    for (const Setting& setting : settings)
    {
      if (refine && &setting != &settings[4])
      {
        continue;
      }
    tissuemesh::ImageCellComplexParameters p;
    p.SmoothingHalfWidth = setting.HalfWidth;
    p.SmoothingPasses = setting.Passes;
    p.SimplificationTolerance = setting.Tolerance;
    p.RefineCorners = refine == 1;
    tissuemesh::ImageCellComplex complex;
    if (!tissuemesh::ExtractImageCellComplex(view, p, complex, error))
    {
      std::printf("  %s: %s\n", setting.Name, error.c_str());
      continue;
    }
    double sum = 0.0, worst = 0.0, inner = 0.0;
    long samples = 0, innerSamples = 0, lines = 0, vertices = 0;
    for (const auto& line : complex.Lines)
    {
      auto it = truth.find(line.Labels);
      if (line.Kind != tissuemesh::ComplexLineKind::Junction || line.Closed || it == truth.end() ||
        it->second.size() != 2)
      {
        continue;
      }
      ++lines;
      vertices += static_cast<long>(line.Points.size());
      const double length = line.Length;
      double along = 0.0;
      for (size_t k = 0; k + 1 < line.Points.size(); ++k)
      {
        const auto& a = line.Points[k];
        const auto& b = line.Points[k + 1];
        const double piece = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
        const int n = std::max(1, static_cast<int>(piece / 0.25));
        for (int i = 0; i < n; ++i)
        {
          const double t = static_cast<double>(i) / n;
          const std::array<double, 3> q{ a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]) };
          const double e = SegmentDistance(q, it->second[0], it->second[1]);
          sum += e;
          worst = std::max(worst, e);
          ++samples;
          // Away from the end corners (more than 2 voxels), where the corner's own error ends.
          const double s = along + t * piece;
          if (s > 2.0 && s < length - 2.0)
          {
            inner += e;
            ++innerSamples;
          }
        }
        along += piece;
      }
    }
    // Interior corner nodes of exactly 4 labels against the exact corner of those labels.
    double cornerSum = 0.0;
    long cornersMatched = 0;
    for (const auto& corner : complex.Corners)
    {
      if (corner.Labels.size() != 4 || corner.OnImageBox)
      {
        continue;
      }
      auto it = exactCorners.find({ corner.Labels[0], corner.Labels[1], corner.Labels[2], corner.Labels[3] });
      if (it != exactCorners.end())
      {
        cornerSum += SegmentDistance(corner.Position, it->second, it->second);
        ++cornersMatched;
      }
    }
    std::printf("  %-22s %s %ld lines, %.2f vertices/line | distance mean %.3f (away from the ends "
                "%.3f), max %.2f | violations %zu, repaired %ld | %ld corners, %.3f from the exact "
                "ones\n",
      setting.Name, refine ? "refined corners" : "mean corners   ", lines,
      lines ? static_cast<double>(vertices) / lines : 0.0, samples ? sum / samples : 0.0,
      innerSamples ? inner / innerSamples : 0.0, worst, complex.Violations.size(),
      static_cast<long>(complex.Statistics.RepairedLines), cornersMatched,
      cornersMatched ? cornerSum / cornersMatched : 0.0);
    }
  }
}

void Bench(const std::string& file)
{
  vtkSmartPointer<vtkImageData> image = tissuemesh::bench::ReadSharedImage(file);
  if (!image)
  {
    return;
  }
  auto* array = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  if (!array)
  {
    std::printf("%s: not a uint16 image, skipped\n", file.c_str());
    return;
  }
  int dims[3];
  image->GetDimensions(dims);
  const tissuemesh::LabelImageView<unsigned short> view{ array->GetPointer(0), { dims[0], dims[1], dims[2] }, 1 };
  tissuemesh::StageCallbacks callbacks;
  callbacks.For = tissuemesh::ThreadedFor();
  std::printf("%s: %d x %d x %d voxels, %d threads\n", file.c_str(), dims[0], dims[1], dims[2],
    vtkSMPTools::GetEstimatedNumberOfThreads());

  // Yardstick: one pass over every voxel.
  const int64_t n = int64_t(dims[0]) * dims[1] * dims[2];
  double t0 = Now();
  long exterior = 0;
  const unsigned short* v = array->GetPointer(0);
  for (int64_t i = 0; i < n; ++i)
  {
    exterior += v[i] == 1;
  }
  const double yardstick = Now() - t0;
  std::printf("  yardstick: one sequential pass over the voxels %.3f s (%ld exterior voxels)\n",
    yardstick, exterior);

  const Setting settings[] = {
    { "staircase (raw)", 0, 0, 0.0, 0.0 },
    { "simplify 0.5 only", 0, 0, 0.5, 0.0 },
    { "smooth 2x2 (default)", 2, 2, 0.5, 0.0 },
    { "smooth 2x2, tol 0.3", 2, 2, 0.3, 0.0 },
    { "smooth 2x2, tol 1.0", 2, 2, 1.0, 0.0 },
    { "smooth 3x3, tol 0.5", 3, 3, 0.5, 0.0 },
    { "default, merge 1.5", 2, 2, 0.5, 1.5 },
    { "default, merge 2.0", 2, 2, 0.5, 2.0 },
    { "default, merge 3.0", 2, 2, 0.5, 3.0 },
  };
  for (const Setting& setting : settings)
  {
    tissuemesh::ImageCellComplexParameters p;
    image->GetSpacing(p.Spacing.data());
    image->GetOrigin(p.Origin.data());
    p.SmoothingHalfWidth = setting.HalfWidth;
    p.SmoothingPasses = setting.Passes;
    p.SimplificationTolerance = setting.Tolerance;
    p.MergeDistance = setting.Merge;
    tissuemesh::ImageCellComplex complex;
    std::string error;
    t0 = Now();
    const bool ok = tissuemesh::ExtractImageCellComplex(view, p, complex, error, callbacks);
    const double seconds = Now() - t0;
    if (!ok)
    {
      std::printf("  %s: %s\n", setting.Name, error.c_str());
      continue;
    }
    Report(setting.Name, complex, seconds);
    if (&setting == &settings[2])
    {
      // The default again, 5 times: the machine is shared, so the least and the median count.
      std::vector<double> times{ seconds }, scans{ complex.Statistics.TimeScan }, cpu;
      for (int repeat = 0; repeat < 4; ++repeat)
      {
        tissuemesh::ImageCellComplex again;
        t0 = Now();
        const double c0 = CpuSeconds();
        tissuemesh::ExtractImageCellComplex(view, p, again, error, callbacks);
        times.push_back(Now() - t0);
        cpu.push_back(CpuSeconds() - c0);
        scans.push_back(again.Statistics.TimeScan);
      }
      std::sort(cpu.begin(), cpu.end());
      std::sort(times.begin(), times.end());
      std::sort(scans.begin(), scans.end());
      std::printf("  default, 5 runs: least %.3f s, median %.3f s (scan least %.3f s); median "
                  "%.1f x the yardstick; CPU time of a run (all threads) least %.3f s, median %.3f s\n",
        times[0], times[2], scans[0], times[2] / yardstick, cpu[0], cpu[cpu.size() / 2]);
      for (size_t k = 0; k < complex.Violations.size() && k < 8; ++k)
      {
        const auto& v = complex.Violations[k];
        const auto& a = complex.Lines[v.LineA];
        const auto& b = complex.Lines[v.LineB];
        std::printf("    violation: line %ld (%ld %ld %ld, corners %ld-%ld, %zu points) and line %ld "
                    "(%ld %ld %ld, corners %ld-%ld, %zu points), %.3f voxel at %.1f %.1f %.1f\n",
          (long)v.LineA, (long)a.Labels[0], (long)a.Labels[1], (long)a.Labels[2], (long)a.First,
          (long)a.Last, a.Points.size(), (long)v.LineB, (long)b.Labels[0], (long)b.Labels[1],
          (long)b.Labels[2], (long)b.First, (long)b.Last, b.Points.size(), v.Distance, v.Where[0],
          v.Where[1], v.Where[2]);
      }
    }
  }
}
} // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    files.push_back(argv[i]);
  }
  BenchAccuracy();
  if (files.empty())
  {
    files = { "sam-crop-114cells.mha", "sam-977cells.mha" };
  }
  for (const std::string& f : files)
  {
    Bench(f);
  }
  return 0;
}
