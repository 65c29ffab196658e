"""EnergyMeshOptimizer from pvpython: the proxy, its documented defaults, its inputs and arrays.

A hand-built conformal tissue (2 x 2 x 1 cubic cells, perturbed) is written as a legacy .vtk
file, read back, and optimised. When the plugin also has LabelGradientFilter and
CellComplexMesher, the full pipeline of the issue runs on the real 114-cell crop:
o = EnergyMeshOptimizer(Input=mesh, Gradient=OutputPort(g, 0), Corners=OutputPort(g, 1)).
"""
import os
import random
import tempfile

import tmtest
from tmtest import check

from paraview.simple import *  # noqa: F401,F403
from paraview import servermanager
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkIOLegacy import vtkPolyDataWriter
import numpy as np

tmtest.load_plugin(globals())


def grid_tissue(n=(2, 2, 1), m=3, noise=0.3, seed=3):
    """Cubic cells of m lattice steps, walls split in two triangles per square (as the C++ tests)."""
    L = [k * m + 1 for k in n]
    ids, pts = {}, []
    for k in range(L[2]):
        for j in range(L[1]):
            for i in range(L[0]):
                if i % m == 0 or j % m == 0 or k % m == 0:
                    ids[(i, j, k)] = len(pts)
                    pts.append((i, j, k))

    def label(c):
        if any(c[a] < 0 or c[a] >= n[a] for a in range(3)):
            return 1
        return 2 + c[0] + n[0] * (c[1] + n[1] * c[2])

    tris, labels = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for w in range(n[axis] + 1):
            for b in range(L[v] - 1):
                for a in range(L[u] - 1):
                    cell = [0, 0, 0]
                    cell[u], cell[v], cell[axis] = a // m, b // m, w - 1
                    low = label(cell)
                    cell[axis] = w
                    high = label(cell)
                    corner = []
                    for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0, 0, 0]
                        p[axis], p[u], p[v] = w * m, a + du, b + dv
                        corner.append(ids[tuple(p)])
                    tris += [(corner[0], corner[1], corner[2]), (corner[0], corner[2], corner[3])]
                    labels += [(low, high), (low, high)]
    rng = random.Random(seed)
    coords = np.array(pts, dtype=float) + np.array(
        [[rng.uniform(-noise, noise) for _ in range(3)] for _ in pts])
    return coords, tris, labels


coords, tris, labels = grid_tissue()
poly = vtkPolyData()
points = vtkPoints()
points.SetData(numpy_to_vtk(coords, deep=True))
poly.SetPoints(points)
cells = vtkCellArray()
for t in tris:
    cells.InsertNextCell(3, t)
poly.SetPolys(cells)
lab = numpy_to_vtk(np.array(labels, dtype=np.int64), deep=True)
lab.SetName("CellLabels")
poly.GetCellData().AddArray(lab)
path = os.path.join(tempfile.mkdtemp(), "grid_tissue.vtk")
writer = vtkPolyDataWriter()
writer.SetFileName(path)
writer.SetInputData(poly)
writer.SetFileTypeToBinary()
writer.Write()

mesh = LegacyVTKReader(FileNames=[path])
o = EnergyMeshOptimizer(Input=mesh)
# Documented defaults (the paper's).
check(o.Iterations == 20, "Iterations default")
check(abs(o.MaximumStep - 1.0) < 1e-12, "MaximumStep default")
check(abs(o.GradientWeight - 0.17) < 1e-12, "GradientWeight default")
check(abs(o.PlanarityWeight - 0.47) < 1e-12, "PlanarityWeight default")
check(abs(o.LineWeight - 1.3) < 1e-12, "LineWeight default")
check(abs(o.QualityWeight - 2.0) < 1e-12, "QualityWeight default")
check(abs(o.SizeWeight - 0.005) < 1e-12, "SizeWeight default")
check(o.BackgroundLabel == 1, "BackgroundLabel default")
check(o.PreventFoldOvers == 1, "PreventFoldOvers default")
check(abs(o.VolumeConstraint - 1.0) < 1e-12, "VolumeConstraint default (beyond the paper)")
check(o.AdaptiveStep == 1, "AdaptiveStep default (beyond the paper)")
o.UpdatePipeline()
out = servermanager.Fetch(o)
check(out.GetNumberOfPolys() == len(tris), "same triangles")
disp = out.GetPointData().GetArray("Displacement")
check(disp is not None and disp.GetNumberOfComponents() == 3, "Displacement array")
moved = vtk_to_numpy(disp)
check(np.abs(moved).max() > 1e-3, "vertices moved")
check(np.allclose(vtk_to_numpy(out.GetPoints().GetData()) - coords, moved), "Displacement = out - in")
fd = out.GetFieldData()
for name in ("EnergyGradient", "EnergyPlanarity", "EnergyLine", "EnergyQuality", "EnergySize",
             "EnergyTotal"):
    check(fd.GetArray(name) is not None and fd.GetArray(name).GetNumberOfTuples() == 21, name)
total = vtk_to_numpy(fd.GetArray("EnergyTotal"))
check(total[-1] < total[0], "the total energy decreases: %s" % total)
check(fd.GetArray("EnergyGradient").GetValue(0) == 0.0, "no Gradient input: image term off")
check(fd.GetArray("InvertedTriangles").GetValue(0) == 0, "no inverted triangle")
check(fd.GetArray("DegenerateTriangles").GetValue(0) == 0, "no degenerate triangle")

# One weight to 0 switches its term off: quality alone.
o2 = EnergyMeshOptimizer(Input=mesh, PlanarityWeight=0, LineWeight=0, SizeWeight=0)
o2.UpdatePipeline()
fd2 = servermanager.Fetch(o2).GetFieldData()
q = vtk_to_numpy(fd2.GetArray("EnergyQuality"))
check(q[-1] < q[0], "quality alone lowers the quality energy")
check(abs(fd2.GetArray("EnergyTotal").GetValue(20) - 2.0 * q[-1]) < 1e-9, "total = 2 x quality")

if "LabelGradientFilter" in globals() and "CellComplexMesher" in globals():
    image = OpenDataFile(tmtest.shared_data("sam-crop-114cells.mha"))
    g = LabelGradientFilter(Input=image)
    m = CellComplexMesher(Input=image)
    r = EnergyMeshOptimizer(Input=m, Gradient=OutputPort(g, 0), Corners=OutputPort(g, 1))
    r.UpdatePipeline()
    rf = servermanager.Fetch(r).GetFieldData()
    check(rf.GetArray("MatchedCorners").GetValue(0) > 50, "corners matched on the crop")
    check(rf.GetArray("InvertedTriangles").GetValue(0) == 0, "crop: no inverted triangle")
    check(rf.GetArray("EnergyTotal").GetValue(20) < rf.GetArray("EnergyTotal").GetValue(0),
          "crop: energy decreases")
    # The cells' image volumes travel with the Gradient image and hold the volumes.
    ve = vtk_to_numpy(rf.GetArray("VolumeError"))
    check(rf.GetArray("VolumeTargets").GetValue(0) > 100, "crop: cells held at their image volume")
    # Junction corners are held and line points slide, so the correction moves only the walls'
    # own points: on the light mesh the error falls by about 40 %.
    check(ve[-1] < 0.7 * ve[0], "crop: the volume error falls: %s" % ve)
    print("crop pipeline: matched corners", rf.GetArray("MatchedCorners").GetValue(0),
          "volume error %.4f -> %.4f" % (ve[0], ve[-1]))
else:
    print("LabelGradientFilter / CellComplexMesher proxies absent: real pipeline not run")
print("ok")
