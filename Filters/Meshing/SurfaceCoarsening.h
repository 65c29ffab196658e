// SPDX-License-Identifier: BSD-3-Clause
// SurfaceCoarsening: makes the mesher's tissue surface light and even, keeping its junction
// structure, without VTK.
//
// Mesh_3 refines the walls around the protecting balls of the junction lines, so a protected
// tissue carries many small triangles along its lines. This pass collapses the edges shorter
// than 4/5 of a target length, shortest first, then flips the edges inside a wall that are not
// Delaunay (Botsch and Kobbelt's split-free isotropic remeshing). Every collapse keeps the
// structure: corners (and every vertex of the exterior's or an unprotected junction) never
// move, a line vertex only merges into its neighbour on the same line, a wall vertex into any
// neighbour; a collapse is refused when it breaks the link condition, flips or folds a triangle,
// makes an angle sharper than it was and than MinimumAngle, an edge longer than 4/3 of the
// target, or takes the surface (or a line) further than MaximumDistance from the removed vertex.
// Vertices are only removed, never moved: what remains lies on the Mesh_3 surface.
#ifndef SurfaceCoarsening_h
#define SurfaceCoarsening_h

#include "LabelImageView.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace tissuemesh
{

struct SurfaceCoarseningParameters
{
  /// Edge length aimed at, in the points' units; edges shorter than 4/5 of it are collapsed.
  double TargetEdgeLength = 10.0;
  /// Largest distance between a removed vertex and the surface (or line) that replaces it.
  double MaximumDistance = 0.5;
  /// The same on the tissue's outer surface (triangles with the exterior), which is curved.
  double MaximumExteriorDistance = 0.25;
  /// No collapse makes a triangle angle sharper than this (degrees) unless the fan already had
  /// a sharper one.
  double MinimumAngle = 20.0;
  /// Largest turn of a triangle's normal in a collapse or a flip (degrees).
  double MaximumNormalChange = 30.0;
  /// Label of the exterior in TriangleLabels.
  int64_t ExteriorLabel = DefaultBackgroundLabel;
  /// The bounds of the image's voxel centres (xmin, xmax, ymin, ymax, zmin, zmax): false
  /// corners are repaired only more than RepairBoxMargin (per axis) inside them, since on the box
  /// the exterior is the cut, not the tissue's surface (the quality criteria leave those corners
  /// out too).
  std::array<double, 6> ImageBox{ { -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL } };
  std::array<double, 3> RepairBoxMargin{ { 0.0, 0.0, 0.0 } };
};

struct SurfaceCoarseningStatistics
{
  int64_t Collapses = 0;
  int64_t Flips = 0;
  /// False surface corners merged into the true corner next to them.
  int64_t MergedCorners = 0;
  /// False surface corners split where an inner line crossed an outer one.
  int64_t SplitCorners = 0;
  /// Cells left as Mesh_3 made them, because coarsening them would have opened them.
  int64_t FrozenCells = 0;
  int64_t TrianglesBefore = 0;
  int64_t TrianglesAfter = 0;
};

/// The surface, changed in place: points (x,y,z), triangles, their two labels, and per point the
/// number of cells that touch it and its junction (PointJunction: the protected line's index,
/// -2 for a corner, -1 elsewhere; may be empty when no line is protected). `creaseLines` flags
/// the lines (by index) that separate one cell from the exterior along a crease of the image
/// box: they are told apart by their index only, as their two sides belong to one wall.
/// Returns false with `error` set (and the surface unchanged) when the coarsened surface would
/// leave a cell open.
bool CoarsenTissueSurface(std::vector<double>& points, std::vector<std::array<int64_t, 3>>& triangles,
  std::vector<std::array<int64_t, 2>>& triangleLabels, std::vector<uint8_t>& pointCellCount,
  std::vector<int32_t>& pointJunction, const std::vector<uint8_t>& creaseLines,
  const SurfaceCoarseningParameters& parameters, SurfaceCoarseningStatistics& statistics,
  std::string& error);

} // namespace tissuemesh

#endif
