// SPDX-License-Identifier: BSD-3-Clause
// CellComplexMeshing: the conformal mesh of every cell of a label image (paper section 3.2),
// without VTK.
//
// The label image is mapped to compact indices (exterior -> 0, cells -> 1..K in increasing label
// order), so that any 8/16/32/64-bit label value is kept exactly and no graph colouring is needed.
// CGAL Mesh_3 refines a Delaunay triangulation of that compact image (Labeled_mesh_domain_3 with
// value_outside = 0, which is the exterior after the mapping). The initial points are our own: one
// point in the middle of every interface between two cells (the exterior included), found from
// the voxels, so that no cell depends on CGAL's random rays. After refinement each cell is checked
// (it has tetrahedra, its surface is closed and oriented); cells that fail get more points (the
// extremes of their boundary, samples of all their interfaces, an interior point) and the mesh is
// refined again, for a bounded number of rounds. The surface is the set of triangles between
// tetrahedra of different labels, with vertices shared by every cell that meets there.
//
// The CGAL instantiation lives in one translation unit (CellComplexMeshingCGAL.cxx); this header
// includes no CGAL header.
#ifndef CellComplexMeshing_h
#define CellComplexMeshing_h

#include "LabelImageBuffer.h"
#include "LabelImageView.h"
#include "StageCallbacks.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tissuemesh
{

/// Mesh_3 parameters. Distances and sizes are in voxels of the smallest spacing.
struct CellComplexMeshingParameters
{
  /// Upper limits that ValidateCellComplexMeshingParameters refuses beyond (the lower ends have
  /// rules no range states: 0 or at least ...); CellComplexMesher gives them to ParaView.
  static constexpr double FacetDistanceLimit = 1e4;  ///< voxels
  static constexpr double FacetAngleLimit = 35.0;    ///< degrees
  static constexpr int MaximumSeedingRoundsLimit = 100;

  /// Upper bound of the distance between a triangle and the image boundary it approximates;
  /// 0 = automatic: cbrt(mean cell volume) / (3 pi) (the paper's empirical value).
  double FacetDistance = 0.0;
  /// Facet distance on the tissue's outer surface (triangles between a cell and the exterior),
  /// relative to FacetDistance. The outer surface is curved, and chords through it lose volume
  /// from every surface cell; interfaces between cells are nearly flat. 0.5 halves the volume
  /// loss (the Meshing README has the numbers); 1.0 is the paper's uniform bound.
  double ExteriorFacetDistanceRatio = 0.5;
  /// Which vertices a surface triangle may have (CGAL::Mesh_facet_topology): 0 = on the surface
  /// (CGAL's default), 1 = on the same surface patch (interface), 2 = the same with CGAL's
  /// adjacency check.
  int FacetTopology = 0;
  /// Upper bound of the radius of the surface Delaunay balls of the triangles (0 = no bound).
  double FacetSize = 9.0;
  /// Lower bound of the triangles' angles, in degrees (CGAL guarantees termination up to 30).
  double FacetAngle = 20.0;
  /// Upper bound of the ratio circumradius / shortest edge of the tetrahedra (0 = no bound).
  double CellRadiusEdgeRatio = 4.0;
  /// Upper bound of the circumradius of the tetrahedra (0 = no bound).
  double TetrahedronSize = 60.0;
  /// Label of the exterior; 0 is exterior too.
  int64_t BackgroundLabel = DefaultBackgroundLabel;
  /// Cells with fewer voxels are not meshed (they become exterior) and are reported.
  int64_t MinimumCellVoxels = 8;
  /// Seed of the random generator CGAL uses; the same seed gives the same mesh (sequential mode).
  uint32_t RandomSeed = 1;
  /// Mesh with CGAL::Parallel_tag (TBB) when the library was built with it.
  bool UseParallel = false;
  /// Refinement stops with an error when the triangulation reaches this many vertices.
  int64_t MaximumNumberOfVertices = 2000000;
  /// Rounds of re-seeding and re-refinement for cells that are missing or not closed.
  int MaximumSeedingRounds = 4;
  /// Protect the image's junction lines (where 3 cells meet, the exterior and the image box
  /// included; ImageCellComplex.h) with CGAL's protecting balls, so that each line becomes a
  /// chain of mesh edges and each of its corners a mesh vertex.
  bool ProtectJunctions = true;
  /// Cells (labels) whose junction lines are left unprotected: MeshCellComplex fills it when a
  /// protected mesh leaves these cells open, and meshes again.
  std::vector<int64_t> UnprotectedCells;
  /// Upper bound of the distance between consecutive mesh vertices on a protected line.
  double JunctionEdgeSize = 15.0;
  /// Smallest radius of a protecting ball. CGAL shrinks the balls until no two of different lines
  /// meet; where lines run close together (short lines between near corners) this bound stops
  /// them from becoming tiny, which would make the mesh around them very fine.
  double JunctionBallRadius = 3.0;
  /// How the protecting balls are placed: false = CGAL's Protect_edges_sizing_field, which
  /// refines the balls until no two of different lines meet (slow on whole meristems, and heavy);
  /// true = evenly along each line, spacing d and radius d / 1.5 (consecutive balls overlap, the
  /// next but one do not), the radius at most half JunctionEdgeSize and 0.4 times the line's
  /// distance to lines that share no corner with it, at least JunctionBallRadius; a corner's
  /// ball takes the smallest radius of its lines.
  bool SpacedJunctionBalls = true;
  /// Corner nodes of the image joined by a line shorter than this become one (0: none).
  double JunctionMergeDistance = 0.0;
  /// Coarsen the surface after Mesh_3 (SurfaceCoarsening.h): edges shorter than 4/5 of
  /// SurfaceEdgeLength are collapsed, keeping the corners and the junction lines.
  bool CoarsenSurface = true;
  /// Edge length the surface is coarsened to, in voxels of the smallest spacing; 0 = automatic:
  /// 0.4 cbrt(mean cell volume), about 165 triangles per cell whatever the resolution and the
  /// voxels' shape.
  double SurfaceEdgeLength = 0.0;
  /// Largest distance between a vertex the coarsening removes and the surface (or junction line)
  /// that replaces it, relative to the facet distance used (so that it follows the cells' size as
  /// the facet distance does); on the outer surface, which is curved, 0.35 times this.
  double CoarseningDistanceRatio = 0.3;
};

/// What a run produced and how.
struct CellComplexMeshingStatistics
{
  double FacetDistanceVoxels = 0;     ///< the facet distance used, in voxels of smallest spacing
  double MeanCellVoxels = 0;          ///< mean number of voxels of the meshed cells
  int64_t NumberOfCells = 0;          ///< cells in the input (labels other than the exterior)
  int64_t NumberOfMeshedCells = 0;    ///< cells at or above MinimumCellVoxels, sent to CGAL
  int64_t NumberOfPresentCells = 0;   ///< cells with a closed surface in the output
  int64_t NumberOfVertices = 0;       ///< vertices of the final triangulation
  int64_t NumberOfInitialPoints = 0;  ///< points we inserted before the first refinement
  int64_t NumberOfAddedSeeds = 0;     ///< points inserted in the later rounds
  int NumberOfRounds = 0;             ///< refinements run (1 when nothing was missing)
  int64_t NumberOfFirstRoundTriangles = 0; ///< surface triangles after the first refinement
  int64_t NumberOfRepairedTetrahedra = 0; ///< relabelled: non-manifold edges, stray pieces
  double MeanTrianglesPerCell = 0;    ///< mean over present cells of their bounding triangles
  bool Parallel = false;              ///< whether CGAL::Parallel_tag was used
  int64_t NumberOfJunctionLines = 0;      ///< junction lines protected
  int64_t NumberOfJunctionCorners = 0;    ///< corner nodes of the image's complex
  int64_t NumberOfUnprotectedLines = 0;   ///< lines left out because they meet another line
  int64_t NumberOfProtectingVertices = 0; ///< vertices after the protection, before any seed
  double TimeJunctions = 0, TimeProtect = 0; ///< seconds
  double TimeLabels = 0, TimeSeeds = 0, TimeRefine = 0, TimeExtract = 0; ///< seconds
  int64_t NumberOfMesh3Triangles = 0; ///< surface triangles before the coarsening
  double SurfaceEdgeLengthVoxels = 0; ///< the coarsening's edge length used (0: none)
  double TimeCoarsen = 0;             ///< seconds
  int64_t NumberOfRepairedCorners = 0; ///< false surface corners the coarsening merged or split
};

/// The mesh. Points are physical coordinates (origin and spacing honoured).
struct CellComplexMeshingResult
{
  /// Surface: points (x,y,z), triangles, the two labels of each triangle (the winding makes the
  /// normal point from TriangleLabels[t][0] to TriangleLabels[t][1]; the exterior is written as
  /// BackgroundLabel), and per point the number of cells (exterior included) touching it.
  std::vector<double> SurfacePoints;
  std::vector<std::array<int64_t, 3>> Triangles;
  std::vector<std::array<int64_t, 2>> TriangleLabels;
  std::vector<uint8_t> PointCellCount;
  /// Per point: the index of the protected junction line it lies on, -2 for a junction corner
  /// (an end of lines), -1 elsewhere.
  std::vector<int32_t> PointJunction;
  /// Per protected junction line (the indices of PointJunction): its 3 sorted labels, the
  /// exterior written as BackgroundLabel (a box crease has 2 and repeats the second).
  std::vector<std::array<int64_t, 3>> JunctionLabels;
  /// Volume: points (x,y,z), positively oriented tetrahedra (VTK order) and their labels.
  std::vector<double> VolumePoints;
  std::vector<std::array<int64_t, 4>> Tetrahedra;
  std::vector<int64_t> TetrahedronLabels;
  /// Every cell label of the input, sorted.
  std::vector<int64_t> Labels;
  /// Cells not in the output as a closed surface: those below MinimumCellVoxels and those that
  /// could not be meshed; sorted.
  std::vector<int64_t> MissingLabels;
  /// The subset of MissingLabels below MinimumCellVoxels.
  std::vector<int64_t> SmallLabels;
  std::vector<int64_t> SmallLabelVoxels; ///< voxel count of each SmallLabels entry
  CellComplexMeshingStatistics Statistics;
  std::vector<std::string> Warnings;
};

/// Whether the library was built with TBB (CGAL::Parallel_tag available).
bool CellComplexMeshingHasParallel();

/// Checks the parameters; returns "" or a message that says what is wrong.
std::string ValidateCellComplexMeshingParameters(const CellComplexMeshingParameters& parameters);

/// Meshes the image. Returns false with `error` set on bad input, abort, or a CGAL failure; no
/// exception escapes.
bool MeshCellComplex(const LabelImageBuffer& image, const CellComplexMeshingParameters& parameters,
  CellComplexMeshingResult& result, std::string& error,
  const StageCallbacks& callbacks = StageCallbacks());

} // namespace tissuemesh

#endif
