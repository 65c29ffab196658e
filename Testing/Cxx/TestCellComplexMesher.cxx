// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMesher on built label images (a Voronoi tissue in a ball, grids of box cells) and on
// the real 114-cell crop: every cell present, closed and outward, conformal, volumes, corners,
// exact labels, physical geometry, determinism, bad input.
#include "CellComplexMesher.h"
#include "TissueMeshTesting.h"
#include "TissueTopology.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt64Array.h"
#include "vtkTypeUInt32Array.h"
#include "vtkTypeUInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace
{
using tissuemesh::TissueTopology;

/// Records error and warning messages of an algorithm.
class MessageLog : public vtkCommand
{
public:
  static MessageLog* New() { return new MessageLog; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "";
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings).push_back(text);
  }
  std::vector<std::string> Errors, Warnings;
  bool ErrorContains(const std::string& word) const
  {
    for (const auto& e : this->Errors)
    {
      if (e.find(word) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  }
};

/// A tissue: Voronoi cells of jittered seeds inside a ball, exterior label 1, cells 2..N+1.
/// Labels are written through `relabel` (cell index -> label) into an array of type A.
template <typename A = vtkUnsignedShortArray>
vtkSmartPointer<vtkImageData> VoronoiTissue(int n, double radius, double cellSize,
  const std::array<double, 3>& spacing, const std::array<double, 3>& origin, unsigned seed,
  std::vector<std::array<double, 3>>* seedsOut = nullptr)
{
  // Physical extent: the ball of the given radius (in units of the smallest spacing) plus margin.
  const double h = std::min({ spacing[0], spacing[1], spacing[2] });
  const double R = radius * h;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<std::array<double, 3>> seeds;
  const double step = cellSize * h;
  const int m = static_cast<int>(std::ceil(R / step)) + 1;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j)
      for (int k = -m; k <= m; ++k)
      {
        std::array<double, 3> s = { (i + jitter(random)) * step, (j + jitter(random)) * step,
          (k + jitter(random)) * step };
        if (std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) < R - 0.3 * step)
        {
          seeds.push_back(s);
        }
      }
  if (seedsOut)
  {
    *seedsOut = seeds;
  }
  int dims[3];
  for (int a = 0; a < 3; ++a)
  {
    dims[a] = static_cast<int>(std::ceil(2 * (R + 3 * h) / spacing[a])) + 1;
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims);
  image->SetSpacing(spacing.data());
  image->SetOrigin(origin.data());
  vtkNew<A> labels;
  labels->SetName("ImageScalars");
  labels->SetNumberOfTuples(image->GetNumberOfPoints());
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        const double p[3] = { x * spacing[0] - (dims[0] - 1) * spacing[0] / 2,
          y * spacing[1] - (dims[1] - 1) * spacing[1] / 2,
          z * spacing[2] - (dims[2] - 1) * spacing[2] / 2 };
        int64_t label = 1;
        if (std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) < R)
        {
          double best = 1e300;
          for (size_t s = 0; s < seeds.size(); ++s)
          {
            const double d = (p[0] - seeds[s][0]) * (p[0] - seeds[s][0]) +
              (p[1] - seeds[s][1]) * (p[1] - seeds[s][1]) +
              (p[2] - seeds[s][2]) * (p[2] - seeds[s][2]);
            if (d < best)
            {
              best = d;
              label = 2 + static_cast<int64_t>(s);
            }
          }
        }
        labels->SetValue((static_cast<vtkIdType>(z) * dims[1] + y) * dims[0] + x,
          static_cast<typename A::ValueType>(label));
      }
  (void)n;
  image->GetPointData()->SetScalars(labels);
  return image;
}

/// A grid of nx*ny*nz box cells of `size` voxels, with a margin of exterior; label of cell c is
/// label(c).
template <typename A, typename F>
vtkSmartPointer<vtkImageData> BoxGrid(int nx, int ny, int nz, int size, int margin, F label,
  int64_t exterior = 1)
{
  const int dims[3] = { nx * size + 2 * margin, ny * size + 2 * margin, nz * size + 2 * margin };
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims);
  vtkNew<A> labels;
  labels->SetName("ImageScalars");
  labels->SetNumberOfTuples(image->GetNumberOfPoints());
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        const int i = (x - margin), j = (y - margin), k = (z - margin);
        int64_t value = exterior;
        if (i >= 0 && j >= 0 && k >= 0 && i < nx * size && j < ny * size && k < nz * size)
        {
          // Stagger alternate rows by half a box so that junctions are 3-cell lines.
          const int shift = ((k / size) % 2) * (size / 2);
          const int ci = std::min(nx - 1, (i + shift) / size);
          value = label(ci + nx * ((j / size) + ny * (k / size)));
        }
        labels->SetValue((static_cast<vtkIdType>(z) * dims[1] + y) * dims[0] + x,
          static_cast<typename A::ValueType>(value));
      }
  image->GetPointData()->SetScalars(labels);
  return image;
}

/// Voxel count of each label.
std::map<int64_t, int64_t> VoxelCounts(vtkImageData* image)
{
  std::map<int64_t, int64_t> counts;
  vtkDataArray* a = image->GetPointData()->GetScalars();
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    ++counts[static_cast<int64_t>(a->GetComponent(i, 0))];
  }
  return counts;
}

struct MeshCheck
{
  TissueTopology Topology;
  std::vector<double> Points;
  std::vector<double> Volumes;
  std::set<int64_t> Labels, Missing;
  int64_t Present = 0, Closed = 0;
  int64_t InSeveralPieces = 0; ///< present cells whose triangles form more than one surface
  double MeanTriangles = 0;
};

/// The connected surfaces of cell c: its triangles joined through shared edges.
int SurfacePieces(const TissueTopology& topology, int32_t c)
{
  std::map<int32_t, int32_t> parent; // triangle -> a triangle of the same piece
  std::function<int32_t(int32_t)> root = [&](int32_t t) {
    const int32_t p = parent[t];
    return p == t ? t : (parent[t] = root(p));
  };
  std::map<int32_t, int32_t> edgeOwner;
  for (const int32_t* r = topology.CellTriangles.Begin(c); r != topology.CellTriangles.End(c); ++r)
  {
    const int32_t t = std::abs(*r) - 1;
    parent.emplace(t, t);
    for (int32_t e : topology.TriangleEdges[t])
    {
      const auto owner = edgeOwner.emplace(e, t);
      if (!owner.second)
      {
        parent[root(t)] = root(owner.first->second);
      }
    }
  }
  int pieces = 0;
  for (const auto& entry : parent)
  {
    pieces += root(entry.first) == entry.first ? 1 : 0;
  }
  return pieces;
}

/// Checks the output against the contract and fills the topology; returns false on a broken
/// contract (with gtest failures).
void CheckMesh(CellComplexMesher* mesher, int64_t background, MeshCheck& check)
{
  vtkPolyData* mesh = mesher->GetOutput();
  ASSERT_NE(mesh, nullptr);
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  auto* cellLabels = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  auto* cellCount =
    vtkUnsignedCharArray::SafeDownCast(mesh->GetPointData()->GetArray("CellCount"));
  auto* labels = vtkTypeInt64Array::SafeDownCast(mesh->GetFieldData()->GetArray("Labels"));
  auto* missing = vtkTypeInt64Array::SafeDownCast(mesh->GetFieldData()->GetArray("MissingLabels"));
  ASSERT_NE(cellLabels, nullptr);
  ASSERT_EQ(cellLabels->GetNumberOfComponents(), 2);
  ASSERT_NE(cellCount, nullptr);
  ASSERT_NE(labels, nullptr);
  ASSERT_NE(missing, nullptr);
  for (vtkIdType i = 0; i < labels->GetNumberOfTuples(); ++i)
  {
    check.Labels.insert(labels->GetValue(i));
  }
  for (vtkIdType i = 0; i < missing->GetNumberOfTuples(); ++i)
  {
    check.Missing.insert(missing->GetValue(i));
  }
  std::vector<std::array<int64_t, 3>> triangles;
  std::vector<std::array<int64_t, 2>> pairs;
  std::set<std::array<int64_t, 3>> unique;
  vtkCellArray* polys = mesh->GetPolys();
  ASSERT_EQ(polys->GetNumberOfCells(), mesh->GetNumberOfCells());
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
  {
    polys->GetCellAtId(c, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    std::array<int64_t, 3> t = { ids->GetId(0), ids->GetId(1), ids->GetId(2) };
    triangles.push_back(t);
    std::sort(t.begin(), t.end());
    EXPECT_TRUE(unique.insert(t).second) << "duplicate triangle " << c;
    const int64_t a = cellLabels->GetTypedComponent(c, 0), b = cellLabels->GetTypedComponent(c, 1);
    EXPECT_TRUE(a == background || check.Labels.count(a)) << a;
    EXPECT_TRUE(b == background || check.Labels.count(b)) << b;
    pairs.push_back({ a, b });
  }
  std::string error;
  ASSERT_TRUE(check.Topology.Build(mesh->GetNumberOfPoints(), triangles, pairs, background, error))
    << error;
  // One vertex where cells meet: CellCount equals the cells around the vertex.
  for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    ASSERT_EQ(cellCount->GetValue(v), check.Topology.CellCount(static_cast<int32_t>(v)));
    ASSERT_GE(cellCount->GetValue(v), 2);
  }
  check.Points.resize(3 * static_cast<size_t>(mesh->GetNumberOfPoints()));
  for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    mesh->GetPoint(v, &check.Points[3 * static_cast<size_t>(v)]);
  }
  check.Volumes = tissuemesh::CellVolumes(check.Topology, check.Points.data());
  int64_t triangleSum = 0;
  for (int64_t label : check.Labels)
  {
    const int32_t c = check.Topology.CellIndex(label);
    if (check.Missing.count(label))
    {
      EXPECT_LT(c, 0) << "label " << label << " is both missing and in the mesh";
      continue;
    }
    EXPECT_GE(c, 0) << "label " << label << " is neither in the mesh nor in MissingLabels";
    if (c < 0)
    {
      continue;
    }
    ++check.Present;
    const bool closed = check.Topology.IsCellClosed(c);
    EXPECT_TRUE(closed) << "cell " << label << " is not closed";
    // Closed and consistently oriented; a positive volume means outward.
    EXPECT_GT(check.Volumes[static_cast<size_t>(c)], 0) << "cell " << label << " is inward";
    check.Closed += closed ? 1 : 0;
    check.InSeveralPieces += SurfacePieces(check.Topology, c) > 1 ? 1 : 0;
    triangleSum += check.Topology.CellTriangles.Size(c);
  }
  check.MeanTriangles = check.Present ? double(triangleSum) / check.Present : 0;

  // Port 1: tetrahedra with labels of present cells only.
  vtkUnstructuredGrid* tets = mesher->GetTetrahedra();
  ASSERT_NE(tets, nullptr);
  auto* tetLabels = vtkTypeInt64Array::SafeDownCast(tets->GetCellData()->GetArray("Label"));
  ASSERT_NE(tetLabels, nullptr);
  ASSERT_GT(tets->GetNumberOfCells(), 0);
  std::set<int64_t> tetLabelSet;
  for (vtkIdType c = 0; c < tets->GetNumberOfCells(); ++c)
  {
    ASSERT_EQ(tets->GetCellType(c), VTK_TETRA);
    tetLabelSet.insert(tetLabels->GetValue(c));
  }
  EXPECT_EQ(static_cast<int64_t>(tetLabelSet.size()), check.Present);
}

vtkSmartPointer<CellComplexMesher> RunMesher(vtkImageData* image, MessageLog* log = nullptr,
  bool parallel = false)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(parallel);
  // The bounds below were measured on the mesher without junction protection (FacetAngle 30),
  // whose accuracy they hold; TestJunctionProtection covers the protected default.
  mesher->SetProtectJunctions(false);
  mesher->SetFacetAngle(30.0);
  if (log)
  {
    mesher->AddObserver(vtkCommand::ErrorEvent, log);
    mesher->AddObserver(vtkCommand::WarningEvent, log);
  }
  mesher->Update();
  return mesher.GetPointer();
}

/// Image corners: centres of 2x2x2 windows with exactly 4 distinct labels (exterior counted
/// once), averaged per label tuple; physical coordinates.
std::map<std::array<int64_t, 4>, std::array<double, 3>> ImageCorners(
  vtkImageData* image, int64_t background)
{
  int d[3];
  image->GetDimensions(d);
  double s[3], o[3];
  image->GetSpacing(s);
  image->GetOrigin(o);
  vtkDataArray* a = image->GetPointData()->GetScalars();
  std::map<std::array<int64_t, 4>, std::array<double, 4>> sums;
  for (int z = 0; z + 1 < d[2]; ++z)
    for (int y = 0; y + 1 < d[1]; ++y)
      for (int x = 0; x + 1 < d[0]; ++x)
      {
        std::set<int64_t> l;
        for (int c = 0; c < 8; ++c)
        {
          int64_t v = static_cast<int64_t>(a->GetComponent(
            ((z + (c >> 2)) * static_cast<vtkIdType>(d[1]) + y + ((c >> 1) & 1)) * d[0] + x +
              (c & 1),
            0));
          l.insert(v == 0 ? background : v);
        }
        if (l.size() == 4)
        {
          std::array<int64_t, 4> key;
          std::copy(l.begin(), l.end(), key.begin());
          auto& e = sums[key];
          e[0] += o[0] + (x + 0.5) * s[0];
          e[1] += o[1] + (y + 0.5) * s[1];
          e[2] += o[2] + (z + 0.5) * s[2];
          e[3] += 1;
        }
      }
  std::map<std::array<int64_t, 4>, std::array<double, 3>> corners;
  for (const auto& e : sums)
  {
    corners[e.first] = { e.second[0] / e.second[3], e.second[1] / e.second[3],
      e.second[2] / e.second[3] };
  }
  return corners;
}

// ------------------------------------------------------------------------------------------------

TEST(CellComplexMesher, VoronoiTissueEveryCellClosedVolumesAndCorners)
{
  auto image = VoronoiTissue(0, 30, 12, { 1, 1, 1 }, { 0, 0, 0 }, 3);
  auto counts = VoxelCounts(image);
  vtkNew<MessageLog> log;
  auto mesher = RunMesher(image, log);
  ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
  MeshCheck check;
  CheckMesh(mesher, 1, check);
  EXPECT_EQ(check.Labels.size(), counts.size() - 1);
  EXPECT_TRUE(check.Missing.empty());
  EXPECT_EQ(check.Closed, static_cast<int64_t>(check.Labels.size()));
  // Volume of each cell against its voxel volume: within 8% for the cells inside the tissue
  // (cells of about 1,800 voxels, whose coarsened walls have edges of 5 voxels; the worst inner
  // cell of ten such tissues, seeds 3 to 12, is 2.8 % to 7.5 % off); chords through the curved
  // outer surface cut a few percent off the surface cells.
  const int32_t exterior = check.Topology.CellIndex(1);
  ASSERT_GE(exterior, 0);
  std::set<int32_t> onSurface;
  for (int32_t t = 0; t < check.Topology.NumberOfTriangles; ++t)
  {
    const auto& cells = check.Topology.TriangleCells[t];
    if (cells[0] == exterior || cells[1] == exterior)
    {
      onSurface.insert(cells[0] == exterior ? cells[1] : cells[0]);
    }
  }
  double worstInside = 0, worstSurface = 0, meanError = 0;
  int inside = 0;
  for (int64_t label : check.Labels)
  {
    const int32_t c = check.Topology.CellIndex(label);
    ASSERT_GE(c, 0);
    const double voxels = static_cast<double>(counts[label]);
    const double error = std::abs(check.Volumes[static_cast<size_t>(c)] - voxels) / voxels;
    meanError += error / check.Labels.size();
    if (onSurface.count(c))
    {
      worstSurface = std::max(worstSurface, error);
      EXPECT_LT(error, 0.09) << "surface cell " << label << ": mesh " << check.Volumes[c]
                             << " voxels " << voxels;
    }
    else
    {
      ++inside;
      worstInside = std::max(worstInside, error);
      EXPECT_LT(error, 0.08) << "inner cell " << label << ": mesh " << check.Volumes[c]
                             << " voxels " << voxels;
    }
  }
  EXPECT_GT(inside, 3);
  EXPECT_LT(meanError, 0.03);
  // Every cell within 5% at a facet distance of 0.75 voxel (about 2x the triangles).
  {
    vtkNew<CellComplexMesher> fine;
    fine->SetInputData(image);
    fine->SetUseParallel(false);
    fine->SetFacetDistance(0.75);
    fine->Update();
    MeshCheck f;
    CheckMesh(fine, 1, f);
    double worst = 0;
    for (int64_t label : f.Labels)
    {
      const int32_t c = f.Topology.CellIndex(label);
      ASSERT_GE(c, 0);
      const double voxels = static_cast<double>(counts[label]);
      const double error = std::abs(f.Volumes[static_cast<size_t>(c)] - voxels) / voxels;
      worst = std::max(worst, error);
      EXPECT_LT(error, 0.05) << "cell " << label << " at FacetDistance 0.75";
    }
    std::cout << "FacetDistance 0.75: " << f.MeanTriangles << " triangles/cell, worst volume error "
              << 100 * worst << "%" << std::endl;
  }
  // Mesh corners (4 cells, exterior included) near the image corners with the same cells.
  const auto corners = ImageCorners(image, 1);
  const auto& topo = check.Topology;
  const auto meshCorners = tissuemesh::testing::MeshCornersByLabels(topo);
  double sum = 0;
  int matched = 0;
  for (const auto& corner : corners)
  {
    auto found = meshCorners.find(corner.first);
    if (found == meshCorners.end())
    {
      continue;
    }
    double best = 1e300;
    for (int32_t v : found->second)
    {
      double d2 = 0;
      for (int a = 0; a < 3; ++a)
      {
        const double diff = check.Points[3 * v + a] - corner.second[a];
        d2 += diff * diff;
      }
      best = std::min(best, std::sqrt(d2));
    }
    sum += best;
    ++matched;
  }
  ASSERT_GT(corners.size(), 20u);
  const double matchedFraction = double(matched) / corners.size();
  const double meanDistance = sum / std::max(1, matched);
  std::cout << "Voronoi tissue: " << check.Labels.size() << " cells (" << inside
            << " inside), facet distance " << mesher->GetFacetDistanceUsed() << " voxels, "
            << check.MeanTriangles << " triangles/cell, volume error: mean " << 100 * meanError
            << "%, worst inside " << 100 * worstInside << "%, worst on the surface "
            << 100 * worstSurface << "%, "
            << matched << "/" << corners.size() << " image corners matched, mean distance "
            << meanDistance << " voxels" << std::endl;
  // Junction lines are not protected features: corners are found within about the facet distance.
  EXPECT_GT(matchedFraction, 0.55);
  EXPECT_LT(meanDistance, 1.5 * mesher->GetFacetDistanceUsed());
}
} // namespace

namespace
{
TEST(CellComplexMesher, RealCropEveryCellPresentAndClosed)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  auto image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  auto counts = VoxelCounts(image);
  vtkNew<MessageLog> log;
  auto mesher = RunMesher(image, log);
  ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
  MeshCheck check;
  CheckMesh(mesher, 1, check);
  std::cout << "crop: " << check.Present << " cells present, " << check.Closed << " closed, "
            << check.InSeveralPieces << " in several pieces, "
            << check.MeanTriangles << " triangles per cell, facet distance "
            << mesher->GetFacetDistanceUsed() << ", missing";
  for (int64_t m : check.Missing)
  {
    std::cout << ' ' << m << '(' << counts[m] << ')';
  }
  std::cout << std::endl;
  for (const auto& w : log->Warnings)
  {
    std::cout << "warning: " << w << std::endl;
  }
  EXPECT_EQ(check.Labels.size(), 114u);
  EXPECT_GE(check.Closed, 111);
  for (const auto& entry : counts)
  {
    if (entry.first != 1 && entry.second >= mesher->GetMinimumCellVoxels())
    {
      EXPECT_EQ(check.Missing.count(entry.first), 0u) << "cell " << entry.first << " ("
                                                       << entry.second << " voxels) missing";
    }
    if (entry.first != 1 && entry.second < mesher->GetMinimumCellVoxels())
    {
      EXPECT_EQ(check.Missing.count(entry.first), 1u) << "small cell " << entry.first
                                                       << " not named in MissingLabels";
    }
  }
  EXPECT_GE(check.MeanTriangles, 100);
  EXPECT_LE(check.MeanTriangles, 250);
  // Each of these cells is one piece of voxels. Labelled by centroid, 9 of them come out of the
  // refinement with a stray tetrahedron or two beside the rest; 6 keep a second piece, which is
  // more than a twentieth of a small cell, or pinched to the rest.
  EXPECT_LE(check.InSeveralPieces, 6);
}
}

namespace
{
std::vector<double> PointsOf(vtkPolyData* mesh)
{
  std::vector<double> xyz(3 * static_cast<size_t>(mesh->GetNumberOfPoints()));
  for (vtkIdType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    mesh->GetPoint(v, &xyz[3 * static_cast<size_t>(v)]);
  }
  return xyz;
}

std::vector<int64_t> LabelsOf(vtkPolyData* mesh)
{
  auto* a = vtkTypeInt64Array::SafeDownCast(mesh->GetCellData()->GetArray("CellLabels"));
  return std::vector<int64_t>(a->GetPointer(0), a->GetPointer(0) + 2 * a->GetNumberOfTuples());
}

TEST(CellComplexMesher, SequentialIsReproducibleParallelIsValid)
{
  auto image = VoronoiTissue(0, 24, 14, { 1, 1, 1 }, { 0, 0, 0 }, 5);
  auto a = RunMesher(image);
  auto b = RunMesher(image);
  ASSERT_GT(a->GetOutput()->GetNumberOfCells(), 0);
  EXPECT_EQ(PointsOf(a->GetOutput()), PointsOf(b->GetOutput()));
  EXPECT_EQ(LabelsOf(a->GetOutput()), LabelsOf(b->GetOutput()));
  MeshCheck sequential;
  CheckMesh(a, 1, sequential);
  if (!CellComplexMesher::HasParallelSupport())
  {
    GTEST_SKIP() << "built without TBB: no parallel mode to test";
  }
  vtkNew<MessageLog> log;
  auto p = RunMesher(image, log, true);
  ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
  MeshCheck parallel;
  CheckMesh(p, 1, parallel);
  EXPECT_EQ(parallel.Closed, static_cast<int64_t>(parallel.Labels.size()));
  EXPECT_TRUE(parallel.Missing.empty());
  // Comparable resolution. CGAL's parallel refinement takes the elements in a looser order and
  // at times inserts many more points than the sequential one (CGAL issue 1507; its own test
  // suite bounds the parallel counts separately): 115-145 triangles per cell against 124 here,
  // and about once in 6,000 runs 235, on a loaded machine. So a heavy mesh is meshed again, and
  // only two in a row fail. Settings that the parallel mode ignored would give several times as
  // many or as few, every time.
  EXPECT_GT(parallel.MeanTriangles, 0.75 * sequential.MeanTriangles);
  if (parallel.MeanTriangles >= 1.6 * sequential.MeanTriangles)
  {
    std::cout << "parallel mesh of " << parallel.MeanTriangles << " triangles per cell: again\n";
    p = RunMesher(image, log, true);
    parallel = MeshCheck();
    CheckMesh(p, 1, parallel);
  }
  EXPECT_LT(parallel.MeanTriangles, 1.6 * sequential.MeanTriangles);
  std::cout << "triangles per cell: sequential " << sequential.MeanTriangles << ", parallel "
            << parallel.MeanTriangles << std::endl;
}

TEST(CellComplexMesher, AnisotropicSpacingAndOrigin)
{
  const std::array<double, 3> spacing = { 0.5, 0.5, 1.0 }, origin = { 10, -5, 3 };
  auto image = VoronoiTissue(0, 24, 14, spacing, origin, 7);
  auto counts = VoxelCounts(image);
  vtkNew<MessageLog> log;
  auto mesher = RunMesher(image, log);
  ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
  MeshCheck check;
  CheckMesh(mesher, 1, check);
  EXPECT_TRUE(check.Missing.empty());
  EXPECT_EQ(check.Closed, static_cast<int64_t>(counts.size() - 1));
  // The tissue is a ball of radius 24 x 0.5 = 12 around the image centre: the mesh spans it.
  int d[3];
  image->GetDimensions(d);
  double bounds[6];
  mesher->GetOutput()->GetBounds(bounds);
  for (int a = 0; a < 3; ++a)
  {
    const double centre = origin[a] + 0.5 * (d[a] - 1) * spacing[a];
    EXPECT_NEAR(bounds[2 * a], centre - 12, 1.0 * spacing[a] + 0.3) << "axis " << a;
    EXPECT_NEAR(bounds[2 * a + 1], centre + 12, 1.0 * spacing[a] + 0.3) << "axis " << a;
    EXPECT_GE(bounds[2 * a], origin[a] - 0.5 * spacing[a]);
    EXPECT_LE(bounds[2 * a + 1], origin[a] + (d[a] - 0.5) * spacing[a]);
  }
  // Physical volumes: voxel count x 0.25.
  double total = 0, voxels = 0;
  for (int64_t label : check.Labels)
  {
    const int32_t c = check.Topology.CellIndex(label);
    ASSERT_GE(c, 0);
    const double v = 0.25 * counts[label];
    EXPECT_NEAR(check.Volumes[c], v, 0.12 * v) << "cell " << label;
    total += check.Volumes[c];
    voxels += v;
  }
  EXPECT_NEAR(total, voxels, 0.05 * voxels);
}

TEST(CellComplexMesher, FinerZSamplingKeepsTheMeshAsLight)
{
  // The real crop, and the same tissue with every slice twice and half as thick: the automatic
  // coarsening length follows the cells' physical size, so the second mesh stays nearly as
  // light. (A length from their voxel count gives it 1.8 times the triangles per cell.)
  TISSUEMESH_REQUIRE_SHARED_DATA(path, "sam-crop-114cells.mha");
  auto image = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(image, nullptr);
  int d[3];
  image->GetDimensions(d);
  vtkDataArray* labels = image->GetPointData()->GetScalars();
  vtkNew<vtkImageData> thin;
  thin->SetDimensions(d[0], d[1], 2 * d[2]);
  thin->SetSpacing(1, 1, 0.5);
  vtkSmartPointer<vtkDataArray> doubled = vtk::TakeSmartPointer(labels->NewInstance());
  doubled->SetName(labels->GetName());
  doubled->SetNumberOfTuples(2 * labels->GetNumberOfTuples());
  const vtkIdType slice = static_cast<vtkIdType>(d[0]) * d[1];
  for (vtkIdType i = 0; i < doubled->GetNumberOfTuples(); ++i)
  {
    const vtkIdType z = i / slice / 2;
    doubled->SetTuple1(i, labels->GetTuple1(z * slice + i % slice));
  }
  thin->GetPointData()->SetScalars(doubled);
  double perCell[2] = { 0, 0 };
  vtkImageData* images[2] = { image, thin };
  for (int i = 0; i < 2; ++i)
  {
    vtkNew<MessageLog> log;
    auto mesher = RunMesher(images[i], log);
    ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
    MeshCheck check;
    CheckMesh(mesher, 1, check);
    perCell[i] = static_cast<double>(mesher->GetOutput()->GetNumberOfCells()) /
      static_cast<double>(check.Labels.size());
  }
  std::cout << "triangles per cell: the crop " << perCell[0] << ", its slices doubled "
            << perCell[1] << std::endl;
  EXPECT_LT(perCell[1], 1.6 * perCell[0]);
}

TEST(CellComplexMesher, ExactLabelsUpTo32BitsMoreThan255Cells)
{
  // 7 x 7 x 6 = 294 box cells, labels near 2^32 - 1, as uint32 and as int64.
  auto label = [](int c) { return static_cast<int64_t>(4294967295LL - 7919LL * c); };
  auto image32 = BoxGrid<vtkTypeUInt32Array>(7, 7, 6, 6, 2, label);
  auto image64 = BoxGrid<vtkTypeInt64Array>(7, 7, 6, 6, 2, label);
  for (vtkImageData* image : { image32.GetPointer(), image64.GetPointer() })
  {
    vtkNew<CellComplexMesher> mesher;
    mesher->SetInputData(image);
    mesher->SetUseParallel(false);
    // Without protection, as RunMesher: the protected mesh of cells this small (a protecting ball
    // is at least 3 voxels in radius) loses up to 40 % of the volume of some boxes.
    mesher->SetProtectJunctions(false);
    mesher->SetFacetDistance(1.0);
    vtkNew<MessageLog> log;
    mesher->AddObserver(vtkCommand::ErrorEvent, log);
    mesher->Update();
    ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
    MeshCheck check;
    CheckMesh(mesher, 1, check);
    std::set<int64_t> expected;
    for (int c = 0; c < 294; ++c)
    {
      expected.insert(label(c));
    }
    EXPECT_EQ(check.Labels, expected);
    EXPECT_TRUE(check.Missing.empty());
    EXPECT_EQ(check.Closed, 294);
    // Boxes of 108 to 324 voxels (staggered rows); their sharp corners are not protected, and the
    // smallest lose up to a quarter of their volume at this facet distance.
    auto counts = VoxelCounts(image);
    for (int64_t l : check.Labels)
    {
      const int32_t c = check.Topology.CellIndex(l);
      ASSERT_GE(c, 0);
      EXPECT_NEAR(check.Volumes[c], counts[l], 0.3 * counts[l]) << "cell " << l;
    }
  }
}

TEST(CellComplexMesher, ExteriorZeroAndBackgroundLabel)
{
  // Exterior 0; label 1 is a cell once BackgroundLabel names another value.
  auto image = BoxGrid<vtkUnsignedShortArray>(2, 2, 2, 10, 3, [](int c) { return int64_t(c + 1); }, 0);
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  mesher->SetBackgroundLabel(1000);
  mesher->Update();
  MeshCheck check;
  CheckMesh(mesher, 1000, check);
  EXPECT_EQ(check.Labels, (std::set<int64_t>{ 1, 2, 3, 4, 5, 6, 7, 8 }));
  EXPECT_EQ(check.Closed, 8);
  EXPECT_GE(check.Topology.CellIndex(1000), 0) << "the exterior is written as BackgroundLabel";

  // With the default BackgroundLabel (1), cell 1 of this image becomes exterior: a warning says
  // so and names the remedy; BackgroundLabel 0 meshes it, without the warning.
  for (const int64_t background : { int64_t(1), int64_t(0) })
  {
    vtkNew<MessageLog> log;
    vtkNew<CellComplexMesher> m;
    m->SetInputData(image);
    m->SetUseParallel(false);
    m->SetBackgroundLabel(background);
    m->AddObserver(vtkCommand::WarningEvent, log);
    m->Update();
    bool warned = false;
    for (const auto& w : log->Warnings)
    {
      warned |= w.find("both 0") != std::string::npos &&
        w.find("set BackgroundLabel to 0") != std::string::npos;
    }
    MeshCheck c;
    CheckMesh(m, background, c);
    if (background == 1)
    {
      EXPECT_TRUE(warned) << "0 and 1 both in the image, 1 taken for exterior";
      EXPECT_EQ(c.Labels.count(1), 0u);
    }
    else
    {
      EXPECT_FALSE(warned);
      EXPECT_EQ(c.Labels, (std::set<int64_t>{ 1, 2, 3, 4, 5, 6, 7, 8 }));
    }
  }
}

TEST(CellComplexMesher, SmallFragmentsAreNamedNotDropped)
{
  auto image = VoronoiTissue(0, 20, 14, { 1, 1, 1 }, { 0, 0, 0 }, 11);
  // A 3-voxel fragment in a corner of the exterior and a 12-voxel one.
  auto* labels = vtkUnsignedShortArray::SafeDownCast(image->GetPointData()->GetScalars());
  int d[3];
  image->GetDimensions(d);
  auto at = [&](int x, int y, int z) { return (static_cast<vtkIdType>(z) * d[1] + y) * d[0] + x; };
  for (int x = 1; x <= 3; ++x)
  {
    labels->SetValue(at(x, 1, 1), 999);
  }
  for (int x = 1; x <= 3; ++x)
    for (int y = 1; y <= 2; ++y)
      for (int z = d[2] - 3; z <= d[2] - 2; ++z)
      {
        labels->SetValue(at(x, y, z), 998);
      }
  vtkNew<MessageLog> log;
  auto mesher = RunMesher(image, log);
  ASSERT_TRUE(log->Errors.empty()) << log->Errors[0];
  MeshCheck check;
  CheckMesh(mesher, 1, check);
  EXPECT_TRUE(check.Labels.count(999) && check.Labels.count(998));
  EXPECT_EQ(check.Missing, std::set<int64_t>{ 999 });
  EXPECT_GE(check.Topology.CellIndex(998), 0) << "a 12-voxel fragment is meshed";
  bool named = false;
  for (const auto& w : log->Warnings)
  {
    named = named || (w.find("999(3)") != std::string::npos);
  }
  EXPECT_TRUE(named) << "the warning names the fragment and its size";
}

void ExpectError(vtkImageData* image, const std::string& word,
  void (*configure)(CellComplexMesher*) = nullptr)
{
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  if (configure)
  {
    configure(mesher);
  }
  vtkNew<MessageLog> log;
  mesher->AddObserver(vtkCommand::ErrorEvent, log);
  mesher->Update();
  EXPECT_TRUE(log->ErrorContains(word)) << "expected an error about '" << word << "', got "
                                        << (log->Errors.empty() ? "none" : log->Errors[0]);
  EXPECT_EQ(mesher->GetOutput()->GetNumberOfCells(), 0);
}

TEST(CellComplexMesher, BadInputGivesClearErrors)
{
  auto tissue = VoronoiTissue(0, 16, 14, { 1, 1, 1 }, { 0, 0, 0 }, 2);
  // Float labels.
  {
    vtkNew<vtkImageData> image;
    image->SetDimensions(8, 8, 8);
    vtkNew<vtkFloatArray> values;
    values->SetNumberOfTuples(512);
    values->FillValue(2.0f);
    image->GetPointData()->SetScalars(values);
    ExpectError(image, "integers");
  }
  // A single label, only the exterior, no exterior.
  {
    auto single = BoxGrid<vtkUnsignedShortArray>(1, 1, 1, 8, 0, [](int) { return int64_t(5); });
    ExpectError(single, "single label");
    auto outside = BoxGrid<vtkUnsignedShortArray>(1, 1, 1, 8, 0, [](int) { return int64_t(1); });
    ExpectError(outside, "only the exterior");
    // Two cells and no exterior: a block of tissue, meshed with a warning.
    auto full = BoxGrid<vtkUnsignedShortArray>(2, 1, 1, 8, 0, [](int c) { return int64_t(c + 2); });
    vtkNew<MessageLog> log;
    vtkSmartPointer<CellComplexMesher> block = RunMesher(full, log);
    EXPECT_TRUE(log->Errors.empty());
    EXPECT_GT(block->GetOutput()->GetNumberOfCells(), 0);
    bool warned = false;
    for (const auto& w : log->Warnings)
    {
      warned |= w.find("no exterior") != std::string::npos;
    }
    EXPECT_TRUE(warned);
  }
  // An empty image.
  {
    vtkNew<vtkImageData> empty;
    ExpectError(empty, "empty");
  }
  // uint64 labels above 2^63 - 1 (no int64 holds them): in the image's first voxel (a block
  // without margin, cell 0 in the corner), and inside, beyond the first chunk of the census.
  {
    const int64_t beyond = std::numeric_limits<int64_t>::min() + 5; // 2^63 + 5 as uint64
    auto first = BoxGrid<vtkTypeUInt64Array>(
      2, 1, 1, 8, 0, [&](int c) { return c == 0 ? beyond : int64_t(2); });
    ExpectError(first, "2^63-1");
    auto inside = BoxGrid<vtkTypeUInt64Array>(
      4, 4, 4, 8, 2, [&](int c) { return c == 50 ? beyond : int64_t(c + 2); });
    ExpectError(inside, "2^63-1");
  }
  // Absurd parameters.
  ExpectError(tissue, "FacetDistance", [](CellComplexMesher* m) { m->SetFacetDistance(-1); });
  ExpectError(tissue, "FacetAngle", [](CellComplexMesher* m) { m->SetFacetAngle(80); });
  ExpectError(tissue, "FacetSize", [](CellComplexMesher* m) { m->SetFacetSize(std::nan("")); });
  ExpectError(
    tissue, "CellRadiusEdgeRatio", [](CellComplexMesher* m) { m->SetCellRadiusEdgeRatio(1); });
  ExpectError(tissue, "MinimumCellVoxels", [](CellComplexMesher* m) { m->SetMinimumCellVoxels(0); });
  // A run that would be too long is stopped at the vertex bound, with an error.
  ExpectError(tissue, "MaximumNumberOfVertices", [](CellComplexMesher* m) {
    m->SetFacetDistance(0.05);
    m->SetMaximumNumberOfVertices(3000);
  });
}

/// Aborts the algorithm at its first progress report during refinement.
class AbortOnProgress : public vtkCommand
{
public:
  static AbortOnProgress* New() { return new AbortOnProgress; }
  void Execute(vtkObject* caller, unsigned long, void* data) override
  {
    ++this->Events;
    if (*static_cast<double*>(data) > 0.08)
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
    }
  }
  int Events = 0;
};

TEST(CellComplexMesher, ProgressAndAbort)
{
  auto image = VoronoiTissue(0, 24, 14, { 1, 1, 1 }, { 0, 0, 0 }, 4);
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputData(image);
  mesher->SetUseParallel(false);
  vtkNew<AbortOnProgress> abort;
  vtkNew<MessageLog> log;
  mesher->AddObserver(vtkCommand::ProgressEvent, abort);
  mesher->AddObserver(vtkCommand::ErrorEvent, log);
  mesher->Update();
  EXPECT_GE(abort->Events, 2);
  EXPECT_TRUE(log->ErrorContains("aborted"));
  EXPECT_EQ(mesher->GetOutput()->GetNumberOfCells(), 0);
}
} // namespace
