// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class CellComplexMesher
 * @brief Conformal triangle mesh of every cell of a segmented tissue image (CGAL Mesh_3).
 *
 * Input: a label image (vtkImageData, integer point scalars, 8 to 64 bits); BackgroundLabel and 0
 * are the exterior, every other value is a cell. The image is refined into labelled tetrahedra
 * with CGAL Mesh_3 (Cerutti & Godin 2015, section 3.2) and the triangles between tetrahedra of
 * different labels form the tissue mesh: one vertex where cells meet, each interface triangle
 * once with both labels. Every cell with at least MinimumCellVoxels voxels is seeded on each of
 * its interfaces, checked (closed, outward oriented) and re-seeded until it is; what is still
 * missing, and what is below the minimum, is named in a warning and in MissingLabels.
 *
 * Output port 0 (vtkPolyData): triangles with cell array `CellLabels` (int64 x2; the normal points
 * from CellLabels[0] to CellLabels[1]; the exterior is written as BackgroundLabel), point array
 * `CellCount` (uint8: cells touching the vertex, exterior included), field arrays `Labels` (int64:
 * every cell of the input) and `MissingLabels` (int64: cells not in the mesh).
 * Output port 1 (vtkUnstructuredGrid): the tetrahedra of the cells, cell array `Label` (int64).
 *
 * Distances and sizes are in voxels of the smallest spacing; the output is in physical
 * coordinates (origin and spacing of the image).
 *
 * Progress is reported between phases and, in sequential mode, during the refinement; abort is
 * honoured at the same places (in parallel mode, between phases only).
 */
#ifndef CellComplexMesher_h
#define CellComplexMesher_h

#include "TissueMeshFiltersModule.h"
#include "vtkPolyDataAlgorithm.h"

class vtkDataArray;
class vtkImageData;
class vtkUnstructuredGrid;
namespace tissuemesh
{
struct CellComplexMeshingParameters;
struct CellComplexMeshingStatistics;
}

class TISSUEMESHFILTERS_EXPORT CellComplexMesher : public vtkPolyDataAlgorithm
{
public:
  static CellComplexMesher* New();
  vtkTypeMacro(CellComplexMesher, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Largest distance between a triangle and the cell boundary it approximates, in voxels of the
  /// smallest spacing. 0 (default) = automatic: cbrt(mean cell volume) / (3 pi), the paper's
  /// value (about 150 triangles per cell).
  vtkSetMacro(FacetDistance, double);
  vtkGetMacro(FacetDistance, double);
  ///@}

  ///@{
  /// The upper limits the filter refuses beyond (for ParaView's range domains): FacetDistance
  /// 10,000 voxels, FacetAngle 35 degrees, MaximumSeedingRounds 100.
  double GetFacetDistanceLimit() const;
  double GetFacetAngleLimit() const;
  int GetMaximumSeedingRoundsLimit() const;
  ///@}

  ///@{
  /// Largest radius of a triangle's surface Delaunay ball, in voxels (0 = no bound). Default 9.
  vtkSetMacro(FacetSize, double);
  vtkGetMacro(FacetSize, double);
  ///@}

  ///@{
  /// Smallest triangle angle, in degrees (0..35; CGAL guarantees termination up to 30). Default 20:
  /// at 30 the refinement grades the mesh finely away from the protected junction lines, for a
  /// much heavier mesh of hardly better triangles (Meshing README).
  vtkSetMacro(FacetAngle, double);
  vtkGetMacro(FacetAngle, double);
  ///@}

  ///@{
  /// Largest ratio circumradius / shortest edge of a tetrahedron (0 = no bound). Default 4.
  vtkSetMacro(CellRadiusEdgeRatio, double);
  vtkGetMacro(CellRadiusEdgeRatio, double);
  ///@}

  ///@{
  /// Largest circumradius of a tetrahedron, in voxels (0 = no bound). Default 60. (CGAL calls
  /// it cell_size; here a cell is a biological cell.)
  vtkSetMacro(TetrahedronSize, double);
  vtkGetMacro(TetrahedronSize, double);
  ///@}

  ///@{
  /// The former name of TetrahedronSize, kept for one release.
  void SetCellSize(double size) { this->SetTetrahedronSize(size); }
  double GetCellSize() { return this->GetTetrahedronSize(); }
  ///@}

  ///@{
  /// Label of the exterior (0 is exterior too). Default 1.
  vtkSetMacro(BackgroundLabel, vtkTypeInt64);
  vtkGetMacro(BackgroundLabel, vtkTypeInt64);
  ///@}

  ///@{
  /// Cells with fewer voxels are not meshed (treated as exterior) and are listed in MissingLabels:
  /// below 2x2x2 voxels a cell cannot be resolved at facet distances of one voxel or more.
  /// Default 8.
  vtkSetMacro(MinimumCellVoxels, vtkIdType);
  vtkGetMacro(MinimumCellVoxels, vtkIdType);
  ///@}

  ///@{
  /// Seed of the random draws: the extra points of cells re-seeded after a round that left
  /// them missing or open, and CGAL's generator. The same seed gives the same mesh, bit for
  /// bit, in sequential mode. Default 1.
  vtkSetMacro(RandomSeed, int);
  vtkGetMacro(RandomSeed, int);
  ///@}

  ///@{
  /// Mesh on all cores with CGAL::Parallel_tag (when built with TBB). Default off: the same input
  /// and parameters then give the same mesh, bit for bit. Parallel runs give meshes of the same
  /// size and quality, but not the same vertices from run to run; Filters/Meshing/README.md has
  /// their times (with the junction lines protected, no faster on 2 cores).
  vtkSetMacro(UseParallel, bool);
  vtkGetMacro(UseParallel, bool);
  vtkBooleanMacro(UseParallel, bool);
  ///@}

  ///@{
  /// The refinement stops with an error at this many vertices (bounds the time and memory of
  /// settings that ask for too fine a mesh). Default 2,000,000.
  vtkSetMacro(MaximumNumberOfVertices, vtkIdType);
  vtkGetMacro(MaximumNumberOfVertices, vtkIdType);
  ///@}

  ///@{
  /// Rounds of re-seeding and re-refinement for cells that are missing or not closed. Default 4.
  vtkSetMacro(MaximumSeedingRounds, int);
  vtkGetMacro(MaximumSeedingRounds, int);
  ///@}

  ///@{
  /// Protect the image's junction lines (where three cells meet, the exterior and the image box
  /// counted) so that each becomes a chain of mesh edges and each of its corners a mesh vertex;
  /// the mesh's point array `JunctionLine` then gives, per point, its line (0-based), -2 for a
  /// corner, -1 elsewhere. Default on.
  vtkSetMacro(ProtectJunctions, bool);
  vtkGetMacro(ProtectJunctions, bool);
  vtkBooleanMacro(ProtectJunctions, bool);
  ///@}

  ///@{
  /// Largest distance between consecutive mesh points on a protected line, in voxels of the
  /// smallest spacing. Default 15, clamped to [0.5, 10000].
  vtkSetClampMacro(JunctionEdgeSize, double, 0.5, 1e4);
  vtkGetMacro(JunctionEdgeSize, double);
  ///@}

  ///@{
  /// Smallest radius of the balls that protect the lines, in voxels of the smallest spacing:
  /// where lines run close together CGAL shrinks the balls, and without this bound the mesh
  /// around short lines becomes very fine. Default 3, clamped to [0.5, 10000] (at most
  /// JunctionEdgeSize when meshing).
  vtkSetClampMacro(JunctionBallRadius, double, 0.5, 1e4);
  vtkGetMacro(JunctionBallRadius, double);
  ///@}

  ///@{
  /// Place the protecting balls evenly along each line (on, default) instead of by CGAL's ball
  /// refinement (off), which is slow on whole meristems and makes the mesh heavier; see the
  /// Meshing README.
  vtkSetMacro(SpacedJunctionBalls, bool);
  vtkGetMacro(SpacedJunctionBalls, bool);
  vtkBooleanMacro(SpacedJunctionBalls, bool);
  ///@}

  ///@{
  /// Image corners joined by a junction line shorter than this (voxels) are protected as one
  /// corner. Default 0 (none), clamped to [0, 20].
  vtkSetClampMacro(JunctionMergeDistance, double, 0.0, 20.0);
  vtkGetMacro(JunctionMergeDistance, double);
  ///@}

  ///@{
  /// Coarsen the surface once the cells are meshed: edges shorter than 4/5 of
  /// SurfaceEdgeLength are collapsed, keeping the corners and the junction lines, so that the
  /// triangles are even and the mesh light. Default on.
  vtkSetMacro(CoarsenSurface, bool);
  vtkGetMacro(CoarsenSurface, bool);
  vtkBooleanMacro(CoarsenSurface, bool);
  ///@}

  ///@{
  /// Edge length (voxels of the smallest spacing) the surface is coarsened to. Default 0 =
  /// automatic: 0.4 cbrt(mean cell volume) (physical, so that a cell of N voxels gets the same
  /// length whatever the voxels' shape), about 165 triangles per cell; clamped to [0, 10000].
  vtkSetClampMacro(SurfaceEdgeLength, double, 0.0, 1e4);
  vtkGetMacro(SurfaceEdgeLength, double);
  ///@}

  ///@{
  /// Largest distance between a vertex the coarsening removes and the surface (or junction line)
  /// that replaces it, as a fraction of the facet distance used; on the outer surface, which is
  /// curved, 0.35 times this. Default 0.3, clamped to [0.01, 10].
  vtkSetClampMacro(CoarseningDistanceRatio, double, 0.01, 10.0);
  vtkGetMacro(CoarseningDistanceRatio, double);
  ///@}

  ///@{
  /// What the last run protected: the junction lines, the lines left unprotected because they
  /// come too close to another, and the triangulation's vertices after the protection.
  vtkGetMacro(NumberOfJunctionLines, vtkIdType);
  vtkGetMacro(NumberOfUnprotectedLines, vtkIdType);
  vtkGetMacro(NumberOfProtectingVertices, vtkIdType);
  vtkGetMacro(JunctionSeconds, double);
  ///@}

  /// Whether this build can mesh in parallel (CGAL with TBB).
  static bool HasParallelSupport();

  /// The facet distance used by the last run, in voxels of the smallest spacing.
  vtkGetMacro(FacetDistanceUsed, double);

  ///@{
  /// What the last run did: refinement rounds (1 when no cell needed re-seeding), points added in
  /// the later rounds, vertices of the triangulation, and seconds spent mapping labels, seeding,
  /// refining (CGAL), extracting/checking the surface and coarsening it.
  vtkGetMacro(NumberOfRounds, int);
  vtkGetMacro(NumberOfAddedSeeds, vtkIdType);
  vtkGetMacro(NumberOfTriangulationVertices, vtkIdType);
  vtkGetMacro(LabelSeconds, double);
  vtkGetMacro(SeedSeconds, double);
  vtkGetMacro(RefineSeconds, double);
  vtkGetMacro(ExtractSeconds, double);
  vtkGetMacro(CoarsenSeconds, double);
  ///@}

  /// The tetrahedra (port 1).
  vtkUnstructuredGrid* GetTetrahedra();

protected:
  CellComplexMesher();
  ~CellComplexMesher() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  /// The label array to mesh (the selected one, else the point scalars); nullptr after an error.
  vtkDataArray* FindLabels(vtkInformationVector** inputVector, vtkImageData* input);
  /// The VTK-free mesher's parameters from the properties.
  tissuemesh::CellComplexMeshingParameters MeshingParameters() const;
  /// Keeps what the last run did, for the Get*() accessors.
  void KeepStatistics(const tissuemesh::CellComplexMeshingStatistics& stats);

  // The properties; the constructor gives them the defaults of CellComplexMeshingParameters.
  double FacetDistance;
  double FacetSize;
  double FacetAngle;
  double CellRadiusEdgeRatio;
  double TetrahedronSize;
  vtkTypeInt64 BackgroundLabel;
  vtkIdType MinimumCellVoxels;
  int RandomSeed;
  bool UseParallel;
  vtkIdType MaximumNumberOfVertices;
  int MaximumSeedingRounds;
  bool ProtectJunctions;
  double JunctionEdgeSize;
  double JunctionBallRadius;
  double JunctionMergeDistance;
  bool CoarsenSurface;
  double SurfaceEdgeLength;
  double CoarseningDistanceRatio;
  bool SpacedJunctionBalls;
  vtkIdType NumberOfJunctionLines = 0;
  vtkIdType NumberOfUnprotectedLines = 0;
  vtkIdType NumberOfProtectingVertices = 0;
  double JunctionSeconds = 0;
  double FacetDistanceUsed = 0.0;
  int NumberOfRounds = 0;
  vtkIdType NumberOfAddedSeeds = 0;
  vtkIdType NumberOfTriangulationVertices = 0;
  double LabelSeconds = 0, SeedSeconds = 0, RefineSeconds = 0, ExtractSeconds = 0;
  double CoarsenSeconds = 0;

private:
  CellComplexMesher(const CellComplexMesher&) = delete;
  void operator=(const CellComplexMesher&) = delete;
};

#endif
