// SPDX-License-Identifier: BSD-3-Clause
// The scoring of a tissue mesh (see TissueQuality.h): one function per group of rows, called in
// the order of the table.
#include "TissueQuality.h"

#include "ImageReference.h"
#include "LabelVoxelCounts.h"
#include "QualityCriteria.h"
#include "TissueTopology.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <sstream>
#include <unordered_map>

namespace tissuemesh
{
namespace quality
{
namespace
{
const double NaN = std::numeric_limits<double>::quiet_NaN();
constexpr double Pi = 3.14159265358979323846;

const char* const RowNames[NumberOfCriterionRows] = { "Region consistency",
  "Interest point preservation", "Cell convexity", "Surface arrangement", "Triangle quality",
  "Size homogeneity", "Mesh lightness", "Region consistency (Dice)",
  "Interest point preservation (same labels)", "Triangle quality (1 - 2 x eccentricity)",
  "Size homogeneity (1 - std/mean/sqrt2)", "Cell coverage" };

double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Set(Criterion& row, const Score& s, const std::string& whyNot)
{
  row.Value = s.Value;
  row.Count = s.Count;
  row.Computed = s.Count > 0;
  if (!row.Computed && row.Note.empty())
  {
    row.Note = whyNot;
  }
}

void NotComputed(Criterion& row, const std::string& why)
{
  row.Value = NaN;
  row.Count = 0;
  row.Computed = false;
  row.Note = why;
}

void AddNote(Criterion& row, const std::string& note)
{
  row.Note += (row.Note.empty() ? "" : "; ") + note;
}

// Labels as a short list for messages: "3, 17, 42 and 5 more".
std::string LabelList(const std::vector<int64_t>& labels)
{
  std::ostringstream os;
  const size_t shown = std::min<size_t>(labels.size(), 8);
  for (size_t i = 0; i < shown; ++i)
  {
    os << (i ? ", " : "") << labels[i];
  }
  if (labels.size() > shown)
  {
    os << " and " << labels.size() - shown << " more";
  }
  return os.str();
}

template <typename T>
int64_t CountMatches(const T* data, int64_t first, int64_t length, int64_t label)
{
  int64_t n = 0;
  for (int64_t i = first; i < first + length; ++i)
  {
    n += static_cast<int64_t>(data[i]) == label ? 1 : 0;
  }
  return n;
}

// The labels with a voxel in the outermost layer of the image: cells the image box cuts.
template <typename T>
void LabelsOnBox(const T* data, const std::array<int64_t, 3>& d, std::vector<int64_t>& out)
{
  std::vector<int64_t> seen;
  auto add = [&](int64_t i, int64_t j, int64_t k) {
    seen.push_back(static_cast<int64_t>(data[i + d[0] * (j + d[1] * k)]));
  };
  for (int64_t k = 0; k < d[2]; ++k)
  {
    for (int64_t j = 0; j < d[1]; ++j)
    {
      const bool face = k == 0 || k == d[2] - 1 || j == 0 || j == d[1] - 1;
      if (face)
      {
        for (int64_t i = 0; i < d[0]; ++i)
        {
          add(i, j, k);
        }
      }
      else
      {
        add(0, j, k);
        add(d[0] - 1, j, k);
      }
    }
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  }
  out = seen;
}

// What every group of rows shares.
struct Context
{
  const QualityInput& In;
  const QualityCallbacks& Callbacks;
  QualityReport& Out;
  TissueTopology Topology;
  bool HaveLabels = false;
  std::string LabelProblem;
  std::vector<int32_t> Cells; // compact indices of the real cells (exterior and 0 excluded)
  std::array<double, 6> MeshBounds{ { 1, -1, 1, -1, 1, -1 } };
  double Clock = Now();

  void Charge(int row)
  {
    const double now = Now();
    (row < 0 ? this->Out.PreparationSeconds : this->Out.Seconds[row]) += now - this->Clock;
    this->Clock = now;
  }
  void Progress(const char* text, double fraction) const
  {
    if (this->Callbacks.Progress)
    {
      this->Callbacks.Progress(text, fraction);
    }
  }
  bool Aborted()
  {
    this->Out.Aborted = this->Out.Aborted || (this->Callbacks.Abort && this->Callbacks.Abort());
    return this->Out.Aborted;
  }
  bool Overlaps(const double b[6]) const
  {
    for (int i = 0; i < 3; ++i)
    {
      if (b[2 * i] > this->MeshBounds[2 * i + 1] || b[2 * i + 1] < this->MeshBounds[2 * i])
      {
        return false;
      }
    }
    return true;
  }
  bool ImageUsable() const { return this->In.HaveImage && this->In.ImageProblem.empty(); }
};

bool BuildTopology(Context& x)
{
  const QualityInput& in = x.In;
  const int64_t np = static_cast<int64_t>(in.Points.size() / 3);
  std::string error;
  x.HaveLabels = in.LabelProblem.empty();
  x.LabelProblem = in.LabelProblem;
  if (x.HaveLabels &&
    !x.Topology.Build(np, in.Triangles, in.Labels, in.BackgroundLabel, error))
  {
    x.HaveLabels = false;
    x.LabelProblem = "the mesh is not a valid tissue mesh: " + error;
  }
  if (!x.HaveLabels)
  {
    // Only the triangle criteria can be measured: the topology with placeholder labels.
    const std::vector<std::array<int64_t, 2>> placeholder(in.Triangles.size(), { { 0, 1 } });
    if (!x.Topology.Build(np, in.Triangles, placeholder, -1, error))
    {
      x.Out.Fatal = "Cannot read the mesh: " + error;
      return false;
    }
    x.Out.Errors.push_back("Only the triangle criteria are computed: " + x.LabelProblem +
      " (expected int64 x2, the labels on either side of each triangle).");
  }
  // Bounds of the points the triangles use.
  for (const auto& t : in.Triangles)
  {
    for (int64_t v : t)
    {
      for (int i = 0; i < 3; ++i)
      {
        const double c = in.Points[3 * v + i];
        if (x.MeshBounds[2 * i] > x.MeshBounds[2 * i + 1])
        {
          x.MeshBounds[2 * i] = x.MeshBounds[2 * i + 1] = c;
        }
        x.MeshBounds[2 * i] = std::min(x.MeshBounds[2 * i], c);
        x.MeshBounds[2 * i + 1] = std::max(x.MeshBounds[2 * i + 1], c);
      }
    }
  }
  if (x.HaveLabels)
  {
    const int32_t nc = static_cast<int32_t>(x.Topology.Labels.size());
    for (int32_t c = 0; c < nc; ++c)
    {
      if (c != x.Topology.Exterior && x.Topology.Labels[c] != 0)
      {
        x.Cells.push_back(c);
      }
    }
  }
  return true;
}

void TriangleRows(Context& x)
{
  auto& rows = x.Out.Rows;
  const double* points = x.In.Points.data();
  const std::string why = "the mesh has no triangles";
  Set(rows[RowTriangle], TriangleQuality(x.Topology, points), why);
  x.Charge(RowTriangle);
  Set(rows[RowTriangleEccentricity], TriangleEccentricityQuality(x.Topology, points), why);
  x.Charge(RowTriangleEccentricity);
  const std::vector<double> areas = TriangleAreas(x.Topology, points);
  Set(rows[RowHomogeneity], SizeHomogeneity(areas), why);
  x.Charge(RowHomogeneity);
  Set(rows[RowHomogeneityRatio], SizeHomogeneityRatio(areas), why);
  x.Charge(RowHomogeneityRatio);
  if (x.In.RefinementRounds > 0)
  {
    // Later rounds refine the whole triangulation again around the cells that failed.
    const std::string note = std::to_string(x.In.RefinementRounds) +
      " extra refinement round(s) of the mesher added " +
      std::to_string(x.In.RefinementTriangles) + " triangles";
    AddNote(rows[RowHomogeneity], note);
    AddNote(rows[RowLightness], note);
  }
}

void CellMeasures(Context& x)
{
  QualityReport& out = x.Out;
  const TissueTopology& topology = x.Topology;
  const double* points = x.In.Points.data();
  const size_t ncell = x.Cells.size();
  out.CellLabel.resize(ncell);
  out.MeshVolume.assign(ncell, NaN);
  out.ImageVolume.assign(ncell, NaN);
  out.HullVolume.assign(ncell, NaN);
  out.Convexity.assign(ncell, NaN);
  out.SurfaceArea.assign(ncell, 0.0);
  out.ExteriorArea.assign(ncell, 0.0);
  out.Dice.assign(ncell, NaN);
  out.VoxelConvexity.assign(ncell, NaN);
  out.Triangles.assign(ncell, 0);
  out.Neighbors.assign(ncell, 0);
  out.OnSurface.assign(ncell, 0);
  out.Closed.assign(ncell, 0);
  out.InImage.assign(ncell, 0);
  out.OnBox.assign(ncell, 0);
  for (size_t i = 0; i < ncell; ++i)
  {
    out.CellLabel[i] = topology.Labels[x.Cells[i]];
  }
  if (!x.HaveLabels)
  {
    return;
  }
  x.Progress("Cell volumes and convex hulls", 0.1);
  const std::vector<double> volumes = CellVolumes(topology, points);
  const std::vector<double> areas = CellSurfaceAreas(topology, points);
  const std::vector<double> triangleAreas = TriangleAreas(topology, points);
  std::vector<std::string> hullErrors(ncell);
  x.Callbacks.For(static_cast<int64_t>(ncell), [&](int64_t begin, int64_t end) {
    std::vector<int32_t> around;
    for (int64_t i = begin; i < end; ++i)
    {
      const int32_t c = x.Cells[i];
      out.Closed[i] = IsCellSurfaceClosed(topology, c) ? 1 : 0;
      out.MeshVolume[i] = out.Closed[i] ? volumes[c] : NaN;
      out.SurfaceArea[i] = areas[c];
      out.Triangles[i] = topology.CellTriangles.Size(c);
      around.clear();
      for (const int32_t* it = topology.CellTriangles.Begin(c); it != topology.CellTriangles.End(c);
           ++it)
      {
        const int32_t t = std::abs(*it) - 1;
        const auto& tc = topology.TriangleCells[t];
        const int32_t other = tc[0] == c ? tc[1] : tc[0];
        if (other == topology.Exterior || topology.Labels[other] == 0)
        {
          out.OnSurface[i] = 1;
          out.ExteriorArea[i] += triangleAreas[t];
        }
        else
        {
          around.push_back(other);
        }
      }
      std::sort(around.begin(), around.end());
      out.Neighbors[i] = std::unique(around.begin(), around.end()) - around.begin();
      out.HullVolume[i] =
        ConvexHullVolume(CellVertexCoordinates(topology, points, c), &hullErrors[i]);
      if (out.Closed[i] && out.HullVolume[i] > 0.0)
      {
        out.Convexity[i] = out.MeshVolume[i] / out.HullVolume[i];
      }
    }
  });
  const int64_t failedHulls =
    std::count_if(hullErrors.begin(), hullErrors.end(), [](const std::string& e) { return !e.empty(); });
  if (failedHulls > 0)
  {
    out.Warnings.push_back("The convex hull failed for " + std::to_string(failedHulls) +
      " cells; they are left out of the convexity criterion.");
  }
}

void CellRows(Context& x)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const size_t ncell = x.Cells.size();
  std::vector<int64_t> open;
  for (size_t i = 0; i < ncell; ++i)
  {
    if (!out.Closed[i])
    {
      open.push_back(out.CellLabel[i]);
    }
  }
  if (!open.empty())
  {
    out.Warnings.push_back(std::to_string(open.size()) + " of " + std::to_string(ncell) +
      " cells are not closed, consistently oriented surfaces (some edge is not used as often in "
      "both directions) (labels " + LabelList(open) + "); they are left out of the volume "
      "criteria (Closed = 0 in the cell table).");
    const std::string note = std::to_string(open.size()) + " open cells left out";
    AddNote(rows[RowRegion], note);
    AddNote(rows[RowConvexity], note);
    AddNote(rows[RowDice], note);
  }
  Set(rows[RowConvexity], CellConvexity(out.MeshVolume, out.HullVolume, out.Closed),
    ncell == 0 ? "the mesh has no cells" : "no closed cell with a solid hull");
  x.Charge(RowConvexity);
  Set(rows[RowLightness], MeshLightness(out.Triangles), "the mesh has no cells");
  x.Charge(RowLightness);
}

void SurfaceArrangementRow(Context& x)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const double* points = x.In.Points.data();
  std::vector<SurfaceCorner> corners = SurfaceCornerAngles(x.Topology, points);
  // Where the image box cuts the tissue, the "exterior" is the end of the image, not the tissue
  // surface: corners there are left out (when the image is known).
  int64_t onBox = 0, spurious = 0, folded = 0;
  std::vector<SurfaceCorner> kept;
  kept.reserve(corners.size());
  for (const SurfaceCorner& c : corners)
  {
    double squares = 0.0;
    for (double a : c.Angles)
    {
      squares += (a - 2.0 * Pi / 3.0) * (a - 2.0 * Pi / 3.0) / 3.0;
    }
    out.CornerDeviation[c.Vertex] = std::sqrt(squares) * 180.0 / Pi;
    const double* p = points + 3 * static_cast<size_t>(c.Vertex);
    if (x.In.HaveImage && x.In.Image.NumberOfVoxels() > 0 &&
      NearImageBox(p, x.In.Image, BoxMarginVoxels))
    {
      out.CornerMark[c.Vertex] = BoxCorner;
      ++onBox;
      continue;
    }
    out.CornerMark[c.Vertex] =
      c.Spurious ? SpuriousCorner : (c.Folded ? FoldedCorner : CountedCorner);
    spurious += c.Spurious ? 1 : 0;
    folded += !c.Spurious && c.Folded ? 1 : 0;
    kept.push_back(c);
  }
  out.SpuriousCorners = spurious;
  out.FoldedCorners = folded;
  out.BoxCorners = onBox;
  Set(rows[RowAngle], SurfaceArrangement(kept),
    "the mesh has no surface corner (3 cells and the exterior) away from the image border");
  if (onBox > 0)
  {
    AddNote(rows[RowAngle], std::to_string(onBox) + " corners at the image border left out");
  }
  if (!kept.empty())
  {
    AddNote(rows[RowAngle], std::to_string(spurious) + " spurious corners (a cell without an "
      "exterior triangle there, angle 0) and " + std::to_string(folded) + " folded corners (an "
      "exterior triangle turned over on the tangent plane) counted");
  }
  x.Charge(RowAngle);
}

// What the label image itself reaches: the convexity of its voxel cells over the cells the
// mesh's row averages, and the arrangement of its corner graph away from the box.
void ImageReferences(Context& x)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const QualityInput& in = x.In;
  const QualityImage& image = in.Image;
  const size_t ncell = x.Cells.size();
  // What the voxels reach: convexity of the voxel cells, over the cells the mesh's row averages.
  x.Progress("Convex hulls of the voxel cells", 0.55);
  out.VoxelConvexity = VoxelCellConvexities(image, out.CellLabel, x.Callbacks.For);
  std::vector<char> useHull(ncell);
  for (size_t i = 0; i < ncell; ++i)
  {
    useHull[i] = out.Closed[i] && out.HullVolume[i] > 0.0 && out.InImage[i];
  }
  rows[RowConvexity].ImageReference = CellConvexity(out.VoxelConvexity, std::vector<double>(ncell, 1.0), useHull).Value;
  // The arrangement of the image's own corner graph, away from the box as for the mesh.
  x.Progress("Corner graph of the image", 0.58);
  ImageCellComplex complex;
  std::string complexError;
  if (ExtractCornerGraph(image, in.BackgroundLabel, x.Callbacks.For, complex, complexError))
  {
    int64_t unmeasured = 0;
    std::vector<SurfaceCorner> graph =
      ImageCornerGraphAngles(complex, in.BackgroundLabel, &unmeasured);
    const size_t all = graph.size();
    graph.erase(std::remove_if(graph.begin(), graph.end(),
                  [&](const SurfaceCorner& c) {
                    return NearImageBox(complex.Corners[c.Vertex].Position.data(), image,
                      BoxMarginVoxels);
                  }),
      graph.end());
    const Score s = SurfaceArrangement(graph);
    rows[RowAngle].ImageReference = s.Value;
    AddNote(rows[RowAngle], "image reference over " + std::to_string(s.Count) +
        " surface corners of the image's corner graph (" + std::to_string(all - graph.size()) +
        " near the box and " + std::to_string(unmeasured) + " without three lines left out)");
  }
  else
  {
    out.Warnings.push_back("The image's corner graph could not be extracted (" + complexError +
      "); Surface arrangement has no image reference.");
  }

}

void ImageRows(Context& x)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const QualityInput& in = x.In;
  const size_t ncell = x.Cells.size();
  const std::string noImage = "no label image connected (Image input)";
  if (!in.HaveImage || !in.ImageProblem.empty())
  {
    if (x.HaveLabels)
    {
      for (int r : { RowRegion, RowDice, RowCoverage })
      {
        NotComputed(rows[r], in.HaveImage ? in.ImageProblem : noImage);
      }
    }
    if (in.HaveImage)
    {
      out.Errors.push_back("The image criteria are not computed: " + in.ImageProblem + ".");
    }
    return;
  }
  const QualityImage& image = in.Image;
  double imageBounds[6];
  for (int i = 0; i < 3; ++i)
  {
    const double a = image.Origin[i], b = a + (image.Dimensions[i] - 1) * image.Spacing[i];
    imageBounds[2 * i] = std::min(a, b) - 0.5 * std::abs(image.Spacing[i]);
    imageBounds[2 * i + 1] = std::max(a, b) + 0.5 * std::abs(image.Spacing[i]);
  }
  if (x.HaveLabels && !x.Overlaps(imageBounds))
  {
    std::ostringstream os;
    const auto& m = x.MeshBounds;
    os << "the mesh (bounds " << m[0] << ".." << m[1] << ", " << m[2] << ".." << m[3] << ", "
       << m[4] << ".." << m[5] << ") and the image (bounds " << imageBounds[0] << ".."
       << imageBounds[1] << ", " << imageBounds[2] << ".." << imageBounds[3] << ", "
       << imageBounds[4] << ".." << imageBounds[5] << ") do not overlap";
    out.Errors.push_back("The image criteria are not computed: " + os.str() + ".");
    for (int r : { RowRegion, RowDice, RowCoverage })
    {
      NotComputed(rows[r], os.str());
    }
    return;
  }
  if (!x.HaveLabels)
  {
    return;
  }
  x.Progress("Image volumes", 0.5);
  const int64_t nvox = image.NumberOfVoxels();
  std::unordered_map<int64_t, int64_t> counts;
  WithLabels(image, [&](const auto* data) { CountLabels(data, nvox, counts); });
  const auto& sp = image.Spacing;
  const double voxelVolume = sp[0] * sp[1] * sp[2];
  std::vector<int64_t> absent;
  for (size_t i = 0; i < ncell; ++i)
  {
    auto it = counts.find(out.CellLabel[i]);
    if (it != counts.end() && it->second > 0)
    {
      out.InImage[i] = 1;
      out.ImageVolume[i] = it->second * voxelVolume;
    }
    else
    {
      absent.push_back(out.CellLabel[i]);
    }
  }
  if (!absent.empty())
  {
    out.Warnings.push_back(std::to_string(absent.size()) + " labels of the mesh are absent from "
      "the image (" + LabelList(absent) + "); they are left out of the image criteria (InImage = "
      "0 in the cell table).");
    const std::string note = std::to_string(absent.size()) + " mesh labels absent from the image";
    AddNote(rows[RowRegion], note);
    AddNote(rows[RowDice], note);
  }
  std::vector<char> useRegion(ncell);
  for (size_t i = 0; i < ncell; ++i)
  {
    useRegion[i] = out.Closed[i] && out.InImage[i];
  }
  Set(rows[RowRegion], RegionConsistency(out.MeshVolume, out.ImageVolume, useRegion),
    "no closed mesh cell is found in the image");
  rows[RowRegion].ImageReference = 1.0; // the image's volumes are the reference themselves
  x.Charge(RowRegion);

  // Coverage: the image's cells that the mesh has.
  int64_t imageCells = 0, meshed = 0;
  for (const auto& kv : counts)
  {
    if (kv.first == in.BackgroundLabel || kv.first == 0)
    {
      continue;
    }
    ++imageCells;
    meshed += x.Topology.CellIndex(kv.first) >= 0 ? 1 : 0;
  }
  if (imageCells > 0)
  {
    Set(rows[RowCoverage], Score{ static_cast<double>(meshed) / imageCells, imageCells }, "");
    rows[RowCoverage].ImageReference = 1.0;
    if (meshed < imageCells)
    {
      AddNote(rows[RowCoverage], std::to_string(imageCells - meshed) + " image cells are not in the mesh");
    }
  }
  else
  {
    NotComputed(rows[RowCoverage], "the image has no cell");
  }
  x.Charge(RowCoverage);

  // The cells the image box cuts (a voxel in its outermost layer).
  std::vector<int64_t> boxLabels;
  WithLabels(image, [&](const auto* data) { LabelsOnBox(data, image.Dimensions, boxLabels); });
  int64_t cut = 0;
  for (size_t i = 0; i < ncell; ++i)
  {
    out.OnBox[i] = std::binary_search(boxLabels.begin(), boxLabels.end(), out.CellLabel[i]) ? 1 : 0;
    cut += out.OnBox[i];
  }

  if (in.ComputeImageReference)
  {
    ImageReferences(x);
  }
  if (cut > 0)
  {
    // Said with the numbers of both groups, so that a reader sees how much the box weighs.
    double sum[2][3] = { { 0, 0, 0 }, { 0, 0, 0 } };
    int64_t n[2][3] = { { 0, 0, 0 }, { 0, 0, 0 } };
    for (size_t i = 0; i < ncell; ++i)
    {
      const int g = out.OnBox[i] ? 0 : 1;
      const double v[3] = { out.Convexity[i], out.VoxelConvexity[i],
        static_cast<double>(out.Triangles[i]) };
      for (int k = 0; k < 3; ++k)
      {
        if (std::isfinite(v[k]))
        {
          sum[g][k] += v[k];
          ++n[g][k];
        }
      }
    }
    auto mean = [&](int g, int k) { return n[g][k] > 0 ? sum[g][k] / n[g][k] : NaN; };
    std::ostringstream convexity, lightness;
    convexity.precision(2);
    convexity << std::fixed << cut << " cells cut by the image box included (mean convexity "
              << mean(0, 0);
    if (n[0][1] > 0 && n[1][1] > 0)
    {
      convexity << ", their voxels " << mean(0, 1) << "; other cells " << mean(1, 0) << " and "
                << mean(1, 1) << ")";
    }
    else
    {
      convexity << "; other cells " << mean(1, 0) << ")";
    }
    lightness.precision(0);
    lightness << std::fixed << cut << " cells cut by the image box included (" << mean(0, 2)
              << " triangles per cell; other cells " << mean(1, 2) << ")";
    AddNote(rows[RowConvexity], convexity.str());
    AddNote(rows[RowLightness], lightness.str());
  }

  x.Charge(RowConvexity);

  if (in.ComputeDice)
  {
    x.Progress("Voxelising the cells (Dice overlap)", 0.6);
    VoxelGrid grid;
    for (int i = 0; i < 3; ++i)
    {
      grid.Dimensions[i] = image.Dimensions[i];
      grid.Spacing[i] = image.Spacing[i];
      grid.Origin[i] = image.Origin[i];
    }
    const double* points = in.Points.data();
    x.Callbacks.For(static_cast<int64_t>(ncell), [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i)
      {
        if (!useRegion[i])
        {
          continue;
        }
        const int64_t label = out.CellLabel[i];
        int64_t inter = 0;
        const int64_t inside = RasterizeCell(x.Topology, points, x.Cells[i], grid,
          [&](int64_t first, int64_t length) {
            WithLabels(image, [&](const auto* data) { inter += CountMatches(data, first, length, label); });
          });
        const double imageCount = out.ImageVolume[i] / voxelVolume;
        out.Dice[i] = 2.0 * inter / (inside + imageCount);
      }
    });
    Set(rows[RowDice], MeanOver(out.Dice, useRegion), "no closed mesh cell is found in the image");
    rows[RowDice].ImageReference = 1.0;
    x.Charge(RowDice);
  }
  else
  {
    NotComputed(rows[RowDice], "ComputeDice is off");
  }
}

void CornerRows(Context& x)
{
  auto& rows = x.Out.Rows;
  const QualityInput& in = x.In;
  if (!x.HaveLabels)
  {
    return;
  }
  const int64_t ncorner = static_cast<int64_t>(in.Corners.size() / 3);
  if (!in.HaveCorners || ncorner == 0)
  {
    const std::string why =
      in.HaveCorners ? "the Corners input has no points" : "no image corners connected (Corners input)";
    NotComputed(rows[RowPoint], why);
    NotComputed(rows[RowPointSameLabels], why);
    return;
  }
  x.Progress("Corner distances", 0.8);
  double cornerBounds[6] = { 1, -1, 1, -1, 1, -1 };
  for (int64_t c = 0; c < ncorner; ++c)
  {
    for (int i = 0; i < 3; ++i)
    {
      const double v = in.Corners[3 * c + i];
      cornerBounds[2 * i] = c == 0 ? v : std::min(cornerBounds[2 * i], v);
      cornerBounds[2 * i + 1] = c == 0 ? v : std::max(cornerBounds[2 * i + 1], v);
    }
  }
  if (!x.Overlaps(cornerBounds))
  {
    x.Out.Warnings.push_back("The image corners and the mesh do not overlap: the interest point "
                             "criterion will be low; are they from the same image?");
    AddNote(rows[RowPoint], "corners and mesh do not overlap");
  }
  double voxelSize = 1.0;
  if (in.HaveImage)
  {
    const auto& s = in.Image.Spacing;
    voxelSize = std::min({ s[0], s[1], s[2] });
  }
  const MeshCorners meshCorners = FindMeshCorners(x.Topology, in.Points.data());
  Set(rows[RowPoint], InterestPointPreservation(in.Corners, meshCorners.Coordinates, voxelSize),
    "the mesh has no corner (vertex of 4 or more cells)");
  rows[RowPoint].ImageReference = 1.0; // the image's corners are at distance 0 of themselves
  x.Charge(RowPoint);
  if (!in.HaveCornerLabels)
  {
    NotComputed(rows[RowPointSameLabels], "the corners have no CornerLabels (int x4) array");
    return;
  }
  int64_t matched = 0;
  Set(rows[RowPointSameLabels],
    InterestPointPreservationSameLabels(
      in.Corners, in.CornerLabels, meshCorners, in.BackgroundLabel, voxelSize, &matched),
    "no image corner has a mesh corner with the same 4 labels");
  AddNote(rows[RowPointSameLabels], std::to_string(matched) + " of " + std::to_string(ncorner) +
      " image corners matched by labels");
  rows[RowPointSameLabels].ImageReference = 1.0;
  x.Charge(RowPointSameLabels);

}

void Compute(Context& x)
{
  if (!BuildTopology(x))
  {
    return;
  }
  x.Out.CornerMark.assign(x.In.Points.size() / 3, NotASurfaceCorner);
  x.Out.CornerDeviation.assign(x.In.Points.size() / 3, NaN);
  if (x.Aborted())
  {
    return;
  }
  x.Progress("Triangle criteria", 0.1);
  x.Charge(-1);
  TriangleRows(x);
  CellMeasures(x);
  if (x.HaveLabels)
  {
    CellRows(x);
    SurfaceArrangementRow(x);
  }
  else
  {
    for (int r : { RowRegion, RowPoint, RowConvexity, RowAngle, RowLightness, RowDice,
           RowPointSameLabels, RowCoverage })
    {
      NotComputed(x.Out.Rows[r], x.LabelProblem);
    }
  }
  if (x.Aborted())
  {
    return;
  }
  x.Charge(-1);
  ImageRows(x);
  if (x.Aborted())
  {
    return;
  }
  x.Charge(-1);
  CornerRows(x);
  x.Charge(-1);
}
} // namespace

const char* CriterionRowName(int row)
{
  return row >= 0 && row < NumberOfCriterionRows ? RowNames[row] : nullptr;
}

QualityReport ComputeTissueQuality(const QualityInput& input, const QualityCallbacks& callbacks)
{
  QualityReport report;
  Context context{ input, callbacks, report };
  try
  {
    Compute(context);
  }
  catch (const std::exception& e)
  {
    report.Fatal = std::string("Quality criteria failed: ") + e.what();
  }
  catch (...)
  {
    report.Fatal = "Quality criteria failed with an unknown error.";
  }
  return report;
}

} // namespace quality
} // namespace tissuemesh
