// SPDX-License-Identifier: BSD-3-Clause
// The whole scoring of a tissue mesh, without VTK: the criteria rows (value, count, note and
// what the image itself reaches), the per-cell measures and the per-point corner marks that
// TissueQualityMetrics writes into its three outputs. The VTK class only reads its inputs into a
// QualityInput and copies the QualityReport into tables and arrays.
#ifndef TissueQuality_h
#define TissueQuality_h

#include "ParallelRange.h"
#include "StageCallbacks.h"
#include "LabelImageBuffer.h"
#include "LabelImageView.h"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace quality
{

/// The rows of the criteria table, in order (the first seven are the paper's).
enum CriterionRow
{
  RowRegion = 0,
  RowPoint,
  RowConvexity,
  RowAngle,
  RowTriangle,
  RowHomogeneity,
  RowLightness,
  RowDice,
  RowPointSameLabels,
  RowTriangleEccentricity,
  RowHomogeneityRatio,
  RowCoverage,
  NumberOfCriterionRows
};
const char* CriterionRowName(int row);

/// One row of the criteria table.
struct Criterion
{
  double Value = std::numeric_limits<double>::quiet_NaN();
  int64_t Count = 0;
  bool Computed = false;
  std::string Note;
  /// The value the label image itself reaches (NaN where none is defined or no image is given).
  double ImageReference = std::numeric_limits<double>::quiet_NaN();
};

/// Per-point mark of the corner output array `SurfaceCorner` (0 for every other point).
enum SurfaceCornerMark : uint8_t
{
  NotASurfaceCorner = 0,
  CountedCorner = 1,  ///< a surface corner the arrangement criterion averages
  SpuriousCorner = 2, ///< counted, but one of its cells has no exterior triangle there (angle 0)
  BoxCorner = 3,      ///< on the image box: left out
  FoldedCorner = 4    ///< counted, not spurious, but the surface folds over there
};

/// Surface corners less than this many voxels (of each axis) beyond the outermost voxel layer of
/// the image, that is less than 3 voxels from its outer faces, are where the image border, not
/// the tissue surface, cuts the cells (the measurements behind the margin are in the Quality
/// README).
constexpr double BoxMarginVoxels = 2.0;

struct QualityInput
{
  /// The mesh: x,y,z per point, triangles, and the two labels of each triangle (winding from
  /// Labels[t][0] to Labels[t][1]). LabelProblem non-empty: the labels are unusable (it says
  /// why), and only the triangle criteria are computed.
  std::vector<double> Points;
  std::vector<std::array<int64_t, 3>> Triangles;
  std::vector<std::array<int64_t, 2>> Labels;
  std::string LabelProblem;
  int64_t BackgroundLabel = DefaultBackgroundLabel;

  /// The label image (Data null: none connected); ImageProblem non-empty: it is unusable.
  LabelImageBuffer Image;
  bool HaveImage = false;
  std::string ImageProblem;

  /// The image corners (x,y,z each) and, when HaveCornerLabels, their 4 labels each.
  bool HaveCorners = false;
  std::vector<double> Corners;
  bool HaveCornerLabels = false;
  std::vector<std::array<int64_t, 4>> CornerLabels;

  bool ComputeDice = true;
  /// Compute the ImageReference column (voxel cell convexity, the image's corner graph).
  bool ComputeImageReference = true;
  /// What the mesher reported: refinement rounds after the first and the triangles they added.
  int RefinementRounds = 0;
  int64_t RefinementTriangles = 0;
};

struct QualityReport
{
  std::vector<Criterion> Rows = std::vector<Criterion>(NumberOfCriterionRows);
  /// Per real cell (exterior excluded), in label order.
  std::vector<int64_t> CellLabel;
  std::vector<double> MeshVolume, ImageVolume, HullVolume, Convexity, SurfaceArea, ExteriorArea,
    Dice, VoxelConvexity;
  std::vector<int64_t> Triangles, Neighbors;
  std::vector<char> OnSurface, Closed, InImage, OnBox;
  /// Per mesh point: a SurfaceCornerMark, and at surface corners the rms deviation of the three
  /// angles from 120 degrees, in degrees (NaN elsewhere).
  std::vector<uint8_t> CornerMark;
  std::vector<double> CornerDeviation;
  int64_t SpuriousCorners = 0, FoldedCorners = 0, BoxCorners = 0;
  /// Warnings and errors for the VTK error mechanism (errors do not stop the scoring);
  /// Fatal non-empty: nothing could be scored.
  std::vector<std::string> Warnings, Errors;
  std::string Fatal;
  bool Aborted = false;
  /// Wall-clock seconds of each row and of the shared preparation (for benchmarks).
  std::array<double, 16> Seconds{};
  double PreparationSeconds = 0.0;
};

/// Scores the mesh. Never throws out of it: an exception becomes Fatal.
QualityReport ComputeTissueQuality(const QualityInput& input, const StageCallbacks& callbacks);

} // namespace quality
} // namespace tissuemesh

#endif
