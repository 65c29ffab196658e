// SPDX-License-Identifier: BSD-3-Clause
// The scoring of a tissue mesh (see TissueQuality.h): one function per group of rows, called in
// the order of the table.
#include "TissueQuality.h"
#include "TissueQualityRows.h"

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
namespace rows
{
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

} // namespace rows

namespace
{
using namespace rows;

const char* const RowNames[NumberOfCriterionRows] = { "Region consistency",
  "Interest point preservation", "Cell convexity", "Surface arrangement", "Triangle quality",
  "Size homogeneity", "Mesh lightness", "Region consistency (Dice)",
  "Interest point preservation (same labels)", "Triangle quality (1 - 2 x eccentricity)",
  "Size homogeneity (1 - std/mean/sqrt2)", "Cell coverage" };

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

QualityReport ComputeTissueQuality(const QualityInput& input, const StageCallbacks& callbacks)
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
