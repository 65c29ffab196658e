// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class TissueQualityMetrics
 * @brief Scores a tissue mesh on the seven quality criteria of Cerutti & Godin (2015).
 *
 * Inputs:
 * - port 0 `Input`: a tissue mesh (vtkPolyData of triangles with the cell array `CellLabels`,
 *   int x2, the labels on either side of each triangle, its winding pointing from
 *   CellLabels[0] to CellLabels[1]).
 * - port 1 `Image` (optional): the segmented label image the mesh was built from (integer point
 *   scalars; the active scalars unless SetInputArrayToProcess(0, ...) names another array).
 * - port 2 `Corners` (optional): the image's cell corners, points with `CornerLabels` (int x4),
 *   as LabelGradientFilter's port 1 gives them.
 *
 * Output port 0, `Criteria`: a vtkTable, one row per criterion with columns `Criterion`
 * (string), `Value` (0..1, 1 best), `Target` (acceptability threshold), `Computed` (1 when the
 * value was measured, 0 when its inputs are missing; Value is then NaN), `Count` (how many
 * cells, triangles or corners the value averages) and `Note` (what was excluded, or why it was
 * not computed). Rows, in this order:
 *  1. `Region consistency`: 1 - mean |V_mesh - V_image| / V_image over the closed mesh cells
 *     found in the image (needs Image).
 *  2. `Interest point preservation`: min(1, sqrt 3 / mean distance, in voxels of the image's
 *     smallest spacing (1 without an image), from each image corner to the nearest mesh corner,
 *     whatever its labels) (needs Corners). Any corner, as the paper's formula reads; the
 *     label-matched reading is the extra row below.
 *  3. `Cell convexity`: mean V_mesh / V_hull over the closed cells (hull of the cell's vertices,
 *     CGAL convex_hull_3).
 *  4. `Surface arrangement`: the paper's angle formula on the surface corners (3 cells and the
 *     exterior); tangent plane normal = mean of the unit exterior-facing triangle normals there.
 *     With an image, corners less than 3 voxels from its outer faces are left out: there the
 *     image border, not the tissue surface, cuts the cells. An image with no exterior voxel (a
 *     block cut from inside a tissue) has no tissue surface: the row is not computed.
 *  5. `Triangle quality`: mean (2 / (3 sqrt 3)) (sin A + sin B + sin C) over all triangles.
 *  6. `Size homogeneity`: min(1, sqrt 2 - std(A) / mean(A)) over all triangle areas.
 *  7. `Mesh lightness`: min(1, 152 / mean number of triangles per cell).
 * then the authors' code variants and extras:
 *  8. `Region consistency (Dice)`: mean over cells of the Dice overlap 2|M n S| / (|M| + |S|)
 *     between the voxels inside the mesh cell and the cell's voxels (needs Image).
 *  9. `Interest point preservation (same labels)`: as row 2, but the nearest mesh corner with
 *     the same 4 labels; image corners without such a mesh corner are left out (Count says how
 *     many were matched).
 * 10. `Triangle quality (1 - 2 x eccentricity)`, eccentricity = 1 - the sine quality.
 * 11. `Size homogeneity (1 - std/mean/sqrt2)`.
 * 12. `Cell coverage`: fraction of the image's cells that the mesh has (needs Image).
 * Criteria are clamped to [0, 1].
 *
 * Targets: the paper draws acceptability ranges (green bands) in its Figures 4 and 10 "based on
 * typical values on reference quality meshes" but prints no number, so every row carries the
 * same target, TargetValue (0.8 by default). (The paper's remark that its empirical facet
 * distance gives a lightness of 0.95 to 1 describes its default mesh, not a threshold.)
 *
 * Output port 1, `Cells`: a vtkTable, one row per cell of the mesh (exterior excluded):
 * `Label`, `MeshVolume` (divergence theorem on the closed oriented surface; NaN when the cell is
 * not closed), `ImageVolume` (voxel count x voxel volume; NaN without image), `HullVolume`,
 * `Convexity`, `Triangles`, `Neighbors` (adjacent cells, exterior not counted), `SurfaceArea`,
 * `ExteriorArea` (area shared with the exterior), `OnSurface` (1 when the cell touches the
 * exterior), `Closed`, `InImage` (1 when the label has voxels in the image), `Dice` (NaN
 * without image). Volumes and areas are in physical units (the mesh's).
 *
 * Output port 2, `Mesh`: the input mesh with two point arrays: `SurfaceCorner` (0 for other
 * points; 1 a surface corner the arrangement averages; 2 such a corner that is spurious: one of
 * its three cells has no exterior triangle there and counts with an angle of 0; 3 a surface
 * corner on the image box (or anywhere, in an image with no exterior voxel), left out; 4 a
 * counted corner, not spurious, where an exterior triangle is turned over on the tangent plane,
 * so that the surface folds) and
 * `SpuriousCorner` (1 where SurfaceCorner is 2), and `CornerAngleDeviation`: at each surface
 * corner the rms deviation of its three angles from 120 degrees, in degrees (NaN elsewhere).
 *
 * The criteria table also has the column `ImageReference`: the value the label image itself
 * reaches (1 for the volume, corner and coverage rows; the convexity of the voxel cells; the
 * arrangement of the image's corner graph; NaN for the triangle rows). Its field data hold
 * `SpuriousCorners`, `FoldedCorners`, `BoxCorners` and `TissueMeshVersion` (git describe of the build).
 * Cells cut by the image box are counted in the convexity and lightness rows (their Note says
 * how many); the cell table marks them (`OnImageBox`) and gives `VoxelConvexity`.
 *
 * A cell whose surface is not closed and consistently oriented (each edge used as often in both
 * directions; non-manifold edges where a cell touches itself are fine) is reported (Closed = 0), left out
 * of the volume criteria, and counted in a warning. Mesh labels absent from the image are left
 * out of the image criteria and reported. Without `CellLabels` only the triangle criteria are
 * computed. Per-cell work (hulls, voxelisation) runs in parallel with vtkSMPTools; the results do
 * not depend on the number of threads.
 */
#ifndef TissueQualityMetrics_h
#define TissueQualityMetrics_h

#include "TissueMeshFiltersModule.h"
#include "vtkTableAlgorithm.h"

class vtkDataArray;
class vtkImageData;

class TISSUEMESHFILTERS_EXPORT TissueQualityMetrics : public vtkTableAlgorithm
{
public:
  static TissueQualityMetrics* New();
  vtkTypeMacro(TissueQualityMetrics, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Label of the exterior (outside the tissue) in the mesh, the image and the corners; label 0
  /// is read as exterior too in the image and the corners. Default 1.
  vtkSetMacro(BackgroundLabel, vtkTypeInt64);
  vtkGetMacro(BackgroundLabel, vtkTypeInt64);

  /// Acceptability threshold written in the `Target` column of every criterion. Default 0.8.
  vtkSetClampMacro(TargetValue, double, 0.0, 1.0);
  vtkGetMacro(TargetValue, double);

  /// Compute the Dice overlap row and column (voxelises every cell, the costliest criterion).
  /// Default on.
  vtkSetMacro(ComputeDice, bool);
  vtkGetMacro(ComputeDice, bool);
  vtkBooleanMacro(ComputeDice, bool);

  /// Compute the ImageReference column: the convexity of the voxel cells and the arrangement of
  /// the image's corner graph (about as long as the other criteria together;
  /// Filters/Quality/README.md). Default on.
  vtkSetMacro(ComputeImageReference, bool);
  vtkGetMacro(ComputeImageReference, bool);
  vtkBooleanMacro(ComputeImageReference, bool);

  /// Convenience: connect the label image (port 1) and the image corners (port 2).
  void SetImageConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetCornersConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(2, output); }

  /// Wall-clock seconds spent on one criterion row in the last run (0 when not computed), and
  /// on reading the mesh and building its topology, which all criteria share. The per-cell
  /// measures (closure, volumes, hulls) count for Cell convexity, the label count of the image
  /// for Region consistency. For benchmarks; not part of the output, which stays identical
  /// from run to run.
  double GetCriterionSeconds(int row) const;
  vtkGetMacro(PreparationSeconds, double);

  /// The criterion names, in row order (the first seven are the paper's).
  static const char* CriterionName(int row);
  static int NumberOfCriteria();

  /// The library's version (git describe when the build was configured).
  static const char* GetLibraryVersion();

protected:
  TissueQualityMetrics();
  ~TissueQualityMetrics() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // BackgroundLabel, ComputeDice and ComputeImageReference: the defaults of
  // tissuemesh::quality::QualityInput (TissueQuality.h), set in the constructor.
  vtkTypeInt64 BackgroundLabel;
  double TargetValue = 0.8;
  bool ComputeDice;
  bool ComputeImageReference;
  double PreparationSeconds = 0.0;
  double Seconds[16] = { 0 };

private:
  vtkDataArray* LabelArray(vtkImageData* image);

  TissueQualityMetrics(const TissueQualityMetrics&) = delete;
  void operator=(const TissueQualityMetrics&) = delete;
};

#endif
