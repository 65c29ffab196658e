# Renders LabelGradientFilter's port 2 (the image's junction lines in black, box creases in red,
# corner nodes in blue) of the real crop over the label image's top slice (one colour per
# cell), for the picture in Filters/Core/README.md and README.md:
#   TISSUEMESH_PLUGIN=.../TissueMesh.so TISSUEMESH_SCREENSHOT=out.png \
#   xvfb-run -a pvbatch Testing/GUI/show-junction-lines.py ../shared/data/sam-crop-114cells.mha
import os
import sys

from paraview.simple import *  # noqa: F401,F403

LoadPlugin(os.environ["TISSUEMESH_PLUGIN"], remote=False, ns=globals())
image = MetaFileSeriesReader(FileNames=[sys.argv[1]])
gradient = LabelGradientFilter(Input=image)
view = CreateView("RenderView")
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
bounds = image.GetDataInformation().GetBounds()
# The label image's top slice, where the image box cuts the cells, under the lines, labels coloured apart (a hash of the label).
hashed = Calculator(Input=image, ResultArrayName="Cell",
                    Function="mod(%s * 2654435761, 997)" % image.PointData.keys()[0])
slice_shown = Show(hashed, view)
slice_shown.SetRepresentationType("Slice")
slice_shown.SliceMode = "XY Plane"
slice_shown.Slice = image.GetDataInformation().GetExtent()[5]
ColorBy(slice_shown, ("POINTS", "Cell"))
cells = GetColorTransferFunction("Cell")
cells.ApplyPreset("Rainbow Uniform", True)
slice_shown.SetScalarBarVisibility(view, False)
slice_shown.Opacity = 0.55
lines = Show(OutputPort(gradient, 2), view)
lines.SetRepresentationType("Wireframe")
lines.LineWidth = 2.0
lines.PointSize = 5.0
lines.RenderPointsAsSpheres = 1
ColorBy(lines, ("CELLS", "JunctionKind"))
kind = GetColorTransferFunction("JunctionKind")
kind.InterpretValuesAsCategories = 1
kind.Annotations = ["0", "junction line", "1", "box crease", "2", "corner"]
kind.IndexedColors = [0.1, 0.1, 0.1, 0.85, 0.1, 0.1, 0.1, 0.3, 0.9]
view.CameraPosition = [0.3, -1.0, 1.1]
view.CameraViewUp = [0, 0, 1]
view.ResetCamera()
view.CameraFocalPoint = [(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2,
                         (bounds[4] + bounds[5]) / 2]
view.ResetCamera()
Render(view)
SaveScreenshot(os.environ["TISSUEMESH_SCREENSHOT"], view, ImageResolution=[1000, 800])
