// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class EnergyMeshOptimizer
 * @brief Moves the vertices of a tissue mesh to minimise the energy of Cerutti & Godin (2015,
 * section 4): image attachment + shape prior + triangle regularity. Topology is unchanged.
 *
 * Inputs:
 * - port 0 `Input`: the tissue mesh (CellComplexMesher port 0): triangles only, cell array
 *   `CellLabels` (integer x2, the cells on either side, exterior = BackgroundLabel or 0).
 * - port 1 `Gradient` (optional): the pseudo-gradient image (LabelGradientFilter port 0) with the
 *   point array `LabelGradient`. Without it the image terms are off. Its smallest spacing is the
 *   voxel of MaximumStep; without it the voxel is 1 physical unit. Its field arrays
 *   `CellVolumeLabels` and `CellVolumes` (which LabelGradientFilter writes) are the image volumes
 *   of the cells for VolumeConstraint; without them the volumes are left free (a warning says
 *   so when VolumeConstraint is not 0). A mesh whose cells differ from them by more than 25 % on
 *   average gets a warning too: its Gradient was likely computed from another image.
 * - port 2 `Corners` (optional): image cell corners (LabelGradientFilter port 1), point array
 *   `CornerLabels` (integer x4). Without it no corner is matched and all corners follow forces.
 *
 * Energy and step: see MeshOptimization.h. Lengths are divided by LengthUnit (by default the
 * mean edge length of the input mesh), so a mesh gives the same result whatever its physical
 * scale; MaximumStep is in voxels of the Gradient image.
 * Mesh corners whose sorted label tuple matches an image corner travel linearly to it over the
 * iterations and feel no force (CornerMatching.h); other vertices follow
 * P <- P - min(1, MaximumStep / |dE/dP|) dE/dP.
 *
 * A gradient image that does not cover every vertex is sampled clamped onto its box (no image
 * force across the border) with a warning that says how many vertices lie more than one voxel
 * outside; an image that covers no vertex at all is an error. Negative weights, step or iterations are clamped
 * to 0 by the setters.
 *
 * Output: the input mesh with optimised points (float64) and the same arrays, plus
 * - point array `Displacement` (float64 x3): output minus input position, physical units;
 * - field arrays, Iterations + 1 values each (entry i: after i iterations; entry 0 = input), in
 *   units of LengthUnit: `EnergyGradient`, `EnergyPlanarity`, `EnergyLine`, `EnergyQuality`,
 *   `EnergySize` (each term unweighted) and `EnergyTotal` (the weighted sum that is descended);
 * - field arrays `RejectedMoves` (int64, per iteration: moves cancelled by the fold-over
 *   safeguard), `InvertedTriangles` and `DegenerateTriangles` (int64, final counts against the
 *   input: normal turned by more than 90 degrees; area below 1e-6 of the mean input area),
 *   `MatchedCorners` (int64), `OptimizerLengthUnit` (float64, the physical length the energies were
 *   measured in), `OptimizerVoxelSize` (float64, the physical voxel of MaximumStep),
 *   `VolumeError` (float64, Iterations + 1 values: mean |V_mesh - V_image| / V_image over the
 *   constrained cells), `VolumeTargets` (int64, the number of constrained cells).
 */
#ifndef EnergyMeshOptimizer_h
#define EnergyMeshOptimizer_h

#include "TissueMeshFiltersModule.h"
#include "vtkPolyDataAlgorithm.h"

#include <array>
#include <cstdint>
#include <vector>

class vtkImageData;
namespace tissuemesh
{
class LabelGradientField;
struct CornerMatch;
struct OptimizerSettings;
class MeshOptimizer;
struct EnergyValues;
class TissueTopology;
}

class TISSUEMESHFILTERS_EXPORT EnergyMeshOptimizer : public vtkPolyDataAlgorithm
{
public:
  static EnergyMeshOptimizer* New();
  vtkTypeMacro(EnergyMeshOptimizer, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The pseudo-gradient image (port 1) and the image corners (port 2), both optional.
  void SetGradientConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetCornersConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(2, output); }

  /// Number of descent iterations (default 20, the paper's).
  vtkSetClampMacro(Iterations, int, 0, 100000);
  vtkGetMacro(Iterations, int);

  /// Fraction of each cell's volume error, against its volume in the image, that is removed
  /// after every step (default 1; beyond the paper; 0 leaves the volumes free as the paper does).
  /// The paper's image term cannot hold walls that are already within a voxel of the image (its
  /// field is nearly flat there), so the shape and regularity terms shift them and the cells'
  /// volumes drift; the constraint adds to each step the smallest move that puts the volumes
  /// back (VolumeConstraint.h). Needs the CellVolumes of the Gradient input.
  vtkSetClampMacro(VolumeConstraint, double, 0.0, 1.0);
  vtkGetMacro(VolumeConstraint, double);

  /// Largest move of a vertex per iteration, sigma_v, in voxels of the gradient image's smallest
  /// spacing (physical units without a gradient image). Default 1.0.
  vtkSetClampMacro(MaximumStep, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumStep, double);

  /// Give each vertex its own step bound, at most MaximumStep (default on; beyond the paper):
  /// halved when the vertex's gradient turns back (it stepped over its minimum), grown by 1.2
  /// otherwise. With the paper's fixed bound nearly every vertex moves the full MaximumStep at
  /// every iteration (its gradient is larger than the bound) and ends up to a voxel from where
  /// the energy is lowest, swinging around it. Off gives the paper's step.
  vtkSetMacro(AdaptiveStep, bool);
  vtkGetMacro(AdaptiveStep, bool);
  vtkBooleanMacro(AdaptiveStep, bool);

  /// Physical length in which the energies are measured (default 0: the mean edge length of the
  /// input mesh). The paper gives its weights without a unit, and its terms scale differently
  /// with length (triangle quality and image pull grow as the unit shrinks, the size term shrinks,
  /// planarity and line do not change), so the weights balance only in a unit tied to the mesh.
  /// The mean edge length makes the result independent of the physical scale and of the image's
  /// resolution. MaximumStep stays in voxels. Negative values are clamped to 0.
  vtkSetClampMacro(LengthUnit, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(LengthUnit, double);

  /// Weight of the image attachment term -|grad S| (default 0.17). 0 switches it off.
  vtkSetClampMacro(GradientWeight, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GradientWeight, double);
  /// Weight of the interface planarity term (default 0.47).
  vtkSetClampMacro(PlanarityWeight, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(PlanarityWeight, double);
  /// Weight of the junction line (Laplacian) term (default 1.3).
  vtkSetClampMacro(LineWeight, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(LineWeight, double);
  /// Weight of the triangle quality (sum of sines) term (default 2.0).
  vtkSetClampMacro(QualityWeight, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(QualityWeight, double);
  /// Weight of the triangle size homogeneity term (default 0.005).
  vtkSetClampMacro(SizeWeight, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SizeWeight, double);

  /// Exterior label (default 1); label 0 is exterior too.
  vtkSetMacro(BackgroundLabel, vtkTypeInt64);
  vtkGetMacro(BackgroundLabel, vtkTypeInt64);

  /// Cancel, for one iteration, the moves that would invert a triangle or collapse it to below
  /// 1 % of its input area (default on). Off gives the paper's plain descent.
  vtkSetMacro(PreventFoldOvers, bool);
  vtkGetMacro(PreventFoldOvers, bool);
  vtkBooleanMacro(PreventFoldOvers, bool);

  /// Keep the vertices that lie on the Gradient image's box (the closure of the cells the image
  /// border cuts, within 0.6 voxel of a box face) on that face: they only slide within it, and
  /// the box triangles are left out of the mean plane of the cells' outer surface (default on).
  /// Off treats them like the tissue surface, as the paper does.
  vtkSetMacro(KeepImageBorder, bool);
  vtkGetMacro(KeepImageBorder, bool);
  vtkBooleanMacro(KeepImageBorder, bool);

  /// Largest accepted MaximumStep (voxels), weight, and LengthUnit (physical units): RequestData
  /// refuses larger values, and NaN, with an error (the setters' clamps let NaN through). The
  /// Get<Property>Limit() getters give them to ParaView's range domains and their test.
  static constexpr double MaximumStepLimit = 1000.0;
  static constexpr double WeightLimit = 1.0e6;
  static constexpr double LengthUnitLimit = 1.0e30;
  double GetMaximumStepLimit() const { return MaximumStepLimit; }
  double GetLengthUnitLimit() const { return LengthUnitLimit; }
  double GetGradientWeightLimit() const { return WeightLimit; }
  double GetPlanarityWeightLimit() const { return WeightLimit; }
  double GetLineWeightLimit() const { return WeightLimit; }
  double GetQualityWeightLimit() const { return WeightLimit; }
  double GetSizeWeightLimit() const { return WeightLimit; }
  /// Keep the mesh's protected junction structure (point array `JunctionLine` not -1): its
  /// corners do not move unless they are matched to an image corner, towards which they travel,
  /// and the vertices of its lines move only along their line (the vertices between two
  /// junction neighbours; the others are held). Default on. Without the array this has no effect.
  vtkSetMacro(HoldJunctions, bool);
  vtkGetMacro(HoldJunctions, bool);
  vtkBooleanMacro(HoldJunctions, bool);

protected:
  EnergyMeshOptimizer();
  ~EnergyMeshOptimizer() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // The defaults of the settings that the VTK-free optimiser shares come from
  // tissuemesh::OptimizerSettings (MeshOptimization.h), set in the constructor.
  int Iterations;
  double VolumeConstraint;
  double MaximumStep = 1.0; // voxels; OptimizerSettings::MaximumStep is in length units
  bool AdaptiveStep;
  double LengthUnit = 0.0;
  double GradientWeight;
  double PlanarityWeight;
  double LineWeight;
  double QualityWeight;
  double SizeWeight;
  vtkTypeInt64 BackgroundLabel; // tissuemesh::DefaultBackgroundLabel (LabelImageView.h)
  bool PreventFoldOvers;
  bool KeepImageBorder;
  bool HoldJunctions = true;

private:
  int Execute(vtkInformationVector** inputVector, vtkInformationVector* outputVector);
  /// The input mesh's triangles, their labels and its points, checked; false after an error.
  bool ReadMesh(vtkPolyData* input, std::vector<std::array<int64_t, 3>>& triangles,
    std::vector<std::array<int64_t, 2>>& labels, std::vector<double>& physical);
  /// The Gradient input as a field to sample, and its smallest spacing; false after an error.
  bool ReadGradient(vtkImageData* gradientImage, double unit,
    tissuemesh::LabelGradientField& field, std::vector<float>& converted, double& voxel);
  /// False, with an error, when the Gradient image holds no vertex of the mesh.
  bool CheckFieldCovers(const tissuemesh::LabelGradientField& field,
    const tissuemesh::TissueTopology& topology, const std::vector<double>& points);
  /// The optimiser's settings from the properties (MaximumStep from voxels to `unit`).
  tissuemesh::OptimizerSettings Settings(double voxel, double unit) const;
  /// The cells' image volumes by compact cell index, in `unit` cubed; empty with a warning.
  std::vector<double> ImageVolumes(vtkImageData* gradientImage,
    const tissuemesh::TissueTopology& topology, double unit);
  /// What the run did, as field arrays of the output, and the warnings it calls for.
  void AddRunRecord(const tissuemesh::MeshOptimizer& optimizer,
    const std::vector<tissuemesh::EnergyValues>& history, const std::vector<int64_t>& rejected,
    double unit, double voxel, vtkPolyData* output);
  /// The Corners input matched to mesh corners; false after an error.
  bool MatchImageCorners(vtkPolyData* corners, const tissuemesh::TissueTopology& topology,
    const std::vector<double>& points, double unit, std::vector<tissuemesh::CornerMatch>& matches);
  // Reports the first real setting that is not a number within its range (NaN, infinity).
  bool CheckSettings();

  EnergyMeshOptimizer(const EnergyMeshOptimizer&) = delete;
  void operator=(const EnergyMeshOptimizer&) = delete;
};

#endif
