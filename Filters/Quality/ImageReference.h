// SPDX-License-Identifier: BSD-3-Clause
// What the segmentation itself reaches on the criteria that can be measured on voxels: the
// convexity of the voxel cells and the surface arrangement of the image's corner graph. A mesh
// that follows the image closely cannot do much better; the chart draws these beside the mesh's.
#ifndef ImageReference_h
#define ImageReference_h

#include "ImageCellComplex.h"
#include "ParallelRange.h"
#include "QualityCriteria.h"
#include "LabelImageBuffer.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace quality
{

/// True when `p` lies less than marginVoxels voxels (of each axis) beyond the outermost voxel
/// layer: closer than 0.5 + marginVoxels voxels to the outermost voxel centres.
bool NearImageBox(const double* p, const LabelImageBuffer& image, double marginVoxels);

/// For each label: its voxel volume over the volume of the convex hull of its voxels' corners
/// (NaN for a label without voxels or with a flat hull). Only the first and last voxel of each
/// row of a cell can be hull vertices, so only their corners are handed to the hull.
std::vector<double> VoxelCellConvexities(
  const LabelImageBuffer& image, const std::vector<int64_t>& labels, const ParallelFor& parallelFor);

/// The image's surface corners (corner nodes of the image's cell complex with the exterior and
/// three cells, not on the image box) with the angles of the corner graph: each corner is joined
/// by a straight line to the corner at the other end of each of its three surface junction lines
/// (exterior and two of its cells), and the angles between those lines are measured in the plane
/// through their unit directions (CornerGraphAngles). Vertex is the corner node's index; Cells
/// hold the three labels. Corners without all three lines to another corner, or whose lines are
/// collinear, are left out and counted in `unmeasured`.
std::vector<SurfaceCorner> ImageCornerGraphAngles(
  const ImageCellComplex& complex, int64_t exteriorLabel, int64_t* unmeasured = nullptr);

/// The angles of the three cells at a corner `p` of a corner graph, given the next corner along
/// the line each pair of cells shares: next[0] for cells 0-1, next[1] for 1-2, next[2] for 0-2.
/// The angles lie in the plane through the tips of the lines' unit directions, and each cell's
/// angle is the sector between its two lines that does not hold the third, so that they sum to
/// 2 pi. Returns false when the lines are collinear (no plane).
bool CornerGraphAngles(const double p[3], const double next[3][3], std::array<double, 3>& angles);

/// The complex of the label image as the corner graph needs it (corners and junction lines,
/// without smoothing or box creases); false with `error` set when it cannot be extracted.
bool ExtractCornerGraph(const LabelImageBuffer& image, int64_t exteriorLabel,
  const ParallelFor& parallelFor, ImageCellComplex& complex, std::string& error);

} // namespace quality
} // namespace tissuemesh

#endif
