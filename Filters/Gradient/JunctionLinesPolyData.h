// SPDX-License-Identifier: BSD-3-Clause
// JunctionLinesPolyData: the image cell complex (Core/ImageCellComplex.h) as a vtkPolyData for
// LabelGradientFilter's port 2, so that its corners and junction lines can be seen over the image.
//
// Points: the corner nodes first (point i = corner i), then the inner vertices of the lines;
// a line's end vertices are its corners' points, and a closed line repeats its first point.
// Cells: one vertex per corner node, then one polyline per line, with cell arrays
// - `JunctionLabels` (int64 x3): a line's sorted labels (a box crease: the exterior and its cell,
//   the cell repeated); a corner's three lowest labels;
// - `JunctionKind` (int32): 0 junction line, 1 box crease, 2 corner node;
// - `LabelCount` (int32): 3 for a junction line, 2 for a crease, a corner's number of labels;
// - `OnImageBox` (uint8): the line lies on the image box, or the corner touches it;
// - `Closed` (uint8): the line closes on itself;
// - `Deviation` (float32): the line's largest distance from its voxel staircase, in voxels.
// Field data: `JunctionViolations` (int64 x2, the pairs of lines that come too close, as line
// numbers counted from 0 among the lines).
#ifndef JunctionLinesPolyData_h
#define JunctionLinesPolyData_h

#include "ImageCellComplex.h"

class vtkImageData;
class vtkPolyData;

namespace tissuemesh
{
namespace gradient
{
/// Fills `out`. The complex was computed with Origin 0 and the image's spacing: its positions
/// divided by the spacing are continuous indices relative to the extent's first voxel, which
/// `grid` (extent, origin, spacing, direction) turns into physical points.
void JunctionLinesToPolyData(const ImageCellComplex& complex, const double spacing[3],
  vtkImageData* grid, vtkPolyData* out);
}
}

#endif
