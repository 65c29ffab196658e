"""CellComplexMesher in pvpython on the real meristem crop (read by ParaView's own .mha reader):
the proxy's defaults, both named output ports and their arrays, every cell of 8 voxels or more
present, the three tiny fragments named in MissingLabels, and an error (not a crash) on an
absurd parameter."""
from paraview.simple import *  # noqa: F401,F403
from paraview import servermanager
from paraview.vtk.util.numpy_support import vtk_to_numpy

import tmtest

tmtest.load_plugin(globals())
path = tmtest.shared_data("sam-crop-114cells.mha")

reader = OpenDataFile(path)
m = CellComplexMesher(Input=reader)
tmtest.check(m.FacetDistance == 0.0, "default FacetDistance is 0 (automatic), got %r" % m.FacetDistance)
tmtest.check(abs(m.FacetAngle - 20) < 1e-12, "default FacetAngle 20, got %r" % m.FacetAngle)
tmtest.check(abs(m.CellRadiusEdgeRatio - 4) < 1e-12, "default CellRadiusEdgeRatio 4")
tmtest.check(abs(m.TetrahedronSize - 60) < 1e-12, "default TetrahedronSize 60")
tmtest.check(m.BackgroundLabel == 1, "default BackgroundLabel 1, got %r" % m.BackgroundLabel)
tmtest.check(m.MinimumCellVoxels == 8, "default MinimumCellVoxels 8, got %r" % m.MinimumCellVoxels)
m.UseParallel = 0  # reproducible
m.UpdatePipeline()

info0 = OutputPort(m, 0).GetDataInformation()
info1 = OutputPort(m, 1).GetDataInformation()
tmtest.check(info0.GetDataClassName() == "vtkPolyData", "port 0: %s" % info0.GetDataClassName())
tmtest.check(info1.GetDataClassName() == "vtkUnstructuredGrid", "port 1: %s" % info1.GetDataClassName())

mesh = servermanager.Fetch(m, idx=0)
# 114 cells of about 150 triangles each (every triangle bounds two), about half of them cut
# by the image box: 8,000-9,000 triangles at the defaults.
tmtest.check(6000 < mesh.GetNumberOfPolys() < 12000,
             "a light mesh of the crop, got %d triangles" % mesh.GetNumberOfPolys())
cl = mesh.GetCellData().GetArray("CellLabels")
cc = mesh.GetPointData().GetArray("CellCount")
labels = mesh.GetFieldData().GetArray("Labels")
missing = mesh.GetFieldData().GetArray("MissingLabels")
tmtest.check(cl is not None and cl.GetNumberOfComponents() == 2 and cl.GetDataTypeSize() == 8,
             "CellLabels int64 x2")
tmtest.check(cc is not None and cc.GetDataTypeAsString() == "unsigned char", "CellCount uint8")
tmtest.check(labels is not None and labels.GetNumberOfTuples() == 114, "Labels lists the 114 cells")
tmtest.check(missing is not None, "MissingLabels present")
pairs = vtk_to_numpy(cl)
counts = vtk_to_numpy(cc)
present = set(pairs.ravel().tolist()) - {1}
missing_set = set(vtk_to_numpy(missing).tolist())
tmtest.check(len(present) >= 111, "at least 111 cells in the mesh, got %d" % len(present))
tmtest.check(len(missing_set) == 114 - len(present), "MissingLabels names every absent cell: %s" % sorted(missing_set))
tmtest.check(not (present & missing_set), "no cell both present and missing")
tmtest.check(counts.min() >= 2 and (counts >= 4).sum() > 100, "CellCount 2.. with many corners")
tmtest.check(bool((pairs[:, 0] != pairs[:, 1]).all()), "two different labels per triangle")
# The mesh lies within the image bounds (physical coordinates, half a voxel around the centres).
b = mesh.GetBounds()
tmtest.check(b[0] >= -0.51 and b[1] <= 159.51 and b[4] >= -0.51 and b[5] <= 119.51, "bounds %s" % (b,))

tets = servermanager.Fetch(m, idx=1)
tl = tets.GetCellData().GetArray("Label")
tmtest.check(tl is not None and tets.GetNumberOfCells() > 0, "tetrahedra with Label")
tmtest.check(set(vtk_to_numpy(tl).tolist()) == present, "tetrahedra of exactly the present cells")

# An absurd parameter gives an error and an empty output; pvpython survives.
m.FacetAngle = 80.0
m.UpdatePipeline()
bad = servermanager.Fetch(m, idx=0)
tmtest.check(bad.GetNumberOfPolys() == 0, "no mesh for FacetAngle 80")
m.FacetAngle = 20.0  # back to the default
m.UpdatePipeline()
again = servermanager.Fetch(m, idx=0)
tmtest.check(again.GetNumberOfPolys() == mesh.GetNumberOfPolys(), "same mesh again (sequential, same seed)")
print("CellComplexMesher: %d triangles, %d cells present, missing %s" % (
    mesh.GetNumberOfPolys(), len(present), sorted(missing_set)))

# A second mesher made while the first is active (pvpython may preselect an array of the active
# source, here CellCount) still reads the labels, and another RandomSeed gives a valid mesh too.
# (The seed draws the extra points of cells re-seeded after a failed round, and CGAL's point
# location; on this image no cell needs re-seeding, so both seeds give the same mesh.)
m2 = CellComplexMesher(Input=reader, UseParallel=0, RandomSeed=2, ProtectJunctions=0)
m2.UpdatePipeline()
other = servermanager.Fetch(m2, idx=0)
pairs2 = vtk_to_numpy(other.GetCellData().GetArray("CellLabels"))
tmtest.check(len(set(pairs2.ravel().tolist()) - {1}) >= 111, "RandomSeed 2: every cell present")
