# Runs inside the ParaView GUI (paraview --script=...): shows the synthetic tissue's cells
# coloured by label and saves a screenshot of the render view.
import os

from paraview.simple import *  # noqa: F401,F403

LoadPlugin(os.environ["TISSUEMESH_PLUGIN"], remote=False, ns=globals())
tissue = SyntheticTissueSource(NumberOfCells=60)
cells = Threshold(Input=tissue, Scalars=["POINTS", "ImageScalars"],
                  LowerThreshold=2, UpperThreshold=1e9)
view = GetActiveViewOrCreate("RenderView")
display = Show(cells, view)
ColorBy(display, ("POINTS", "ImageScalars"))
display.RescaleTransferFunctionToDataRange(True)
view.CameraPosition = [1, -2, 1.5]
view.CameraViewUp = [0, 0, 1]
view.ResetCamera()
Render(view)
SaveScreenshot(os.environ["TISSUEMESH_SCREENSHOT"], view, ImageResolution=[800, 600])
