// SPDX-License-Identifier: BSD-3-Clause
// Tests of SyntheticTissueSource: the label image, its exact ground truth, and its failures.
#include "SyntheticTissue.h"
#include "SyntheticTissueSource.h"
#include "TissueMeshTesting.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <vector>

namespace
{
constexpr double Pi = 3.14159265358979323846;

// Counts the errors and warnings an algorithm reports, instead of printing them.
class Observer : public vtkCommand
{
public:
  static Observer* New() { return new Observer; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings) += 1;
    if (this->Last.empty() && data)
    {
      this->Last = static_cast<const char*>(data);
    }
  }
  int Errors = 0;
  int Warnings = 0;
  std::string Last;
};

struct Result
{
  vtkSmartPointer<vtkImageData> Image;
  vtkSmartPointer<vtkPolyData> Corners;
  vtkSmartPointer<vtkTable> Cells;
  int Errors = 0;
  int Warnings = 0;
  std::string Message;
  bool Ok = false;
};

Result Make(int cells, double size = 14.0, int layers = 3, std::array<double, 3> spacing = { 1, 1, 1 },
  int seed = 1)
{
  vtkNew<SyntheticTissueSource> source;
  vtkNew<Observer> observer;
  source->AddObserver(vtkCommand::ErrorEvent, observer);
  source->AddObserver(vtkCommand::WarningEvent, observer);
  source->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
  source->SetNumberOfCells(cells);
  source->SetCellSize(size);
  source->SetNumberOfLayers(layers);
  source->SetSpacing(spacing.data());
  source->SetRandomSeed(seed);
  Result r;
  r.Ok = source->GetExecutive()->Update() != 0;
  r.Image = source->GetImageOutput();
  r.Corners = source->GetCornersOutput();
  r.Cells = source->GetCellsOutput();
  r.Errors = observer->Errors;
  r.Warnings = observer->Warnings;
  r.Message = observer->Last;
  return r;
}

const uint16_t* Labels(vtkImageData* image)
{
  auto* a = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  return a ? a->GetPointer(0) : nullptr;
}

double Field(vtkFieldData* fd, const char* name, int c = 0)
{
  vtkDataArray* a = fd->GetArray(name);
  return a ? a->GetComponent(0, c) : std::nan("");
}

// The test's own reference tissue, made once.
const Result& Reference()
{
  static Result r = Make(100);
  return r;
}
} // namespace

TEST(SyntheticTissueSource, OutputsAndCellsPresent)
{
  const Result& r = Reference();
  ASSERT_TRUE(r.Ok) << r.Message;
  EXPECT_EQ(r.Errors, 0);
  vtkImageData* image = r.Image;
  int dims[3];
  image->GetDimensions(dims);
  double origin[3];
  image->GetOrigin(origin);
  EXPECT_EQ(origin[0], 0.0);
  EXPECT_EQ(origin[1], 0.0);
  EXPECT_EQ(origin[2], 0.0);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  ASSERT_NE(scalars, nullptr);
  EXPECT_STREQ(scalars->GetName(), "ImageScalars");
  EXPECT_EQ(scalars->GetDataType(), VTK_UNSIGNED_SHORT);
  std::cout << "image " << dims[0] << " x " << dims[1] << " x " << dims[2] << " voxels, "
            << r.Corners->GetNumberOfPoints() << " corners; repair rounds "
            << Field(r.Corners->GetFieldData(), "RepairRounds") << ", remaining degeneracies "
            << Field(r.Corners->GetFieldData(), "RemainingDegeneracies") << ", closest seeds "
            << Field(r.Corners->GetFieldData(), "MinimumSeedDistance") << std::endl;

  // Labels: exactly 1 and 2..101, every cell non-empty, counts as in the table.
  const uint16_t* l = Labels(image);
  const vtkIdType nv = image->GetNumberOfPoints();
  std::vector<int64_t> count(65536, 0);
  for (vtkIdType i = 0; i < nv; ++i)
  {
    ++count[l[i]];
  }
  EXPECT_EQ(count[0], 0);
  EXPECT_GT(count[1], 0);
  for (int v = 2; v < 65536; ++v)
  {
    if (v <= 101)
    {
      EXPECT_GT(count[v], 0) << "cell " << v << " is empty";
    }
    else
    {
      ASSERT_EQ(count[v], 0) << "unexpected label " << v;
    }
  }
  // The exterior surrounds the dome: the image border is all exterior.
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        if (x == 0 || y == 0 || z == 0 || x == dims[0] - 1 || y == dims[1] - 1 || z == dims[2] - 1)
        {
          ASSERT_EQ(l[(size_t(z) * dims[1] + y) * dims[0] + x], 1);
        }
      }
  vtkTable* t = r.Cells;
  ASSERT_EQ(t->GetNumberOfRows(), 100);
  for (const char* name : { "Label", "VoxelCount", "VoxelVolume", "ExactVolume", "Seed", "Layer", "OnSurface" })
  {
    EXPECT_NE(t->GetColumnByName(name), nullptr) << name;
  }
  auto* label = vtkTypeInt64Array::SafeDownCast(t->GetColumnByName("Label"));
  ASSERT_NE(label, nullptr);
  vtkDataArray* voxels = vtkDataArray::SafeDownCast(t->GetColumnByName("VoxelCount"));
  for (vtkIdType i = 0; i < 100; ++i)
  {
    EXPECT_EQ(label->GetValue(i), i + 2);
    EXPECT_EQ(int64_t(voxels->GetTuple1(i)), count[i + 2]);
  }
  auto* cl = vtkTypeInt64Array::SafeDownCast(r.Corners->GetPointData()->GetArray("CornerLabels"));
  ASSERT_NE(cl, nullptr);
  EXPECT_EQ(cl->GetNumberOfComponents(), 4);
  EXPECT_EQ(r.Corners->GetNumberOfVerts(), r.Corners->GetNumberOfPoints());
}

TEST(SyntheticTissueSource, InformationBeforeData)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetSpacing(0.5, 0.5, 1.0);
  source->UpdateInformation();
  vtkInformation* info = source->GetOutputInformation(0);
  int extent[6];
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
  double spacing[3];
  info->Get(vtkDataObject::SPACING(), spacing);
  EXPECT_EQ(spacing[0], 0.5);
  EXPECT_EQ(spacing[2], 1.0);
  EXPECT_EQ(source->GetImageOutput()->GetNumberOfPoints(), 0); // nothing generated yet
  source->Update();
  int dims[3];
  source->GetImageOutput()->GetDimensions(dims);
  EXPECT_EQ(extent[1], dims[0] - 1);
  EXPECT_EQ(extent[3], dims[1] - 1);
  EXPECT_EQ(extent[5], dims[2] - 1);
}

TEST(SyntheticTissueSource, Deterministic)
{
  const Result& a = Reference();
  const Result b = Make(100);
  const Result c = Make(100, 14.0, 3, { 1, 1, 1 }, 2);
  ASSERT_TRUE(a.Ok && b.Ok && c.Ok);
  const vtkIdType n = a.Image->GetNumberOfPoints();
  ASSERT_EQ(n, b.Image->GetNumberOfPoints());
  EXPECT_EQ(std::memcmp(Labels(a.Image), Labels(b.Image), n * sizeof(uint16_t)), 0);
  ASSERT_EQ(a.Corners->GetNumberOfPoints(), b.Corners->GetNumberOfPoints());
  for (vtkIdType i = 0; i < a.Corners->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3];
    a.Corners->GetPoint(i, p);
    b.Corners->GetPoint(i, q);
    ASSERT_TRUE(p[0] == q[0] && p[1] == q[1] && p[2] == q[2]);
  }
  auto* ea = vtkDataArray::SafeDownCast(a.Cells->GetColumnByName("ExactVolume"));
  auto* eb = vtkDataArray::SafeDownCast(b.Cells->GetColumnByName("ExactVolume"));
  for (vtkIdType i = 0; i < 100; ++i)
  {
    ASSERT_EQ(ea->GetTuple1(i), eb->GetTuple1(i));
  }
  // Another seed: another tissue.
  bool differs = c.Image->GetNumberOfPoints() != n;
  if (!differs)
  {
    differs = std::memcmp(Labels(a.Image), Labels(c.Image), n * sizeof(uint16_t)) != 0;
  }
  EXPECT_TRUE(differs);
}

TEST(SyntheticTissueSource, ThreadsGiveTheSameImage)
{
  Result one, two;
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 1, "STDThread", false }, [&]() { one = Make(150, 12.0); });
  vtkSMPTools::LocalScope(vtkSMPTools::Config{ 2, "STDThread", false }, [&]() { two = Make(150, 12.0); });
  ASSERT_TRUE(one.Ok && two.Ok);
  const vtkIdType n = one.Image->GetNumberOfPoints();
  ASSERT_EQ(n, two.Image->GetNumberOfPoints());
  EXPECT_EQ(std::memcmp(Labels(one.Image), Labels(two.Image), n * sizeof(uint16_t)), 0);
  EXPECT_EQ(one.Corners->GetNumberOfPoints(), two.Corners->GetNumberOfPoints());
}

// Each cell is the Voronoi cell of its seed within the dome: brute-force nearest seeds.
TEST(SyntheticTissueSource, VoxelsTakeTheirNearestSeed)
{
  const Result& r = Reference();
  ASSERT_TRUE(r.Ok);
  int dims[3];
  r.Image->GetDimensions(dims);
  const double* c = vtkDoubleArray::SafeDownCast(r.Image->GetFieldData()->GetArray("DomeCenter"))->GetPointer(0);
  const double R = Field(r.Image->GetFieldData(), "DomeRadius");
  vtkDataArray* seeds = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("Seed"));
  const uint16_t* l = Labels(r.Image);
  int checked = 0;
  for (vtkIdType i = 0; i < r.Image->GetNumberOfPoints(); i += 7)
  {
    double p[3];
    r.Image->GetPoint(i, p);
    const double d2c = (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]);
    int expected = 1;
    if (p[2] >= c[2] && d2c <= R * R)
    {
      double best = 1e300;
      for (vtkIdType s = 0; s < seeds->GetNumberOfTuples(); ++s)
      {
        double q[3];
        seeds->GetTuple(s, q);
        const double d = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
        if (d < best)
        {
          best = d;
          expected = int(s) + 2;
        }
      }
      ++checked;
    }
    ASSERT_EQ(int(l[i]), expected) << "voxel " << i;
  }
  EXPECT_GT(checked, 1000);
}

// Convex in the voxel sense: along every line of the 13 lattice directions a cell's voxels form
// one run; and each cell is one 6-connected component.
TEST(SyntheticTissueSource, CellsAreConvexAndConnected)
{
  const Result& r = Reference();
  ASSERT_TRUE(r.Ok);
  int dims[3];
  r.Image->GetDimensions(dims);
  const uint16_t* l = Labels(r.Image);
  auto at = [&](int x, int y, int z) { return l[(size_t(z) * dims[1] + y) * dims[0] + x]; };
  auto inside = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < dims[0] && y < dims[1] && z < dims[2];
  };
  int violations = 0;
  std::vector<int> closedOn(65536, -1);
  int line = 0;
  for (int dz = 0; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
      {
        // One direction of each opposite pair.
        if (!(dz > 0 || (dz == 0 && dy > 0) || (dz == 0 && dy == 0 && dx > 0)))
        {
          continue;
        }
        for (int z = 0; z < dims[2]; ++z)
          for (int y = 0; y < dims[1]; ++y)
            for (int x = 0; x < dims[0]; ++x)
            {
              if (inside(x - dx, y - dy, z - dz))
              {
                continue; // not the start of a line
              }
              ++line;
              int previous = -1;
              for (int px = x, py = y, pz = z; inside(px, py, pz); px += dx, py += dy, pz += dz)
              {
                const int v = at(px, py, pz);
                if (v != previous)
                {
                  if (v >= 2 && closedOn[v] == line)
                  {
                    ++violations;
                  }
                  if (previous >= 2)
                  {
                    closedOn[previous] = line;
                  }
                  previous = v;
                }
              }
            }
      }
  EXPECT_EQ(violations, 0) << "cells not convex along lattice lines";

  std::vector<char> seen(size_t(r.Image->GetNumberOfPoints()), 0);
  std::vector<int> components(65536, 0);
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        const size_t i = (size_t(z) * dims[1] + y) * dims[0] + x;
        const int v = l[i];
        if (v < 2 || seen[i])
        {
          continue;
        }
        ++components[v];
        std::vector<std::array<int, 3>> stack{ { { x, y, z } } };
        seen[i] = 1;
        while (!stack.empty())
        {
          const auto p = stack.back();
          stack.pop_back();
          const int n6[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
          for (const auto& d : n6)
          {
            const int q[3] = { p[0] + d[0], p[1] + d[1], p[2] + d[2] };
            if (!inside(q[0], q[1], q[2]))
            {
              continue;
            }
            const size_t j = (size_t(q[2]) * dims[1] + q[1]) * dims[0] + q[0];
            if (!seen[j] && l[j] == v)
            {
              seen[j] = 1;
              stack.push_back({ { q[0], q[1], q[2] } });
            }
          }
        }
      }
  for (int v = 2; v <= 101; ++v)
  {
    EXPECT_EQ(components[v], 1) << "cell " << v << " has " << components[v] << " 6-connected parts";
  }
}

TEST(SyntheticTissueSource, Layers)
{
  const Result& r = Reference();
  ASSERT_TRUE(r.Ok);
  vtkDataArray* layer = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("Layer"));
  vtkDataArray* surface = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("OnSurface"));
  int perLayer[4] = { 0, 0, 0, 0 }, inner = 0;
  for (vtkIdType i = 0; i < 100; ++i)
  {
    const int k = int(layer->GetTuple1(i));
    ASSERT_TRUE(k >= 1 && k <= 3);
    ++perLayer[k];
    if (k == 1)
    {
      EXPECT_EQ(surface->GetTuple1(i), 1.0) << "L1 cell " << i + 2 << " does not touch the exterior";
    }
    inner += surface->GetTuple1(i) == 0.0 ? 1 : 0;
  }
  std::cout << "layers: " << perLayer[1] << " " << perLayer[2] << " " << perLayer[3] << ", "
            << inner << " cells not touching the exterior" << std::endl;
  EXPECT_GT(perLayer[1], perLayer[2]);
  EXPECT_GT(perLayer[2], 0);
  EXPECT_GT(perLayer[3], 0);
  EXPECT_GT(inner, 5);
}

// Exact volumes sum to the dome; voxel volumes agree with them within the voxelisation error.
void CheckVolumes(const Result& r, double d)
{
  ASSERT_TRUE(r.Ok);
  const double R = Field(r.Image->GetFieldData(), "DomeRadius");
  vtkDataArray* exact = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("ExactVolume"));
  vtkDataArray* voxel = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("VoxelVolume"));
  const vtkIdType n = r.Cells->GetNumberOfRows();
  double se = 0.0, sv = 0.0, worst = 0.0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double e = exact->GetTuple1(i), v = voxel->GetTuple1(i);
    EXPECT_GT(e, 0.0);
    se += e;
    sv += v;
    worst = std::max(worst, std::fabs(v - e) / e);
  }
  const double dome = 2.0 / 3.0 * Pi * R * R * R;
  std::cout << "dome " << dome << ", sum exact " << se << ", sum voxel " << sv
            << ", worst cell voxel/exact error " << worst << std::endl;
  EXPECT_NEAR(se / dome, 1.0, 1e-6);
  EXPECT_NEAR(sv / dome, 1.0, 0.02);
  EXPECT_NEAR(dome / n, Pi / 6.0 * d * d * d, 1e-6 * dome / n);
  EXPECT_LT(worst, 0.2);
}

TEST(SyntheticTissueSource, Volumes)
{
  CheckVolumes(Reference(), 14.0);
}

TEST(SyntheticTissueSource, AnisotropicSpacing)
{
  // CellSize is in voxels of the smallest spacing: 14 x 0.5 physical.
  const Result r = Make(80, 14.0, 3, { 0.5, 0.5, 1.25 });
  ASSERT_TRUE(r.Ok) << r.Message;
  double s[3];
  r.Image->GetSpacing(s);
  EXPECT_EQ(s[0], 0.5);
  EXPECT_EQ(s[2], 1.25);
  int dims[3];
  r.Image->GetDimensions(dims);
  const double R = Field(r.Image->GetFieldData(), "DomeRadius");
  // The grid covers the dome with its margin in physical units.
  EXPECT_GT((dims[0] - 1) * s[0], 2 * R);
  EXPECT_GT((dims[2] - 1) * s[2], R);
  EXPECT_LT((dims[2] - 1) * s[2], 1.5 * R);
  CheckVolumes(r, 7.0);
}

// Each ground-truth corner is a Voronoi vertex of the seeds (or an edge crossing the dome surface),
// and its cells all meet in the image around it.
TEST(SyntheticTissueSource, CornersAreExactAndInTheImage)
{
  const Result& r = Reference();
  ASSERT_TRUE(r.Ok);
  vtkPolyData* corners = r.Corners;
  auto* labels = vtkTypeInt64Array::SafeDownCast(corners->GetPointData()->GetArray("CornerLabels"));
  vtkDataArray* onSurface = corners->GetPointData()->GetArray("OnSurface");
  ASSERT_TRUE(labels && onSurface);
  const double* c = vtkDoubleArray::SafeDownCast(r.Image->GetFieldData()->GetArray("DomeCenter"))->GetPointer(0);
  const double R = Field(r.Image->GetFieldData(), "DomeRadius");
  vtkDataArray* seeds = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("Seed"));
  int dims[3];
  r.Image->GetDimensions(dims);
  const uint16_t* l = Labels(r.Image);
  const vtkIdType n = corners->GetNumberOfPoints();
  EXPECT_GT(n, 300); // about 7 corners per cell
  int surface = 0;
  std::set<std::array<int64_t, 4>> tuples;
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3];
    corners->GetPoint(i, p);
    std::array<int64_t, 4> t;
    for (int k = 0; k < 4; ++k)
    {
      t[k] = labels->GetTypedComponent(i, k);
    }
    ASSERT_TRUE(std::is_sorted(t.begin(), t.end()));
    EXPECT_TRUE(tuples.insert(t).second) << "corner tuple repeated";
    const bool s = onSurface->GetTuple1(i) != 0.0;
    surface += s ? 1 : 0;
    EXPECT_EQ(s, t[0] == 1);
    const double rc = std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]));
    if (s)
    {
      EXPECT_TRUE(std::fabs(rc - R) < 1e-9 * R || std::fabs(p[2] - c[2]) < 1e-9 * R) << "surface corner off the dome";
      EXPECT_LE(rc, R * (1 + 1e-9));
      EXPECT_GE(p[2], c[2] - 1e-9 * R);
    }
    else
    {
      EXPECT_LT(rc, R);
      EXPECT_GT(p[2], c[2]);
    }
    // Equidistant from its cells' seeds, and no seed is closer.
    double ref = -1.0, nearest = 1e300;
    for (vtkIdType k = 0; k < seeds->GetNumberOfTuples(); ++k)
    {
      double q[3];
      seeds->GetTuple(k, q);
      const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      nearest = std::min(nearest, d);
      if (std::find(t.begin(), t.end(), k + 2) != t.end())
      {
        if (ref < 0.0)
        {
          ref = d;
        }
        EXPECT_NEAR(d, ref, 1e-9 * R);
      }
    }
    EXPECT_NEAR(nearest, ref, 1e-9 * R);
    // The cells meet in the 4x4x4 voxels around the corner.
    std::set<int64_t> present;
    for (int z = int(std::floor(p[2])) - 1; z <= int(std::floor(p[2])) + 2; ++z)
      for (int y = int(std::floor(p[1])) - 1; y <= int(std::floor(p[1])) + 2; ++y)
        for (int x = int(std::floor(p[0])) - 1; x <= int(std::floor(p[0])) + 2; ++x)
        {
          present.insert(l[(size_t(z) * dims[1] + y) * dims[0] + x]);
        }
    for (int64_t v : t)
    {
      EXPECT_TRUE(present.count(v)) << "label " << v << " absent around corner " << i;
    }
  }
  const double dropped = Field(corners->GetFieldData(), "DroppedCorners");
  const double separation = Field(corners->GetFieldData(), "MinimumCornerDistance");
 std::cout << n << " corners (" << surface << " on the surface), " << dropped
            << " dropped, " << Field(corners->GetFieldData(), "AmbiguousCorners")
            << " ambiguous, closest pair " << separation << " voxels" << std::endl;
  EXPECT_GT(surface, 100);
  EXPECT_GT(n - surface, 100);
  const double ambiguous = Field(corners->GetFieldData(), "AmbiguousCorners");
  EXPECT_LE(dropped, 0.02 * n);
  EXPECT_LE(ambiguous, 0.02 * n);
  EXPECT_GE(separation, tissuemesh::SyntheticTissue::MinimumCornerSeparation);

  // The image's own corners (2x2x2 windows with exactly 4 labels) find the ground truth.
  std::map<std::array<int64_t, 4>, std::array<double, 4>> image;
  for (int z = 0; z + 1 < dims[2]; ++z)
    for (int y = 0; y + 1 < dims[1]; ++y)
      for (int x = 0; x + 1 < dims[0]; ++x)
      {
        std::set<int64_t> w;
        for (int k = 0; k < 8; ++k)
        {
          w.insert(l[(size_t(z + (k >> 2)) * dims[1] + y + ((k >> 1) & 1)) * dims[0] + x + (k & 1)]);
        }
        if (w.size() == 4)
        {
          std::array<int64_t, 4> t;
          std::copy(w.begin(), w.end(), t.begin());
          auto& acc = image[t];
          acc[0] += x + 0.5, acc[1] += y + 0.5, acc[2] += z + 0.5, acc[3] += 1;
        }
      }
  int matched = 0;
  double distance = 0.0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    std::array<int64_t, 4> t;
    for (int k = 0; k < 4; ++k)
    {
      t[k] = labels->GetTypedComponent(i, k);
    }
    auto it = image.find(t);
    if (it != image.end())
    {
      double p[3];
      corners->GetPoint(i, p);
      const auto& a = it->second;
      distance += std::sqrt(std::pow(a[0] / a[3] - p[0], 2) + std::pow(a[1] / a[3] - p[1], 2) + std::pow(a[2] / a[3] - p[2], 2));
      ++matched;
    }
  }
  std::cout << "image corners: " << image.size() << " tuples, " << matched
            << " ground-truth corners found, mean distance " << distance / std::max(1, matched)
            << " voxels" << std::endl;
  EXPECT_GE(matched, 0.9 * n);
  EXPECT_LT(distance / std::max(1, matched), 1.0);
}

TEST(SyntheticTissueSource, SmallCounts)
{
  for (int cells : { 1, 2, 3, 4, 5, 9 })
  {
    const Result r = Make(cells, 10.0);
    ASSERT_TRUE(r.Ok) << cells << ": " << r.Message;
    EXPECT_EQ(r.Cells->GetNumberOfRows(), cells);
    vtkDataArray* voxels = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("VoxelCount"));
    for (vtkIdType i = 0; i < cells; ++i)
    {
      EXPECT_GT(voxels->GetTuple1(i), 0.0) << cells << " cells: cell " << i + 2 << " empty";
    }
  }
}

TEST(SyntheticTissueSource, BadParametersAreErrors)
{
  struct Case
  {
    int cells;
    double size;
    int layers;
    std::array<double, 3> spacing;
  };
  const Case cases[] = { { 0, 14, 3, { 1, 1, 1 } }, { -3, 14, 3, { 1, 1, 1 } },
    { 60001, 14, 3, { 1, 1, 1 } }, { 100, -14, 3, { 1, 1, 1 } }, { 100, 0, 3, { 1, 1, 1 } },
    { 100, std::nan(""), 3, { 1, 1, 1 } }, { 100, 14, 0, { 1, 1, 1 } },
    { 100, 14, 3, { 1, 0, 1 } }, { 100, 14, 3, { 1, -1, 1 } }, { 100, 14, 3, { 1, std::nan(""), 1 } },
    { 60000, 40, 3, { 1, 1, 1 } } /* 600 M voxels */ };
  for (const Case& c : cases)
  {
    const Result r = Make(c.cells, c.size, c.layers, c.spacing);
    EXPECT_FALSE(r.Ok) << c.cells << " " << c.size;
    EXPECT_GE(r.Errors, 1) << c.cells << " " << c.size;
    EXPECT_EQ(r.Image->GetNumberOfPoints(), 0);
    std::cout << "error: " << r.Message.substr(0, 160) << std::endl;
  }
}

TEST(SyntheticTissueSource, AbortLeavesNoOutput)
{
  vtkNew<SyntheticTissueSource> source;
  source->SetNumberOfCells(200);
  vtkNew<vtkCallbackCommand> stop;
  stop->SetCallback([](vtkObject* caller, unsigned long, void*, void*) {
    static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
  });
  source->AddObserver(vtkCommand::ProgressEvent, stop);
  source->Update();
  EXPECT_EQ(source->GetImageOutput()->GetNumberOfPoints(), 0);
}

// A bigger tissue (the size the later stages are benchmarked at) keeps almost all its corners.
TEST(SyntheticTissueSource, LargerTissueKeepsItsCorners)
{
  const Result r = Make(300, 20.0);
  ASSERT_TRUE(r.Ok) << r.Message;
  const double n = double(r.Corners->GetNumberOfPoints());
  const double ambiguous = Field(r.Corners->GetFieldData(), "AmbiguousCorners");
  const double dropped = Field(r.Corners->GetFieldData(), "DroppedCorners");
  std::cout << n << " corners kept, " << ambiguous << " ambiguous, " << dropped << " dropped"
            << std::endl;
  EXPECT_GT(n, 5.0 * 300);
  EXPECT_LE(ambiguous + dropped, 0.01 * n);
  vtkDataArray* voxels = vtkDataArray::SafeDownCast(r.Cells->GetColumnByName("VoxelCount"));
  for (vtkIdType i = 0; i < 300; ++i)
  {
    EXPECT_GT(voxels->GetTuple1(i), 0.0);
  }
}
