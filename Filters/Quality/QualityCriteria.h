// SPDX-License-Identifier: BSD-3-Clause
// The seven quality criteria of a tissue mesh (Cerutti & Godin 2015, sections 3.3 and 5), and
// the authors' code variants, as plain functions without VTK so that tests can check each one
// on hand-built shapes. Every criterion lies in [0, 1] (1 best); each function says what it
// averages over and returns how many items it used, so that the caller can mark a criterion as
// not computed (Count == 0) rather than report a meaningless value.
//
// Points are x,y,z per vertex (physical units); the mesh is a TissueTopology (see Core).
#ifndef QualityCriteria_h
#define QualityCriteria_h

#include "TissueTopology.h"

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace quality
{

/// A criterion's value and the number of items (cells, triangles, corners) it averages over.
/// Count == 0 means that nothing could be measured and Value is NaN.
struct Score
{
  double Value = std::numeric_limits<double>::quiet_NaN();
  int64_t Count = 0;
};

/// The paper's n_oct: triangles of a good triangulation of a space-filling truncated octahedron.
constexpr double LightnessReferenceTriangles = 152.0;

// ---- Triangles --------------------------------------------------------------------------------

/// (2 / (3 sqrt 3)) (sin A + sin B + sin C) of one triangle: 1 when equilateral, 0 when flat.
double TriangleSineQuality(const double a[3], const double b[3], const double c[3]);
/// Area of one triangle.
double TriangleArea(const double a[3], const double b[3], const double c[3]);

/// Triangle quality: mean TriangleSineQuality over all triangles of the mesh.
Score TriangleQuality(const TissueTopology& topology, const double* points);
/// The authors' code variant: 1 - 2 x mean eccentricity, the eccentricity of a triangle being
/// 1 - TriangleSineQuality; clamped to [0, 1].
Score TriangleEccentricityQuality(const TissueTopology& topology, const double* points);

/// Size homogeneity: min(1, sqrt 2 - std(A) / mean(A)) over the areas A of all triangles
/// (population standard deviation), clamped at 0.
Score SizeHomogeneity(const std::vector<double>& areas);
/// The authors' code variant: 1 - std(A) / mean(A) / sqrt 2, clamped to [0, 1].
Score SizeHomogeneityRatio(const std::vector<double>& areas);
/// Areas of all triangles, in triangle order.
std::vector<double> TriangleAreas(const TissueTopology& topology, const double* points);

// ---- Cells ------------------------------------------------------------------------------------

/// True when the cell's outward-oriented triangles form a closed surface: every edge is used as
/// often in one direction as in the other (a 2-cycle), so the divergence theorem gives the
/// enclosed volume. Unlike TissueTopology::IsCellClosed this accepts non-manifold edges where the
/// cell touches itself (two voxels sharing only an edge, say), which do not spoil the volume.
bool IsCellSurfaceClosed(const TissueTopology& topology, int32_t cell);

/// Mesh lightness: min(1, 152 / mean number of triangles bounding a cell), over the given
/// per-cell triangle counts.
Score MeshLightness(const std::vector<int64_t>& trianglesPerCell);

/// Region consistency: 1 - mean over cells of |V_mesh - V_image| / V_image, over the cells whose
/// `use` flag is set and whose image volume is positive; clamped at 0.
Score RegionConsistency(const std::vector<double>& meshVolumes,
  const std::vector<double>& imageVolumes, const std::vector<char>& use);

/// Cell convexity: min(1, mean over cells of V_mesh / V_hull), over the cells whose `use` flag
/// is set and whose hull volume is positive.
Score CellConvexity(const std::vector<double>& meshVolumes, const std::vector<double>& hullVolumes,
  const std::vector<char>& use);

/// Mean of the given per-cell values over the cells whose `use` flag is set and whose value is
/// finite (used for the Dice overlap row).
Score MeanOver(const std::vector<double>& values, const std::vector<char>& use);

/// Volume of the convex hull of the points (x,y,z each), computed with CGAL's convex_hull_3.
/// Returns 0 for fewer than 4 points or coplanar points, and NaN (with `error` filled) if CGAL
/// fails. Thread-safe.
double ConvexHullVolume(const std::vector<double>& xyz, std::string* error = nullptr);

/// Volume, in grid cells, of the convex hull of integer grid points. Points within 2^14 of each
/// other (every real cell) are hulled in plain double arithmetic, which is exact on such small
/// integers, so no predicate needs the exact fallback that makes voxel corners (coplanar by the
/// thousand) slow; others go through ConvexHullVolume. Thread-safe.
double GridConvexHullVolume(
  const std::vector<std::array<int64_t, 3>>& points, std::string* error = nullptr);

/// The distinct vertices of a cell's triangles (compact cell index), as x,y,z.
std::vector<double> CellVertexCoordinates(
  const TissueTopology& topology, const double* points, int32_t cell);

// ---- Corners ----------------------------------------------------------------------------------

/// Distance from each query point to the nearest of `targets` (x,y,z each); infinity when there
/// is no target. Exact (no approximation), deterministic.
std::vector<double> NearestDistances(const std::vector<double>& queries,
  const std::vector<double>& targets);

/// Interest point preservation: min(1, sqrt 3 / mean distance in voxels), the distance of each
/// image corner to the nearest mesh corner divided by `voxelSize`.
Score InterestPointPreservation(const std::vector<double>& imageCorners,
  const std::vector<double>& meshCorners, double voxelSize);

/// A mesh corner: a vertex touched by 4 or more cells (exterior counted).
struct MeshCorners
{
  std::vector<int32_t> Vertices;
  std::vector<double> Coordinates;          // x,y,z per corner
  std::vector<std::array<int64_t, 4>> Tuples; // sorted labels, for corners of exactly 4 cells
  std::vector<char> HasTuple;               // 1 when exactly 4 cells meet there
};
MeshCorners FindMeshCorners(const TissueTopology& topology, const double* points);

/// The variant that matches labels: for each image corner whose label tuple (sorted, exterior
/// written as exteriorLabel; label 0 also read as exterior) belongs to a mesh corner, the distance
/// to the nearest mesh corner with that tuple; then min(1, sqrt 3 / mean). `matched` receives the
/// number of image corners that found a mesh corner with their tuple.
Score InterestPointPreservationSameLabels(const std::vector<double>& imageCorners,
  const std::vector<std::array<int64_t, 4>>& imageTuples, const MeshCorners& meshCorners,
  int64_t exteriorLabel, double voxelSize, int64_t* matched = nullptr);

/// Projected cell angles at one surface corner: the three cells' angles, in radians, measured on
/// the tangent plane. Returned by SurfaceCornerAngles for tests and per-corner output.
struct SurfaceCorner
{
  int32_t Vertex = -1;
  std::array<int32_t, 3> Cells{ { -1, -1, -1 } }; // compact cell indices
  std::array<double, 3> Angles{ { 0, 0, 0 } };
  /// One of the three cells has no exterior triangle at the vertex: it reaches the corner only
  /// through walls, and its angle counts as 0 (a defect of the mesh, kept in the criterion).
  bool Spurious = false;
  /// Some exterior triangle at the vertex is turned over on the tangent plane (its projected
  /// angle is negative): the surface folds there, and the angles need not sum to 2 pi.
  bool Folded = false;
};

/// The surface corners of the mesh (vertices touched by exactly 3 cells and the exterior) and the
/// projected angles of the 3 cells there. The tangent plane's normal is the normalised mean of
/// the unit normals (pointing to the exterior) of the exterior triangles around the vertex; each
/// cell's angle is the signed sum, on that plane, of the angles at the vertex of the cell's
/// exterior triangles, so that a reflex angle is measured right. At a corner that is neither
/// Spurious nor Folded the three angles sum to 2 pi.
std::vector<SurfaceCorner> SurfaceCornerAngles(const TissueTopology& topology, const double* points);

/// Surface arrangement: min(1, sqrt 2 - sqrt(mean over corners of the mean over their 3 cells of
/// (theta - 2 pi / 3)^2) / (pi / 3)), clamped at 0.
Score SurfaceArrangement(const std::vector<SurfaceCorner>& corners);

// ---- Image overlap (Dice) ---------------------------------------------------------------------

/// A regular grid of voxel centres: index (i, j, k) is at Origin + (i, j, k) * Spacing, and the
/// voxel id is i + Dimensions[0] * (j + Dimensions[1] * k).
struct VoxelGrid
{
  std::array<int64_t, 3> Dimensions{ { 0, 0, 0 } };
  std::array<double, 3> Origin{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1, 1, 1 } };
};

/// Calls `run(firstVoxelId, length)` for each run of consecutive voxels along x whose centre lies
/// inside the closed surface of `cell` (winding number > 0, from its outward-oriented triangles).
/// Voxels are inside when x_in <= x < x_out along a row; points on an edge shared by two
/// triangles count once. Returns the number of voxels inside.
template <typename RunFunction>
int64_t RasterizeCell(const TissueTopology& topology, const double* points, int32_t cell,
  const VoxelGrid& grid, RunFunction&& run);

/// Row runs of a cell, as (first voxel id, length) pairs; the non-template core of RasterizeCell.
std::vector<std::pair<int64_t, int64_t>> CellVoxelRuns(
  const TissueTopology& topology, const double* points, int32_t cell, const VoxelGrid& grid);

template <typename RunFunction>
int64_t RasterizeCell(const TissueTopology& topology, const double* points, int32_t cell,
  const VoxelGrid& grid, RunFunction&& run)
{
  int64_t total = 0;
  for (const auto& r : CellVoxelRuns(topology, points, cell, grid))
  {
    run(r.first, r.second);
    total += r.second;
  }
  return total;
}

} // namespace quality
} // namespace tissuemesh

#endif
