"""LabelGradientFilter in pvpython on the real meristem crop (read by ParaView's own .mha reader):
both output ports, their arrays, the 351 image corners (58 with the exterior), and an error
(not a crash) on a bad Radius."""
from paraview.simple import *  # noqa: F401,F403
from paraview import servermanager
from paraview.vtk.util.numpy_support import vtk_to_numpy

import tmtest

tmtest.load_plugin(globals())
path = tmtest.shared_data("sam-crop-114cells.mha")

reader = OpenDataFile(path)
g = LabelGradientFilter(Input=reader)
tmtest.check(abs(g.Radius - 1.5) < 1e-12, "default Radius is 1.5, got %r" % g.Radius)
tmtest.check(g.BackgroundLabel == 1, "default BackgroundLabel is 1, got %r" % g.BackgroundLabel)
tmtest.check(g.RefineCorners == 1, "default RefineCorners is on, got %r" % g.RefineCorners)
g.UpdatePipeline()

# The ports as the pipeline browser sees them, then the data itself.
info0 = OutputPort(g, 0).GetDataInformation()
info1 = OutputPort(g, 1).GetDataInformation()
tmtest.check(info0.GetDataClassName() == "vtkImageData", "port 0: %s" % info0.GetDataClassName())
tmtest.check(info1.GetDataClassName() == "vtkPolyData", "port 1: %s" % info1.GetDataClassName())
tmtest.check(info1.GetNumberOfPoints() == 351, "port 1: %d points" % info1.GetNumberOfPoints())
tmtest.check(OutputPort(g, 0).PointData["LabelGradient"] is not None, "LabelGradient listed on port 0")

field = servermanager.Fetch(g, idx=0)
tmtest.check(field.IsA("vtkImageData"), "port 0 is an image, got %s" % field.GetClassName())
tmtest.check(tuple(field.GetDimensions()) == (160, 160, 120),
             "port 0 is on the input grid, got %s" % (field.GetDimensions(),))
lg = field.GetPointData().GetArray("LabelGradient")
lv = field.GetPointData().GetArray("LabelGradientVector")
tmtest.check(lg is not None and lg.GetDataTypeAsString() == "float", "LabelGradient float32")
tmtest.check(lv is not None and lv.GetNumberOfComponents() == 3 and lv.GetDataTypeAsString() == "float",
             "LabelGradientVector float32 x3")
values = vtk_to_numpy(lg)
# Smoothed counts lie between 1 (inside cells) and 16 (8 labels, doubled); cells and walls exist.
tmtest.check(values.min() >= 0.99 and values.max() <= 16.0, "range %g..%g" % (values.min(), values.max()))
tmtest.check(values.max() > 3.0 and (values < 1.2).sum() > 0, "field has walls and cell interiors")

corners = servermanager.Fetch(g, idx=1)
tmtest.check(corners.IsA("vtkPolyData"), "port 1 is a polydata, got %s" % corners.GetClassName())
labels = corners.GetPointData().GetArray("CornerLabels")
tmtest.check(labels is not None and labels.GetNumberOfComponents() == 4, "CornerLabels int64 x4")
tmtest.check(labels.GetDataTypeSize() == 8, "CornerLabels is 64-bit")
tuples = vtk_to_numpy(labels)
tmtest.check(corners.GetNumberOfPoints() == 351, "351 corners, got %d" % corners.GetNumberOfPoints())
tmtest.check(corners.GetNumberOfVerts() == 351, "one vertex cell per corner")
tmtest.check(int((tuples[:, 0] == 1).sum()) == 58, "58 corners with the exterior, got %d" % (tuples[:, 0] == 1).sum())
tmtest.check(bool((tuples[:, :-1] < tuples[:, 1:]).all()), "CornerLabels sorted and distinct")

# A bad Radius gives an error and empty outputs, pvpython survives.
g.Radius = -1.0
g.UpdatePipeline()
bad = servermanager.Fetch(g, idx=0)
tmtest.check(bad.GetPointData().GetArray("LabelGradient") is None, "no field for Radius -1")
g.Radius = 2.0
g.UpdatePipeline()
again = servermanager.Fetch(g, idx=1)
tmtest.check(again.GetNumberOfPoints() == 351, "corners do not depend on Radius")
print("LabelGradientFilter in pvpython: OK (%d corners)" % again.GetNumberOfPoints())
