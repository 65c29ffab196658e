"""The quality spider chart: a PNG from plain values and from TissueQualityMetrics outputs (two
overlaid series). The Python View script is tested by test_spider_view.py."""
import builtins
import math
import os
import tempfile

import numpy as np

import tmtest
from tmtest import check
from paraview.simple import OutputPort

tmtest.load_plugin(globals())

import tmquality
from tissuemesh import spider

out = tempfile.mkdtemp(prefix="tm_spider_")


pixels, count_colour, band_pixels = tmquality.pixels, tmquality.count_colour, tmquality.band_pixels


# 1. Plain values, two series, one value not computed.
a = dict(zip(spider.CRITERIA, [0.7, 0.5, 0.85, 0.9, 0.75, 0.95, 1.0]))
b = dict(zip(spider.CRITERIA, [0.9, float("nan"), 0.9, 0.95, 0.88, 0.99, 1.0]))
png = os.path.join(out, "values.png")
fig = spider.spider_chart([("initial", a), ("optimised", b)], png, title="test")
img = pixels(png)
check(img.std() > 20, "the chart is not blank (std %.1f)" % img.std())
check(band_pixels(img) > 2000, "the green band is drawn (%d px)" % band_pixels(img))
check(count_colour(img, (31, 119, 180)) > 200, "series 1 colour drawn")
check(count_colour(img, (214, 39, 40)) > 200, "series 2 colour drawn")
legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
check(any("initial" in t for t in legend) and any("optimised (1 not computed)" in t for t in legend),
      "legend %r" % legend)

# A higher target makes a thinner band.
png2 = os.path.join(out, "target.png")
spider.spider_chart([("initial", a)], png2, targets=0.95)
check(band_pixels(pixels(png2)) < band_pixels(img) / 2, "target 0.95: thinner band")

# 2. From TissueQualityMetrics: the proxy, a fetched vtkTable and a dict give the same series.
image = tmquality.three_cell_image()
mesh = tmquality.voxel_face_mesh(image)
image.UpdatePipeline()
mesh.UpdatePipeline()
q_image = TissueQualityMetrics(Input=mesh, Image=image)  # noqa: F405
q_plain = TissueQualityMetrics(Input=mesh)  # noqa: F405
from paraview import servermanager
s1 = spider.series_from_table(q_image, "with image")
s2 = spider.series_from_table(servermanager.Fetch(q_plain), "without image")
s3 = spider.series_from_table(OutputPort(q_image, 0), "port")
same = lambda x, y: x == y or (math.isnan(x) and math.isnan(y))  # noqa: E731
check(s1[1].keys() == s3[1].keys() and builtins.all(same(s1[1][k], s3[1][k]) for k in s1[1]),
      "proxy and output port give the same values")
check(abs(s1[1]["Region consistency"] - 1.0) < 1e-12, "region consistency of the voxel mesh: %r" % s1[1])
check(math.isnan(s2[1]["Region consistency"]), "not computed is NaN")
check(builtins.all(abs(s1[2][c] - 0.8) < 1e-12 for c in spider.CRITERIA), "targets read from the table")
check(spider.series_from_table({"Cell convexity": (0.5, 0.9)})[2] == {"Cell convexity": 0.9},
      "dict with targets")
png3 = os.path.join(out, "tables.png")
spider.spider_chart([s1, s2], png3, title="voxel mesh")
img3 = pixels(png3)
check(img3.std() > 20 and band_pixels(img3) > 2000, "table chart drawn")

print("test_spider: OK (pictures in %s)" % out)
