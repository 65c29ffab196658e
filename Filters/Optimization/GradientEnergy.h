// SPDX-License-Identifier: BSD-3-Clause
// Image attachment energy (paper section 4.2.1, equation 1): E_gradient(v) = -|grad S|(P(v)),
// where |grad S| is the pseudo-gradient image (LabelGradientFilter's `LabelGradient` array),
// sampled by trilinear interpolation.
//
// Force: the exact gradient of that trilinear interpolant (equation 6 with the interpolant as
// |grad S|), not the interpolated `LabelGradientVector`. This keeps the energy that is reported
// and the force that moves the vertices consistent (the descent direction is the true
// derivative of the reported energy, which the finite-difference test checks), at the price of
// a force that is continuous only inside each voxel; the Gaussian-smoothed field makes the jumps
// across voxel faces small.
//
// Outside the image the position is clamped onto the image box (the value of the nearest
// boundary point, no force along the clamped axes): a vertex outside feels only the other terms.
#ifndef GradientEnergy_h
#define GradientEnergy_h

#include "TissueMeshFiltersModule.h"
#include "Vec3.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace tissuemesh
{
/// Per vertex, the 4 x 4 x 4 field values around the voxel cell it sampled last. A vertex moves
/// by less than a voxel per iteration, so most samples fall within a voxel of the cell before
/// (far more than in the very same cell; Filters/Optimization/README.md), and the field, far
/// larger than the caches, is then not read: the samples read the 8 values from the window, in 2 cache
/// lines. The values are the same floats, so the result is the same as without the windows.
/// 256 bytes per vertex.
class FieldWindows
{
public:
  struct Window
  {
    Window() {} // not zeroed: a window is loaded before it is read (its origin says when)
    alignas(64) float Values[64]; // x fastest, then y, then z
  };
  static constexpr int32_t Empty = -16; // origin of a window not loaded yet

  /// n empty windows.
  void Reset(int64_t n)
  {
    this->Origins.assign(static_cast<size_t>(n), { Empty, Empty, Empty });
    this->Windows.resize(static_cast<size_t>(n));
  }
  /// Index of the window's first grid point along each axis.
  std::array<int32_t, 3>& Origin(int64_t i) { return this->Origins[i]; }
  float* Values(int64_t i) { return this->Windows[i].Values; }

private:
  std::vector<std::array<int32_t, 3>> Origins;
  std::vector<Window> Windows;
};

class TISSUEMESHFILTERS_EXPORT LabelGradientField
{
public:
  /// Sets the field: `values` (x fastest, dims[0] * dims[1] * dims[2] floats, not copied: it
  /// must outlive this object), the image's origin and spacing (physical), and `unit`, the
  /// physical length of one unit of the coordinates given to Sample (the optimiser works in
  /// voxels of the smallest spacing). Returns false on empty dims or non-positive spacing.
  bool Set(const float* values, const int dims[3], const double origin[3],
    const double spacing[3], double unit);

  bool IsSet() const { return this->Values != nullptr; }

  /// True when q (in units of `unit`) lies inside the image box grown by `margin` voxels on
  /// each side.
  bool Contains(const Vec3& q, double margin = 0.0) const;

  /// Index coordinate of q along axis a (0 at the first grid point, dims[a] - 1 at the last).
  double IndexCoordinate(const Vec3& q, int a) const
  {
    const double p[3] = { q.X, q.Y, q.Z };
    return this->Scale[a] * p[a] + this->Offset[a];
  }
  int Dimension(int a) const { return this->Dims[a]; }
  /// Coordinate along axis a (units of `unit`) of the index coordinate u.
  double Coordinate(double u, int a) const { return (u - this->Offset[a]) / this->Scale[a]; }

  /// Interpolated value at q and its exact gradient with respect to q (same units).
  inline double Sample(const Vec3& q, Vec3& grad) const;

  /// Where q falls: the index of the cell's first grid point (linear, and along each axis), the
  /// fractions inside it and the derivative of the index coordinates (0 along a clamped axis);
  /// the offsets of the 8 values.
  struct Location
  {
    int64_t Base;
    double F[3], D[3];
    int64_t Step[3];
    int32_t Index[3];
  };
  inline Location Locate(const Vec3& q) const;

  /// Asks the processor to load the values Sample(l, grad, windows, i) will read from the field
  /// when window i does not hold l's cell. The field is far larger than the caches and the
  /// mesh's vertices sample it at scattered places: locating a block of vertices and prefetching
  /// all their windows before sampling any keeps many reads in flight.
  inline void Prefetch(const Location& l, FieldWindows& windows, int64_t i) const;
  /// Sample(q, grad) at l = Locate(q), from window i, which is first reloaded around l's cell
  /// when it does not hold it.
  inline double Sample(const Location& l, Vec3& grad, FieldWindows& windows, int64_t i) const;

private:
  static inline double Interpolate(const float c[8], const Location& l, Vec3& grad);
  inline void Load(const Location& l, float c[8]) const;
  /// Whether a window at `origin` holds the cell of l, and where a window around it starts.
  static inline bool Holds(const std::array<int32_t, 3>& origin, const Location& l);
  inline std::array<int32_t, 3> WindowOrigin(const Location& l) const;
  inline void LoadWindow(const std::array<int32_t, 3>& origin, float* values) const;

  /// Index along axis a of the first grid point of the cell that Sample interpolates in at index
  /// coordinate u (clamped to the grid; NaN gives 0).
  int LowerIndex(double u, int a) const
  {
    // The last cell holds the last grid point; a single layer gives 0 (handled by step 0).
    const int last = std::max(0, this->Dims[a] - 2);
    return u > 0.0 ? static_cast<int>(std::min(u, static_cast<double>(last))) : 0;
  }

  const float* Values = nullptr;
  int Dims[3] = { 0, 0, 0 };
  int64_t Strides[3] = { 1, 0, 0 };
  double Scale[3] = { 1, 1, 1 };  // index coordinate = Scale * q + Offset
  double Offset[3] = { 0, 0, 0 };
};

/// Image attachment energy of one vertex (-value) and its gradient (-grad of the interpolant).
inline double GradientEnergy(const LabelGradientField& field, const Vec3& q, Vec3& grad)
{
  const double value = field.Sample(q, grad);
  grad *= -1.0;
  return -value;
}

/// A prefetch of the cache line holding *p. GCC 12 drops __builtin_prefetch from the optimiser's
/// loops as dead code; a volatile asm statement stays.
inline void PrefetchLine(const float* p)
{
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  asm volatile("prefetcht0 %0" : : "m"(*p));
#elif defined(__GNUC__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}

inline bool LabelGradientField::Holds(const std::array<int32_t, 3>& origin, const Location& l)
{
  // The cell [i, i + 1] lies in the window [o, o + 3] when o <= i <= o + 2.
  return static_cast<uint32_t>(l.Index[0] - origin[0]) <= 2u &&
    static_cast<uint32_t>(l.Index[1] - origin[1]) <= 2u &&
    static_cast<uint32_t>(l.Index[2] - origin[2]) <= 2u;
}

inline std::array<int32_t, 3> LabelGradientField::WindowOrigin(const Location& l) const
{
  // One voxel of margin on each side of the cell, inside the grid when it is 4 points or more.
  std::array<int32_t, 3> o;
  for (int a = 0; a < 3; ++a)
  {
    o[a] = std::max(0, std::min(l.Index[a] - 1, this->Dims[a] - 4));
  }
  return o;
}

inline void LabelGradientField::Prefetch(const Location& l, FieldWindows& windows, int64_t i) const
{
  const std::array<int32_t, 3>& origin = windows.Origin(i);
  if (Holds(origin, l))
  {
    // The two z layers of the window that the sample reads, one cache line each.
    const float* w = windows.Values(i) + 16 * (l.Index[2] - origin[2]);
    PrefetchLine(w);
    PrefetchLine(w + 16);
    return;
  }
  if (this->Dims[0] < 4 || this->Dims[1] < 4 || this->Dims[2] < 4)
  {
    return; // a grid this thin is small: nothing worth prefetching, and rows would run past it
  }
  const std::array<int32_t, 3> o = this->WindowOrigin(l);
  const float* v = this->Values + o[0] + o[1] * this->Strides[1] + o[2] * this->Strides[2];
  for (int z = 0; z < 4; ++z)
  {
    for (int y = 0; y < 4; ++y)
    {
      // A row of 4 values may straddle two cache lines.
      const float* row = v + y * this->Strides[1] + z * this->Strides[2];
      PrefetchLine(row);
      PrefetchLine(row + 3);
    }
  }
}

inline void LabelGradientField::LoadWindow(const std::array<int32_t, 3>& o, float* values) const
{
  if (this->Dims[0] >= 4 && this->Dims[1] >= 4 && this->Dims[2] >= 4)
  {
    // WindowOrigin keeps the window inside the grid.
    const float* v = this->Values + o[0] + o[1] * this->Strides[1] + o[2] * this->Strides[2];
    for (int z = 0; z < 4; ++z)
    {
      for (int y = 0; y < 4; ++y)
      {
        const float* row = v + y * this->Strides[1] + z * this->Strides[2];
        std::copy(row, row + 4, values + 16 * z + 4 * y);
      }
    }
    return;
  }
  // A grid thinner than 4 points along some axis: the window repeats its last points there;
  // the repeats are read only where the direct sampling also reads that point (a step of 0
  // along an axis of one point).
  for (int z = 0; z < 4; ++z)
  {
    for (int y = 0; y < 4; ++y)
    {
      for (int x = 0; x < 4; ++x)
      {
        const int64_t i = std::min(o[0] + x, this->Dims[0] - 1) +
          std::min(o[1] + y, this->Dims[1] - 1) * this->Strides[1] +
          std::min(o[2] + z, this->Dims[2] - 1) * this->Strides[2];
        values[16 * z + 4 * y + x] = this->Values[i];
      }
    }
  }
}

inline LabelGradientField::Location LabelGradientField::Locate(const Vec3& q) const
{
  const double p[3] = { q.X, q.Y, q.Z };
  Location l;
  l.Base = 0;
  for (int a = 0; a < 3; ++a)
  {
    double u = this->Scale[a] * p[a] + this->Offset[a];
    const double hi = this->Dims[a] - 1;
    l.D[a] = this->Scale[a]; // derivative of the index coordinate
    if (!(u > 0.0)) // also catches NaN
    {
      u = 0.0;
      l.D[a] = 0.0;
    }
    else if (u >= hi)
    {
      u = hi;
      l.D[a] = 0.0;
    }
    const int i = this->LowerIndex(u, a);
    l.Index[a] = i;
    l.F[a] = u - i;
    l.Step[a] = this->Dims[a] > 1 ? this->Strides[a] : 0;
    l.Base += i * this->Strides[a];
  }
  return l;
}

inline void LabelGradientField::Load(const Location& l, float c[8]) const
{
  const float* v = this->Values + l.Base;
  const int64_t* st = l.Step;
  c[0] = v[0];
  c[1] = v[st[0]];
  c[2] = v[st[1]];
  c[3] = v[st[0] + st[1]];
  c[4] = v[st[2]];
  c[5] = v[st[0] + st[2]];
  c[6] = v[st[1] + st[2]];
  c[7] = v[st[0] + st[1] + st[2]];
}

// c = c000, c100, c010, c110, c001, c101, c011, c111 (x fastest).
inline double LabelGradientField::Interpolate(const float c[8], const Location& l, Vec3& grad)
{
  const double c000 = c[0], c100 = c[1], c010 = c[2], c110 = c[3];
  const double c001 = c[4], c101 = c[5], c011 = c[6], c111 = c[7];
  const double fx = l.F[0], fy = l.F[1], fz = l.F[2];
  // Interpolate along x, then y, then z, keeping the partial derivatives.
  const double c00 = c000 + fx * (c100 - c000), c10 = c010 + fx * (c110 - c010);
  const double c01 = c001 + fx * (c101 - c001), c11 = c011 + fx * (c111 - c011);
  const double c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  const double value = c0 + fz * (c1 - c0);
  const double dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
  const double dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
  const double dvdx = dx0 + fz * (dx1 - dx0);
  const double dvdy = (c10 - c00) + fz * ((c11 - c01) - (c10 - c00));
  const double dvdz = c1 - c0;
  grad = Vec3(dvdx * l.D[0], dvdy * l.D[1], dvdz * l.D[2]);
  return value;
}

inline double LabelGradientField::Sample(const Vec3& q, Vec3& grad) const
{
  const Location l = this->Locate(q);
  float c[8];
  this->Load(l, c);
  return Interpolate(c, l, grad);
}

inline double LabelGradientField::Sample(
  const Location& l, Vec3& grad, FieldWindows& windows, int64_t i) const
{
  std::array<int32_t, 3>& origin = windows.Origin(i);
  float* w = windows.Values(i);
  if (!Holds(origin, l))
  {
    origin = this->WindowOrigin(l);
    this->LoadWindow(origin, w);
  }
  // The 8 values of the cell, in Load's order; along an axis of one grid point the window's
  // repeat of that point stands for Load's step of 0.
  const float* v = w + (l.Index[0] - origin[0]) + 4 * (l.Index[1] - origin[1]) +
    16 * (l.Index[2] - origin[2]);
  const float c[8] = { v[0], v[1], v[4], v[5], v[16], v[17], v[20], v[21] };
  return Interpolate(c, l, grad);
}

/// Image attachment energy of one vertex at l = field.Locate(q), through its window i (see
/// FieldWindows).
inline double GradientEnergy(const LabelGradientField& field,
  const LabelGradientField::Location& l, Vec3& grad, FieldWindows& windows, int64_t i)
{
  const double value = field.Sample(l, grad, windows, i);
  grad *= -1.0;
  return -value;
}
} // namespace tissuemesh

#endif
