// SPDX-License-Identifier: BSD-3-Clause
#include "SyntheticTissue.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <utility>

namespace tissuemesh
{
namespace
{
// Reports the fraction of the seed placement done; true when the user stops it.
bool Stop(const StageCallbacks& callbacks, double fraction)
{
  callbacks.Report(fraction, "Placing cell seeds");
  return callbacks.Aborted();
}

// How badly each of n seeds is involved: the sum of the severities (0..1) of its configurations.
std::vector<double> SeverityPerSeed(const std::vector<std::pair<std::vector<int>, double>>& bad, int n)
{
  std::vector<double> score(n, 0.0);
  for (const auto& g : bad)
  {
    for (int i : g.first)
    {
      score[i] += g.second;
    }
  }
  return score;
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

constexpr double Pi = 3.14159265358979323846;

// The standard library's distributions are implementation-defined: map the engine ourselves so
// that a seed gives the same tissue with every compiler.
double Uniform(std::mt19937_64& engine)
{
  return double(engine() >> 11) * (1.0 / 9007199254740992.0); // [0, 1)
}

void UnitVector(std::mt19937_64& engine, double u[3])
{
  for (;;)
  {
    double n2 = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      u[k] = 2.0 * Uniform(engine) - 1.0;
      n2 += u[k] * u[k];
    }
    if (n2 > 1e-6 && n2 <= 1.0)
    {
      const double n = std::sqrt(n2);
      for (int k = 0; k < 3; ++k)
      {
        u[k] /= n;
      }
      return;
    }
  }
}

double Distance2(const double* a, const double* b)
{
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

double HemisphereVolume(double r)
{
  return r > 0.0 ? (2.0 / 3.0) * Pi * r * r * r : 0.0;
}

// Signed area of the intersection of the disc of radius r centred at the origin with the
// triangle (origin, a, b).
double TriangleDiscArea(const double a[2], const double b[2], double r)
{
  const double d[2] = { b[0] - a[0], b[1] - a[1] };
  const double qa = d[0] * d[0] + d[1] * d[1];
  if (qa <= 0.0)
  {
    return 0.0;
  }
  const double qb = 2.0 * (a[0] * d[0] + a[1] * d[1]);
  const double qc = a[0] * a[0] + a[1] * a[1] - r * r;
  double ts[4] = { 0.0, 0.0, 0.0, 1.0 };
  int n = 1;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc > 0.0)
  {
    const double s = std::sqrt(disc);
    const double t1 = (-qb - s) / (2.0 * qa), t2 = (-qb + s) / (2.0 * qa);
    if (t1 > 0.0 && t1 < 1.0)
    {
      ts[n++] = t1;
    }
    if (t2 > 0.0 && t2 < 1.0)
    {
      ts[n++] = t2;
    }
  }
  ts[n++] = 1.0;
  double area = 0.0;
  for (int k = 0; k + 1 < n; ++k)
  {
    const double p[2] = { a[0] + ts[k] * d[0], a[1] + ts[k] * d[1] };
    const double q[2] = { a[0] + ts[k + 1] * d[0], a[1] + ts[k + 1] * d[1] };
    const double tm = 0.5 * (ts[k] + ts[k + 1]);
    const double m[2] = { a[0] + tm * d[0], a[1] + tm * d[1] };
    const double cross = p[0] * q[1] - p[1] * q[0];
    if (m[0] * m[0] + m[1] * m[1] <= r * r)
    {
      area += 0.5 * cross;
    }
    else
    {
      area += 0.5 * r * r * std::atan2(cross, p[0] * q[0] + p[1] * q[1]);
    }
  }
  return area;
}

// Keeps the part of the convex polygon where nx*x + ny*y <= c.
void ClipPolygon(std::vector<double>& poly, std::vector<double>& tmp, double nx, double ny, double c)
{
  tmp.clear();
  const size_t n = poly.size() / 2;
  for (size_t i = 0; i < n; ++i)
  {
    const double* p = &poly[2 * i];
    const double* q = &poly[2 * ((i + 1) % n)];
    const double fp = nx * p[0] + ny * p[1] - c;
    const double fq = nx * q[0] + ny * q[1] - c;
    if (fp <= 0.0)
    {
      tmp.push_back(p[0]);
      tmp.push_back(p[1]);
    }
    if ((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0))
    {
      const double t = fp / (fp - fq);
      tmp.push_back(p[0] + t * (q[0] - p[0]));
      tmp.push_back(p[1] + t * (q[1] - p[1]));
    }
  }
  poly.swap(tmp);
}

// Circumcentre of four points; the caller orders them (by seed) so that the rounding, hence the
// result, does not depend on how CGAL stores the tetrahedron.
std::array<double, 3> Circumcentre(const double* p0, const double* p1, const double* p2, const double* p3)
{
  const double a[3] = { p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2] };
  const double b[3] = { p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2] };
  const double c[3] = { p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2] };
  const double bc[3] = { b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0] };
  const double ca[3] = { c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2], c[0] * a[1] - c[1] * a[0] };
  const double ab[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
  const double det = 2.0 * (a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]);
  const double la = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  const double lb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  const double lc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  std::array<double, 3> r;
  for (int k = 0; k < 3; ++k)
  {
    r[k] = p0[k] + (la * bc[k] + lb * ca[k] + lc * ab[k]) / det;
  }
  return r;
}

struct Crossing
{
  double P[3];
  double Cosine; // |cos| of the angle between the edge and the surface normal
  double Rim;    // distance to the rim circle of the base, along the surface piece it is on
};

// Where a + t dir, t in (0, tmax), crosses the surface of the dome {|x - C| <= R, z >= C_z}.
int DomeCrossings(const double* C, double R, const double a[3], const double dir[3], double tmax, Crossing out[2])
{
  const double e[3] = { a[0] - C[0], a[1] - C[1], a[2] - C[2] };
  const double qa = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
  const double qb = 2.0 * (e[0] * dir[0] + e[1] * dir[1] + e[2] * dir[2]);
  const double qc = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - R * R;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (qa <= 0.0 || disc <= 0.0)
  {
    return 0;
  }
  const double sq = std::sqrt(disc);
  double lo = (-qb - sq) / (2.0 * qa), hi = (-qb + sq) / (2.0 * qa);
  int loKind = 1, hiKind = 1; // 1 sphere, 2 base
  if (dir[2] > 0.0)
  {
    const double tz = -e[2] / dir[2];
    if (tz > lo)
    {
      lo = tz, loKind = 2;
    }
  }
  else if (dir[2] < 0.0)
  {
    const double tz = -e[2] / dir[2];
    if (tz < hi)
    {
      hi = tz, hiKind = 2;
    }
  }
  else if (e[2] < 0.0)
  {
    return 0;
  }
  if (!(lo < hi))
  {
    return 0;
  }
  const double tl[2] = { lo, hi };
  const int kinds[2] = { loKind, hiKind };
  int count = 0;
  for (int w = 0; w < 2; ++w)
  {
    const double tt = tl[w];
    if (!(tt > 0.0 && tt < tmax))
    {
      continue;
    }
    Crossing& c = out[count++];
    double* p = c.P;
    for (int k = 0; k < 3; ++k)
    {
      p[k] = a[k] + tt * dir[k];
    }
    double normal[3];
    if (kinds[w] == 1)
    {
      const double r = std::sqrt(Distance2(p, C));
      for (int k = 0; k < 3; ++k)
      {
        normal[k] = (p[k] - C[k]) / r;
        p[k] = C[k] + R * normal[k]; // exactly on the sphere
      }
      c.Rim = p[2] - C[2];
    }
    else
    {
      p[2] = C[2]; // exactly on the base
      normal[0] = 0.0, normal[1] = 0.0, normal[2] = -1.0;
      c.Rim = R - std::sqrt((p[0] - C[0]) * (p[0] - C[0]) + (p[1] - C[1]) * (p[1] - C[1]));
    }
    c.Cosine = std::fabs(normal[0] * dir[0] + normal[1] * dir[1] + normal[2] * dir[2]) / std::sqrt(qa);
  }
  return count;
}

// The seeds of the Delaunay facet of cell c opposite its vertex i, sorted; the fourth entry -1.
std::array<int, 4> FacetSeeds(const Delaunay::Cell_handle& c, int i)
{
  std::array<int, 4> s{ { -1, -1, -1, -1 } };
  for (int k = 0, m = 0; k < 4; ++k)
  {
    if (k != i)
    {
      s[m++] = c->vertex(k)->info();
    }
  }
  std::sort(s.begin(), s.begin() + 3);
  return s;
}

struct RawCorner
{
  SyntheticTissueCorner Corner;
  std::array<int, 4> Seeds{ { -1, -1, -1, -1 } };
  bool Ambiguous = false; // too close to another corner, to the surface or to the rim
};
} // namespace

bool SyntheticTissue::Inside(const double p[3]) const
{
  return p[2] >= this->Center[2] && Distance2(p, this->Center.data()) <= this->Radius * this->Radius;
}

bool SyntheticTissue::Plan(const SyntheticTissueParameters& parameters, std::string& error)
{
  std::ostringstream msg;
  const SyntheticTissueParameters& p = parameters;
  if (p.NumberOfCells < 1 || p.NumberOfCells > MaximumCells)
  {
    msg << "NumberOfCells must be between 1 and " << MaximumCells << ", not " << p.NumberOfCells;
  }
  else if (!std::isfinite(p.CellSize) || p.CellSize < 3.0 || p.CellSize > MaximumCellSize)
  {
    msg << "CellSize (mean cell diameter in voxels) must be between 3 and " << MaximumCellSize
        << ", not " << p.CellSize;
  }
  else if (p.NumberOfLayers < 1 || p.NumberOfLayers > MaximumLayers)
  {
    msg << "NumberOfLayers must be between 1 and " << MaximumLayers << ", not "
        << p.NumberOfLayers;
  }
  else
  {
    for (double s : p.Spacing)
    {
      if (!std::isfinite(s) || s <= 0.0)
      {
        msg << "Spacing must be three positive numbers, not " << p.Spacing[0] << " "
            << p.Spacing[1] << " " << p.Spacing[2];
        break;
      }
    }
  }
  if (msg.str().empty())
  {
    const double hmin = std::min({ p.Spacing[0], p.Spacing[1], p.Spacing[2] });
    const double hmax = std::max({ p.Spacing[0], p.Spacing[1], p.Spacing[2] });
    if (hmax / hmin > 100.0)
    {
      msg << "Spacing is too anisotropic (largest / smallest > 100): " << p.Spacing[0] << " "
          << p.Spacing[1] << " " << p.Spacing[2];
    }
  }
  if (!msg.str().empty())
  {
    error = msg.str();
    return false;
  }

  this->Parameters = p;
  this->Spacing = p.Spacing;
  const double hmin = std::min({ p.Spacing[0], p.Spacing[1], p.Spacing[2] });
  const double hmax = std::max({ p.Spacing[0], p.Spacing[1], p.Spacing[2] });
  // Mean cell volume pi/6 d^3, dome volume 2/3 pi R^3 = N pi/6 d^3.
  this->CellDiameter = p.CellSize * hmin;
  const double d = this->CellDiameter;
  this->Radius = std::cbrt(double(p.NumberOfCells) * d * d * d / 4.0);
  // Layers as thick as their cells are wide (hexagonal sheet of cells of the mean volume).
  this->LayerThickness = std::cbrt(Pi / 6.0 / (std::sqrt(3.0) / 2.0)) * d;
  const double margin = std::max(2.0 * hmax, 0.25 * d);
  const double R = this->Radius;
  double dims[3];
  for (int k = 0; k < 2; ++k)
  {
    dims[k] = std::ceil((2.0 * R + 2.0 * margin) / p.Spacing[k]) + 1.0;
  }
  // The base plane half-way between two voxel planes: no voxel centre lies on it.
  const double zb = (std::floor(margin / p.Spacing[2]) + 0.5) * p.Spacing[2];
  dims[2] = std::ceil((zb + R + margin) / p.Spacing[2]) + 1.0;
  const double total = dims[0] * dims[1] * dims[2];
  if (!(total <= double(MaximumVoxels)))
  {
    msg << "the image would have " << dims[0] << " x " << dims[1] << " x " << dims[2] << " = "
        << total << " voxels, more than the limit of " << MaximumVoxels
        << " (512^3): use fewer or smaller cells, or a coarser spacing";
    error = msg.str();
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    this->Dimensions[k] = int(dims[k]);
  }
  this->Center = { { 0.5 * (dims[0] - 1.0) * p.Spacing[0], 0.5 * (dims[1] - 1.0) * p.Spacing[1],
    zb } };

  // Where each layer's seeds go, and how many: in proportion to the layer's volume.
  const double t = this->LayerThickness;
  const int L = p.NumberOfLayers;
  std::vector<Domain> domains;
  std::vector<double> volumes;
  for (int k = 1; k < L; ++k)
  {
    Domain dom;
    dom.Shell = true;
    dom.Rho = R - (k - 0.5) * t;
    dom.ZMin = 0.5 * t;
    dom.Layer = k;
    const double v = HemisphereVolume(R - (k - 1) * t) - HemisphereVolume(R - k * t);
    if (dom.Rho >= dom.ZMin + 0.25 * t)
    {
      domains.push_back(dom);
      volumes.push_back(v);
    }
    else if (!volumes.empty())
    {
      volumes.back() += v;
    }
  }
  {
    Domain dom;
    dom.Shell = false;
    dom.Rho = R - (L - 1) * t - 0.25 * t;
    dom.ZMin = 0.25 * t;
    dom.Layer = L;
    const double v = HemisphereVolume(R - (L - 1) * t);
    if (dom.Rho >= dom.ZMin + 0.25 * t)
    {
      domains.push_back(dom);
      volumes.push_back(v);
    }
    else if (!volumes.empty())
    {
      volumes.back() += v;
    }
  }
  if (!domains.empty() && domains.back().Shell)
  {
    // No room for a core: the deepest layer fills it. A shell with nothing inside would put all
    // its seeds on one sphere, whose Voronoi vertices all coincide at the centre.
    Domain& dom = domains.back();
    dom.Shell = false;
    dom.Rho = R - (dom.Layer - 1) * t - 0.25 * t;
    dom.ZMin = 0.25 * t;
  }
  if (domains.empty())
  {
    // A dome too small for layers: one ball of seeds well inside it.
    Domain dom;
    dom.Shell = false;
    dom.Rho = 0.7 * R;
    dom.ZMin = 0.2 * R;
    dom.Layer = 1;
    domains.push_back(dom);
    volumes.push_back(HemisphereVolume(R));
  }
  // Largest remainder rounding so that the counts sum to N.
  const double vsum = std::accumulate(volumes.begin(), volumes.end(), 0.0);
  int assigned = 0;
  std::vector<std::pair<double, int>> remainders;
  for (size_t k = 0; k < domains.size(); ++k)
  {
    const double exact = p.NumberOfCells * volumes[k] / vsum;
    domains[k].Count = int(std::floor(exact));
    assigned += domains[k].Count;
    remainders.emplace_back(-(exact - domains[k].Count), int(k));
  }
  std::sort(remainders.begin(), remainders.end());
  for (size_t k = 0; assigned < p.NumberOfCells; ++k)
  {
    ++domains[remainders[k % remainders.size()].second].Count;
    ++assigned;
  }
  for (size_t k = 0; k < domains.size(); ++k)
  {
    Domain& dom = domains[k];
    if (dom.Count == 0)
    {
      continue;
    }
    if (dom.Shell)
    {
      const double area = 2.0 * Pi * dom.Rho * (dom.Rho - dom.ZMin);
      dom.Spacing = std::sqrt(area / (dom.Count * std::sqrt(3.0) / 2.0));
    }
    else
    {
      // Face-centred cubic packing (s^3 / sqrt(2) per seed) of the ball cap the seeds go in.
      const double h = dom.Rho - dom.ZMin;
      const double cap = Pi * h * h * (3.0 * dom.Rho - h) / 3.0;
      dom.Spacing = std::cbrt(cap / dom.Count * std::sqrt(2.0));
    }
  }
  this->Domains = domains;
  this->Cells.clear();
  this->Corners.clear();
  this->AllCorners.clear();
  this->Image.clear();
  return true;
}

void SyntheticTissue::Project(const Domain& dom, double p[3]) const
{
  // Seeds that leave their domain are reflected back in, not clamped: clamping would stack them
  // on one circle or plane, i.e. on cospherical configurations (degenerate Voronoi vertices).
  double r[3] = { p[0] - this->Center[0], p[1] - this->Center[1], p[2] - this->Center[2] };
  if (dom.Shell)
  {
    double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (n < 1e-12 * dom.Rho)
    {
      r[0] = 0.0, r[1] = 0.0, r[2] = n = 1.0;
    }
    for (int k = 0; k < 3; ++k)
    {
      r[k] *= dom.Rho / n;
    }
    if (r[2] < dom.ZMin)
    {
      r[2] = std::min(dom.Rho, 2.0 * dom.ZMin - r[2]);
      const double h = std::sqrt(std::max(0.0, dom.Rho * dom.Rho - r[2] * r[2]));
      double m = std::sqrt(r[0] * r[0] + r[1] * r[1]);
      if (m < 1e-12 * dom.Rho)
      {
        r[0] = 1.0, r[1] = 0.0, m = 1.0;
      }
      r[0] *= h / m;
      r[1] *= h / m;
    }
  }
  else
  {
    if (r[2] < dom.ZMin)
    {
      r[2] = std::min(dom.Rho, 2.0 * dom.ZMin - r[2]);
    }
    const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (n > dom.Rho)
    {
      // Reflect through the sphere, then keep above the floor.
      const double target = std::max(0.0, 2.0 * dom.Rho - n);
      for (int k = 0; k < 3; ++k)
      {
        r[k] *= target / n;
      }
      if (r[2] < dom.ZMin)
      {
        r[2] = dom.ZMin + 0.5 * (dom.Rho - dom.ZMin) * (dom.ZMin - r[2]) / dom.Rho;
        const double h = std::sqrt(std::max(0.0, dom.Rho * dom.Rho - r[2] * r[2]));
        const double m = std::sqrt(r[0] * r[0] + r[1] * r[1]);
        if (m > h && m > 0.0)
        {
          r[0] *= h / m;
          r[1] *= h / m;
        }
      }
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    p[k] = this->Center[k] + r[k];
  }
}

void SyntheticTissue::BuildSeedGrid()
{
  const int n = int(this->Cells.size());
  this->SeedXYZ.resize(3 * size_t(n));
  for (int i = 0; i < n; ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      this->SeedXYZ[3 * i + k] = this->Cells[i].Seed[k];
    }
  }
  const double R = this->Radius;
  double mean = 0.0;
  for (const Domain& dom : this->Domains)
  {
    mean += dom.Spacing * dom.Count;
  }
  mean /= std::max(1, n);
  this->GridStep = std::max(mean * 0.8, 1e-9);
  this->GridOrigin = { { this->Center[0] - R, this->Center[1] - R, this->Center[2] } };
  const double extent[3] = { 2 * R, 2 * R, R };
  for (int k = 0; k < 3; ++k)
  {
    this->GridSize[k] = std::max(1, std::min(1024, int(std::ceil(extent[k] / this->GridStep))));
  }
  const size_t buckets = size_t(this->GridSize[0]) * this->GridSize[1] * this->GridSize[2];
  std::vector<int32_t> bucketOf(n);
  this->GridStart.assign(buckets + 1, 0);
  for (int i = 0; i < n; ++i)
  {
    int c[3];
    for (int k = 0; k < 3; ++k)
    {
      c[k] = int(std::floor((this->SeedXYZ[3 * i + k] - this->GridOrigin[k]) / this->GridStep));
      c[k] = std::max(0, std::min(this->GridSize[k] - 1, c[k]));
    }
    bucketOf[i] = int32_t((size_t(c[2]) * this->GridSize[1] + c[1]) * this->GridSize[0] + c[0]);
    ++this->GridStart[bucketOf[i] + 1];
  }
  for (size_t b = 0; b < buckets; ++b)
  {
    this->GridStart[b + 1] += this->GridStart[b];
  }
  this->GridItems.assign(n, 0);
  std::vector<int32_t> fill(this->GridStart.begin(), this->GridStart.end() - 1);
  for (int i = 0; i < n; ++i)
  {
    this->GridItems[fill[bucketOf[i]]++] = i;
  }
}

int SyntheticTissue::Nearest(const double q[3], int hint) const
{
  const int n = int(this->Cells.size());
  const double* seeds = this->SeedXYZ.data();
  int best = -1;
  double bestD = std::numeric_limits<double>::infinity();
  int c[3];
  for (int k = 0; k < 3; ++k)
  {
    c[k] = int(std::floor((q[k] - this->GridOrigin[k]) / this->GridStep));
    c[k] = std::max(0, std::min(this->GridSize[k] - 1, c[k]));
  }
  auto scan = [&](const int lo[3], const int hi[3]) {
    for (int z = lo[2]; z <= hi[2]; ++z)
    {
      for (int y = lo[1]; y <= hi[1]; ++y)
      {
        const size_t row = (size_t(z) * this->GridSize[1] + y) * this->GridSize[0];
        const int32_t* b = this->GridItems.data() + this->GridStart[row + lo[0]];
        const int32_t* e = this->GridItems.data() + this->GridStart[row + hi[0] + 1];
        for (; b != e; ++b)
        {
          const double dd = Distance2(q, seeds + 3 * *b);
          if (dd < bestD || (dd == bestD && *b < best))
          {
            bestD = dd;
            best = *b;
          }
        }
      }
    }
  };
  if (hint >= 0 && hint < n)
  {
    best = hint;
    bestD = Distance2(q, seeds + 3 * hint);
  }
  else
  {
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::max(0, c[k] - 1);
      hi[k] = std::min(this->GridSize[k] - 1, c[k] + 1);
    }
    scan(lo, hi);
    if (best < 0)
    {
      for (int i = 0; i < n; ++i)
      {
        const double dd = Distance2(q, seeds + 3 * i);
        if (dd < bestD)
        {
          bestD = dd;
          best = i;
        }
      }
      return best;
    }
  }
  // Every seed at least as close as the current best lies in this box of buckets.
  const double r = std::sqrt(bestD) * (1.0 + 1e-9) + 1e-12;
  int lo[3], hi[3];
  for (int k = 0; k < 3; ++k)
  {
    lo[k] = std::max(0, int(std::floor((q[k] - r - this->GridOrigin[k]) / this->GridStep)));
    hi[k] = std::min(this->GridSize[k] - 1, int(std::floor((q[k] + r - this->GridOrigin[k]) / this->GridStep)));
  }
  scan(lo, hi);
  return best;
}

// 1. A random start in each layer's domain.
void SyntheticTissue::RandomStart(
  std::mt19937_64& engine, SeedPoints& seeds, std::vector<int>& domainOf) const
{
  for (size_t k = 0; k < this->Domains.size(); ++k)
  {
    const Domain& dom = this->Domains[k];
    for (int i = 0; i < dom.Count; ++i)
    {
      double p[3];
      if (dom.Shell)
      {
        const double z = dom.ZMin + (dom.Rho - dom.ZMin) * Uniform(engine); // uniform in area
        const double phi = 2.0 * Pi * Uniform(engine);
        const double h = std::sqrt(std::max(0.0, dom.Rho * dom.Rho - z * z));
        p[0] = this->Center[0] + h * std::cos(phi);
        p[1] = this->Center[1] + h * std::sin(phi);
        p[2] = this->Center[2] + z;
      }
      else
      {
        for (;;)
        {
          p[0] = dom.Rho * (2.0 * Uniform(engine) - 1.0);
          p[1] = dom.Rho * (2.0 * Uniform(engine) - 1.0);
          p[2] = dom.ZMin + (dom.Rho - dom.ZMin) * Uniform(engine);
          if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= dom.Rho * dom.Rho)
          {
            break;
          }
        }
        for (int c = 0; c < 3; ++c)
        {
          p[c] += this->Center[c];
        }
      }
      seeds.push_back({ { p[0], p[1], p[2] } });
      domainOf.push_back(int(k));
    }
  }
}

// 2. Repulsion: seeds closer than their spacing push each other apart (Jacobi steps, so the
// order of the loop does not matter), then go back onto their layer.
bool SyntheticTissue::RepelSeeds(SeedPoints& seeds, const std::vector<int>& domainOf,
  const StageCallbacks& callbacks, std::string& error) const
{
  const int n = int(seeds.size());
  const double R = this->Radius;
  double step = 0.0;
  for (const Domain& dom : this->Domains)
  {
    step = std::max(step, dom.Spacing);
  }
  const double reach = 1.1 * step;
  std::vector<std::array<double, 3>> move(n);
  std::vector<int32_t> start, items, bucket(n);
  int gs[3];
  const double go[3] = { this->Center[0] - R, this->Center[1] - R, this->Center[2] };
  const double ext[3] = { 2 * R, 2 * R, R };
  for (int k = 0; k < 3; ++k)
  {
    gs[k] = std::max(1, std::min(512, int(std::ceil(ext[k] / reach))));
  }
  const size_t nb = size_t(gs[0]) * gs[1] * gs[2];
  const int iterations = 80;
  for (int it = 0; it < iterations && n > 1; ++it)
  {
    if (Stop(callbacks, 0.3 * it / iterations))
    {
      error = "aborted";
      return false;
    }
    start.assign(nb + 1, 0);
    auto cellOf = [&](const std::array<double, 3>& p, int c[3]) {
      for (int k = 0; k < 3; ++k)
      {
        c[k] = std::max(0, std::min(gs[k] - 1, int(std::floor((p[k] - go[k]) / reach))));
      }
    };
    for (int i = 0; i < n; ++i)
    {
      int c[3];
      cellOf(seeds[i], c);
      bucket[i] = int32_t((size_t(c[2]) * gs[1] + c[1]) * gs[0] + c[0]);
      ++start[bucket[i] + 1];
    }
    for (size_t b = 0; b < nb; ++b)
    {
      start[b + 1] += start[b];
    }
    items.assign(n, 0);
    {
      std::vector<int32_t> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i)
      {
        items[fill[bucket[i]]++] = i;
      }
    }
    for (int i = 0; i < n; ++i)
    {
      int c[3];
      cellOf(seeds[i], c);
      double m[3] = { 0, 0, 0 };
      const double si = this->Domains[domainOf[i]].Spacing;
      for (int z = std::max(0, c[2] - 1); z <= std::min(gs[2] - 1, c[2] + 1); ++z)
      {
        for (int y = std::max(0, c[1] - 1); y <= std::min(gs[1] - 1, c[1] + 1); ++y)
        {
          for (int x = std::max(0, c[0] - 1); x <= std::min(gs[0] - 1, c[0] + 1); ++x)
          {
            const size_t b = (size_t(z) * gs[1] + y) * gs[0] + x;
            for (int32_t j = start[b]; j < start[b + 1]; ++j)
            {
              const int o = items[j];
              if (o == i)
              {
                continue;
              }
              const double r = 1.05 * 0.5 * (si + this->Domains[domainOf[o]].Spacing);
              const double dd = std::sqrt(Distance2(seeds[i].data(), seeds[o].data()));
              if (dd < r && dd > 0.0)
              {
                const double f = 0.3 * (r - dd) / dd;
                for (int k = 0; k < 3; ++k)
                {
                  m[k] += f * (seeds[i][k] - seeds[o][k]);
                }
              }
              else if (dd == 0.0)
              {
                m[0] += 0.1 * si * ((i < o) ? 1.0 : -1.0);
              }
            }
          }
        }
      }
      const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      const double cap = 0.25 * si;
      const double scale = len > cap ? cap / len : 1.0;
      for (int k = 0; k < 3; ++k)
      {
        move[i][k] = m[k] * scale;
      }
    }
    for (int i = 0; i < n; ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        seeds[i][k] += move[i][k];
      }
      this->Project(this->Domains[domainOf[i]], seeds[i].data());
    }
  }
  return true;
}

// 3. Labels by layer, then from the apex down (stable, deterministic order).
void SyntheticTissue::LabelSeeds(const SeedPoints& seeds, const std::vector<int>& domainOf)
{
  const int n = int(seeds.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const int la = this->Domains[domainOf[a]].Layer, lb = this->Domains[domainOf[b]].Layer;
    if (la != lb)
    {
      return la < lb;
    }
    if (seeds[a][2] != seeds[b][2])
    {
      return seeds[a][2] > seeds[b][2];
    }
    if (seeds[a][0] != seeds[b][0])
    {
      return seeds[a][0] < seeds[b][0];
    }
    if (seeds[a][1] != seeds[b][1])
    {
      return seeds[a][1] < seeds[b][1];
    }
    return a < b;
  });
  this->Cells.assign(n, SyntheticTissueCell());
  this->SeedDomain.assign(n, 0);
  for (int i = 0; i < n; ++i)
  {
    SyntheticTissueCell& cell = this->Cells[i];
    cell.Label = i + 2;
    cell.Seed = seeds[order[i]];
    this->SeedDomain[i] = domainOf[order[i]];
    cell.Layer = this->Domains[this->SeedDomain[i]].Layer;
  }
}

// The smallest distance between two seeds (the seed grid built).
double SyntheticTissue::SmallestSeedDistance() const
{
  const int n = int(this->Cells.size());
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
  {
    const double* q = this->SeedXYZ.data() + 3 * i;
    int c[3];
    for (int k = 0; k < 3; ++k)
    {
      c[k] = std::max(0, std::min(this->GridSize[k] - 1,
                            int(std::floor((q[k] - this->GridOrigin[k]) / this->GridStep))));
    }
    for (int z = std::max(0, c[2] - 2); z <= std::min(this->GridSize[2] - 1, c[2] + 2); ++z)
      for (int y = std::max(0, c[1] - 2); y <= std::min(this->GridSize[1] - 1, c[1] + 2); ++y)
        for (int x = std::max(0, c[0] - 2); x <= std::min(this->GridSize[0] - 1, c[0] + 2); ++x)
        {
          const size_t b = (size_t(z) * this->GridSize[1] + y) * this->GridSize[0] + x;
          for (int32_t j = this->GridStart[b]; j < this->GridStart[b + 1]; ++j)
          {
            const int o = this->GridItems[j];
            if (o != i)
            {
              best = std::min(best, Distance2(q, this->SeedXYZ.data() + 3 * o));
            }
          }
        }
  }
  return std::sqrt(best);
}

// The seed groups of near-degenerate Voronoi configurations, sorted (the order of CGAL's cells
// depends on its insertion shuffle).
bool SyntheticTissue::FindDegeneracies(Degeneracies& bad, std::string& error)
{
  bad.clear();
  if (!this->ComputeCorners(&bad, false, error))
  {
    return false;
  }
  for (auto& g : bad)
  {
    std::sort(g.first.begin(), g.first.end());
  }
  std::sort(bad.begin(), bad.end());
  bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  return true;
}

// Step 4, phase 1, global: move one seed of each bad configuration a little; keep the moves that
// do not make the seed's own count of bad configurations worse.
bool SyntheticTissue::SpreadDegenerateSeeds(std::mt19937_64& engine, double keepApart, int maxRounds,
  Degeneracies& bad, const StageCallbacks& callbacks, std::string& error)
{
  const int n = int(this->Cells.size());
  for (int round = 0; !bad.empty() && round < maxRounds; ++round)
  {
    if (Stop(callbacks, 0.3 + 0.4 * round / maxRounds))
    {
      error = "aborted";
      return false;
    }
    ++this->RepairRounds;
    const std::vector<double> before = SeverityPerSeed(bad, n);
    this->BuildSeedGrid();
    std::vector<char> moved(n, 0);
    std::vector<std::pair<int, std::array<double, 3>>> old;
    for (const auto& g : bad)
    {
      const std::vector<int>& group = g.first;
      const int i = group[size_t(engine() % group.size())];
      if (moved[i])
      {
        continue;
      }
      moved[i] = 1;
      const Domain& dom = this->Domains[this->SeedDomain[i]];
      for (int attempt = 0; attempt < 8; ++attempt)
      {
        double u[3], p[3];
        UnitVector(engine, u);
        for (int k = 0; k < 3; ++k)
        {
          p[k] = this->Cells[i].Seed[k] + 0.08 * dom.Spacing * u[k];
        }
        this->Project(dom, p);
        // Seeds move at most once per round by less than a bucket: the 5^3 buckets around
        // hold every seed closer than keepApart.
        bool ok = true;
        int c[3];
        for (int k = 0; k < 3; ++k)
        {
          c[k] = std::max(0, std::min(this->GridSize[k] - 1,
                                int(std::floor((p[k] - this->GridOrigin[k]) / this->GridStep))));
        }
        for (int z = std::max(0, c[2] - 2); ok && z <= std::min(this->GridSize[2] - 1, c[2] + 2); ++z)
          for (int y = std::max(0, c[1] - 2); ok && y <= std::min(this->GridSize[1] - 1, c[1] + 2); ++y)
            for (int x = std::max(0, c[0] - 2); ok && x <= std::min(this->GridSize[0] - 1, c[0] + 2); ++x)
            {
              const size_t b = (size_t(z) * this->GridSize[1] + y) * this->GridSize[0] + x;
              for (int32_t j = this->GridStart[b]; j < this->GridStart[b + 1]; ++j)
              {
                const int o = this->GridItems[j];
                if (o != i && Distance2(p, this->Cells[o].Seed.data()) < keepApart * keepApart)
                {
                  ok = false;
                  break;
                }
              }
            }
        if (ok)
        {
          old.emplace_back(i, this->Cells[i].Seed);
          this->Cells[i].Seed = { { p[0], p[1], p[2] } };
          break;
        }
      }
    }
    Degeneracies after;
    if (!this->FindDegeneracies(after, error))
    {
      return false;
    }
    const std::vector<double> now = SeverityPerSeed(after, n);
    bool reverted = false;
    for (const auto& o : old)
    {
      if (now[o.first] >= before[o.first])
      {
        this->Cells[o.first].Seed = o.second;
        reverted = true;
      }
    }
    if (reverted)
    {
      if (!this->FindDegeneracies(bad, error))
      {
        return false;
      }
    }
    else
    {
      bad.swap(after);
    }
  }
  return true;
}

// Step 4, phase 2, local, for what remains: sweeps find the bad configurations in the whole
// diagram, then for one seed of each try a few small moves, scored on the Delaunay triangulation
// of the seeds around it only, and keep the best move when it lowers the local badness. Sequential and seeded: deterministic.
bool SyntheticTissue::RepairDegeneraciesLocally(std::mt19937_64& engine, double keepApart,
  bool repair, Degeneracies& bad, const StageCallbacks& callbacks, std::string& error)
{
  const int n = int(this->Cells.size());
  double smax = 0.0;
  for (const Domain& dom : this->Domains)
  {
    smax = std::max(smax, dom.Spacing);
  }
  const double rCheck = 1.0 * smax, rLoc = 2.0 * smax;
  const int maxSweeps = 20;
  const int candidates = 8;
  // Within a bounded number of local evaluations (about 0.1 ms each).
  int64_t budget = repair ? 12000 : 0;
  for (int sweep = 0; !bad.empty() && sweep < maxSweeps && budget > 0; ++sweep)
  {
    if (Stop(callbacks, 0.7 + 0.25 * (1.0 - double(budget) / 12000.0)))
    {
      error = "aborted";
      return false;
    }
    ++this->RepairRounds;
    this->BuildSeedGrid();
    std::vector<char> moved(n, 0);
    const int span = int(std::ceil((rLoc + 0.2 * smax) / this->GridStep));
    std::vector<int> near;
    for (const auto& g : bad)
    {
      const std::vector<int>& group = g.first;
      const int i = group[size_t(engine() % group.size())];
      if (moved[i] || budget <= 0)
      {
        continue;
      }
      moved[i] = 1;
      const std::array<double, 3> old = this->Cells[i].Seed;
      // The seeds around (live positions; seeds move once per sweep by < 0.2 smax).
      near.clear();
      int c[3];
      for (int k = 0; k < 3; ++k)
      {
        c[k] = std::max(0, std::min(this->GridSize[k] - 1,
                              int(std::floor((old[k] - this->GridOrigin[k]) / this->GridStep))));
      }
      for (int z = std::max(0, c[2] - span); z <= std::min(this->GridSize[2] - 1, c[2] + span); ++z)
        for (int y = std::max(0, c[1] - span); y <= std::min(this->GridSize[1] - 1, c[1] + span); ++y)
          for (int x = std::max(0, c[0] - span); x <= std::min(this->GridSize[0] - 1, c[0] + span); ++x)
          {
            const size_t b = (size_t(z) * this->GridSize[1] + y) * this->GridSize[0] + x;
            for (int32_t j = this->GridStart[b]; j < this->GridStart[b + 1]; ++j)
            {
              const int o = this->GridItems[j];
              if (Distance2(this->Cells[o].Seed.data(), old.data()) < (rLoc + 0.2 * smax) * (rLoc + 0.2 * smax))
              {
                near.push_back(o);
              }
            }
          }
      std::sort(near.begin(), near.end());
      const double base = this->LocalScore(i, old.data(), near, old.data(), rCheck, rLoc);
      --budget;
      double best = base;
      std::array<double, 3> bestP = old;
      const Domain& dom = this->Domains[this->SeedDomain[i]];
      for (int attempt = 0; attempt < candidates && best > 0.0; ++attempt)
      {
        double u[3], q[3];
        UnitVector(engine, u);
        const double step = (attempt % 2 == 0 ? 0.06 : 0.12) * dom.Spacing;
        for (int k = 0; k < 3; ++k)
        {
          q[k] = old[k] + step * u[k];
        }
        this->Project(dom, q);
        bool ok = true;
        for (int o : near)
        {
          if (o != i && Distance2(q, this->Cells[o].Seed.data()) < keepApart * keepApart)
          {
            ok = false;
            break;
          }
        }
        if (!ok)
        {
          continue;
        }
        const double score = this->LocalScore(i, q, near, old.data(), rCheck, rLoc);
        --budget;
        if (score < best)
        {
          best = score;
          bestP = { { q[0], q[1], q[2] } };
        }
      }
      this->Cells[i].Seed = bestP;
    }
    if (!this->FindDegeneracies(bad, error))
    {
      return false;
    }
  }
  return true;
}

bool SyntheticTissue::PlaceSeeds(std::string& error, const StageCallbacks& callbacks)
{
  try
  {
    std::mt19937_64 engine(this->Parameters.RandomSeed);
    SeedPoints seeds;
    std::vector<int> domainOf;
    this->RandomStart(engine, seeds, domainOf);
    const int n = int(seeds.size());
    if (!this->RepelSeeds(seeds, domainOf, callbacks, error))
    {
      return false;
    }
    this->LabelSeeds(seeds, domainOf);

    // 4. Remove near-degenerate Voronoi configurations by small seed moves.
    this->BuildSeedGrid();
    const double relaxedMinimum = n > 1 ? this->SmallestSeedDistance() : 0.0;
    const double keepApart = 0.95 * relaxedMinimum;
    // Phase 1, global: a budget of rounds that keeps it within about a second; small tissues
    // (the ones tests use) converge.
    // Cells under 6 voxels across cannot keep their corners a voxel apart: no repair then.
    const bool repair = this->Parameters.CellSize >= 6.0;
    const int maxRounds = !repair || n > 5000 ? 0 : std::max(2, std::min(200, 20000 / std::max(1, n)));
    this->RepairRounds = 0;
    Degeneracies bad;
    if (!this->FindDegeneracies(bad, error))
    {
      return false;
    }
    if (!this->SpreadDegenerateSeeds(engine, keepApart, maxRounds, bad, callbacks, error) ||
      !this->RepairDegeneraciesLocally(engine, keepApart, repair, bad, callbacks, error))
    {
      return false;
    }
    this->RemainingDegeneracies = int(bad.size());
    // Final corners, the cells' neighbours for the volumes, and the corners left ambiguous.
    if (!this->ComputeCorners(nullptr, true, error))
    {
      return false;
    }
    this->BuildSeedGrid();
    this->MinimumSeedDistance = n > 1 ? this->SmallestSeedDistance() : 0.0;
    this->ComputeExactVolumes(this->Neighbours, this->Breaks, this->InteriorCell);
  }
  catch (const std::exception& e)
  {
    error = std::string("seed placement failed: ") + e.what();
    return false;
  }
  catch (...)
  {
    error = "seed placement failed with an unknown exception";
    return false;
  }
  return true;
}

namespace
{
using BadGroups = std::vector<std::pair<std::vector<int>, double>>;

// Where ComputeCorners collects its corners: the dome, the voxel size below which a corner is
// ambiguous, and the near-degenerate seed groups (null when they are not wanted).
struct CornerSink
{
  const double* C;
  double R;
  double Hmax;
  BadGroups* Bad;
  std::vector<RawCorner> Raw;

  // Where the segment a + t dir, t in [0, tmax], crosses the dome surface: surface corners of the
  // seeds s[0..2], ambiguous where the edge grazes the surface or runs near the base's rim.
  void AddCrossings(const double a[3], const double dir[3], double tmax, const std::array<int, 4>& s)
  {
    Crossing cr[2];
    const int count = DomeCrossings(this->C, this->R, a, dir, tmax, cr);
    for (int w = 0; w < count; ++w)
    {
      RawCorner rc;
      rc.Corner.Position = { { cr[w].P[0], cr[w].P[1], cr[w].P[2] } };
      rc.Corner.OnSurface = true;
      rc.Seeds = s;
      rc.Seeds[3] = -1;
      if (cr[w].Cosine < 0.25 || cr[w].Rim < 1.5 * this->Hmax)
      {
        rc.Ambiguous = true;
        if (this->Bad)
        {
          this->Bad->push_back({ { s[0], s[1], s[2] },
            std::max(0.0, 1.0 - cr[w].Cosine / 0.25) +
              std::max(0.0, 1.0 - cr[w].Rim / (1.5 * this->Hmax)) });
        }
      }
      this->Raw.push_back(rc);
    }
  }

  // A Voronoi vertex inside the dome: an inner corner, ambiguous within a voxel of the surface.
  void AddInner(const double p[3], const std::array<int, 4>& seeds)
  {
    RawCorner rc;
    rc.Corner.Position = { { p[0], p[1], p[2] } };
    rc.Corner.OnSurface = false;
    rc.Seeds = seeds;
    const double depth = std::min(this->R - std::sqrt(Distance2(p, this->C)), p[2] - this->C[2]);
    if (depth < 1.0 * this->Hmax)
    {
      rc.Ambiguous = true;
      if (this->Bad)
      {
        this->Bad->push_back({ { seeds[0], seeds[1], seeds[2], seeds[3] }, 1.0 - depth / this->Hmax });
      }
    }
    this->Raw.push_back(rc);
  }
};

Point SeedPoint(const std::vector<SyntheticTissueCell>& cells, int i)
{
  return Point(cells[i].Seed[0], cells[i].Seed[1], cells[i].Seed[2]);
}

// The circumcentre of a Delaunay cell, from its seeds in sorted order (the same bits whichever
// way CGAL stores the cell).
std::array<double, 3> CellCentre(const Delaunay::Cell_handle& c, const std::vector<SyntheticTissueCell>& cells)
{
  std::array<int, 4> v{ { c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
    c->vertex(3)->info() } };
  std::sort(v.begin(), v.end());
  return Circumcentre(cells[v[0]].Seed.data(), cells[v[1]].Seed.data(), cells[v[2]].Seed.data(),
    cells[v[3]].Seed.data());
}

// Three cells: one Voronoi edge, the line through the circumcentre of the seeds, normal to them.
void ThreeCellCorners(const std::vector<SyntheticTissueCell>& cells, CornerSink& sink,
  std::vector<std::vector<int>>& neighbours)
{
  const Point p0 = SeedPoint(cells, 0), p1 = SeedPoint(cells, 1), p2 = SeedPoint(cells, 2);
  if (!CGAL::collinear(p0, p1, p2))
  {
    const Point cc = CGAL::circumcenter(p0, p1, p2);
    const K::Vector_3 nv = CGAL::cross_product(p1 - p0, p2 - p0);
    const double len = std::sqrt(nv.squared_length());
    const double dir[3] = { nv.x() / len, nv.y() / len, nv.z() / len };
    const double R = sink.R;
    const double a[3] = { cc.x() - 3 * R * dir[0], cc.y() - 3 * R * dir[1], cc.z() - 3 * R * dir[2] };
    sink.AddCrossings(a, dir, 6 * R, { { 0, 1, 2, -1 } });
  }
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      if (i != j)
      {
        neighbours[i].push_back(j);
      }
    }
  }
}

// The Voronoi neighbours of every seed, sorted.
void DelaunayNeighbours(const Delaunay& dt, std::vector<std::vector<int>>& neighbours)
{
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
  {
    std::vector<Delaunay::Vertex_handle> adj;
    dt.finite_adjacent_vertices(v, std::back_inserter(adj));
    std::vector<int>& nb = neighbours[v->info()];
    for (const auto& w : adj)
    {
      nb.push_back(w->info());
    }
    std::sort(nb.begin(), nb.end());
  }
}

// The seeds on the convex hull: their Voronoi cells are unbounded.
std::vector<char> UnboundedCells(const Delaunay& dt, int n)
{
  std::vector<char> unbounded(n, 0);
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
  {
    if (dt.is_infinite(c))
    {
      for (int k = 0; k < 4; ++k)
      {
        if (!dt.is_infinite(c->vertex(k)))
        {
          unbounded[c->vertex(k)->info()] = 1;
        }
      }
    }
  }
  return unbounded;
}

// The Voronoi edges (duals of Delaunay facets: 3 cells) crossing the dome surface: segments
// between two circumcentres, rays from one on the hull.
void FacetCrossings(const Delaunay& dt, const std::vector<SyntheticTissueCell>& cells, CornerSink& sink)
{
  for (auto f = dt.finite_facets_begin(); f != dt.finite_facets_end(); ++f)
  {
    const Delaunay::Cell_handle c = f->first;
    const int i = f->second;
    const std::array<int, 4> s = FacetSeeds(c, i);
    Point fp[3];
    for (int k = 0; k < 3; ++k)
    {
      fp[k] = SeedPoint(cells, s[k]);
    }
    const Delaunay::Cell_handle o = c->neighbor(i);
    const bool cInf = dt.is_infinite(c), oInf = dt.is_infinite(o);
    if (!cInf && !oInf)
    {
      // From the lexicographically smaller end, whichever way CGAL stores the facet.
      std::array<double, 3> a = CellCentre(c, cells), b = CellCentre(o, cells);
      if (b < a)
      {
        std::swap(a, b);
      }
      const double dir[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
      sink.AddCrossings(a.data(), dir, 1.0, s);
    }
    else
    {
      // A ray from the finite cell's circumcentre, away from its opposite vertex.
      const Delaunay::Cell_handle fin = cInf ? o : c;
      const Point apex = cInf ? o->vertex(o->index(c))->point() : c->vertex(i)->point();
      const std::array<double, 3> a = CellCentre(fin, cells);
      K::Vector_3 nv = CGAL::cross_product(fp[1] - fp[0], fp[2] - fp[0]);
      if (nv * (apex - fp[0]) > 0.0)
      {
        nv = -nv;
      }
      const double len = std::sqrt(nv.squared_length());
      if (len <= 0.0)
      {
        continue;
      }
      const double* pa = a.data();
      const double dir[3] = { nv.x() / len, nv.y() / len, nv.z() / len };
      const double reach = std::sqrt(Distance2(pa, sink.C)) + 2.0 * sink.R;
      sink.AddCrossings(pa, dir, reach, s);
    }
  }
}

// Each corner's labels (seed + 2, the exterior for a missing fourth), sorted, and the corners in
// a canonical order (CGAL's cell order depends on its insertion shuffle).
void LabelAndOrder(std::vector<RawCorner>& raw)
{
  for (RawCorner& rc : raw)
  {
    std::array<int64_t, 4>& l = rc.Corner.Labels;
    for (int k = 0; k < 4; ++k)
    {
      l[k] = rc.Seeds[k] >= 0 ? rc.Seeds[k] + 2 : SyntheticTissue::ExteriorLabel;
    }
    std::sort(l.begin(), l.end());
  }
  std::sort(raw.begin(), raw.end(), [](const RawCorner& a, const RawCorner& b) {
    if (a.Corner.Labels != b.Corner.Labels)
    {
      return a.Corner.Labels < b.Corner.Labels;
    }
    return a.Corner.Position < b.Corner.Position;
  });
}

// Marks both corners of every pair closer than sep voxels ambiguous (their seeds a bad group);
// returns the smallest distance between two corners left unambiguous (infinity if none).
double MarkCloseCorners(std::vector<RawCorner>& raw, const std::array<double, 3>& spacing,
  double sep, BadGroups* bad)
{
  std::vector<std::pair<double, std::pair<size_t, size_t>>> close;
  // Bucket the corners by cells of `sep` voxels, sort by bucket, and compare each corner with
  // the corners of the 27 buckets around it. The three buckets dx = -1, 0, 1 of a row have
  // consecutive keys, and in key order each row's window only moves forward: a sweep.
  const size_t m = raw.size();
  std::vector<std::pair<int64_t, int>> keys(m);
  const int64_t big = 1 << 20;
  for (size_t i = 0; i < m; ++i)
  {
    int64_t c[3];
    for (int k = 0; k < 3; ++k)
    {
      c[k] = int64_t(std::floor(raw[i].Corner.Position[k] / spacing[k] / sep)) + 2;
    }
    keys[i] = { (c[2] * big + c[1]) * big + c[0], int(i) };
  }
  std::sort(keys.begin(), keys.end());
  size_t cursor[9] = { 0, 0, 0, 0, 0, 0, 0, 0, 0 };
  for (size_t q = 0; q < m; ++q)
  {
    const size_t i = size_t(keys[q].second);
    int row = 0;
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy, ++row)
      {
        const int64_t key0 = keys[q].first + (dz * big + dy) * big - 1;
        size_t& it = cursor[row];
        while (it < m && keys[it].first < key0)
        {
          ++it;
        }
        for (size_t w = it; w < m && keys[w].first <= key0 + 2; ++w)
        {
          const size_t j = size_t(keys[w].second);
          if (j <= i)
          {
            continue;
          }
          double d2 = 0.0;
          for (int k = 0; k < 3; ++k)
          {
            const double dd = (raw[i].Corner.Position[k] - raw[j].Corner.Position[k]) / spacing[k];
            d2 += dd * dd;
          }
          const double d = std::sqrt(d2);
          close.emplace_back(d, std::make_pair(i, j));
          if (d < sep)
          {
            raw[i].Ambiguous = raw[j].Ambiguous = true;
            if (bad)
            {
              std::vector<int> group;
              for (int k = 0; k < 4; ++k)
              {
                if (raw[i].Seeds[k] >= 0)
                {
                  group.push_back(raw[i].Seeds[k]);
                }
                if (raw[j].Seeds[k] >= 0)
                {
                  group.push_back(raw[j].Seeds[k]);
                }
              }
              std::sort(group.begin(), group.end());
              group.erase(std::unique(group.begin(), group.end()), group.end());
              bad->push_back({ group, 1.0 - d / sep });
            }
          }
        }
      }
  }
  // Closest pair among the corners kept (pairs beyond the buckets are farther than sep).
  double minimum = std::numeric_limits<double>::infinity();
  for (const auto& c : close)
  {
    if (!raw[c.second.first].Ambiguous && !raw[c.second.second].Ambiguous)
    {
      minimum = std::min(minimum, c.first);
    }
  }
  return minimum;
}
} // namespace

bool SyntheticTissue::ComputeCorners(
  std::vector<std::pair<std::vector<int>, double>>* bad, bool cells, std::string& error)
{
  const int n = int(this->Cells.size());
  CornerSink sink{ this->Center.data(), this->Radius,
    std::max({ this->Spacing[0], this->Spacing[1], this->Spacing[2] }), bad, {} };
  this->Neighbours.assign(n, std::vector<int>());
  this->Breaks.assign(n, std::vector<double>());
  this->InteriorCell.assign(n, 0);
  if (n == 3)
  {
    ThreeCellCorners(this->Cells, sink, this->Neighbours);
  }
  else if (n == 2)
  {
    this->Neighbours[0].push_back(1);
    this->Neighbours[1].push_back(0);
  }
  else if (n >= 4)
  {
    std::vector<std::pair<Point, int>> points;
    points.reserve(n);
    for (int i = 0; i < n; ++i)
    {
      points.emplace_back(SeedPoint(this->Cells, i), i);
    }
    Delaunay dt(points.begin(), points.end());
    if (dt.dimension() < 3)
    {
      error = "the seeds are coplanar (no 3-D Voronoi diagram)";
      return false;
    }
    std::vector<char> unbounded(n, 0), outside(n, 0);
    if (cells)
    {
      DelaunayNeighbours(dt, this->Neighbours);
      unbounded = UnboundedCells(dt, n);
    }
    // Inner corners: the Voronoi vertices inside the dome. A cell with a vertex outside, or
    // unbounded, is not interior; each vertex's height is a break of its cells' z ranges.
    for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
    {
      const std::array<double, 3> cc = CellCentre(c, this->Cells);
      const double p[3] = { cc[0], cc[1], cc[2] };
      const bool in = this->Inside(p);
      std::array<int, 4> seeds;
      for (int k = 0; k < 4; ++k)
      {
        seeds[k] = c->vertex(k)->info();
        if (cells)
        {
          outside[seeds[k]] = outside[seeds[k]] || !in;
          this->Breaks[seeds[k]].push_back(p[2]);
        }
      }
      if (in)
      {
        sink.AddInner(p, seeds);
      }
    }
    for (int i = 0; i < n; ++i)
    {
      this->InteriorCell[i] = !unbounded[i] && !outside[i];
    }
    FacetCrossings(dt, this->Cells, sink);
  }
  std::vector<RawCorner>& raw = sink.Raw;
  LabelAndOrder(raw);
  const double sep = MinimumCornerSeparation;
  const double minimum = MarkCloseCorners(raw, this->Spacing, sep, bad);
  this->MinimumCornerDistance = std::isfinite(minimum) ? minimum : 2.0 * sep;
  this->AllCorners.clear();
  this->AmbiguousCorners = 0;
  for (const RawCorner& rc : raw)
  {
    if (rc.Ambiguous)
    {
      ++this->AmbiguousCorners;
    }
    else
    {
      this->AllCorners.push_back(rc.Corner);
    }
  }
  return true;
}

double SyntheticTissue::LocalScore(int moved, const double p[3], const std::vector<int>& near,
  const double centre[3], double rCheck, double rLoc) const
{
  if (near.size() < 5)
  {
    return 0.0;
  }
  const double* C = this->Center.data();
  const double R = this->Radius;
  const double hmax = std::max({ this->Spacing[0], this->Spacing[1], this->Spacing[2] });
  const double sep = MinimumCornerSeparation;
  auto pos = [&](int id) { return id == moved ? p : this->Cells[id].Seed.data(); };
  std::vector<std::pair<Point, int>> points;
  points.reserve(near.size());
  for (int id : near)
  {
    const double* q = pos(id);
    points.emplace_back(Point(q[0], q[1], q[2]), id);
  }
  Delaunay dt(points.begin(), points.end());
  if (dt.dimension() < 3)
  {
    return 0.0;
  }
  struct Local
  {
    std::array<int, 4> S;
    std::array<double, 3> P;
    double Single;
    bool operator<(const Local& o) const { return S != o.S ? S < o.S : P < o.P; }
  };
  std::vector<Local> corners;
  const double reach = rCheck + sep * hmax;
  // A corner is trusted when the ball through its seeds lies within the local seeds' ball.
  auto keep = [&](const double* q, int seed) {
    const double dc = std::sqrt(Distance2(q, centre));
    return dc < reach && dc + std::sqrt(Distance2(q, pos(seed))) < rLoc;
  };
  auto centreOf = [&](Delaunay::Cell_handle c) {
    std::array<int, 4> v{ { c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info() } };
    std::sort(v.begin(), v.end());
    return Circumcentre(pos(v[0]), pos(v[1]), pos(v[2]), pos(v[3]));
  };
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
  {
    const std::array<double, 3> cc = centreOf(c);
    if (!this->Inside(cc.data()) || !keep(cc.data(), c->vertex(0)->info()))
    {
      continue;
    }
    Local l;
    l.S = { { c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info() } };
    std::sort(l.S.begin(), l.S.end());
    l.P = cc;
    const double depth = std::min(R - std::sqrt(Distance2(cc.data(), C)), cc[2] - C[2]);
    l.Single = depth < hmax ? 1.0 - depth / hmax : 0.0;
    corners.push_back(l);
  }
  for (auto f = dt.finite_facets_begin(); f != dt.finite_facets_end(); ++f)
  {
    const Delaunay::Cell_handle c = f->first;
    const int i = f->second;
    const std::array<int, 4> s = FacetSeeds(c, i);
    const Delaunay::Cell_handle o = c->neighbor(i);
    const bool cInf = dt.is_infinite(c), oInf = dt.is_infinite(o);
    Crossing cr[2];
    int count = 0;
    if (!cInf && !oInf)
    {
      std::array<double, 3> a = centreOf(c), b = centreOf(o);
      if (b < a)
      {
        std::swap(a, b);
      }
      const double dir[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
      count = DomeCrossings(C, R, a.data(), dir, 1.0, cr);
    }
    else
    {
      const Delaunay::Cell_handle fin = cInf ? o : c;
      const int apexId = cInf ? o->vertex(o->index(c))->info() : c->vertex(i)->info();
      const std::array<double, 3> a = centreOf(fin);
      const double* f0 = pos(s[0]);
      const double* f1 = pos(s[1]);
      const double* f2 = pos(s[2]);
      const double* ap = pos(apexId);
      const double u[3] = { f1[0] - f0[0], f1[1] - f0[1], f1[2] - f0[2] };
      const double v[3] = { f2[0] - f0[0], f2[1] - f0[1], f2[2] - f0[2] };
      double nv[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0] };
      if (nv[0] * (ap[0] - f0[0]) + nv[1] * (ap[1] - f0[1]) + nv[2] * (ap[2] - f0[2]) > 0.0)
      {
        nv[0] = -nv[0], nv[1] = -nv[1], nv[2] = -nv[2];
      }
      const double len = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
      if (len <= 0.0)
      {
        continue;
      }
      const double dir[3] = { nv[0] / len, nv[1] / len, nv[2] / len };
      count = DomeCrossings(C, R, a.data(), dir, std::sqrt(Distance2(a.data(), C)) + 2.0 * R, cr);
    }
    for (int w = 0; w < count; ++w)
    {
      if (!keep(cr[w].P, s[0]))
      {
        continue;
      }
      Local l;
      l.S = { { -1, s[0], s[1], s[2] } };
      l.P = { { cr[w].P[0], cr[w].P[1], cr[w].P[2] } };
      l.Single = std::max(0.0, 1.0 - cr[w].Cosine / 0.25) + std::max(0.0, 1.0 - cr[w].Rim / (1.5 * hmax));
      corners.push_back(l);
    }
  }
  // A canonical order, so that the sum does not depend on CGAL's internal order.
  std::sort(corners.begin(), corners.end());
  double score = 0.0;
  for (size_t a = 0; a < corners.size(); ++a)
  {
    const bool ina = Distance2(corners[a].P.data(), centre) < rCheck * rCheck;
    if (ina)
    {
      score += corners[a].Single;
    }
    for (size_t b = a + 1; b < corners.size(); ++b)
    {
      if (!ina && Distance2(corners[b].P.data(), centre) >= rCheck * rCheck)
      {
        continue;
      }
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        const double dd = (corners[a].P[k] - corners[b].P[k]) / this->Spacing[k];
        d2 += dd * dd;
      }
      if (d2 < sep * sep)
      {
        score += 1.0 - std::sqrt(d2) / sep;
      }
    }
  }
  return score;
}

void SyntheticTissue::ComputeExactVolumes(const std::vector<std::vector<int>>& neighbours,
  const std::vector<std::vector<double>>& breaks, const std::vector<char>& interior)
{
  const int n = int(this->Cells.size());
  const double* C = this->Center.data();
  const double R = this->Radius;
  const double zTop = C[2] + R;
  std::vector<double> poly, tmp;
  // Area of the horizontal slice of cell i at height z: its Voronoi polygon within the disc.
  auto slice = [&](int i, double z) {
    const double rr = R * R - (z - C[2]) * (z - C[2]);
    if (rr <= 0.0 || z < C[2])
    {
      return 0.0;
    }
    const double r = std::sqrt(rr);
    poly = { C[0] - 1.01 * R, C[1] - 1.01 * R, C[0] + 1.01 * R, C[1] - 1.01 * R, C[0] + 1.01 * R,
      C[1] + 1.01 * R, C[0] - 1.01 * R, C[1] + 1.01 * R };
    const double* s = this->Cells[i].Seed.data();
    for (int j : neighbours[i])
    {
      const double* o = this->Cells[j].Seed.data();
      // (x - (s + o) / 2) . (o - s) <= 0
      const double a[3] = { o[0] - s[0], o[1] - s[1], o[2] - s[2] };
      const double c = 0.5 * (a[0] * (o[0] + s[0]) + a[1] * (o[1] + s[1]) + a[2] * (o[2] + s[2])) - a[2] * z;
      if (a[0] == 0.0 && a[1] == 0.0)
      {
        if (c < 0.0)
        {
          return 0.0;
        }
        continue;
      }
      ClipPolygon(poly, tmp, a[0], a[1], c);
      if (poly.size() < 6)
      {
        return 0.0;
      }
    }
    double area = 0.0;
    const size_t m = poly.size() / 2;
    for (size_t k = 0; k < m; ++k)
    {
      const double pa[2] = { poly[2 * k] - C[0], poly[2 * k + 1] - C[1] };
      const double pb[2] = { poly[2 * ((k + 1) % m)] - C[0], poly[2 * ((k + 1) % m) + 1] - C[1] };
      area += TriangleDiscArea(pa, pb, r);
    }
    return area;
  };
  // Gauss-Legendre, 5 points on [a, b].
  static const double gx[5] = { 0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
    0.9061798459386640 };
  static const double gw[5] = { 0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
    0.2369268850561891, 0.2369268850561891 };
  auto gauss = [&](int i, double a, double b) {
    const double h = 0.5 * (b - a), m = 0.5 * (a + b);
    double sum = 0.0;
    for (int k = 0; k < 5; ++k)
    {
      sum += gw[k] * slice(i, m + h * gx[k]);
    }
    return sum * h;
  };
  const double tolerance = 1e-9 * this->CellDiameter * this->CellDiameter * this->CellDiameter;
  // Adaptive bisection where the slice area is not polynomial (the sphere, tangencies).
  std::function<double(int, double, double, double, int)> adapt = [&](int i, double a, double b,
                                                                   double whole, int depth) {
    const double m = 0.5 * (a + b);
    const double left = gauss(i, a, m), right = gauss(i, m, b);
    if (depth >= 24 || std::fabs(left + right - whole) <= tolerance)
    {
      return left + right;
    }
    return adapt(i, a, m, left, depth + 1) + adapt(i, m, b, right, depth + 1);
  };
  for (int i = 0; i < n; ++i)
  {
    // A bounded cell inside the dome lies between its lowest and highest Voronoi vertices.
    std::vector<double> z;
    if (!interior[i])
    {
      z = { C[2], zTop };
    }
    for (double b : breaks[i])
    {
      if (interior[i] || (b > C[2] && b < zTop))
      {
        z.push_back(b);
      }
    }
    std::sort(z.begin(), z.end());
    z.erase(std::unique(z.begin(), z.end()), z.end());
    double volume = 0.0;
    for (size_t k = 0; k + 1 < z.size(); ++k)
    {
      const double a = z[k], b = z[k + 1];
      if (b - a <= 0.0)
      {
        continue;
      }
      if (interior[i])
      {
        // The slice area of a polytope is quadratic between vertex heights: the 2-point Gauss
        // rule is exact.
        const double h = 0.5 * (b - a), m = 0.5 * (a + b), x = h / std::sqrt(3.0);
        volume += h * (slice(i, m - x) + slice(i, m + x));
      }
      else
      {
        // On the dome's surface the sphere makes it transcendental: refine.
        volume += adapt(i, a, b, gauss(i, a, b), 0);
      }
    }
    this->Cells[i].ExactVolume = volume;
  }
}

void SyntheticTissue::LabelSlices(uint16_t* labels, int zBegin, int zEnd) const
{
  const int nx = this->Dimensions[0], ny = this->Dimensions[1];
  for (int z = zBegin; z < zEnd; ++z)
  {
    for (int y = 0; y < ny; ++y)
    {
      uint16_t* row = labels + (size_t(z) * ny + y) * nx;
      int hint = -1;
      double q[3] = { 0.0, y * this->Spacing[1], z * this->Spacing[2] };
      for (int x = 0; x < nx; ++x)
      {
        q[0] = x * this->Spacing[0];
        if (!this->Inside(q))
        {
          row[x] = uint16_t(ExteriorLabel);
          continue;
        }
        hint = this->Nearest(q, hint);
        row[x] = uint16_t(hint + 2);
      }
    }
  }
}

void SyntheticTissue::Measure(const uint16_t* labels)
{
  const int nx = this->Dimensions[0], ny = this->Dimensions[1], nz = this->Dimensions[2];
  const int n = int(this->Cells.size());
  std::vector<int64_t> count(n + 2, 0);
  std::vector<char> surface(n + 2, 0);
  const size_t sy = size_t(nx), sz = size_t(nx) * ny;
  for (int z = 0; z < nz; ++z)
  {
    for (int y = 0; y < ny; ++y)
    {
      const uint16_t* row = labels + (size_t(z) * ny + y) * nx;
      for (int x = 0; x < nx; ++x)
      {
        const uint16_t l = row[x];
        if (l < 2 || int(l) >= n + 2)
        {
          continue;
        }
        ++count[l];
        if (!surface[l])
        {
          const uint16_t* v = row + x;
          if (x == 0 || x == nx - 1 || y == 0 || y == ny - 1 || z == 0 || z == nz - 1 ||
            v[-1] < 2 || v[1] < 2 || v[-ptrdiff_t(sy)] < 2 || v[sy] < 2 || v[-ptrdiff_t(sz)] < 2 ||
            v[sz] < 2)
          {
            surface[l] = 1;
          }
        }
      }
    }
  }
  const double voxel = this->Spacing[0] * this->Spacing[1] * this->Spacing[2];
  for (int i = 0; i < n; ++i)
  {
    this->Cells[i].VoxelCount = count[i + 2];
    this->Cells[i].VoxelVolume = double(count[i + 2]) * voxel;
    this->Cells[i].OnSurface = surface[i + 2] != 0;
  }
  // Keep a corner when its cells all meet in the 4x4x4 voxels around it.
  this->Corners.clear();
  this->DroppedCorners = 0;
  for (const SyntheticTissueCorner& c : this->AllCorners)
  {
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k)
    {
      const int b = int(std::floor(c.Position[k] / this->Spacing[k]));
      lo[k] = std::max(0, b - 1);
      hi[k] = std::min(this->Dimensions[k] - 1, b + 2);
    }
    bool found[4] = { false, false, false, false };
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x)
        {
          const int64_t l = labels[(size_t(z) * ny + y) * nx + x];
          for (int k = 0; k < 4; ++k)
          {
            found[k] = found[k] || (l == c.Labels[k]);
          }
        }
    if (found[0] && found[1] && found[2] && found[3])
    {
      this->Corners.push_back(c);
    }
    else
    {
      ++this->DroppedCorners;
    }
  }
}

bool SyntheticTissue::Generate(const SyntheticTissueParameters& parameters, std::string& error)
{
  if (!this->Plan(parameters, error) || !this->PlaceSeeds(error))
  {
    return false;
  }
  this->Image.assign(size_t(this->NumberOfVoxels()), uint16_t(ExteriorLabel));
  this->LabelSlices(this->Image.data(), 0, this->Dimensions[2]);
  this->Measure(this->Image.data());
  return true;
}

} // namespace tissuemesh
