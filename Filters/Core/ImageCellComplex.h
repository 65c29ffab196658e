// SPDX-License-Identifier: BSD-3-Clause
// ImageCellComplex: the corners and junction lines of a label image (its cell complex), without
// VTK, as polylines that a mesher can protect (CGAL's Mesh_domain_with_polyline_features_3) and a
// user can look at.
//
// The image is read on its dual grid: a window is a 2x2x2 block of voxels (its centre is a dual
// vertex) and two face-adjacent windows share a 2x2 square of voxels (a dual edge). The exterior
// (0 and Background) counts as one label, written as Background.
// - A corner node is a connected cluster (26-neighbourhood) of node windows: windows holding 4 or
//   more labels, and on the image box also the windows where a line or a box crease must end (see
//   below). Its position is the mean of its window centres, refined (RefineCorners) inside the
//   image.
// - A junction line is a chain of dual edges whose square holds exactly 3 labels, the same 3 all
//   along, running from corner node to corner node through windows holding exactly those 3
//   labels; a line with no corner closes on itself (Closed).
// - Staircase degeneracies: where a line runs obliquely, some 3-label windows have more than two
//   3-label faces (small cycles and spurs of the same triple). The rule: for each connected set
//   of 3-label windows of one triple, its ends are the corner nodes it touches; the line between
//   two ends is the shortest chain of windows (breadth-first, ties broken by window order), and
//   windows off that chain are left out (counted in UnusedLineWindows). A set touching 3 or more
//   corner nodes becomes the shortest chains from its first corner to every other one, split
//   where they branch (the branch window becomes a node of 3 labels). A set touching one corner or
//   none becomes a loop: the shortest chain from that corner (or the set's first window) to the
//   window farthest from it and a second shortest chain back that shares no window with the
//   first; a set without such a second chain (a spur) is left out.
// - Image box: with PadWithExterior the image is read as if padded by one voxel of exterior, so
//   the walls between two cells end on the box in lines with the exterior, and every line ends in
//   a corner node. The box is made of the windows that hold the outermost voxel layer (the
//   padding when PadWithExterior; the image's own border voxels otherwise, so that an image padded
//   by the caller gives the same complex in both modes, shifted by the origin). On the box's 12
//   edges, windows with 3 or more labels are nodes (a line with the exterior bends there), as are
//   the box corners inside tissue. Along each box edge, the runs of windows holding the exterior
//   and one cell are the box creases (Kind BoxCrease, 2 labels), from node to node (a run that
//   ends where the edge enters the exterior ends in a node of 2 labels). Without padding, a line
//   that reaches the image border (not padded) ends in a node of 3 labels there.
// - Geometry: the chain of window centres (end nodes included) is smoothed by a moving average
//   (SmoothingHalfWidth windows each side, SmoothingPasses times, ends fixed, the average
//   narrowed near the ends) and then simplified by Douglas-Peucker with SimplificationTolerance:
//   straight where the line is straight within that tolerance, with as few vertices as that.
// - Corner merging: corner nodes joined by a line and closer than MergeDistance become one node
//   (the window-weighted mean); the lines joining them are dropped, and so are the rings
//   without corner narrower than MergeDistance (they surround a contact of a few voxel faces).
// - Validity: the lines may meet only at their end nodes. Every pair of segments of different
//   lines, and of non-adjacent segments of one line, is checked for a distance below
//   ValidityDistance, except at a shared end node; what fails is returned in Violations.
#ifndef ImageCellComplex_h
#define ImageCellComplex_h

#include "LabelImageView.h"
#include "ParallelRange.h"
#include "StageCallbacks.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tissuemesh
{

/// How the complex is extracted. Distances are in voxels of the smallest spacing.
struct ImageCellComplexParameters
{
  /// Physical position of voxel (0, 0, 0) and the voxel size: positions are Origin + Spacing *
  /// continuous voxel index.
  std::array<double, 3> Spacing{ 1.0, 1.0, 1.0 };
  std::array<double, 3> Origin{ 0.0, 0.0, 0.0 };
  /// Read the image as if padded by one voxel of exterior (see above). Default true.
  bool PadWithExterior = true;
  /// Produce the box creases (lines of Kind BoxCrease). Default true.
  bool BoxCreases = true;
  /// Moving-average half-width in windows (0 = no smoothing) and number of passes. Default 2, 2.
  int SmoothingHalfWidth = 2;
  int SmoothingPasses = 2;
  /// Douglas-Peucker tolerance: the largest distance of a smoothed point from the simplified
  /// line. Default 0.5 voxel; 0 keeps every window.
  double SimplificationTolerance = 0.5;
  /// Move each corner node of 4 or more labels inside the image from its mean window centre:
  /// with 4 labels to where the walls between them meet (CornerWallFit.h, as LabelGradientFilter's
  /// image corners), with more to the point nearest to its lines, each fitted to its first 10
  /// windows; at most 1.5 voxels. Default true.
  bool RefineCorners = true;
  /// Corner nodes joined by a line and closer than this become one node, and rings narrower
  /// than this are dropped. Default 0 (off).
  double MergeDistance = 0.0;
  /// Lines closer than this anywhere but at a shared end node are a violation. Default 0.05.
  double ValidityDistance = 0.05;
  /// Check the lines against each other and reshape those in a violation (Violations). Default
  /// true: a mesher needs lines that meet only at their ends; the corners and which lines join
  /// them alone need no check.
  bool CheckValidity = true;
  /// The extraction stops with an error when more windows than this hold 3 or more labels (an
  /// image of countless tiny cells). Default 20 000 000.
  int64_t MaximumComplexWindows = 20000000;
};

enum class ComplexLineKind : uint8_t
{
  Junction = 0,  ///< where exactly 3 labels meet
  BoxCrease = 1, ///< an edge of the image box inside one cell (2 labels: exterior and the cell)
};

struct ComplexCorner
{
  /// Physical position.
  std::array<double, 3> Position{ 0.0, 0.0, 0.0 };
  /// Sorted labels of its windows (4 or more inside the image; 2 or 3 on the image box, or 3 for
  /// a branch of one triple).
  std::vector<int64_t> Labels;
  int64_t Windows = 0;
  bool OnImageBox = false;
};

struct ComplexLine
{
  ComplexLineKind Kind = ComplexLineKind::Junction;
  /// Sorted labels, exterior written as Background; a BoxCrease has 2 and repeats the last.
  std::array<int64_t, 3> Labels{ 0, 0, 0 };
  /// Physical vertices from the First corner's position to the Last one's. A Closed line repeats
  /// its first vertex at the end; First = Last = its corner, or -1 when it has none.
  std::vector<std::array<double, 3>> Points;
  int64_t First = -1;
  int64_t Last = -1;
  bool Closed = false;
  /// Every window of the line is on the image box.
  bool OnImageBox = false;
  /// Windows of the staircase chain (end nodes not counted).
  int64_t Windows = 0;
  /// Largest and mean distance of the staircase's window centres from Points, and the length
  /// of Points, in voxels of the smallest spacing.
  double MaximumDeviation = 0.0;
  double MeanDeviation = 0.0;
  double Length = 0.0;
};

/// Two lines (or one line with itself) closer than ValidityDistance away from a shared end.
struct ComplexViolation
{
  int64_t LineA = -1;
  int64_t LineB = -1;
  /// Midpoint of the closest points (physical) and their distance (voxels of smallest spacing).
  std::array<double, 3> Where{ 0.0, 0.0, 0.0 };
  double Distance = 0.0;
};

struct ImageCellComplexStatistics
{
  int64_t MixedWindows = 0;      ///< windows holding 2 or more labels
  int64_t ComplexWindows = 0;    ///< windows holding 3 or more labels
  int64_t NodeWindows = 0;       ///< windows of corner nodes
  int64_t UnusedLineWindows = 0; ///< 3-label windows left off every line (staircase rule)
  int64_t DroppedComponents = 0; ///< sets of 3-label windows with no line (spurs)
  int64_t BranchNodes = 0;       ///< nodes added where the chains of one triple branch
  int64_t MergedCorners = 0;     ///< corner nodes removed by MergeDistance
  int64_t DroppedLines = 0;      ///< lines and rings removed by MergeDistance
  int64_t RepairedLines = 0;     ///< lines shaped again with less smoothing to end a violation
  int64_t RefinedCorners = 0;    ///< corner nodes moved by RefineCorners
  /// Over the junction lines: shortest length, shortest distance between the end nodes of a
  /// line, mean vertices per line, largest and mean deviation (voxels of smallest spacing).
  double ShortestLine = 0.0;
  double ShortestCornerDistance = 0.0;
  double MeanVerticesPerLine = 0.0;
  double MaximumDeviation = 0.0;
  double MeanDeviation = 0.0;
  double TimeScan = 0.0, TimeGraph = 0.0, TimeGeometry = 0.0, TimeValidity = 0.0; ///< seconds
};

struct ImageCellComplex
{
  std::vector<ComplexCorner> Corners;
  /// Junction lines first (sorted by labels, then by first corner), then box creases.
  std::vector<ComplexLine> Lines;
  std::vector<ComplexViolation> Violations;
  ImageCellComplexStatistics Statistics;
  /// For example: the image has no junction at all.
  std::vector<std::string> Warnings;
};

/// Checks the parameters; returns "" or a message that says what is wrong.
std::string ValidateImageCellComplexParameters(const ImageCellComplexParameters& parameters);

/// Extracts the complex. Returns false with `error` set on bad input, too many complex windows,
/// abort ("aborted") or out of memory; no exception escapes. Violations are data, not errors.
/// The scan runs on `callbacks.For`, over slabs of z.
template <typename T>
bool ExtractImageCellComplex(const LabelImageView<T>& image,
  const ImageCellComplexParameters& parameters, ImageCellComplex& out, std::string& error,
  const StageCallbacks& callbacks = StageCallbacks());

} // namespace tissuemesh

#endif
