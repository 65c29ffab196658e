// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class SyntheticTissueSource
 * @brief A synthetic shoot apical meristem of convex cells, with its exact ground truth.
 *
 * A hemispherical dome of cells in layers (L1 just under the surface, L2, ..., the last layer
 * filling the core) sits in a label image with the exterior (label 1) all around it, flat base
 * included. The cells (labels 2..N+1) are the Voronoi cells of well separated seeds clipped by
 * the dome, so they are convex and their corners are known exactly.
 *
 * Outputs:
 * - port 0, "Image": vtkImageData, origin 0, spacing = Spacing, uint16 point scalars
 *   `ImageScalars`; field arrays `DomeCenter` (3), `DomeRadius`, `LayerThickness` (physical units;
 *   the base plane is z = DomeCenter[2]).
 * - port 1, "Corners": vtkPolyData of vertices, point arrays `CornerLabels` (int64 x4, sorted,
 *   exterior = 1) and `OnSurface` (int: 0 cell corner inside, 1 on the dome surface); field arrays
 *   `DroppedCorners` (exact corners whose cells do not all meet in the image, not output),
 *   `AmbiguousCorners` (exact corners closer than a voxel to another one, to the surface or to
 *   the rim of the base, not output),
 *   `MinimumCornerDistance` (voxels), `RemainingDegeneracies`.
 * - port 2, "Cells": vtkTable, one row per cell: `Label` (int64), `VoxelCount` (int64),
 *   `VoxelVolume` (count x voxel volume), `ExactVolume` (the exact convex cell), `Seed` (3),
 *   `Layer` (1 = L1), `OnSurface` (1 when the cell touches the exterior in the image).
 *
 * The same parameters give the same outputs bit for bit, with any number of threads.
 */
#ifndef SyntheticTissueSource_h
#define SyntheticTissueSource_h

#include "TissueMeshFiltersModule.h"
#include "vtkAlgorithm.h"

class vtkImageData;
class vtkPolyData;
class vtkTable;

class TISSUEMESHFILTERS_EXPORT SyntheticTissueSource : public vtkAlgorithm
{
public:
  static SyntheticTissueSource* New();
  vtkTypeMacro(SyntheticTissueSource, vtkAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Number of cells, 1..60000 (default 100). Other values are an error at update.
  vtkSetMacro(NumberOfCells, int);
  vtkGetMacro(NumberOfCells, int);
  ///@}

  ///@{
  /// Mean cell diameter (of the sphere of the mean cell volume), in voxels of the smallest
  /// spacing, 3..1000 (default 14).
  vtkSetMacro(CellSize, double);
  vtkGetMacro(CellSize, double);
  ///@}

  ///@{
  /// Number of cell layers (default 3): L1 .. L(n-1) are sheets under the dome surface, the
  /// last layer fills the core. 1..64.
  vtkSetMacro(NumberOfLayers, int);
  vtkGetMacro(NumberOfLayers, int);
  ///@}

  ///@{
  /// Voxel size (default 1 1 1); anisotropic spacing is allowed, the geometry is physical.
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  ///@}

  ///@{
  /// Seed of the random generator (default 1): the same seed gives the same tissue.
  vtkSetMacro(RandomSeed, int);
  vtkGetMacro(RandomSeed, int);
  ///@}

  ///@{
  /// The upper limits of NumberOfCells, CellSize and NumberOfLayers (for ParaView's range
  /// domains): larger values are an error at update.
  int GetNumberOfCellsLimit() const;
  double GetCellSizeLimit() const;
  int GetNumberOfLayersLimit() const;
  ///@}

  /// Port 0, 1, 2 outputs.
  vtkImageData* GetImageOutput();
  vtkPolyData* GetCornersOutput();
  vtkTable* GetCellsOutput();

  vtkTypeBool ProcessRequest(
    vtkInformation* request, vtkInformationVector** inputs, vtkInformationVector* outputs) override;

protected:
  SyntheticTissueSource();
  ~SyntheticTissueSource() override = default;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*);

  // The properties; the constructor gives them the defaults of SyntheticTissueParameters.
  int NumberOfCells;
  double CellSize;
  int NumberOfLayers;
  double Spacing[3];
  int RandomSeed;

private:
  SyntheticTissueSource(const SyntheticTissueSource&) = delete;
  void operator=(const SyntheticTissueSource&) = delete;
};

#endif
