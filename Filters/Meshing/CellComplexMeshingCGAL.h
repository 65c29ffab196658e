// SPDX-License-Identifier: BSD-3-Clause
// The CGAL Mesh_3 part of CellComplexMeshing, behind an interface without CGAL types: one
// translation unit (CellComplexMeshingCGAL.cxx) instantiates Mesh_3, which is slow to compile.
#ifndef CellComplexMeshingCGAL_h
#define CellComplexMeshingCGAL_h

#include "CellComplexMeshing.h"
#include "LargeBuffer.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace detail
{

/// The compact label image CGAL meshes: exterior 0, cells 1..K, padded with one layer of
/// exterior voxels on every side so that cells touching the image border are closed half a voxel
/// beyond it, like their voxels. Exactly one of Data16 / Data32 is allocated (Data16 when K < 65535).
struct CompactImage
{
  LargeArray<uint16_t> Data16;
  LargeArray<int32_t> Data32;
  std::array<int64_t, 3> Dimensions{ 0, 0, 0 }; ///< padded dimensions
  std::array<double, 3> Spacing{ 1, 1, 1 };
  std::array<double, 3> Origin{ 0, 0, 0 }; ///< physical position of padded voxel (0,0,0)
  int32_t NumberOfCells = 0;               ///< K

  int32_t At(int64_t index) const
  {
    return this->Data16 ? this->Data16[index] : this->Data32[index];
  }
  bool Wide() const { return !this->Data16; }
};

/// A point on the boundary between two face-adjacent voxels of different labels: CGAL finds the
/// exact boundary point of its labelled function on the segment between the voxel centres.
struct SurfaceSeed
{
  int64_t From = 0; ///< padded voxel index
  int64_t To = 0;   ///< padded voxel index of a face neighbour with another label
};

/// A point inside a cell (voxel centre) that becomes a vertex of the volume.
struct InteriorSeed
{
  int64_t Voxel = 0;
  int32_t Cell = 0; ///< compact label
};

/// Mesh_3 criteria. The sizes and distances are lengths in the image's physical units (the
/// parameters of the same names are in voxels): hence the `Length` in their names.
struct PhysicalCriteria
{
  double FacetAngle = 30; ///< degrees
  double FacetSizeLength = 0, FacetDistanceLength = 1, TetrahedronSizeLength = 0;
  double ExteriorFacetDistanceLength = 1; ///< on the patches between a cell and the exterior
  double CellRadiusEdgeRatio = 4;
  /// CGAL::Mesh_facet_topology: 0 vertices on the surface, 1 on the same surface patch, 2 the same
  /// with the adjacency check.
  int FacetTopology = 0;
};

/// A 1-D feature to protect: a polyline in physical coordinates. A closed line repeats its first
/// point at the end. Lines may share end points and must not meet elsewhere.
using FeaturePolyline = std::vector<std::array<double, 3>>;

/// Where the spaced protecting balls of the lines go (PlanJunctionBalls, JunctionFeatures.h):
/// per line of 2 points or more, Intervals equal intervals of Length / Intervals carrying balls
/// of Radius; the corners (the end points that lines share) with the smallest radius of their
/// lines.
struct JunctionBallPlan
{
  std::vector<double> Radius;            ///< per line (0 for a line of fewer than 2 points)
  std::vector<double> Length;            ///< per line
  std::vector<int> Intervals;            ///< per line (0 for a line of fewer than 2 points)
  std::vector<std::array<int, 2>> Ends;  ///< per line: its end corners (-1 when closed)
  /// Per corner, in increasing lexicographic order of position: the position and ball radius.
  std::vector<std::array<double, 3>> CornerPositions;
  std::vector<double> CornerRadius;
};

/// Labelled tetrahedra taken from the complex (physical points, compact labels 1..K).
struct TetrahedralMesh
{
  std::vector<double> Points;
  /// Per point, the feature it lies on: the index of its protected polyline (0-based) when it is
  /// on a line, -2 when it is a corner (an end point shared by lines), -1 elsewhere.
  std::vector<int32_t> PointFeature;
  std::vector<std::array<int64_t, 4>> Tetrahedra; ///< positively oriented
  std::vector<int32_t> Labels;
  /// Per tetrahedron, the tetrahedron across face f (opposite vertex f), or -1 outside the complex.
  std::vector<std::array<int64_t, 4>> Neighbours;
};

/// One Mesh_3 run that can be re-seeded and refined again.
class Mesh3Session
{
public:
  Mesh3Session(const CompactImage& image, const PhysicalCriteria& criteria, uint32_t seed,
    bool parallel, int64_t maximumNumberOfVertices);
  ~Mesh3Session();
  Mesh3Session(const Mesh3Session&) = delete;
  Mesh3Session& operator=(const Mesh3Session&) = delete;

  /// Protects `lines` with CGAL's protecting balls (Protect_edges_sizing_field): each line
  /// becomes a chain of mesh edges, its ends mesh vertices. `edgeSize` bounds the distance
  /// between consecutive protecting vertices and `minimalSize` the smallest ball radius (physical
  /// units; 0: no bound). Call before any seed is inserted.
  /// Returns false with `error` when CGAL rejects the features.
  /// With `spaced`, the balls are placed where `plan` says (PlanJunctionBalls), evenly along
  /// each line, instead of by CGAL's ball refinement. Calls no callback, so it may run on a
  /// task of its own.
  bool ProtectFeatures(const std::vector<FeaturePolyline>& lines, const JunctionBallPlan& plan,
    double edgeSize, double minimalSize, bool spaced, std::string& error);
  /// Inserts boundary points; returns how many new vertices were inserted.
  int64_t InsertSurfaceSeeds(const std::vector<SurfaceSeed>& seeds);
  /// Inserts interior points; returns how many new vertices were inserted.
  int64_t InsertInteriorSeeds(const std::vector<InteriorSeed>& seeds);
  /// Refines (refine_mesh_3, no perturbation, no exudation). Returns false with `error` when the
  /// vertex bound was reached, the user aborted, or CGAL failed. Progress is reported between
  /// `progressFrom` and `progressTo`.
  bool Refine(const StageCallbacks& callbacks, double progressFrom,
    double progressTo, std::string& error);
  /// The labelled tetrahedra of the complex.
  void Extract(TetrahedralMesh& mesh) const;
  int64_t NumberOfVertices() const;
  bool IsParallel() const;

private:
  struct Impl;
  std::unique_ptr<Impl> Internals;
};

} // namespace detail
} // namespace tissuemesh

#endif
