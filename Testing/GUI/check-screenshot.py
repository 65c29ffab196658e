"""Fails unless the screenshot shows a coloured tissue: many distinct colours over a sizeable
part of the picture (a blank or single-colour view has one or two)."""
import sys

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

path = sys.argv[1]
reader = vtkPNGReader()
reader.SetFileName(path)
reader.Update()
image = reader.GetOutput()
pixels = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3]
background = pixels[0]
covered = (abs(pixels.astype(int) - background.astype(int)).sum(axis=1) > 30).mean()
colours = len({tuple(p) for p in pixels[::7]})
print("screenshot %s: %dx%d, %.1f%% of pixels differ from the background, %d distinct colours"
      % (path, image.GetDimensions()[0], image.GetDimensions()[1], 100 * covered, colours))
if covered < 0.05 or colours < 50:
    print("FAILED: the view looks blank")
    sys.exit(1)
print("passed")
