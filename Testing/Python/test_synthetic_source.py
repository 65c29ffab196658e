# SPDX-License-Identifier: BSD-3-Clause
"""pvpython: the SyntheticTissueSource proxy makes a label image, exact corners and a cell table."""
import tmtest
from paraview.simple import *  # noqa: F401,F403
from paraview import servermanager

tmtest.load_plugin(globals())

source = SyntheticTissueSource(NumberOfCells=60, CellSize=12.0, NumberOfLayers=3, RandomSeed=3)
tmtest.check(list(source.Spacing) == [1.0, 1.0, 1.0], "default Spacing is 1 1 1")
source.UpdatePipeline()

image = servermanager.Fetch(source, idx=0)
corners = servermanager.Fetch(source, idx=1)
cells = servermanager.Fetch(source, idx=2)

# Port 0: uint16 labels 1 (exterior) and 2..61, origin 0.
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np

scalars = image.GetPointData().GetScalars()
tmtest.check(scalars is not None and scalars.GetName() == "ImageScalars", "point scalars ImageScalars")
tmtest.check(scalars.GetDataTypeAsString() == "unsigned short", "labels are uint16")
labels = np.unique(vtk_to_numpy(scalars))
tmtest.check(list(labels) == [1] + list(range(2, 62)), "labels are 1 and 2..61: %s" % labels[:5])
tmtest.check(tuple(image.GetOrigin()) == (0.0, 0.0, 0.0), "origin 0")
info = source.GetDataInformation(0)
tmtest.check(info.GetNumberOfPoints() == image.GetNumberOfPoints(), "data information matches")

# Port 1: vertices with CornerLabels (int64 x4, sorted, exterior 1).
cl = corners.GetPointData().GetArray("CornerLabels")
tmtest.check(cl is not None and cl.GetNumberOfComponents() == 4, "CornerLabels x4")
tmtest.check(cl.GetDataTypeAsString() in ("long", "long long", "idtype"), "CornerLabels int64: %s" % cl.GetDataTypeAsString())
tuples = vtk_to_numpy(cl)
tmtest.check(corners.GetNumberOfPoints() > 150, "about 7 corners per cell: %d" % corners.GetNumberOfPoints())
tmtest.check(corners.GetNumberOfVerts() == corners.GetNumberOfPoints(), "one vertex cell per corner")
tmtest.check(bool((np.diff(tuples, axis=1) > 0).all()), "labels sorted and distinct")
tmtest.check(bool((tuples[:, 0] == 1).any()) and bool((tuples[:, 0] > 1).any()), "surface and inner corners")

# Port 2: one row per cell.
tmtest.check(cells.GetNumberOfRows() == 60, "60 rows")
for name in ("Label", "VoxelCount", "VoxelVolume", "ExactVolume", "Seed", "Layer", "OnSurface"):
    tmtest.check(cells.GetColumnByName(name) is not None, "column %s" % name)
voxel = vtk_to_numpy(cells.GetColumnByName("VoxelVolume"))
exact = vtk_to_numpy(cells.GetColumnByName("ExactVolume"))
tmtest.check(bool((voxel > 0).all()), "every cell has voxels")
tmtest.check(abs(voxel.sum() / exact.sum() - 1.0) < 0.02, "voxel and exact volumes agree")
layers = vtk_to_numpy(cells.GetColumnByName("Layer"))
tmtest.check(set(layers.tolist()) == {1, 2, 3}, "three layers: %s" % set(layers.tolist()))

# Anisotropic spacing through the proxy.
source.Spacing = [0.5, 0.5, 1.0]
source.UpdatePipeline()
image = servermanager.Fetch(source, idx=0)
tmtest.check(tuple(image.GetSpacing()) == (0.5, 0.5, 1.0), "spacing honoured")

# A bad parameter is an error, not a crash.
source.CellSize = 1000.0
source.NumberOfCells = 60000
source.UpdatePipeline()
tmtest.check(source.GetDataInformation(0).GetNumberOfPoints() == 0, "no image after a bad parameter")
print("SyntheticTissueSource: OK")
