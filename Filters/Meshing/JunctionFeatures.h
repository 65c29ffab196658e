// SPDX-License-Identifier: BSD-3-Clause
// JunctionFeatures: the image's junction lines as the polylines CGAL Mesh_3 protects, without
// VTK.
//
// The lines come from the image's cell complex (ImageCellComplex.h), read on the compact padded
// image the mesher meshes, so that the lines with the exterior on the image box and the box's
// creases are there too. CGAL requires protected polylines to meet only at their ends: a line
// that comes closer to another than the complex's ValidityDistance anywhere else is not
// protected (its wall is meshed as without protection) and is counted, so that invalid input can
// never reach CGAL, where it crashes or refines forever.
#ifndef JunctionFeatures_h
#define JunctionFeatures_h

#include "CellComplexMeshingCGAL.h"
#include "ImageCellComplex.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace detail
{

/// The protected lines and what was left out.
struct JunctionFeatureSet
{
  std::vector<FeaturePolyline> Lines;
  /// Per entry of Lines: its 3 compact labels (a box crease repeats its second label), sorted.
  std::vector<std::array<int32_t, 3>> Labels;
  int64_t Corners = 0;          ///< corner nodes of the complex
  int64_t InvalidLines = 0;     ///< lines left unprotected because they meet another line
  ImageCellComplexStatistics Statistics;
  std::vector<std::string> Warnings;
};

/// Extracts the junction lines of `image` (exterior 0, padded by one voxel of exterior).
/// Returns false with `error` set when the extraction fails or is aborted.
bool ExtractJunctionFeatures(const CompactImage& image, const ImageCellComplexParameters& base,
  const StageCallbacks& callbacks, JunctionFeatureSet& features, std::string& error);

/// The spaced protecting balls of `lines` (SpacedJunctionBalls): per line a uniform spacing d
/// with balls of radius d / 1.5 (consecutive balls overlap, the next but one do not), the radius
/// at most half `edgeSize` and 0.4 times the line's distance to the lines that share no corner
/// with it, at least `minimalSize`; a corner's ball takes the smallest radius of its lines.
/// The lines' clearances are measured in parallel (`parallelFor`); the plan does not depend on
/// the split.
JunctionBallPlan PlanJunctionBalls(const std::vector<FeaturePolyline>& lines, double edgeSize,
  double minimalSize, const ParallelFor& parallelFor);

} // namespace detail
} // namespace tissuemesh

#endif
