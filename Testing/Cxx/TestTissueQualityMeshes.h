// SPDX-License-Identifier: BSD-3-Clause
// Hand-built tissue meshes with known answers, for the quality tests: a surface per cell given
// as outward triangles, prisms over polygons that share vertices, and the voxel-face mesh of a
// label image (every face between two voxels of different labels, two triangles each), whose
// cell volumes are exactly the voxel volumes.
#ifndef TestTissueQualityMeshes_h
#define TestTissueQualityMeshes_h

#include "TissueTopology.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <gtest/gtest.h>

namespace tissuemesh
{
namespace testing
{

struct TestMesh
{
  std::vector<std::array<double, 3>> Points;
  std::vector<std::array<int64_t, 3>> Triangles;
  std::vector<std::array<int64_t, 2>> Labels; // normal points from Labels[0] to Labels[1]

  int64_t AddPoint(double x, double y, double z)
  {
    this->Points.push_back({ { x, y, z } });
    return static_cast<int64_t>(this->Points.size()) - 1;
  }
  void AddTriangle(int64_t a, int64_t b, int64_t c, int64_t from, int64_t to)
  {
    this->Triangles.push_back({ { a, b, c } });
    this->Labels.push_back({ { from, to } });
  }
  std::vector<double> Flat() const
  {
    std::vector<double> xyz;
    for (const auto& p : this->Points)
    {
      xyz.insert(xyz.end(), p.begin(), p.end());
    }
    return xyz;
  }
};

/// The vtkPolyData of a test mesh, with CellLabels (int64 x2), CellCount (uint8) and the field
/// array Labels, as the data contract says.
constexpr double Pi = 3.14159265358979323846;

/// The topology of a test mesh; a mesh that does not build one fails the current test.
inline TissueTopology Topology(const TestMesh& m, int64_t exterior = 1)
{
  TissueTopology t;
  std::string error;
  EXPECT_TRUE(t.Build(static_cast<int64_t>(m.Points.size()), m.Triangles, m.Labels, exterior, error))
    << error;
  return t;
}

inline vtkSmartPointer<vtkPolyData> ToPolyData(const TestMesh& m, int64_t exterior = 1)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& p : m.Points)
  {
    points->InsertNextPoint(p.data());
  }
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("CellLabels");
  labels->SetNumberOfComponents(2);
  std::vector<std::set<int64_t>> around(m.Points.size());
  std::set<int64_t> all;
  for (size_t t = 0; t < m.Triangles.size(); ++t)
  {
    const vtkIdType ids[3] = { m.Triangles[t][0], m.Triangles[t][1], m.Triangles[t][2] };
    polys->InsertNextCell(3, ids);
    const vtkTypeInt64 l[2] = { m.Labels[t][0], m.Labels[t][1] };
    labels->InsertNextTypedTuple(l);
    for (vtkIdType v : ids)
    {
      around[v].insert(l[0]);
      around[v].insert(l[1]);
    }
    all.insert(l[0]);
    all.insert(l[1]);
  }
  vtkNew<vtkUnsignedCharArray> count;
  count->SetName("CellCount");
  for (const auto& s : around)
  {
    count->InsertNextValue(static_cast<unsigned char>(std::min<size_t>(s.size(), 255)));
  }
  vtkNew<vtkTypeInt64Array> field;
  field->SetName("Labels");
  for (int64_t l : all)
  {
    if (l != exterior)
    {
      field->InsertNextValue(l);
    }
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetPolys(polys);
  pd->GetCellData()->AddArray(labels);
  pd->GetPointData()->AddArray(count);
  pd->GetFieldData()->AddArray(field);
  return pd;
}

/// A cube [0, s]^3 as cell `label` in the exterior, each face split into 4 triangles from its
/// centre (congruent right isosceles triangles).
inline TestMesh CubeCell(double s, int64_t label = 2, int64_t exterior = 1)
{
  TestMesh m;
  int64_t corner[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        corner[i][j][k] = m.AddPoint(i * s, j * s, k * s);
  // Each face as 4 corners in counter-clockwise order seen from outside.
  const int64_t faces[6][4] = {
    { corner[0][0][0], corner[0][1][0], corner[1][1][0], corner[1][0][0] }, // z = 0
    { corner[0][0][1], corner[1][0][1], corner[1][1][1], corner[0][1][1] }, // z = s
    { corner[0][0][0], corner[1][0][0], corner[1][0][1], corner[0][0][1] }, // y = 0
    { corner[0][1][0], corner[0][1][1], corner[1][1][1], corner[1][1][0] }, // y = s
    { corner[0][0][0], corner[0][0][1], corner[0][1][1], corner[0][1][0] }, // x = 0
    { corner[1][0][0], corner[1][1][0], corner[1][1][1], corner[1][0][1] }, // x = s
  };
  for (const auto& f : faces)
  {
    double c[3] = { 0, 0, 0 };
    for (int64_t v : f)
      for (int i = 0; i < 3; ++i)
        c[i] += m.Points[v][i] / 4.0;
    const int64_t centre = m.AddPoint(c[0], c[1], c[2]);
    for (int e = 0; e < 4; ++e)
    {
      m.AddTriangle(centre, f[e], f[(e + 1) % 4], label, exterior);
    }
  }
  return m;
}

/// A regular octahedron of edge a: 8 equilateral triangles.
inline TestMesh OctahedronCell(double a, int64_t label = 2, int64_t exterior = 1)
{
  TestMesh m;
  const double r = a / std::sqrt(2.0);
  const int64_t px = m.AddPoint(r, 0, 0), nx = m.AddPoint(-r, 0, 0), py = m.AddPoint(0, r, 0),
                ny = m.AddPoint(0, -r, 0), pz = m.AddPoint(0, 0, r), nz = m.AddPoint(0, 0, -r);
  const int64_t faces[8][3] = { { px, py, pz }, { py, nx, pz }, { nx, ny, pz }, { ny, px, pz },
    { py, px, nz }, { nx, py, nz }, { ny, nx, nz }, { px, ny, nz } };
  for (const auto& f : faces)
  {
    m.AddTriangle(f[0], f[1], f[2], label, exterior);
  }
  return m;
}

/// Prisms z in [0, h] over polygons of the xy plane that share vertices: `xy` holds the 2-D
/// vertices, `polygons[c]` the counter-clockwise vertex ids of cell labels[c]. Side faces
/// between two cells are emitted once; faces on no other cell face the exterior.
inline TestMesh PrismTissue(const std::vector<std::array<double, 2>>& xy,
  const std::vector<std::vector<int>>& polygons, const std::vector<int64_t>& labels, double h,
  int64_t exterior = 1)
{
  TestMesh m;
  const int n = static_cast<int>(xy.size());
  for (const auto& p : xy)
    m.AddPoint(p[0], p[1], 0.0);
  for (const auto& p : xy)
    m.AddPoint(p[0], p[1], h);
  // Directed side edges -> cell.
  std::map<std::pair<int, int>, int64_t> sides;
  for (size_t c = 0; c < polygons.size(); ++c)
  {
    const auto& poly = polygons[c];
    for (size_t i = 1; i + 1 < poly.size(); ++i)
    {
      m.AddTriangle(n + poly[0], n + poly[i], n + poly[i + 1], labels[c], exterior); // top
      m.AddTriangle(poly[0], poly[i + 1], poly[i], labels[c], exterior);             // bottom
    }
    for (size_t i = 0; i < poly.size(); ++i)
    {
      sides[{ poly[i], poly[(i + 1) % poly.size()] }] = labels[c];
    }
  }
  for (const auto& s : sides)
  {
    const int p = s.first.first, q = s.first.second;
    auto reverse = sides.find({ q, p });
    if (reverse != sides.end() && reverse->second != s.second && p > q)
    {
      continue; // emitted from the other side
    }
    const int64_t other = reverse == sides.end() ? exterior : reverse->second;
    // Outward from cell s.second (edge p -> q counter-clockwise), towards `other`.
    m.AddTriangle(p, q, n + q, s.second, other);
    m.AddTriangle(p, n + q, n + p, s.second, other);
  }
  return m;
}

/// The voxel-face mesh of a label image: between two face-adjacent voxels of different labels
/// (outside the image is exterior), two triangles on the shared voxel face, at the voxel
/// boundaries (centre +- spacing / 2). Labels 0 and `exterior` are both the exterior.
inline TestMesh VoxelFaceMesh(vtkImageData* image, int64_t exterior = 1)
{
  TestMesh m;
  int dims[3];
  image->GetDimensions(dims);
  double origin[3], spacing[3];
  image->GetOrigin(origin);
  image->GetSpacing(spacing);
  int extent[6];
  image->GetExtent(extent);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  auto label = [&](int i, int j, int k) -> int64_t {
    if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2])
      return exterior;
    const int64_t l =
      static_cast<int64_t>(scalars->GetComponent(i + dims[0] * (j + static_cast<int64_t>(dims[1]) * k), 0));
    return l == 0 ? exterior : l;
  };
  std::unordered_map<int64_t, int64_t> vertex; // grid corner id -> point id
  const int64_t cx = dims[0] + 1, cy = dims[1] + 1;
  auto corner = [&](int i, int j, int k) {
    const int64_t key = i + cx * (j + cy * static_cast<int64_t>(k));
    auto it = vertex.find(key);
    if (it != vertex.end())
      return it->second;
    const int64_t id = m.AddPoint(origin[0] + (extent[0] + i - 0.5) * spacing[0],
      origin[1] + (extent[2] + j - 0.5) * spacing[1], origin[2] + (extent[4] + k - 0.5) * spacing[2]);
    vertex[key] = id;
    return id;
  };
  for (int axis = 0; axis < 3; ++axis)
  {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    int idx[3];
    for (idx[2] = -1; idx[2] < dims[2]; ++idx[2])
      for (idx[1] = -1; idx[1] < dims[1]; ++idx[1])
        for (idx[0] = -1; idx[0] < dims[0]; ++idx[0])
        {
          // The face between voxel idx and idx + e_axis; skip rows outside on the other axes.
          if (idx[u] < 0 || idx[v] < 0)
            continue;
          int nb[3] = { idx[0], idx[1], idx[2] };
          nb[axis] += 1;
          const int64_t a = label(idx[0], idx[1], idx[2]);
          const int64_t b = label(nb[0], nb[1], nb[2]);
          if (a == b)
            continue;
          // Face corners at axis coordinate idx[axis] + 1, spanning u and v.
          int c0[3] = { idx[0], idx[1], idx[2] };
          c0[axis] += 1;
          int c1[3] = { c0[0], c0[1], c0[2] };
          c1[u] += 1;
          int c2[3] = { c1[0], c1[1], c1[2] };
          c2[v] += 1;
          int c3[3] = { c0[0], c0[1], c0[2] };
          c3[v] += 1;
          const int64_t p0 = corner(c0[0], c0[1], c0[2]), p1 = corner(c1[0], c1[1], c1[2]),
                        p2 = corner(c2[0], c2[1], c2[2]), p3 = corner(c3[0], c3[1], c3[2]);
          // (e_u x e_v) = e_axis: p0 p1 p2 winds with its normal along +axis, from a to b.
          m.AddTriangle(p0, p1, p2, a, b);
          m.AddTriangle(p0, p2, p3, a, b);
        }
  }
  return m;
}

/// Image cell corners as LabelGradientFilter's port 1 gives them (a reference for tests): the
/// centre of each 2 x 2 x 2 voxel window holding exactly 4 distinct labels (0 read as exterior),
/// averaged over the windows of the same sorted tuple; point array CornerLabels (int64 x4).
inline vtkSmartPointer<vtkPolyData> ImageCorners(vtkImageData* image, int64_t exterior = 1)
{
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  std::vector<int64_t> l(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
  for (size_t i = 0; i < l.size(); ++i)
  {
    l[i] = static_cast<int64_t>(scalars->GetComponent(static_cast<vtkIdType>(i), 0));
    l[i] = l[i] == 0 ? exterior : l[i];
  }
  std::map<std::array<int64_t, 4>, std::array<double, 4>> sums; // x, y, z, count
  for (int k = 0; k + 1 < dims[2]; ++k)
    for (int j = 0; j + 1 < dims[1]; ++j)
      for (int i = 0; i + 1 < dims[0]; ++i)
      {
        int64_t w[8];
        int n = 0;
        for (int dk = 0; dk < 2; ++dk)
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di)
              w[n++] = l[(i + di) + dims[0] * ((j + dj) + static_cast<size_t>(dims[1]) * (k + dk))];
        std::sort(w, w + 8);
        const int distinct = static_cast<int>(std::unique(w, w + 8) - w);
        if (distinct != 4)
          continue;
        auto& s = sums[{ { w[0], w[1], w[2], w[3] } }];
        s[0] += i + 0.5;
        s[1] += j + 0.5;
        s[2] += k + 0.5;
        s[3] += 1;
      }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkTypeInt64Array> tuples;
  tuples->SetName("CornerLabels");
  tuples->SetNumberOfComponents(4);
  for (const auto& kv : sums)
  {
    double ijk[3] = { kv.second[0] / kv.second[3], kv.second[1] / kv.second[3],
      kv.second[2] / kv.second[3] };
    double xyz[3];
    image->TransformContinuousIndexToPhysicalPoint(ijk, xyz);
    const vtkIdType id = points->InsertNextPoint(xyz);
    verts->InsertNextCell(1, &id);
    const vtkTypeInt64 t[4] = { kv.first[0], kv.first[1], kv.first[2], kv.first[3] };
    tuples->InsertNextTypedTuple(t);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetVerts(verts);
  pd->GetPointData()->AddArray(tuples);
  return pd;
}

/// A label image of the given dimensions filled by f(i, j, k) (uint16 point scalars).
template <typename F>
vtkSmartPointer<vtkImageData> LabelImage(int nx, int ny, int nz, F&& f,
  const std::array<double, 3>& spacing = { { 1, 1, 1 } },
  const std::array<double, 3>& origin = { { 0, 0, 0 } })
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(nx, ny, nz);
  image->SetSpacing(spacing.data());
  image->SetOrigin(origin.data());
  image->AllocateScalars(VTK_UNSIGNED_SHORT, 1);
  image->GetPointData()->GetScalars()->SetName("ImageScalars");
  auto* p = static_cast<unsigned short*>(image->GetScalarPointer());
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        *p++ = static_cast<unsigned short>(f(i, j, k));
  return image;
}

} // namespace testing
} // namespace tissuemesh

#endif
