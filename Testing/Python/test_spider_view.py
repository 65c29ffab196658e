"""The ParaView Python View script of the spider chart (tissuemesh/spider_view.py), rendered in
pvpython with two TissueQualityMetrics outputs shown: the PNG must hold the green band and both
series. The Python View renders through an X window even offscreen, so without a display the
test runs itself again under xvfb-run (skipped when xvfb-run is absent)."""
import builtins
import os
import shutil
import subprocess
import sys
import tempfile

if not os.environ.get("DISPLAY"):
    xvfb, pvpython = shutil.which("xvfb-run"), shutil.which("pvpython")
    if os.environ.get("TM_SPIDER_VIEW_RELAUNCHED") or not xvfb or not pvpython:
        print("SKIPPED: no display and no xvfb-run for the Python View")
        sys.exit(77)
    env = dict(os.environ, TM_SPIDER_VIEW_RELAUNCHED="1")
    sys.exit(subprocess.call([xvfb, "-a", "-s", "-screen 0 1280x1024x24", pvpython,
                              os.path.abspath(__file__)], env=env))

import numpy as np

import tmtest
from tmtest import check
from paraview.simple import CreateView, Render, SaveScreenshot, Show

tmtest.load_plugin(globals())
import tmquality
from tissuemesh import spider

out = tempfile.mkdtemp(prefix="tm_spider_view_")


pixels, count_colour, band_pixels = tmquality.pixels, tmquality.count_colour, tmquality.band_pixels


image = tmquality.three_cell_image()
mesh = tmquality.voxel_face_mesh(image)
image.UpdatePipeline()
mesh.UpdatePipeline()
q_image = TissueQualityMetrics(Input=mesh, Image=image)  # noqa: F821
q_plain = TissueQualityMetrics(Input=mesh)  # noqa: F821

# 3. The Python View script, rendered in pvpython.
script = os.path.join(os.path.dirname(spider.__file__), "spider_view.py")
view = CreateView("PythonView")  # noqa: F405
view.Script = open(script).read()
view.ViewSize = [800, 600]
Show(q_image, view)  # noqa: F405
Show(q_plain, view)  # noqa: F405
Render(view)  # noqa: F405
png4 = os.path.join(out, "python_view.png")
SaveScreenshot(png4, view, ImageResolution=[800, 600])  # noqa: F405
img4 = pixels(png4)
print("python view: %s, std %.1f, band %d px, series %d/%d px" % (
    png4, img4.std(), band_pixels(img4), count_colour(img4, (31, 119, 180)),
    count_colour(img4, (214, 39, 40))))
check(img4.std() > 20, "the Python View is not blank")
check(band_pixels(img4) > 2000, "the Python View draws the green band")
check(count_colour(img4, (31, 119, 180)) > 200 and count_colour(img4, (214, 39, 40)) > 200,
      "the Python View draws both series")
print("test_spider: OK (pictures in %s)" % out)
