// SPDX-License-Identifier: BSD-3-Clause
// Benchmark of LabelGradientFilter on the full meristem (sam-977cells, 428 x 428 x 344 uint16):
// wall time of the corners and of the field (label count + Gaussian + gradient, timed from the
// filter's progress events), total, voxels per second, peak memory against the budget (4 x the
// input + the outputs), and, in the same run, a plain vtkImageGaussianSmooth of the same image
// cast to float (same sigma, same 3-sigma cut) as a yardstick. A second yardstick is the cost of
// writing fresh memory of the outputs' size once (page faults and zeroing by the kernel), which
// any filter producing these outputs pays: on the 2-core virtual machine of the project it costs
// more than the computation itself.
// usage: BenchLabelGradient [--no-yardstick] [image.mha]   (default: sam-977cells.mha)
#include "LabelGradientFilter.h"
#include "LargeBuffer.h"
#include "Measure.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkImageCast.h"
#include "vtkImageData.h"
#include "vtkImageGaussianSmooth.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"


#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace
{
using tissuemesh::bench::CpuSeconds;
using tissuemesh::bench::Now;

struct PhaseClock
{
  LabelGradientFilter* Filter = nullptr;
  double Start = 0.0;
  std::vector<std::pair<std::string, double>> Ends; // phase text, time when it ended
  std::vector<double> CpuEnds;
  std::string Current;
  double CurrentEnd = 0.0;
  double CurrentCpuEnd = 0.0;
};

void OnProgress(vtkObject*, unsigned long, void* client, void*)
{
  auto* clock = static_cast<PhaseClock*>(client);
  const char* text = clock->Filter->GetProgressText();
  const std::string phase = text ? text : "";
  if (phase != clock->Current && !clock->Current.empty())
  {
    clock->Ends.emplace_back(clock->Current, clock->CurrentEnd);
    clock->CpuEnds.push_back(clock->CurrentCpuEnd);
  }
  clock->Current = phase;
  clock->CurrentEnd = Now();
  clock->CurrentCpuEnd = CpuSeconds();
}

struct Run
{
  double Total = 0, Corners = 0, Field = 0, PeakMiB = 0, Cpu = 0;
  vtkIdType NumberOfCorners = 0;
  std::vector<std::pair<std::string, double>> Phases;
  std::vector<double> PhaseCpu;
};

Run RunFilter(vtkImageData* image)
{
  tissuemesh::bench::ResetPeakMemory();
  const double before = tissuemesh::bench::PeakMemoryMiB();
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  PhaseClock clock;
  clock.Filter = filter;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetCallback(OnProgress);
  observer->SetClientData(&clock);
  filter->AddObserver(vtkCommand::ProgressEvent, observer);
  const double cpuStart = CpuSeconds();
  clock.Start = Now();
  filter->Update();
  const double end = Now();
  if (!clock.Current.empty())
  {
    clock.Ends.emplace_back(clock.Current, clock.CurrentEnd);
    clock.CpuEnds.push_back(clock.CurrentCpuEnd);
  }
  Run run;
  run.Total = end - clock.Start;
  run.Cpu = CpuSeconds() - cpuStart;
  double previous = clock.Start, previousCpu = cpuStart;
  for (size_t i = 0; i < clock.Ends.size(); ++i)
  {
    const auto& phase = clock.Ends[i];
    run.PhaseCpu.push_back(clock.CpuEnds[i] - previousCpu);
    previousCpu = clock.CpuEnds[i];
    run.Phases.emplace_back(phase.first, phase.second - previous);
    if (phase.first.rfind("Image corners", 0) == 0)
    {
      run.Corners += phase.second - previous;
    }
    previous = phase.second;
  }
  run.Field = run.Total - run.Corners;
  run.PeakMiB = tissuemesh::bench::PeakMemoryMiB() - before;
  run.NumberOfCorners = filter->GetCornersOutput()->GetNumberOfPoints();
  return run;
}
} // namespace

int main(int argc, char* argv[])
{
  vtkSmartPointer<vtkImageData> image;
  bool yardstick = true;
  std::string file;
  for (int i = 1; i < argc; ++i)
  {
    if (std::string(argv[i]) == "--no-yardstick")
    {
      yardstick = false;
    }
    else
    {
      file = argv[i];
    }
  }
  if (!file.empty())
  {
    vtkNew<vtkMetaImageReader> reader;
    reader->SetFileName(file.c_str());
    reader->Update();
    image = reader->GetOutput();
  }
  else
  {
    image = tissuemesh::bench::ReadSharedImage("sam-977cells.mha");
  }
  if (!image || image->GetNumberOfPoints() == 0 || !image->GetPointData()->GetScalars())
  {
    std::fprintf(stderr, "BenchLabelGradient: no image to run on\n");
    return 1;
  }
  int dims[3];
  image->GetDimensions(dims);
  const double voxels = static_cast<double>(image->GetNumberOfPoints());
  const double inputMiB =
    voxels * image->GetPointData()->GetScalars()->GetDataTypeSize() / (1024.0 * 1024.0);
  const double outputMiB = voxels * 4 * sizeof(float) / (1024.0 * 1024.0);
  std::printf("image: %d x %d x %d = %.0f voxels (%.0f MiB of %s labels)\n", dims[0], dims[1],
    dims[2], voxels, inputMiB, image->GetPointData()->GetScalars()->GetDataTypeAsString());

  vtkSMPTools::SetBackend("STDThread"); // the program's choice; the library keeps the host's
  std::printf("vtkSMPTools backend %s, %d threads\n", vtkSMPTools::GetBackend(),
    vtkSMPTools::GetEstimatedNumberOfThreads());

  // Twice: the first run also pays for faulting in the fresh output pages, as a user would.
  for (int repeat = 0; repeat < 2; ++repeat)
  {
    const Run run = RunFilter(image);
    std::printf("\nLabelGradientFilter (Radius 1.5), run %d:\n", repeat + 1);
    for (size_t i = 0; i < run.Phases.size(); ++i)
    {
      std::printf("  %-40s %7.3f s wall %7.3f s cpu\n", run.Phases[i].first.c_str(),
        run.Phases[i].second, run.PhaseCpu[i]);
    }
    std::printf("  corners: %.3f s (%lld corners)\n  field:   %.3f s\n  total:   %.3f s  "
                "(%.1f M voxels/s; %.3f s of cpu: cpu / wall = %.2f with %d threads)\n",
      run.Corners, static_cast<long long>(run.NumberOfCorners), run.Field, run.Total,
      voxels / run.Total / 1e6, run.Cpu, run.Cpu / run.Total,
      vtkSMPTools::GetEstimatedNumberOfThreads());
    std::printf("  peak memory during the filter: %.0f MiB (budget 4 x input + outputs = %.0f + "
                "%.0f = %.0f MiB)\n",
      run.PeakMiB, 4 * inputMiB, outputMiB, 4 * inputMiB + outputMiB);
    if (repeat == 1 && yardstick)
    {
      // Yardstick: ParaView's own (unoptimised) VTK Gaussian on the same image, as float.
      double t0 = Now();
      vtkNew<vtkImageCast> cast;
      cast->SetInputData(image);
      cast->SetOutputScalarTypeToFloat();
      cast->Update();
      const double castTime = Now() - t0;
      vtkNew<vtkImageGaussianSmooth> smooth;
      smooth->SetInputConnection(cast->GetOutputPort());
      smooth->SetDimensionality(3);
      smooth->SetStandardDeviations(1.5, 1.5, 1.5);
      smooth->SetRadiusFactors(3.0, 3.0, 3.0);
      t0 = Now();
      smooth->Update();
      const double smoothTime = Now() - t0;
      std::printf("\nyardstick vtkImageGaussianSmooth (sigma 1.5, cut at 3 sigma, float): %.3f s "
                  "(cast to float %.3f s, not counted)\n",
        smoothTime, castTime);
      std::printf("ratio LabelGradientFilter total / vtkImageGaussianSmooth: %.2f\n",
        run.Total / smoothTime);
    }
  }
  {
    // After a pause: on virtual machines that hand freed memory back to the host (free page
    // reporting, about 2 s), memory is cold again, as the filter's outputs were.
    std::this_thread::sleep_for(std::chrono::seconds(4));
    const size_t bytes = static_cast<size_t>(voxels) * 4 * sizeof(float);
    const double t0 = Now(), c0 = CpuSeconds();
    tissuemesh::LargeArray<char> fresh = tissuemesh::MakeLargeArray<char>(bytes);
    if (fresh)
    {
      vtkSMPTools::For(0, static_cast<vtkIdType>(bytes >> 20), [&](vtkIdType b, vtkIdType e) {
        std::memset(fresh.get() + (b << 20), 1, static_cast<size_t>(e - b) << 20);
      });
      std::printf("\nyardstick: first write of %.0f MiB of fresh memory (the outputs' size), %d "
                  "threads: %.3f s wall, %.3f s cpu\n",
        bytes / 1048576.0, vtkSMPTools::GetEstimatedNumberOfThreads(), Now() - t0, CpuSeconds() - c0);
    }
  }
  return 0;
}
