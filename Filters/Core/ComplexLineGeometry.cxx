// SPDX-License-Identifier: BSD-3-Clause
#include "ComplexLineGeometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

namespace tissuemesh
{
double Distance(const Point3& a, const Point3& b)
{
  const Point3 d{ a[0] - b[0], a[1] - b[1], a[2] - b[2] };
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

namespace
{
Point3 Sub(const Point3& a, const Point3& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}
double Dot(const Point3& a, const Point3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double PointSegmentDistance(const Point3& p, const Point3& a, const Point3& b)
{
  const Point3 ab = Sub(b, a);
  const double len2 = Dot(ab, ab);
  double t = len2 > 0.0 ? Dot(Sub(p, a), ab) / len2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  const Point3 q{ a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2] };
  return Distance(p, q);
}

void Simplify(const std::vector<Point3>& p, size_t first, size_t last, double tolerance,
  std::vector<uint8_t>& keep)
{
  // Iterative, so that long staircases cannot exhaust the stack.
  std::vector<std::pair<size_t, size_t>> stack{ { first, last } };
  while (!stack.empty())
  {
    const auto range = stack.back();
    stack.pop_back();
    double worst = -1.0;
    size_t at = range.first;
    for (size_t i = range.first + 1; i < range.second; ++i)
    {
      const double d = PointSegmentDistance(p[i], p[range.first], p[range.second]);
      if (d > worst)
      {
        worst = d;
        at = i;
      }
    }
    if (worst > tolerance)
    {
      keep[at] = 1;
      stack.emplace_back(range.first, at);
      stack.emplace_back(at, range.second);
    }
  }
}
} // namespace

void SmoothChain(std::vector<Point3>& points, int halfWidth, int passes, bool closed)
{
  const int64_t n = static_cast<int64_t>(points.size());
  if (halfWidth <= 0 || passes <= 0 || n < 3)
  {
    return;
  }
  // A closed chain repeats its first point: average over the n - 1 distinct ones.
  const int64_t m = closed ? n - 1 : n;
  std::vector<Point3> next(points);
  for (int pass = 0; pass < passes; ++pass)
  {
    for (int64_t i = closed ? 0 : 1; i < m - (closed ? 0 : 1); ++i)
    {
      // On a ring the average spans at most half of it, so that small rings do not shrink away.
      const int64_t h = closed ? std::min<int64_t>(halfWidth, (m - 1) / 4)
                               : std::min<int64_t>({ halfWidth, i, n - 1 - i });
      Point3 sum{ 0.0, 0.0, 0.0 };
      for (int64_t k = i - h; k <= i + h; ++k)
      {
        const Point3& q = points[static_cast<size_t>(((k % m) + m) % m)];
        for (int a = 0; a < 3; ++a)
        {
          sum[a] += q[a];
        }
      }
      for (int a = 0; a < 3; ++a)
      {
        next[i][a] = sum[a] / static_cast<double>(2 * h + 1);
      }
    }
    points.swap(next);
    next = points;
  }
  if (closed)
  {
    points[n - 1] = points[0];
  }
}

std::vector<Point3> SimplifyChain(const std::vector<Point3>& points, double tolerance, bool closed)
{
  const size_t n = points.size();
  if (n <= 2)
  {
    return points;
  }
  std::vector<uint8_t> keep(n, 0);
  keep[0] = keep[n - 1] = 1;
  std::vector<size_t> splits{ 0 };
  if (closed && n >= 4)
  {
    splits.push_back((n - 1) / 3);
    splits.push_back(2 * (n - 1) / 3);
  }
  splits.push_back(n - 1);
  for (size_t s = 0; s + 1 < splits.size(); ++s)
  {
    keep[splits[s]] = 1;
    if (splits[s + 1] > splits[s])
    {
      Simplify(points, splits[s], splits[s + 1], tolerance, keep);
    }
  }
  std::vector<Point3> result;
  for (size_t i = 0; i < n; ++i)
  {
    if (keep[i])
    {
      result.push_back(points[i]);
    }
  }
  return result;
}

double DistanceToPolyline(const Point3& p, const std::vector<Point3>& polyline)
{
  if (polyline.size() == 1)
  {
    return Distance(p, polyline[0]);
  }
  double best = HUGE_VAL;
  for (size_t i = 0; i + 1 < polyline.size(); ++i)
  {
    best = std::min(best, PointSegmentDistance(p, polyline[i], polyline[i + 1]));
  }
  return best;
}

double SegmentDistance(const Point3& p0, const Point3& p1, const Point3& q0, const Point3& q1,
  Point3& onP, Point3& onQ)
{
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Point3 d1 = Sub(p1, p0), d2 = Sub(q1, q0), r = Sub(p0, q0);
  const double a = Dot(d1, d1), e = Dot(d2, d2), f = Dot(d2, r);
  double s = 0.0, t = 0.0;
  const double tiny = 1e-300;
  if (a <= tiny && e <= tiny)
  {
    s = t = 0.0;
  }
  else if (a <= tiny)
  {
    t = std::min(1.0, std::max(0.0, f / e));
  }
  else
  {
    const double c = Dot(d1, r);
    if (e <= tiny)
    {
      s = std::min(1.0, std::max(0.0, -c / a));
    }
    else
    {
      const double b = Dot(d1, d2);
      const double denom = a * e - b * b;
      s = denom > 1e-12 * a * e ? std::min(1.0, std::max(0.0, (b * f - c * e) / denom)) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0)
      {
        t = 0.0;
        s = std::min(1.0, std::max(0.0, -c / a));
      }
      else if (t > 1.0)
      {
        t = 1.0;
        s = std::min(1.0, std::max(0.0, (b - c) / a));
      }
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    onP[k] = p0[k] + s * d1[k];
    onQ[k] = q0[k] + t * d2[k];
  }
  return Distance(onP, onQ);
}

bool FitCornerToLines(const std::vector<std::vector<Point3>>& pieces, int use, double maximumShift, Point3& corner)
{
  // Sum over the lines of (I - d d^T) x = (I - d d^T) c: x is the point nearest to them all.
  double m[3][3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }, r[3] = { 0, 0, 0 };
  int lines = 0;
  for (const std::vector<Point3>& piece : pieces)
  {
    const size_t n = std::min(piece.size(), static_cast<size_t>(use));
    if (n < 3)
    {
      continue;
    }
    Point3 c{ 0, 0, 0 };
    for (size_t i = 0; i < n; ++i)
    {
      for (int a = 0; a < 3; ++a)
      {
        c[a] += piece[i][a] / static_cast<double>(n);
      }
    }
    // Direction: from the mean of the first half to the mean of the second (robust on staircases).
    Point3 d{ 0, 0, 0 };
    for (size_t i = 0; i < n; ++i)
    {
      const double w = i < n / 2 ? -1.0 : (2 * i + 1 == n ? 0.0 : 1.0);
      for (int a = 0; a < 3; ++a)
      {
        d[a] += w * piece[i][a];
      }
    }
    const double len = std::sqrt(Dot(d, d));
    if (!(len > 0.0))
    {
      continue;
    }
    for (int a = 0; a < 3; ++a)
    {
      d[a] /= len;
    }
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        const double p = (a == b ? 1.0 : 0.0) - d[a] * d[b];
        m[a][b] += p;
        r[a] += p * c[b];
      }
    }
    ++lines;
  }
  if (lines < 3)
  {
    return false;
  }
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
    m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  // det is the product of the eigenvalues of m (each at most `lines`): nearly parallel lines
  // leave one near 0.
  if (!(std::fabs(det) > 0.05 * lines * lines))
  {
    return false;
  }
  Point3 x;
  for (int k = 0; k < 3; ++k)
  {
    double mk[3][3];
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        mk[a][b] = b == k ? r[a] : m[a][b];
      }
    }
    x[k] = (mk[0][0] * (mk[1][1] * mk[2][2] - mk[1][2] * mk[2][1]) -
             mk[0][1] * (mk[1][0] * mk[2][2] - mk[1][2] * mk[2][0]) +
             mk[0][2] * (mk[1][0] * mk[2][1] - mk[1][1] * mk[2][0])) / det;
  }
  if (!(Distance(x, corner) <= maximumShift))
  {
    return false;
  }
  corner = x;
  return true;
}

void ShapeLine(ComplexLine& line, const std::vector<Point3>& centres,
  const std::vector<ComplexCorner>& corners, const LineShape& shape, int level)
{
  std::vector<Point3> chain;
  chain.reserve(centres.size() + 2);
  if (line.First >= 0)
  {
    chain.push_back(corners[line.First].Position);
  }
  chain.insert(chain.end(), centres.begin(), centres.end());
  if (line.Last >= 0)
  {
    chain.push_back(corners[line.Last].Position);
  }
  else if (!chain.empty())
  {
    chain.push_back(chain.front());
  }
  double tolerance = shape.Tolerance;
  int passes = shape.Passes;
  if (level >= 1)
  {
    tolerance *= 0.5;
  }
  if (level >= 2)
  {
    tolerance *= 0.5;
    passes = std::min(passes, 1);
  }
  if (level >= MaximumRepairLevel)
  {
    tolerance = 0.0;
    passes = 0;
  }
  if (line.Kind == ComplexLineKind::Junction)
  {
    // A loop through a corner keeps the corner fixed and, like a ring, is averaged over at
    // most half of its length.
    const int halfWidth = line.Closed && line.First >= 0
      ? std::min<int>(shape.HalfWidth, static_cast<int>((chain.size() - 2) / 4))
      : shape.HalfWidth;
    SmoothChain(chain, halfWidth, passes, line.Closed && line.First < 0);
  }
  line.Points = SimplifyChain(chain, tolerance * shape.Unit, line.Closed);
  line.MaximumDeviation = line.MeanDeviation = line.Length = 0.0;
  double sum = 0.0;
  for (const Point3& c : centres)
  {
    const double d = DistanceToPolyline(c, line.Points) / shape.Unit;
    line.MaximumDeviation = std::max(line.MaximumDeviation, d);
    sum += d;
  }
  line.MeanDeviation = centres.empty() ? 0.0 : sum / static_cast<double>(centres.size());
  for (size_t k = 0; k + 1 < line.Points.size(); ++k)
  {
    line.Length += Distance(line.Points[k], line.Points[k + 1]) / shape.Unit;
  }
}

std::vector<ComplexViolation> FindLineViolations(const std::vector<ComplexLine>& lines,
  double distance, double unit, const std::vector<uint8_t>* involving)
{
  struct Segment
  {
    int64_t Line;
    int64_t Index;
  };
  std::vector<Segment> segments;
  Point3 low{ HUGE_VAL, HUGE_VAL, HUGE_VAL };
  double longest = 0.0;
  for (size_t l = 0; l < lines.size(); ++l)
  {
    const auto& p = lines[l].Points;
    for (size_t i = 0; i + 1 < p.size(); ++i)
    {
      segments.push_back({ static_cast<int64_t>(l), static_cast<int64_t>(i) });
      longest = std::max(longest, Distance(p[i], p[i + 1]));
      for (int a = 0; a < 3; ++a)
      {
        low[a] = std::min(low[a], std::min(p[i][a], p[i + 1][a]));
      }
    }
  }
  if (segments.empty())
  {
    return {};
  }
  // Uniform grid of cells a few segments long; each segment goes into the cells its box (grown
  // by `distance`) overlaps, and two segments are compared in the lowest cell they share only.
  const double cell = std::max(4.0 * unit, std::min(longest, 16.0 * unit)) + distance;
  auto cellOf = [&](double v, int a) {
    return static_cast<int64_t>(std::floor((v - low[a] + distance) / cell));
  };
  const size_t ns = segments.size();
  std::vector<std::array<int64_t, 6>> range(ns);
  std::vector<std::array<double, 6>> box(ns);
  int64_t size[3] = { 1, 1, 1 };
  for (size_t s = 0; s < ns; ++s)
  {
    const auto& p = lines[segments[s].Line].Points;
    const Point3& a = p[segments[s].Index];
    const Point3& b = p[segments[s].Index + 1];
    for (int k = 0; k < 3; ++k)
    {
      box[s][k] = std::min(a[k], b[k]) - distance;
      box[s][k + 3] = std::max(a[k], b[k]);
      range[s][k] = cellOf(std::min(a[k], b[k]) - distance, k);
      range[s][k + 3] = cellOf(std::max(a[k], b[k]) + distance, k);
      size[k] = std::max(size[k], range[s][k + 3] + 1);
    }
  }
  std::vector<std::pair<int64_t, int64_t>> entries; // (cell, segment)
  for (size_t s = 0; s < ns; ++s)
  {
    for (int64_t i = range[s][0]; i <= range[s][3]; ++i)
      for (int64_t j = range[s][1]; j <= range[s][4]; ++j)
        for (int64_t k = range[s][2]; k <= range[s][5]; ++k)
        {
          entries.emplace_back((k * size[1] + j) * size[0] + i, static_cast<int64_t>(s));
        }
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (size_t first = 0; first < entries.size();)
  {
    size_t last = first;
    while (last < entries.size() && entries[last].first == entries[first].first)
    {
      ++last;
    }
    const int64_t c = entries[first].first;
    const int64_t ci = c % size[0], cj = (c / size[0]) % size[1], ck = c / (size[0] * size[1]);
    for (size_t u = first; u < last; ++u)
      for (size_t v = u + 1; v < last; ++v)
      {
        const auto& ru = range[entries[u].second];
        const auto& rv = range[entries[v].second];
        if (std::max(ru[0], rv[0]) != ci || std::max(ru[1], rv[1]) != cj || std::max(ru[2], rv[2]) != ck)
        {
          continue;
        }
        const auto& bu = box[entries[u].second];
        const auto& bv = box[entries[v].second];
        if (bu[0] > bv[3] || bv[0] > bu[3] || bu[1] > bv[4] || bv[1] > bu[4] || bu[2] > bv[5] ||
          bv[2] > bu[5])
        {
          continue; // boxes (one grown by the distance) apart
        }
        if (involving && !(*involving)[segments[entries[u].second].Line] &&
          !(*involving)[segments[entries[v].second].Line])
        {
          continue;
        }
        pairs.emplace_back(entries[u].second, entries[v].second);
      }
    first = last;
  }

  std::map<std::pair<int64_t, int64_t>, ComplexViolation> found;
  for (const auto& pair : pairs)
  {
    const Segment& u = segments[pair.first];
    const Segment& v = segments[pair.second];
    const ComplexLine& lu = lines[u.Line];
    const ComplexLine& lv = lines[v.Line];
    const Point3& p0 = lu.Points[u.Index];
    const Point3& p1 = lu.Points[u.Index + 1];
    const Point3& q0 = lv.Points[v.Index];
    const Point3& q1 = lv.Points[v.Index + 1];
    const int64_t lastU = static_cast<int64_t>(lu.Points.size()) - 2;
    if (u.Line == v.Line)
    {
      const int64_t gap = std::abs(u.Index - v.Index);
      if (gap <= 1 || (lu.Closed && gap == lastU))
      {
        continue; // neighbours along the line share a vertex
      }
    }
    Point3 onP, onQ;
    const double d = SegmentDistance(p0, p1, q0, q1, onP, onQ);
    if (d >= distance)
    {
      continue;
    }
    // Segments that start from one shared end vertex of both lines may touch there only: they
    // fail when one runs along the other (its far end is close to the other segment).
    if (u.Line != v.Line)
    {
      const int64_t lastV = static_cast<int64_t>(lv.Points.size()) - 2;
      const Point3* sharedP = nullptr;
      const Point3* farP = nullptr;
      const Point3* farQ = nullptr;
      const Point3* endsU[2] = { u.Index == 0 ? &p0 : nullptr, u.Index == lastU ? &p1 : nullptr };
      const Point3* endsV[2] = { v.Index == 0 ? &q0 : nullptr, v.Index == lastV ? &q1 : nullptr };
      for (int i = 0; i < 2 && !sharedP; ++i)
        for (int j = 0; j < 2 && !sharedP; ++j)
        {
          if (endsU[i] && endsV[j] && *endsU[i] == *endsV[j])
          {
            sharedP = endsU[i];
            farP = i == 0 ? &p1 : &p0;
            farQ = j == 0 ? &q1 : &q0;
          }
        }
      if (sharedP &&
        PointSegmentDistance(*farP, q0, q1) >= distance && PointSegmentDistance(*farQ, p0, p1) >= distance)
      {
        continue;
      }
    }
    const auto key = std::make_pair(std::min(u.Line, v.Line), std::max(u.Line, v.Line));
    auto it = found.find(key);
    if (it == found.end() || d / unit < it->second.Distance)
    {
      ComplexViolation violation;
      violation.LineA = key.first;
      violation.LineB = key.second;
      for (int k = 0; k < 3; ++k)
      {
        violation.Where[k] = 0.5 * (onP[k] + onQ[k]);
      }
      violation.Distance = d / unit;
      found[key] = violation;
    }
  }
  std::vector<ComplexViolation> result;
  for (const auto& item : found)
  {
    result.push_back(item.second);
  }
  return result;
}
}
