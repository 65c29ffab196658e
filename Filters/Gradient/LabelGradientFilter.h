// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class LabelGradientFilter
 * @brief The image attachment field of a label image and its cell corners (paper section 4.2.1).
 *
 * Input: a 3-D label image (vtkImageData; the array chosen with SetInputArrayToProcess(0, ...),
 * by default the point scalars), one integer component of 8, 16, 32 or 64 bits, signed or not.
 * BackgroundLabel and 0 are the exterior of the tissue; every other value is a cell.
 *
 * Output port 0, the pseudo-gradient: an image on the input's grid (extent, origin, spacing,
 * direction) with point arrays
 * - `LabelGradient` (float32): for each voxel, the number of distinct labels in the ball of
 *   radius Radius around it (the exterior counted as one label, the number doubled when the ball
 *   holds exterior), smoothed by a Gaussian of standard deviation Radius. Radius is in voxels of
 *   the smallest spacing: the ball and the Gaussian are physical (round in micrometres) when the
 *   spacing is anisotropic. The ball is clipped to the image (the image border is not exterior);
 *   the Gaussian is cut at 3 standard deviations and renormalised at the image border. Before
 *   smoothing the value is 1 deep inside a cell, 2 deep in the exterior, 2 on an interface
 *   between two cells, 4 on the tissue surface, 6 on a surface junction, 8 at a surface corner.
 * - `LabelGradientVector` (float32 x3, unless ComputeGradientVectors is off): the gradient of
 *   LabelGradient in physical units (per unit of length of the spacing), central differences
 *   inside, one-sided at the image border.
 * The value ranges of both arrays are computed here and cached in the arrays (ArrayRanges.h),
 * so that ParaView does not scan 63 M voxels again in its unoptimised VTK.
 * and field arrays `CellVolumeLabels` (int64, ascending) and `CellVolumes` (float64): every
 * cell label of the image (BackgroundLabel and 0 left out) and its volume, voxel count x voxel
 * volume. EnergyMeshOptimizer holds the mesh cells at these volumes (its VolumeConstraint);
 * they travel with the pseudo-gradient so the optimiser needs no fourth input.
 *
 * Output port 1, the image cell corners: a vtkPolyData of points, one vertex cell each, at the
 * centres of the 2x2x2 voxel windows holding exactly 4 distinct labels (exterior counted as
 * one), averaged per sorted label tuple, then (RefineCorners, default on) moved to the meeting
 * point of planes fitted to the walls between the 4 labels (CornerRefinement.h; the Gradient
 * README gives its accuracy), with point arrays `CornerLabels` (int64 x4, sorted ascending, the
 * exterior written as BackgroundLabel) and `WindowCount` (int32, windows averaged). Windows
 * with 5 or more labels add their centre to those of their 4-label subsets that exist as 4-label
 * windows elsewhere, and create no corner of their own (see CornerWindows.h). Field data: `FourLabelWindows` and `ManyLabelWindows` (int64 counts).
 *
 * Output port 2 (ComputeJunctionLines, default on), the image's junction lines
 * (Core/ImageCellComplex.h, converted by JunctionLinesPolyData.h): the corner nodes (one vertex
 * cell each: clusters of 2x2x2 windows with 4 or more labels, and on the image box the ends of
 * lines and creases) and the lines where
 * exactly 3 labels meet, from corner node to corner node (or closed), smoothed out of the voxel
 * staircase (JunctionSmoothing) and simplified (JunctionTolerance), as polylines. The image is
 * read as if padded by one voxel of exterior, so walls reaching the border end in lines with the
 * exterior, and the box's edges inside a cell are box creases. Cell arrays `JunctionLabels` (int64
 * x3), `JunctionKind` (0 line, 1 box crease, 2 corner node), `LabelCount`, `OnImageBox`, `Closed`
 * and `Deviation` (largest distance from the staircase, voxels); field array
 * `JunctionViolations` (pairs of lines closer than 0.05 voxel away from their ends, with a
 * warning).
 * When the image has too many windows of 3+ labels (countless tiny cells) port 2 is empty, with
 * a warning; ports 0 and 1 are complete.
 *
 * An image holding one label only (or only exterior) is valid: the field is constant (1, or 2
 * for the exterior), its gradient 0, there is no corner, and a warning says so. Errors (no
 * output): no or non-integer or multi-component scalars, an empty extent, fewer than 2 voxels
 * along an axis (2-D images are not supported), a zero spacing, Radius <= 0, Radius > 50 or a
 * Radius larger than the image along one of its axes.
 *
 * The work runs on vtkSMPTools' threads (the host's backend); the result is identical whatever
 * the number of threads. Memory: besides the outputs, one byte per voxel, and about 100 bytes per
 * window of 3 or more labels for the junction lines.
 */
#ifndef LabelGradientFilter_h
#define LabelGradientFilter_h

#include "TissueMeshFiltersModule.h"
#include "vtkAlgorithm.h"

#include <cstdint>
#include <string>

class vtkDataArray;
class vtkImageData;
class vtkPolyData;

class TISSUEMESHFILTERS_EXPORT LabelGradientFilter : public vtkAlgorithm
{
public:
  static LabelGradientFilter* New();
  vtkTypeMacro(LabelGradientFilter, vtkAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Radius of the counting ball and standard deviation of the Gaussian, in voxels of the
  /// smallest spacing. Default 1.5. Must lie in (0, 50] (checked when the filter runs).
  vtkSetMacro(Radius, double);
  vtkGetMacro(Radius, double);
  /// The largest Radius the filter accepts (for ParaView's range domain): 50.
  double GetRadiusLimit() const;
  ///@}

  ///@{
  /// Label of the exterior of the tissue (0 is exterior too). Default 1.
  vtkSetMacro(BackgroundLabel, vtkTypeInt64);
  vtkGetMacro(BackgroundLabel, vtkTypeInt64);
  ///@}

  ///@{
  /// Moves each image corner from the mean centre of its windows to the meeting point of the
  /// walls between its 4 labels, fitted to the voxel faces nearby (CornerRefinement.h). Default
  /// on. Off gives the plain window average of the data contract.
  vtkSetMacro(RefineCorners, bool);
  vtkGetMacro(RefineCorners, bool);
  vtkBooleanMacro(RefineCorners, bool);
  ///@}

  ///@{
  /// Compute `LabelGradientVector` (port 0), 12 bytes per voxel (0.75 GB on a 63 M-voxel
  /// image). Default on. EnergyMeshOptimizer reads `LabelGradient` only: off saves that memory
  /// and time when the vectors are not looked at (the tissuemesh command turns it off).
  vtkSetMacro(ComputeGradientVectors, bool);
  vtkGetMacro(ComputeGradientVectors, bool);
  vtkBooleanMacro(ComputeGradientVectors, bool);
  ///@}

  ///@{
  /// Compute the junction lines of port 2. Default on; off leaves port 2 empty
  /// (Filters/Gradient/README.md has what they cost).
  vtkSetMacro(ComputeJunctionLines, bool);
  vtkGetMacro(ComputeJunctionLines, bool);
  vtkBooleanMacro(ComputeJunctionLines, bool);
  ///@}

  ///@{
  /// Junction lines (port 2): half-width, in voxels along the line, of the moving average that
  /// takes the voxel staircase out of each line (0 keeps the staircase). Default 2, in [0, 20].
  vtkSetClampMacro(JunctionSmoothing, int, 0, 20);
  vtkGetMacro(JunctionSmoothing, int);
  ///@}

  ///@{
  /// Junction lines: largest distance, in voxels of the smallest spacing, between a smoothed line
  /// and its simplified polyline (straight where the line is straight within it). Default 0.5,
  /// in [0, 10]; 0 keeps a vertex per voxel window.
  vtkSetClampMacro(JunctionTolerance, double, 0.0, 10.0);
  vtkGetMacro(JunctionTolerance, double);
  ///@}

  ///@{
  /// Junction lines: corners joined by a line and closer than this (voxels of the smallest
  /// spacing) become one corner, and the line between them is dropped. Default 0 (off), in
  /// [0, 10].
  vtkSetClampMacro(JunctionMergeDistance, double, 0.0, 10.0);
  vtkGetMacro(JunctionMergeDistance, double);
  ///@}

  /// The pseudo-gradient image (port 0), the image corners (port 1) and the image's junction
  /// lines and corner nodes (port 2).
  vtkImageData* GetGradientOutput();
  vtkPolyData* GetCornersOutput();
  vtkPolyData* GetJunctionsOutput();

  /// Connects the label image.
  void SetInputData(vtkDataObject* input);

  vtkTypeBool ProcessRequest(
    vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector) override;

protected:
  LabelGradientFilter();
  ~LabelGradientFilter() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*);

  /// The label array chosen with SetInputArrayToProcess, else the point scalars; sets `problem`
  /// (when still empty) to why there is none.
  vtkDataArray* FindLabels(vtkInformationVector** inputVector, vtkImageData* input, std::string& problem);

  // Radius, BackgroundLabel and RefineCorners: the defaults of tissuemesh::gradient::
  // PseudoGradientJob (PseudoGradient.h); the Junction settings: those of
  // tissuemesh::ImageCellComplexParameters (ImageCellComplex.h). Set in the constructor.
  double Radius;
  vtkTypeInt64 BackgroundLabel;
  bool RefineCorners;
  bool ComputeGradientVectors = true;
  bool ComputeJunctionLines = true;
  int JunctionSmoothing;
  double JunctionTolerance;
  double JunctionMergeDistance;

private:
  LabelGradientFilter(const LabelGradientFilter&) = delete;
  void operator=(const LabelGradientFilter&) = delete;
};

#endif
