// SPDX-License-Identifier: BSD-3-Clause
// The optimiser's energy terms, without VTK: every analytic gradient against central finite
// differences (random triangles, small hand-built tissues, a smooth field sampled on a grid),
// and each term alone lowering its own energy on a perturbed tissue.
#include "ChunkGroupSums.h"
#include "CornerMatching.h"
#include "GradientEnergy.h"
#include "LineEnergy.h"
#include "MeshOptimization.h"
#include "PlanarityEnergy.h"
#include "SpatialOrder.h"
#include "TestMeshOptimizationGrid.h"
#include "TissueTopology.h"
#include "TriangleBlock.h"
#include "TriangleQualityEnergy.h"
#include "TriangleSizeEnergy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <cstdio>
#include <numeric>
#include <random>

using namespace tissuemesh;
using tissuemesh::testing::GridTissue;
using tissuemesh::testing::MakeGridTissue;
using tissuemesh::testing::Perturb;

namespace
{
double Uniform(std::mt19937& rng, double lo, double hi)
{
  return lo + (hi - lo) * (rng() / 4294967295.0);
}

Vec3 RandomPoint(std::mt19937& rng, double scale)
{
  return Vec3(Uniform(rng, -scale, scale), Uniform(rng, -scale, scale), Uniform(rng, -scale, scale));
}

// Relative error |a - b| / max(|b|, floor) of two gradients stored as flat arrays.
double RelativeError(const std::vector<double>& a, const std::vector<double>& b, double floor)
{
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i)
  {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num) / std::max(std::sqrt(den), floor);
}

// Central differences of f over every coordinate of x.
std::vector<double> CentralDifferences(
  std::vector<double> x, const std::function<double(const std::vector<double>&)>& f, double h)
{
  std::vector<double> g(x.size());
  for (size_t i = 0; i < x.size(); ++i)
  {
    const double x0 = x[i];
    x[i] = x0 + h;
    const double fp = f(x);
    x[i] = x0 - h;
    const double fm = f(x);
    x[i] = x0;
    g[i] = (fp - fm) / (2 * h);
  }
  return g;
}

// Triangle energy checked at its three vertices.
void CheckTriangleGradient(
  const std::function<double(const Vec3&, const Vec3&, const Vec3&, Vec3&, Vec3&, Vec3&)>& energy,
  uint32_t seed)
{
  std::mt19937 rng(seed);
  int checked = 0;
  while (checked < 200)
  {
    const double scale = std::pow(10.0, Uniform(rng, -1, 1.5)); // 0.1 .. 30 voxels
    const Vec3 a = RandomPoint(rng, scale), b = RandomPoint(rng, scale), c = RandomPoint(rng, scale);
    if (TriangleQuality(a, b, c) < 0.05)
    {
      continue; // nearly degenerate: the energy is steep, FD needs tiny steps
    }
    Vec3 ga, gb, gc;
    energy(a, b, c, ga, gb, gc);
    std::vector<double> x = { a.X, a.Y, a.Z, b.X, b.Y, b.Z, c.X, c.Y, c.Z };
    std::vector<double> g = { ga.X, ga.Y, ga.Z, gb.X, gb.Y, gb.Z, gc.X, gc.Y, gc.Z };
    auto f = [&](const std::vector<double>& p) {
      Vec3 u, v, w;
      return energy(Vec3::From(p.data()), Vec3::From(p.data() + 3), Vec3::From(p.data() + 6), u, v, w);
    };
    const std::vector<double> fd = CentralDifferences(x, f, 1e-6 * scale);
    double gnorm = 0;
    for (double v : g)
    {
      gnorm += v * v;
    }
    EXPECT_LT(RelativeError(g, fd, 1e-12), 1e-5)
      << "triangle " << checked << " scale " << scale << " |g| " << std::sqrt(gnorm);
    ++checked;
  }
}

struct SmallTissue
{
  GridTissue Grid;
  TissueTopology Topology;
};

SmallTissue MakeSmall(int nx, int ny, int nz, int m, double noise, uint32_t seed)
{
  SmallTissue s;
  s.Grid = MakeGridTissue(nx, ny, nz, m, 2.0);
  Perturb(s.Grid.Points, noise, seed);
  std::string error;
  EXPECT_TRUE(s.Topology.Build(s.Grid.NumberOfPoints(), s.Grid.Triangles, s.Grid.Labels, 1, error))
    << error;
  return s;
}

OptimizerSettings Only(double gradient, double planarity, double line, double quality, double size)
{
  OptimizerSettings s;
  s.GradientWeight = gradient;
  s.PlanarityWeight = planarity;
  s.LineWeight = line;
  s.QualityWeight = quality;
  s.SizeWeight = size;
  return s;
}

// A smooth field with maxima on the walls of a grid of cubes of side `period`.
double WallField(double x, double y, double z, double period)
{
  const double k = 2 * M_PI / period;
  return 3.0 + std::cos(k * x) + std::cos(k * y) + std::cos(k * z) + 0.3 * std::sin(0.7 * x + 0.2 * z);
}

struct SampledField
{
  std::vector<float> Values;
  int Dims[3];
  double Origin[3];
  double Spacing[3];
  LabelGradientField Field;
};

// Samples WallField on a grid covering [lo, hi]^3 with an anisotropic spacing; unit = the
// optimiser's length unit (physical length of one coordinate unit).
void Sample(SampledField& s, double lo, double hi, double period, double unit)
{
  const double spacing[3] = { 0.5, 0.4, 0.6 };
  for (int a = 0; a < 3; ++a)
  {
    s.Spacing[a] = spacing[a];
    s.Origin[a] = lo;
    s.Dims[a] = static_cast<int>(std::ceil((hi - lo) / spacing[a])) + 1;
  }
  s.Values.resize(static_cast<size_t>(s.Dims[0]) * s.Dims[1] * s.Dims[2]);
  size_t n = 0;
  for (int k = 0; k < s.Dims[2]; ++k)
    for (int j = 0; j < s.Dims[1]; ++j)
      for (int i = 0; i < s.Dims[0]; ++i)
      {
        s.Values[n++] = static_cast<float>(WallField(
          lo + i * spacing[0], lo + j * spacing[1], lo + k * spacing[2], period));
      }
  ASSERT_TRUE(s.Field.Set(s.Values.data(), s.Dims, s.Origin, s.Spacing, unit));
}
} // namespace

TEST(SpatialOrder, MortonOrderSortsByInterleavedBitsAndKeepsTiesInInputOrder)
{
  // Oracle: each coordinate quantised to 21 bits over the bounding box's largest extent, the
  // bits interleaved one at a time (x lowest), indices stably sorted by that key.
  std::mt19937 random(3);
  std::uniform_real_distribution<double> u(-40.0, 60.0);
  std::vector<double> points;
  for (int i = 0; i < 5000; ++i)
  {
    for (int a = 0; a < 3; ++a)
    {
      points.push_back(a == 2 ? 0.25 * u(random) : u(random));
    }
  }
  for (int i = 0; i < 500; ++i) // exact repeats of earlier points: ties
  {
    const size_t j = 3 * static_cast<size_t>(random() % 5000);
    points.insert(points.end(), { points[j], points[j + 1], points[j + 2] });
  }
  const int64_t n = static_cast<int64_t>(points.size() / 3);
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = hi[a] = points[a];
    for (int64_t i = 0; i < n; ++i)
    {
      lo[a] = std::min(lo[a], points[3 * i + a]);
      hi[a] = std::max(hi[a], points[3 * i + a]);
    }
  }
  const double scale = 2097151.0 / std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] });
  std::vector<uint64_t> key(n, 0);
  for (int64_t i = 0; i < n; ++i)
  {
    for (int a = 0; a < 3; ++a)
    {
      const double q = std::floor((points[3 * i + a] - lo[a]) * scale);
      const uint64_t c = static_cast<uint64_t>(std::min(2097151.0, std::max(0.0, q)));
      for (int bit = 0; bit < 21; ++bit)
      {
        key[i] |= ((c >> bit) & 1u) << (3 * bit + a);
      }
    }
  }
  std::vector<int64_t> expected(n);
  std::iota(expected.begin(), expected.end(), int64_t(0));
  std::stable_sort(expected.begin(), expected.end(),
    [&](int64_t a, int64_t b) { return key[a] < key[b]; });
  EXPECT_EQ(MortonOrder(points.data(), n), expected);
  EXPECT_TRUE(MortonOrder(points.data(), 0).empty());
  EXPECT_EQ(MortonOrder(points.data(), 1), std::vector<int64_t>{ 0 });
}

TEST(EnergyTerms, TriangleQualityGradientMatchesFiniteDifferences)
{
  CheckTriangleGradient(
    [](const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga, Vec3& gb, Vec3& gc) {
      return TriangleQualityEnergy(a, b, c, ga, gb, gc);
    },
    11);
  // The area outputs of the full overload agree with TriangleArea.
  std::mt19937 rng(4);
  for (int i = 0; i < 50; ++i)
  {
    const Vec3 a = RandomPoint(rng, 3), b = RandomPoint(rng, 3), c = RandomPoint(rng, 3);
    Vec3 ga, gb, gc, n, da, db, dc, ea, eb, ec;
    double area;
    TriangleQualityEnergy(a, b, c, ga, gb, gc, area, n, da, db, dc);
    EXPECT_NEAR(area, TriangleArea(a, b, c, ea, eb, ec), 1e-12);
    EXPECT_NEAR(Norm(da - ea) + Norm(db - eb) + Norm(dc - ec), 0.0, 1e-12);
    EXPECT_NEAR(Norm(n), 1.0, 1e-12);
  }
}

TEST(EnergyTerms, TriangleQualityValues)
{
  Vec3 ga, gb, gc;
  // Equilateral: 0, and a minimum (zero gradient).
  const double e = TriangleQualityEnergy(
    Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, std::sqrt(3.0), 0), ga, gb, gc);
  EXPECT_NEAR(e, 0.0, 1e-14);
  EXPECT_NEAR(Norm(ga) + Norm(gb) + Norm(gc), 0.0, 1e-12);
  // Right isosceles: 1 - 2/(3 sqrt 3) (1 + sqrt 2).
  EXPECT_NEAR(TriangleQualityEnergy(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), ga, gb, gc),
    1.0 - 2.0 / (3.0 * std::sqrt(3.0)) * (1.0 + std::sqrt(2.0)), 1e-14);
  // Degenerate: 1, no gradient, no NaN.
  EXPECT_EQ(TriangleQualityEnergy(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), ga, gb, gc), 1.0);
  EXPECT_EQ(Norm(ga), 0.0);
  EXPECT_EQ(TriangleQualityEnergy(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(2, 0, 0), ga, gb, gc), 1.0);
}

// The vectorised block kernel computes the scalar functions' operations in their order: the
// same bits, for random, tiny, huge and degenerate triangles, in every lane.
TEST(EnergyTerms, TriangleBlockGivesTheScalarBits)
{
  std::mt19937 rng(21);
  const double wq3 = 2.0 / 3.0, ws3 = 0.005 / 3.0, meanArea = 0.7;
  const double origin[3] = { 0.3, -1.2, 2.5 };
  const Vec3 o = Vec3::From(origin);
  auto at = [](const Vec3& v, int j) { return j == 0 ? v.X : (j == 1 ? v.Y : v.Z); };
  for (int round = 0; round < 40; ++round)
  {
    TriangleBlock block;
    std::array<std::array<Vec3, 3>, TriangleBlock::Size> tris;
    for (int l = 0; l < TriangleBlock::Size; ++l)
    {
      const double scale = std::pow(10.0, Uniform(rng, -4, 4));
      auto& t = tris[l];
      t = { RandomPoint(rng, scale), RandomPoint(rng, scale), RandomPoint(rng, scale) };
      if (l % 7 == 3)
      {
        t[2] = t[0] + (t[1] - t[0]) * 2.0; // collinear
      }
      if (l % 11 == 5)
      {
        t[1] = t[0]; // two equal corners
      }
      for (int k = 0; k < 3; ++k)
      {
        block.Corner[3 * k][l] = t[k].X;
        block.Corner[3 * k + 1][l] = t[k].Y;
        block.Corner[3 * k + 2][l] = t[k].Z;
      }
    }
    ComputeTriangleBlockAreas(block); // the areas are the kernel's input
    ComputeTriangleBlock(block, wq3, ws3, meanArea, origin);
    for (int l = 0; l < TriangleBlock::Size; ++l)
    {
      const Vec3 &a = tris[l][0], &b = tris[l][1], &c = tris[l][2];
      Vec3 g[3], d[3], n;
      double area;
      const double e = TriangleQualityEnergy(a, b, c, g[0], g[1], g[2], area, n, d[0], d[1], d[2]);
      EXPECT_EQ(block.EnergyQ[l], e);
      EXPECT_EQ(block.Area[l], area);
      EXPECT_EQ(block.Volume[l], Dot(a - o, Cross(b - o, c - o)) / 6.0);
      const double s2 = ws3 * 2.0 * (area - meanArea);
      for (int j = 0; j < 3; ++j)
      {
        EXPECT_EQ(block.Normal[j][l], at(n, j));
        for (int k = 0; k < 3; ++k)
        {
          const Vec3 r = g[k] * wq3 + d[k] * s2;
          EXPECT_EQ(block.Regularity[3 * k + j][l], at(r, j)) << "lane " << l << " corner " << k;
        }
      }
    }
  }
}

// The optimiser samples the field through per-vertex windows of 4 x 4 x 4 values: the same
// bits as sampling the field itself, wherever the walk goes (inside, across window borders, out
// of the image), and on grids thinner than a window (1, 2, 3 points along an axis).
TEST(EnergyTerms, FieldWindowsGiveTheDirectSamples)
{
  const int shapes[][3] = { { 17, 13, 11 }, { 1, 9, 7 }, { 2, 3, 8 }, { 3, 1, 2 }, { 4, 4, 4 } };
  std::mt19937 rng(5);
  for (const auto& dims : shapes)
  {
    std::vector<float> values(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    for (float& v : values)
    {
      v = static_cast<float>(Uniform(rng, 0.0, 4.0));
    }
    const double origin[3] = { -1.0, 0.5, 2.0 }, spacing[3] = { 0.5, 0.7, 0.4 };
    LabelGradientField field;
    ASSERT_TRUE(field.Set(values.data(), dims, origin, spacing, 1.0));
    FieldWindows windows;
    const int walkers = 6;
    windows.Reset(walkers);
    std::vector<Vec3> at(walkers);
    for (int w = 0; w < walkers; ++w)
    {
      at[w] = Vec3(Uniform(rng, -1.5, 8.0), Uniform(rng, 0.0, 8.0), Uniform(rng, 1.5, 6.0));
    }
    int64_t reloads = 0;
    for (int step = 0; step < 300; ++step)
    {
      for (int w = 0; w < walkers; ++w)
      {
        // Steps of up to a voxel, some of them far out of the image and back.
        at[w] += Vec3(Uniform(rng, -0.4, 0.4), Uniform(rng, -0.5, 0.5), Uniform(rng, -0.3, 0.3));
        if (step % 97 == 50)
        {
          at[w] = Vec3(30.0, -20.0, 4.0);
        }
        const LabelGradientField::Location l = field.Locate(at[w]);
        const std::array<int32_t, 3> before = windows.Origin(w);
        field.Prefetch(l, windows, w);
        Vec3 gw, gd;
        const double viaWindow = field.Sample(l, gw, windows, w);
        const double direct = field.Sample(at[w], gd);
        reloads += windows.Origin(w) != before ? 1 : 0;
        ASSERT_EQ(viaWindow, direct) << dims[0] << "x" << dims[1] << "x" << dims[2] << " step " << step;
        ASSERT_EQ(gw.X, gd.X);
        ASSERT_EQ(gw.Y, gd.Y);
        ASSERT_EQ(gw.Z, gd.Z);
      }
    }
    // The walks leave their windows now and then, and stay in them most of the time; a window
    // holding the whole grid is loaded once.
    if (dims[0] > 4 && dims[1] > 4 && dims[2] > 4)
    {
      EXPECT_GT(reloads, walkers);
      EXPECT_LT(reloads, 300 * walkers / 2);
    }
    else if (dims[0] <= 4 && dims[1] <= 4 && dims[2] <= 4)
    {
      EXPECT_EQ(reloads, walkers);
    }
  }
}

TEST(EnergyTerms, TriangleAreaGradientMatchesFiniteDifferences)
{
  CheckTriangleGradient(TriangleArea, 12);
  Vec3 ga, gb, gc;
  EXPECT_DOUBLE_EQ(TriangleArea(Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 0), ga, gb, gc), 6.0);
}

TEST(EnergyTerms, PlaneEnergyIsHuberDistance)
{
  InterfacePlane plane;
  plane.Valid = true;
  plane.Normal = Vec3(0, 0, 1);
  plane.Point = Vec3(5, 5, 2);
  Vec3 g;
  EXPECT_DOUBLE_EQ(PlaneEnergy(Vec3(0, 0, 2.5), plane, g), 0.125);
  EXPECT_DOUBLE_EQ(g.Z, 0.5);
  EXPECT_DOUBLE_EQ(PlaneEnergy(Vec3(0, 0, -1), plane, g), 2.5); // distance 3 -> 3 - 1/2
  EXPECT_DOUBLE_EQ(g.Z, -1.0);
  plane.Valid = false;
  EXPECT_EQ(PlaneEnergy(Vec3(0, 0, -1), plane, g), 0.0);
}

TEST(EnergyTerms, TrilinearFieldGradientMatchesFiniteDifferences)
{
  SampledField s;
  Sample(s, -1.0, 9.0, 6.0, 0.5); // coordinates in units of 0.5
  std::mt19937 rng(3);
  int checked = 0;
  double interpolationError = 0;
  while (checked < 300)
  {
    // A point in coordinate units whose index coordinates stay 1e-3 away from voxel faces, so
    // that the central difference does not straddle two trilinear pieces.
    const Vec3 q(Uniform(rng, 0, 16), Uniform(rng, 0, 16), Uniform(rng, 0, 16));
    bool nearFace = false;
    const double p[3] = { q.X * 0.5, q.Y * 0.5, q.Z * 0.5 };
    for (int a = 0; a < 3; ++a)
    {
      const double u = (p[a] - s.Origin[a]) / s.Spacing[a];
      nearFace = nearFace || std::fabs(u - std::round(u)) < 1e-3;
    }
    if (nearFace)
    {
      continue;
    }
    Vec3 g;
    const double e = GradientEnergy(s.Field, q, g);
    std::vector<double> x = { q.X, q.Y, q.Z };
    auto f = [&](const std::vector<double>& y) {
      Vec3 unused;
      return GradientEnergy(s.Field, Vec3::From(y.data()), unused);
    };
    const std::vector<double> fd = CentralDifferences(x, f, 1e-7);
    EXPECT_LT(RelativeError({ g.X, g.Y, g.Z }, fd, 1e-6), 1e-5) << "at " << q.X << " " << q.Y << " " << q.Z;
    // The interpolant approximates the analytic field.
    interpolationError = std::max(interpolationError, std::fabs(-e - WallField(p[0], p[1], p[2], 6.0)));
    ++checked;
  }
  EXPECT_LT(interpolationError, 0.1);
}

TEST(EnergyTerms, TrilinearFieldClampsOutsideTheImage)
{
  SampledField s;
  Sample(s, 0.0, 4.0, 4.0, 1.0);
  Vec3 gin, gout;
  const double inside = s.Field.Sample(Vec3(4.0, 2.1, 1.3), gin);
  const double outside = s.Field.Sample(Vec3(7.0, 2.1, 1.3), gout);
  EXPECT_FALSE(s.Field.Contains(Vec3(7.0, 2.1, 1.3)));
  EXPECT_TRUE(s.Field.Contains(Vec3(4.0, 2.1, 1.3)));
  // The x spacing is 0.5: 4.2 is 0.4 voxel past the last sample, 4.6 is 1.2 voxels past it.
  EXPECT_FALSE(s.Field.Contains(Vec3(4.2, 2.1, 1.3)));
  EXPECT_TRUE(s.Field.Contains(Vec3(4.2, 2.1, 1.3), 1.0));
  EXPECT_FALSE(s.Field.Contains(Vec3(4.6, 2.1, 1.3), 1.0));
  EXPECT_NEAR(inside, outside, 1e-12);
  EXPECT_EQ(gout.X, 0.0); // no force across the border
  EXPECT_NEAR(gout.Y, gin.Y, 1e-12);
  const double nan = std::nan("");
  EXPECT_TRUE(std::isfinite(s.Field.Sample(Vec3(nan, 1, 1), gout)));
}

// Mesh-level gradients: the optimiser's gather of each term against finite differences of the
// reported energy on a small perturbed tissue (2 x 2 x 1 cells: interfaces, junction lines,
// interior and surface corners).
class MeshGradient : public ::testing::TestWithParam<int>
{
};

TEST_P(MeshGradient, MatchesFiniteDifferencesOfTheEnergy)
{
  const int term = GetParam();
  SmallTissue s = MakeSmall(2, 2, 1, 2, 0.3, 5);
  SampledField field;
  Sample(field, -2.0, 10.0, 4.0, 1.0);
  OptimizerSettings settings = Only(term == 0 ? 0.17 : 0, term == 1 ? 0.47 : 0,
    term == 2 ? 1.3 : 0, term == 3 ? 2.0 : 0, term == 4 ? 0.005 : 0);
  if (term == 5) // everything but planarity (whose planes move with the points)
  {
    settings = Only(0.17, 0, 1.3, 2.0, 0.005);
  }
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
  std::vector<double> grad;
  opt.Evaluate(&grad);

  std::function<double(const std::vector<double>&)> energy;
  if (term == 1)
  {
    // Planes frozen at the evaluation point, as the paper and the optimiser do.
    const std::vector<InterfacePlane> planes = opt.GetPlanes();
    const CSR& vi = opt.GetVertexInterfaces();
    energy = [&, planes](const std::vector<double>& p) {
      double e = 0;
      for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
      {
        for (const int32_t* i = vi.Begin(v); i != vi.End(v); ++i)
        {
          Vec3 g;
          e += PlaneEnergy(Vec3::From(p.data() + 3 * v), planes[*i], g);
        }
      }
      return settings.PlanarityWeight * e;
    };
  }
  else
  {
    energy = [&](const std::vector<double>& p) {
      opt.SetPoints(p);
      return opt.Evaluate(nullptr).Total;
    };
  }
  // The FD step must not cross a voxel face of the field: 1e-7 with points far from faces is
  // not guaranteed here, so the gradient term uses a step that is tiny against the voxel.
  const std::vector<double> fd = CentralDifferences(s.Grid.Points, energy, term == 1 ? 1e-6 : 1e-7);
  double fdNorm = 0;
  for (double v : fd)
  {
    fdNorm += v * v;
  }
  ASSERT_GT(fdNorm, 1e-6) << "the test must exercise a non-zero gradient";
  EXPECT_LT(RelativeError(grad, fd, 1e-9), 1e-5) << "term " << term;
}

INSTANTIATE_TEST_SUITE_P(EachTerm, MeshGradient, ::testing::Values(0, 1, 2, 3, 4, 5));

// The triangles' terms are summed per vertex in chunks of triangles, each chunk on one thread, and
// a vertex whose triangles lie in several chunks gets one partial sum per chunk. On a tissue of
// several such chunks (2 048 triangles each), the gradient at those vertices against finite
// differences of the reported energy.
TEST(EnergyTerms, GradientAtVerticesWhoseTrianglesSpanSeveralChunks)
{
  constexpr int32_t chunk = 2048;
  SmallTissue s = MakeSmall(4, 4, 2, 4, 0.3, 11);
  const TissueTopology& topo = s.Topology;
  ASSERT_GE(topo.NumberOfTriangles, 2 * chunk);
  std::vector<int32_t> spanning;
  for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
  {
    const int32_t* t = topo.VertexTriangles.Begin(v);
    const int32_t n = topo.VertexTriangles.Size(v);
    if (n > 0 && t[0] / chunk != t[n - 1] / chunk)
    {
      spanning.push_back(v);
    }
  }
  ASSERT_GE(spanning.size(), 50u) << "the test must exercise vertices across chunks";
  const OptimizerSettings settings = Only(0, 0, 1.3, 2.0, 0.005);
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, nullptr, settings, error)) << error;
  std::vector<double> grad;
  opt.Evaluate(&grad);
  // Central differences over the coordinates of those vertices alone.
  std::vector<double> x, analytic;
  for (int32_t v : spanning)
  {
    for (int a = 0; a < 3; ++a)
    {
      x.push_back(s.Grid.Points[3 * static_cast<size_t>(v) + a]);
      analytic.push_back(grad[3 * static_cast<size_t>(v) + a]);
    }
  }
  const auto energy = [&](const std::vector<double>& y) {
    std::vector<double> p = s.Grid.Points;
    for (size_t i = 0; i < y.size(); ++i)
    {
      p[3 * static_cast<size_t>(spanning[i / 3]) + i % 3] = y[i];
    }
    opt.SetPoints(p);
    return opt.Evaluate(nullptr).Total;
  };
  const std::vector<double> fd = CentralDifferences(x, energy, 1e-7);
  EXPECT_LT(RelativeError(analytic, fd, 1e-9), 1e-5);
}

TEST(EnergyTerms, LineEnergyOnAJunctionLineIsTheLaplacianPull)
{
  // A straight path 0-1-2 with the middle vertex off the line: gradient = P1 - mean(P0, P2).
  const double points[9] = { 0, 0, 0, 1, 0.5, 0, 2, 0, 0 };
  const int32_t nb[2] = { 0, 2 };
  Vec3 g;
  const double e = LineEnergy(points, 1, nb, nb + 2, g);
  EXPECT_NEAR(g.X, 0.0, 1e-15);
  EXPECT_NEAR(g.Y, 0.5, 1e-15);
  EXPECT_NEAR(e, 0.125 * (1.25 + 1.25), 1e-15);
}

// The fold-over guard computes the areas the next evaluation starts from, and redoes those of the
// triangles whose corners it moved back. On a tissue of several chunks, with steps large enough
// to fold triangles, every evaluation after a step must give the bits of an optimiser that
// computes everything afresh at the same positions.
TEST(EnergyTerms, AnEvaluationAfterTheGuardGivesTheBitsOfAFreshOne)
{
  SmallTissue s = MakeSmall(4, 4, 2, 4, 0.3, 11);
  ASSERT_GE(s.Topology.NumberOfTriangles, 2 * 2048);
  SampledField field;
  Sample(field, -3.0, 27.0, 8.0, 1.0);
  OptimizerSettings settings; // the paper's weights
  settings.MaximumStep = 3.0; // beyond the cells' lattice step of 2: folds
  settings.AdaptiveStep = false;
  MeshOptimizer opt, fresh;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
  ASSERT_TRUE(fresh.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
  int64_t cancelled = 0;
  for (int i = 0; i < 6; ++i)
  {
    cancelled += opt.Step(i);
    const std::vector<double>& p = opt.GetPoints();
    fresh.SetPoints(std::vector<double>(p.begin(), p.end())); // areas computed afresh
    std::vector<double> g, gFresh;
    const EnergyValues e = opt.Evaluate(&g), eFresh = fresh.Evaluate(&gFresh);
    EXPECT_EQ(e.Quality, eFresh.Quality) << "step " << i;
    EXPECT_EQ(e.Size, eFresh.Size) << "step " << i;
    EXPECT_EQ(e.Total, eFresh.Total) << "step " << i;
    EXPECT_TRUE(g == gFresh) << "step " << i;
  }
  EXPECT_GT(cancelled, 0) << "the guard must have moved vertices back";
  std::printf("%lld moves cancelled in 6 steps\n", static_cast<long long>(cancelled));
}

// Per-chunk sums of items into groups, added per group in chunk order: the same values as sums
// taken item by item (to round-off), the same bits whichever order the chunks are filled in (as
// the threads of a parallel pass fill them), and each group's item count.
TEST(ChunkGroupSums, GiveTheGroupSumsWhateverTheOrderOfTheChunks)
{
  constexpr int64_t items = 10000, chunk = 256;
  constexpr int32_t groups = 300;
  std::mt19937 rng(5);
  std::vector<int32_t> group(items);
  std::vector<double> value(2 * items);
  for (int64_t i = 0; i < items; ++i)
  {
    // Runs of one group, as the triangles of one wall come in runs, and scattered repeats.
    group[i] = static_cast<int32_t>(i % 7 == 0 ? rng() % groups : (i / 40) % groups);
    value[2 * i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    value[2 * i + 1] = std::uniform_real_distribution<double>(0.0, 1e6)(rng);
  }
  ChunkGroupSums<2> forward, backward;
  forward.Build(items, chunk, groups, [&](int64_t i) { return group[i]; });
  backward.Build(items, chunk, groups, [&](int64_t i) { return group[i]; });
  const int64_t chunks = (items + chunk - 1) / chunk;
  auto fill = [&](ChunkGroupSums<2>& sums, int64_t c) {
    sums.ClearChunk(c);
    for (int64_t i = c * chunk; i < std::min(items, (c + 1) * chunk); ++i)
    {
      double* v = sums.ItemValues(i);
      v[0] += value[2 * i];
      v[1] += value[2 * i + 1];
    }
  };
  for (int64_t c = 0; c < chunks; ++c)
  {
    fill(forward, c);
    fill(backward, chunks - 1 - c);
  }
  std::vector<double> direct(2 * groups, 0.0);
  std::vector<int32_t> count(groups, 0);
  for (int64_t i = 0; i < items; ++i)
  {
    direct[2 * group[i]] += value[2 * i];
    direct[2 * group[i] + 1] += value[2 * i + 1];
    ++count[group[i]];
  }
  ASSERT_EQ(forward.NumberOfGroups(), groups);
  EXPECT_GT(forward.NumberOfSlots(), groups); // groups that span chunks have several slots
  EXPECT_LT(forward.NumberOfSlots(), items / 5);
  for (int32_t g = 0; g < groups; ++g)
  {
    double a[2], b[2];
    forward.SumGroup(g, a);
    backward.SumGroup(g, b);
    EXPECT_EQ(a[0], b[0]) << "group " << g;
    EXPECT_EQ(a[1], b[1]) << "group " << g;
    EXPECT_NEAR(a[0], direct[2 * g], 1e-12 * count[g]) << "group " << g;
    EXPECT_NEAR(a[1], direct[2 * g + 1], 1e-15 * std::fabs(direct[2 * g + 1]) * count[g])
      << "group " << g;
    EXPECT_EQ(forward.GroupSize(g), count[g]) << "group " << g;
  }
}

// The planes and the cells' volumes come from per-chunk sums, taken by the triangle pass, or for
// the first evaluation from the triangles the set-up stored: both must give the same bits, and
// volumes that match CellVolumes.
TEST(EnergyTerms, TheFirstEvaluationGivesTheBitsOfALaterOne)
{
  SmallTissue s = MakeSmall(4, 4, 2, 4, 0.3, 11);
  ASSERT_GE(s.Topology.NumberOfTriangles, 2 * 2048);
  SampledField field;
  Sample(field, -3.0, 27.0, 8.0, 1.0);
  std::vector<double> targets = CellVolumes(s.Topology, s.Grid.Points.data());
  for (double& v : targets)
  {
    v *= 1.25; // every cell 20 % smaller than its target: relative error 0.2
  }
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, OptimizerSettings(), error))
    << error;
  ASSERT_GT(opt.SetCellVolumeTargets(targets), 0);
  std::vector<double> g1, g2;
  const EnergyValues e1 = opt.Evaluate(&g1); // from the set-up's triangles
  const std::vector<InterfacePlane> planes1 = opt.GetPlanes();
  opt.SetPoints(s.Grid.Points); // the same positions, computed afresh
  const EnergyValues e2 = opt.Evaluate(&g2);
  EXPECT_NEAR(e1.VolumeError, 0.2, 1e-12);
  EXPECT_EQ(e1.VolumeError, e2.VolumeError);
  EXPECT_EQ(e1.Planarity, e2.Planarity);
  EXPECT_EQ(e1.Total, e2.Total);
  EXPECT_TRUE(g1 == g2);
  ASSERT_EQ(planes1.size(), opt.GetPlanes().size());
  for (size_t i = 0; i < planes1.size(); ++i)
  {
    const InterfacePlane& a = planes1[i];
    const InterfacePlane& b = opt.GetPlanes()[i];
    EXPECT_TRUE(a.Valid == b.Valid && a.Normal.X == b.Normal.X && a.Normal.Y == b.Normal.Y &&
      a.Normal.Z == b.Normal.Z && a.Point.X == b.Point.X && a.Point.Y == b.Point.Y &&
      a.Point.Z == b.Point.Z)
      << "plane " << i;
  }
}

// Each term alone, at its paper weight, lowers its own energy on a perturbed tissue.
class TermAlone : public ::testing::TestWithParam<int>
{
};

TEST_P(TermAlone, LowersItsOwnEnergy)
{
  const int term = GetParam();
  SmallTissue s = MakeSmall(3, 3, 2, 3, 0.6, 9); // lattice step 2: cells of 6 units
  SampledField field;
  Sample(field, -3.0, 21.0, 6.0, 1.0); // field maxima on the walls x, y, z = 0, 6, 12, ...
  OptimizerSettings settings = Only(term == 0 ? 0.17 : 0, term == 1 ? 0.47 : 0,
    term == 2 ? 1.3 : 0, term == 3 ? 2.0 : 0, term == 4 ? 0.005 : 0);
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
  std::vector<EnergyValues> history;
  std::vector<int64_t> rejected;
  ASSERT_TRUE(opt.Run(history, rejected));
  ASSERT_EQ(history.size(), 21u);
  auto pick = [term](const EnergyValues& e) {
    const double v[5] = { e.Gradient, e.Planarity, e.Line, e.Quality, e.Size };
    return v[term];
  };
  const double first = pick(history.front()), last = pick(history.back());
  EXPECT_LT(last, first - 1e-3 * std::fabs(first)) << "term " << term;
  // The total is that term times its weight.
  EXPECT_NEAR(history.back().Total,
    last * (term == 0 ? 0.17 : term == 1 ? 0.47 : term == 2 ? 1.3 : term == 3 ? 2.0 : 0.005),
    1e-9 * std::fabs(history.back().Total) + 1e-12);
  const TriangleDefects d = opt.CountDefects();
  EXPECT_EQ(d.Inverted, 0);
  EXPECT_EQ(d.Degenerate, 0);
  std::printf("term %d alone: %.6g -> %.6g, %lld moves cancelled\n", term, first, last,
    static_cast<long long>(std::accumulate(rejected.begin(), rejected.end(), int64_t(0))));
}

INSTANTIATE_TEST_SUITE_P(EachTerm, TermAlone, ::testing::Values(0, 1, 2, 3, 4));

// AdaptiveStep: no vertex ever moves by more than MaximumStep, and the full energy ends lower
// than with the paper's fixed bound, under which the vertices swing across their minimum.
TEST(EnergyTerms, AdaptiveStepEndsLowerWithinTheSameBound)
{
  SmallTissue s = MakeSmall(3, 3, 2, 3, 0.6, 9);
  SampledField field;
  Sample(field, -3.0, 21.0, 6.0, 1.0);
  double finals[2];
  for (int adaptive = 0; adaptive < 2; ++adaptive)
  {
    OptimizerSettings settings; // the paper's weights
    settings.AdaptiveStep = adaptive != 0;
    settings.MaximumStep = 0.25;
    MeshOptimizer opt;
    std::string error;
    ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
    double longest = 0;
    for (int i = 0; i < settings.Iterations; ++i)
    {
      const std::vector<double> before = opt.GetPoints();
      opt.Step(i);
      const std::vector<double>& after = opt.GetPoints();
      for (size_t v = 0; v < before.size(); v += 3)
      {
        longest = std::max(longest, std::hypot(after[v] - before[v], after[v + 1] - before[v + 1],
                                      after[v + 2] - before[v + 2]));
      }
    }
    finals[adaptive] = opt.Evaluate(nullptr).Total;
    EXPECT_LE(longest, settings.MaximumStep * (1 + 1e-12)) << "adaptive " << adaptive;
    const TriangleDefects d = opt.CountDefects();
    EXPECT_EQ(d.Inverted, 0);
    EXPECT_EQ(d.Degenerate, 0);
  }
  std::printf("total energy after 20 steps: fixed bound %.6g, adaptive %.6g\n", finals[0], finals[1]);
  EXPECT_LT(finals[1], finals[0]);
}

// The outer surface of a cell is split where it folds: on a grid of cubes each outer face of a
// cell is a patch with its own plane, so the unperturbed grid has no planarity energy (one plane
// through a corner cell's three outer faces would cut them all).
TEST(EnergyTerms, OuterSurfacesAreSplitAtCreases)
{
  SmallTissue s = MakeSmall(2, 2, 1, 3, 0.0, 1);
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, nullptr, Only(0, 0.47, 0, 0, 0), error)) << error;
  const EnergyValues e = opt.Evaluate(nullptr);
  EXPECT_NEAR(e.Planarity, 0.0, 1e-12);
  int outer = 0, walls = 0;
  for (size_t i = 0; i < opt.GetPlanes().size(); ++i)
  {
    const auto& cells = s.Topology.Interfaces[opt.GetPlaneInterface()[i]];
    const bool exterior = cells[0] == s.Topology.Exterior || cells[1] == s.Topology.Exterior;
    (exterior ? outer : walls) += 1;
    const Vec3 n = opt.GetPlanes()[i].Normal;
    EXPECT_NEAR(std::max({ std::fabs(n.X), std::fabs(n.Y), std::fabs(n.Z) }), 1.0, 1e-12) << "plane " << i;
  }
  // 4 cells, each with a top, a bottom and two side faces outside; 4 walls between them.
  EXPECT_EQ(outer, 16);
  EXPECT_EQ(walls, 4);
}

TEST(EnergyTerms, CornerMatchingTakesTheNearestVertexOfATuple)
{
  // In a grid of cubes 4 cells meet along whole lines: all the vertices of such a line share one
  // label tuple. The image corner of that tuple is matched to the nearest of them only.
  SmallTissue s = MakeSmall(2, 2, 1, 3, 0.0, 1);
  std::vector<int32_t> withTuple;
  std::array<int64_t, 4> tuple{};
  for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
  {
    if (s.Topology.VertexCells.Size(v) == 4 && !s.Topology.TouchesExterior(v))
    {
      withTuple.push_back(v);
      int k = 0;
      for (const int32_t* c = s.Topology.VertexCells.Begin(v); c != s.Topology.VertexCells.End(v); ++c)
      {
        tuple[k++] = s.Topology.Labels[*c];
      }
    }
  }
  ASSERT_GE(withTuple.size(), 2u); // the inner vertical line of the 2 x 2 x 1 grid
  const int32_t chosen = withTuple[1];
  const double* p = s.Grid.Points.data() + 3 * chosen;
  std::vector<std::array<int64_t, 4>> labels = { { tuple[3], tuple[1], tuple[0], tuple[2] },
    { 1, 1, 2, 3 } }; // the second has a repeated label: ignored
  std::vector<double> positions = { p[0] + 0.1, p[1] - 0.2, p[2] + 0.3, 0, 0, 0 };
  std::vector<CornerMatch> m = MatchCorners(s.Topology, s.Grid.Points.data(), labels, positions, 1);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].Vertex, chosen);
  EXPECT_DOUBLE_EQ(m[0].Target[1], p[1] - 0.2);

  // Two image corners with the same tuple are averaged, and label 0 reads as the exterior label
  // (here the exterior label passed is one of the tuple's cells, written 0 in the image tuple).
  std::array<int64_t, 4> withZero = tuple;
  withZero[0] = 0;
  labels = { withZero, tuple };
  positions = { p[0] - 1, p[1], p[2], p[0] + 1, p[1], p[2] + 0.5 };
  m = MatchCorners(s.Topology, s.Grid.Points.data(), labels, positions, tuple[0]);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].Vertex, chosen);
  EXPECT_DOUBLE_EQ(m[0].Target[0], p[0]);
  EXPECT_DOUBLE_EQ(m[0].Target[2], p[2] + 0.25);
}

TEST(EnergyTerms, MatchedCornersTravelLinearlyToTheirTargets)
{
  SmallTissue s = MakeSmall(2, 2, 1, 3, 0.2, 2);
  OptimizerSettings settings = Only(0, 0, 0, 0, 0); // no force: only the corner travel
  settings.Iterations = 4;
  MeshOptimizer opt;
  std::string error;
  ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, nullptr, settings, error)) << error;
  CornerMatch m;
  m.Vertex = 5;
  const double* p0 = s.Grid.Points.data() + 15;
  m.Target[0] = p0[0] + 0.4;
  m.Target[1] = p0[1] - 0.8;
  m.Target[2] = p0[2];
  opt.SetCornerTargets({ m });
  for (int i = 0; i < 4; ++i)
  {
    opt.Step(i);
    const double* p = opt.GetPoints().data() + 15;
    EXPECT_NEAR(p[0], p0[0] + 0.1 * (i + 1), 1e-12);
    EXPECT_NEAR(p[1], p0[1] - 0.2 * (i + 1), 1e-12);
  }
  EXPECT_EQ(opt.GetPoints()[16], m.Target[1]);
  // Every other vertex stayed.
  for (size_t i = 0; i < s.Grid.Points.size(); ++i)
  {
    if (i / 3 != 5)
    {
      ASSERT_EQ(opt.GetPoints()[i], s.Grid.Points[i]);
    }
  }
}

// KeepImageBorder: exterior vertices on a face of the gradient image's box (here the three low
// faces, the image starting at 0 where the tissue does) slide within that face and keep their
// coordinate along its normal exactly, under all the terms; without it, they leave the face.
TEST(EnergyTerms, VerticesOnTheImageBoxStayOnIt)
{
  SmallTissue s = MakeSmall(2, 2, 1, 2, 0.2, 7); // lattice step 2: cells of 4 units, 0..8
  SampledField field;
  Sample(field, 0.0, 9.0, 4.0, 1.0); // low box faces at 0; high faces beyond the tissue
  for (bool keep : { true, false })
  {
    OptimizerSettings settings; // the paper's weights
    settings.KeepImageBorder = keep;
    MeshOptimizer opt;
    std::string error;
    ASSERT_TRUE(opt.Setup(s.Topology, s.Grid.Points, &field.Field, settings, error)) << error;
    // The volume correction must keep to the faces too: every cell gets a target 3 % above its
    // volume, so it has something to move.
    std::vector<double> targets = CellVolumes(s.Topology, s.Grid.Points.data());
    for (double& t : targets)
    {
      t *= 1.03;
    }
    EXPECT_EQ(opt.SetCellVolumeTargets(targets), static_cast<int64_t>(targets.size()) - 1);
    // Expected border axes: the lattice coordinate 0 (perturbed by at most 0.2 < 0.6 voxel).
    int64_t onFace = 0, moved = 0, movedInFace = 0;
    for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
    {
      uint8_t expected = 0;
      for (int a = 0; a < 3; ++a)
      {
        expected |= static_cast<uint8_t>((s.Grid.Points[3 * v + a] < 1.0 ? 1u : 0u) << a);
      }
      onFace += expected != 0;
      EXPECT_EQ(opt.GetBorderAxes()[v] & 7u, keep ? expected : 0) << "vertex " << v;
      // Every vertex of this tissue touches the exterior except the inner ones.
      EXPECT_EQ((opt.GetBorderAxes()[v] & MeshOptimizer::ClampToBox) != 0,
        keep && s.Topology.TouchesExterior(v)) << "vertex " << v;
    }
    ASSERT_GT(onFace, 20);
    // A vertex on a box face lies on the box's closure: it feels no plane of a cell's outer
    // surface (that plane would drag it along the face), only the planes of its walls.
    int64_t facePlanes = 0, otherExteriorPlanes = 0;
    const CSR& vi = opt.GetVertexInterfaces();
    for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
    {
      for (const int32_t* i = vi.Begin(v); i != vi.End(v); ++i)
      {
        const auto& cells = s.Topology.Interfaces[opt.GetPlaneInterface()[*i]];
        const bool exterior = cells[0] == s.Topology.Exterior || cells[1] == s.Topology.Exterior;
        const bool face = s.Topology.TouchesExterior(v) &&
          (s.Grid.Points[3 * v] < 1.0 || s.Grid.Points[3 * v + 1] < 1.0 || s.Grid.Points[3 * v + 2] < 1.0);
        (face ? facePlanes : otherExteriorPlanes) += exterior;
      }
    }
    EXPECT_EQ(facePlanes == 0, keep);
    EXPECT_GT(otherExteriorPlanes, 0);
    // Edges within a box face trace cut walls: not junction lines when the border is kept.
    int64_t boxJunctions = 0;
    const CSR& jn = opt.GetJunctionNeighbors();
    for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
    {
      for (const int32_t* u = jn.Begin(v); u != jn.End(v); ++u)
      {
        for (int a = 0; a < 3; ++a)
        {
          boxJunctions += s.Grid.Points[3 * v + a] < 1.0 && s.Grid.Points[3 * *u + a] < 1.0;
        }
      }
    }
    if (keep)
    {
      EXPECT_EQ(boxJunctions, 0);
    }
    else
    {
      EXPECT_GT(boxJunctions, 0);
    }
    std::vector<EnergyValues> history;
    std::vector<int64_t> rejected;
    ASSERT_TRUE(opt.Run(history, rejected));
    const std::vector<double>& out = opt.GetPoints();
    for (int32_t v = 0; v < s.Topology.NumberOfPoints; ++v)
    {
      for (int a = 0; a < 3; ++a)
      {
        if (keep && s.Topology.TouchesExterior(v))
        {
          // Never beyond the box of the image's voxels (half a voxel before the first point).
          EXPECT_GE(out[3 * v + a], std::min(s.Grid.Points[3 * v + a],
            field.Field.Coordinate(-0.5, a))) << "vertex " << v;
        }
        if (s.Grid.Points[3 * v + a] < 1.0)
        {
          moved += out[3 * v + a] != s.Grid.Points[3 * v + a];
        }
        else if (s.Grid.Points[3 * v + (a + 1) % 3] < 1.0)
        {
          movedInFace += out[3 * v + a] != s.Grid.Points[3 * v + a];
        }
      }
    }
    if (keep)
    {
      EXPECT_EQ(moved, 0) << "a border vertex left its box face";
      EXPECT_GT(movedInFace, 0) << "border vertices must still slide within their face";
    }
    else
    {
      EXPECT_GT(moved, 0) << "the test must be able to fail";
    }
    const TriangleDefects d = opt.CountDefects();
    EXPECT_EQ(d.Inverted, 0);
    EXPECT_EQ(d.Degenerate, 0);
  }
}
