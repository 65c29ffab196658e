// SPDX-License-Identifier: BSD-3-Clause
// ComplexLineGeometry: the shape of the image's junction lines (smoothing a staircase of window
// centres, simplifying it to few vertices, its distance from the staircase) and the check that
// lines meet only at their ends, without VTK. Used by ImageCellComplex.
#ifndef ComplexLineGeometry_h
#define ComplexLineGeometry_h

#include "ImageCellComplex.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
using Point3 = std::array<double, 3>;

/// Moving average of half-width `halfWidth`, `passes` times. Open chains keep both ends fixed
/// and narrow the average near them (point i averages i - h .. i + h with h <= min(i, n-1-i)).
/// Closed chains (first point repeated at the end) average every point cyclically, over at most
/// half of the ring (h <= (n - 2) / 4), so that small rings do not shrink to a point.
void SmoothChain(std::vector<Point3>& points, int halfWidth, int passes, bool closed);

/// Douglas-Peucker: the fewest kept points such that every point is within `tolerance` of the
/// kept polyline; the ends are kept. A closed chain (first = last) keeps at least 3 distinct
/// vertices (it is split in thirds first), so that it never folds onto itself.
std::vector<Point3> SimplifyChain(const std::vector<Point3>& points, double tolerance, bool closed);

/// Euclidean distance between two points.
double Distance(const Point3& a, const Point3& b);

/// Distance from p to the polyline.
double DistanceToPolyline(const Point3& p, const std::vector<Point3>& polyline);

/// Distance between segments [p0, p1] and [q0, q1], with the closest points.
double SegmentDistance(const Point3& p0, const Point3& p1, const Point3& q0, const Point3& q1,
  Point3& onP, Point3& onQ);

/// Pairs of lines (or a line with itself, LineA == LineB) closer than `distance` (physical) away
/// from a shared end vertex; one entry per pair, at its closest place. `unit` converts the
/// reported distance (physical / unit). With `involving`, only pairs with a flagged line.
std::vector<ComplexViolation> FindLineViolations(const std::vector<ComplexLine>& lines,
  double distance, double unit, const std::vector<uint8_t>* involving = nullptr);

/// How a staircase becomes a line (ImageCellComplexParameters, `Unit` = smallest spacing).
struct LineShape
{
  int HalfWidth;
  int Passes;
  double Tolerance;
  double Unit;
};

/// The point nearest, in least squares, to the straight lines fitted to the first window centres
/// of each line leaving a corner (`pieces`, each ordered from the corner outwards, at least 3
/// centres used per piece, at most `use`). False (and `corner` unchanged) with fewer than 3
/// pieces, nearly parallel lines, or a point farther than `maximumShift` from `corner`.
bool FitCornerToLines(const std::vector<std::vector<Point3>>& pieces, int use, double maximumShift, Point3& corner);

/// Repair levels of ShapeLine: 1 halves the tolerance, 2 quarters it with one smoothing pass,
/// 3 (the last) keeps the staircase itself.
constexpr int MaximumRepairLevel = 3;

/// Sets line.Points (from the First corner through the window centres to the Last corner, or
/// back to the first centre for a ring), its deviation from the centres and its length. Box
/// creases are straight and never smoothed.
void ShapeLine(ComplexLine& line, const std::vector<Point3>& centres,
  const std::vector<ComplexCorner>& corners, const LineShape& shape, int level);
}

#endif
