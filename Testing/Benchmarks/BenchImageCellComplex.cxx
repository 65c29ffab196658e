// SPDX-License-Identifier: BSD-3-Clause
// Benchmark of ExtractImageCellComplex (the image's corners and junction lines) on the real
// meristems: wall time of each phase on the threads of ThreadedFor (vtkSMPTools' count, 2 on the
// project's machine), against a yardstick measured in the same run (one plain pass counting the
// exterior voxels, a lower bound of any scan), and what comes out: corners, lines, vertices per
// line, deviation from the staircase, shortest lines and corner distances, violations, for a few
// settings of the simplification tolerance and of the corner merge distance.
// usage: BenchImageCellComplex [image.mha ...]   (default: sam-crop-114cells.mha sam-977cells.mha)
#include "ImageCellComplex.h"
#include "Measure.h"
#include "ThreadedFor.h"

#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace
{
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
  tissuemesh::ImageCellComplexCallbacks callbacks;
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
      std::printf("  default: %.1f x the yardstick\n", seconds / yardstick);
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
