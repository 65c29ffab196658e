// SPDX-License-Identifier: BSD-3-Clause
// The rows of TissueQuality that read the label image: Region consistency, Cell coverage, the
// Dice overlap, the notes on the cells the image box cuts, and what the image itself reaches.
#include "ImageReference.h"
#include "LabelVoxelCounts.h"
#include "TissueQualityRows.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

namespace tissuemesh
{
namespace quality
{
namespace rows
{
namespace
{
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

// What the label image itself reaches: the convexity of its voxel cells over the cells the
// mesh's row averages, and the arrangement of its corner graph away from the box.
void ImageReferences(Context& x, bool haveExterior)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const QualityInput& in = x.In;
  const LabelImageBuffer& image = in.Image;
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
  if (!haveExterior)
  {
    return; // no tissue surface, no arrangement to compare with (OnlyTheBoxIsSurface)
  }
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

// Cell coverage: the image's cells that the mesh has.
void CoverageRow(Context& x, const std::unordered_map<int64_t, int64_t>& counts)
{
  auto& rows = x.Out.Rows;
  const QualityInput& in = x.In;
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

}

// The notes on the cells the image box cuts, with both groups' means.
void BoxNotes(Context& x, int64_t cut)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const size_t ncell = x.Cells.size();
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

}

// The Dice overlap of each closed cell found in the image with its voxels.
void DiceRow(Context& x, const std::vector<char>& useRegion, double voxelVolume)
{
  auto& rows = x.Out.Rows;
  QualityReport& out = x.Out;
  const QualityInput& in = x.In;
  const LabelImageBuffer& image = in.Image;
  const size_t ncell = x.Cells.size();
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

// A block of tissue with no exterior voxel: its only surface is the image box, so none of the
// mesh's surface corners is the tissue's, wherever Mesh_3's box faces lie.
void OnlyTheBoxIsSurface(Context& x)
{
  QualityReport& out = x.Out;
  for (uint8_t& mark : out.CornerMark)
  {
    if (mark == SpuriousCorner || mark == FoldedCorner || mark == CountedCorner)
    {
      mark = BoxCorner;
      ++out.BoxCorners;
    }
  }
  out.SpuriousCorners = 0;
  out.FoldedCorners = 0;
  NotComputed(out.Rows[RowAngle],
    "the image has no exterior voxel: the tissue's only surface is the image box");
}

} // namespace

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
  const LabelImageBuffer& image = in.Image;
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
  const bool haveExterior = counts.count(0) > 0 || counts.count(in.BackgroundLabel) > 0;
  if (!haveExterior)
  {
    OnlyTheBoxIsSurface(x);
  }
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

  CoverageRow(x, counts);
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
    ImageReferences(x, haveExterior);
  }
  BoxNotes(x, cut);
  x.Charge(RowConvexity);
  DiceRow(x, useRegion, voxelVolume);
}

} // namespace rows
} // namespace quality
} // namespace tissuemesh
