# Renders the outer surface of a tissue mesh seen from above, one colour per cell, with its edges,
# for the pictures in Filters/Meshing/README.md:
#   TISSUEMESH_SCREENSHOT=out.png xvfb-run -a pvbatch Testing/GUI/show-outer-surface.py mesh.vtp
import os
import sys

from paraview.simple import *  # noqa: F401,F403

mesh = XMLPolyDataReader(FileName=[sys.argv[1]])
background = float(os.environ.get("TISSUEMESH_BACKGROUND", "1"))
# The triangles between a cell and the exterior, coloured by their cell (a hash of its label, so
# that neighbours differ).
outer = PythonCalculator(Input=mesh, ArrayAssociation="Cell Data", ArrayName="Cell",
                         Expression="(where(CellLabels[:,0] == %r, CellLabels[:,1], CellLabels[:,0]) "
                                    "* 2654435761) %% 997" % background)
mask = PythonCalculator(Input=outer, ArrayAssociation="Cell Data", ArrayName="Outer",
                        Expression="1.0 * ((CellLabels[:,0] == %r) | (CellLabels[:,1] == %r))"
                                   % (background, background))
surface = Threshold(Input=mask, Scalars=["CELLS", "Outer"], LowerThreshold=0.5,
                    UpperThreshold=1.5)
view = CreateView("RenderView")
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
shown = Show(surface, view)
shown.SetRepresentationType("Surface With Edges")
shown.EdgeColor = [0.15, 0.15, 0.15]
ColorBy(shown, ("CELLS", "Cell"))
lut = GetColorTransferFunction("Cell")
lut.ApplyPreset("Rainbow Uniform", True)
shown.SetScalarBarVisibility(view, False)
view.CameraPosition = [0, 0, 1]
view.CameraViewUp = [0, 1, 0]
view.ResetCamera()
camera = GetActiveCamera()
camera.Zoom(float(os.environ.get("TISSUEMESH_ZOOM", "2.2")))
Render(view)
SaveScreenshot(os.environ["TISSUEMESH_SCREENSHOT"], view, ImageResolution=[900, 900])
