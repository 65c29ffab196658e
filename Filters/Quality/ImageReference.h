// SPDX-License-Identifier: BSD-3-Clause
// What the segmentation itself reaches on the criteria that can be measured on voxels: the
// convexity of the voxel cells and the surface arrangement of the image's corner graph. A mesh
// that follows the image closely cannot do much better; the chart draws these beside the mesh's.
#ifndef ImageReference_h
#define ImageReference_h

#include "ParallelRange.h"
#include "QualityCriteria.h"
#include "QualityImage.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
namespace quality
{

/// True when `p` lies less than marginVoxels voxels (of each axis) beyond the outermost voxel
/// layer: closer than 0.5 + marginVoxels voxels to the outermost voxel centres.
bool NearImageBox(const double* p, const QualityImage& image, double marginVoxels);

/// For each label: its voxel volume over the volume of the convex hull of its voxels' corners
/// (NaN for a label without voxels or with a flat hull). Only the first and last voxel of each
/// row of a cell can be hull vertices, so only their corners are handed to the hull.
std::vector<double> VoxelCellConvexities(
  const QualityImage& image, const std::vector<int64_t>& labels, const ParallelFor& parallelFor);

/// The image's surface corners (one exterior label and three cells among the four) with the
/// angles of the corner graph: each corner is joined by a straight line to the next corner along
/// each of its three surface junction lines (exterior and two of its cells), and the angles
/// between the lines are measured in the plane through the three lines' unit directions, so that
/// they sum to 2 pi. Vertex is the corner's index; Cells hold the three labels. Corners whose
/// next corner along some line is not found, or whose lines are collinear, are left out and
/// counted in `unmeasured`. Labels 0 and exteriorLabel are both the exterior.
std::vector<SurfaceCorner> ImageCornerGraphAngles(const std::vector<double>& corners,
  const std::vector<std::array<int64_t, 4>>& labels, int64_t exteriorLabel,
  int64_t* unmeasured = nullptr);

/// The next corner along the junction line of the three labels `line` (sorted, exterior written
/// as exteriorLabel), seen from corner `from`: for each corner, the index of the nearest other
/// corner whose four labels contain the line's three, or -1. This reads the junction line as the
/// straight segment to that corner; a tracer of the image's junction lines can replace it.
std::vector<std::array<int64_t, 3>> NextCornersAlongJunctions(const std::vector<double>& corners,
  const std::vector<std::array<int64_t, 4>>& canonicalLabels, int64_t exteriorLabel);

} // namespace quality
} // namespace tissuemesh

#endif
