// SPDX-License-Identifier: BSD-3-Clause
// A minimal 3-vector for the optimiser's hot loops: plain doubles, everything inline, so that the
// per-vertex and per-triangle kernels compile to straight-line code.
#ifndef Vec3_h
#define Vec3_h

#include <cmath>

namespace tissuemesh
{
struct Vec3
{
  double X = 0, Y = 0, Z = 0;

  Vec3() = default;
  Vec3(double x, double y, double z)
    : X(x)
    , Y(y)
    , Z(z)
  {
  }
  static Vec3 From(const double* p) { return Vec3(p[0], p[1], p[2]); }
  void To(double* p) const
  {
    p[0] = this->X;
    p[1] = this->Y;
    p[2] = this->Z;
  }
  Vec3 operator+(const Vec3& o) const { return Vec3(X + o.X, Y + o.Y, Z + o.Z); }
  Vec3 operator-(const Vec3& o) const { return Vec3(X - o.X, Y - o.Y, Z - o.Z); }
  Vec3 operator*(double s) const { return Vec3(X * s, Y * s, Z * s); }
  Vec3& operator+=(const Vec3& o)
  {
    X += o.X;
    Y += o.Y;
    Z += o.Z;
    return *this;
  }
  Vec3& operator-=(const Vec3& o)
  {
    X -= o.X;
    Y -= o.Y;
    Z -= o.Z;
    return *this;
  }
  Vec3& operator*=(double s)
  {
    X *= s;
    Y *= s;
    Z *= s;
    return *this;
  }
};

inline double Dot(const Vec3& a, const Vec3& b)
{
  return a.X * b.X + a.Y * b.Y + a.Z * b.Z;
}
inline Vec3 Cross(const Vec3& a, const Vec3& b)
{
  return Vec3(a.Y * b.Z - a.Z * b.Y, a.Z * b.X - a.X * b.Z, a.X * b.Y - a.Y * b.X);
}
inline double Norm(const Vec3& a)
{
  return std::sqrt(Dot(a, a));
}
} // namespace tissuemesh

#endif
