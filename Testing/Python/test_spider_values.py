"""What the spider chart plots, point by point against the criteria tables: the Python View's
figure (tissuemesh/spider_view.chart_figure, the one its render() draws) for the initial and the
optimised mesh of the bundled sample, with the dashed polygon of the image's own references, and
every axis label inside the picture at the sizes a user sees."""
import math
import os
import sys

import numpy as np

import tmtest
from tmtest import check

tmtest.load_plugin(globals())
from tissuemesh import pipeline, spider, spider_view  # noqa: E402

sample = tmtest.sample_data("synthetic-meristem.inr.gz")
result = pipeline.run(sample, {"iterations": 5}, log=lambda line: None)
mesher = result["proxies"]["mesher"]
reader = result["proxies"]["reader"]
gradient = result["proxies"]["gradient"]
initial_quality = pipeline.new_filter("TissueQualityMetrics",
                                      [(mesher, 0), (reader, 0), (gradient, 1)])
initial_quality.GetClientSideObject().Update()
tables = [pipeline.output(initial_quality, 0), pipeline.output(result["proxies"]["quality"], 0)]


class TablesView:
    """The two calls of a ParaView Python View that the script makes, over fixed tables."""

    def __init__(self, shown):
        self.shown = shown

    def GetNumberOfVisibleDataObjects(self):
        return len(self.shown)

    def GetVisibleDataObjectForRendering(self, i):
        return self.shown[i]


def column(table, name):
    c = table.GetColumnByName(name)
    return [c.GetValue(i) for i in range(table.GetNumberOfRows())]


def plotted(table):
    """{criterion: value as the chart must place it}: clipped to [0, 1], 0 when not computed."""
    out = {}
    for name, value, computed in zip(column(table, "Criterion"), column(table, "Value"),
                                     column(table, "Computed")):
        out[name] = 0.0 if not computed or math.isnan(value) else min(1.0, max(0.0, value))
    return out


n = len(spider.CRITERIA)
angles = np.pi / 2 - 2 * np.pi * np.arange(n) / n
references = dict(zip(column(tables[1], "Criterion"), column(tables[1], "ImageReference")))
check(abs(references["Interest point preservation"] - 1.0) < 1e-12 and
      0.0 < references["Cell convexity"] < 1.0 and math.isnan(references["Mesh lightness"]),
      "image references in the table: %r" % references)

for width, height in ((780, 860), (520, 420)):
    figure = spider_view.chart_figure(TablesView(tables), width, height)
    ax = figure.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    for k, table in enumerate(tables):
        name = "mesh %d" % (k + 1)
        line = next((l for label, l in lines.items() if label.startswith(name)), None)
        check(line is not None, "%s is drawn (lines %r)" % (name, list(lines)))
        x, y = line.get_data()
        check(len(x) == n + 1 and abs(x[0] - x[-1]) < 1e-12, "%s is a closed polygon" % name)
        expected = plotted(table)
        for i, criterion in enumerate(spider.CRITERIA):
            r = math.hypot(x[i], y[i])
            check(abs(r - expected[criterion]) < 1e-12,
                  "%s, %s: plotted at %.15g, table %.15g" % (name, criterion, r,
                                                             expected[criterion]))
            if r > 1e-9:
                check(abs(math.atan2(y[i], x[i]) - math.atan2(math.sin(angles[i]),
                                                              math.cos(angles[i]))) < 1e-12,
                      "%s on its own axis" % criterion)
    reference = next((l for label, l in lines.items() if label.startswith("the image itself")),
                     None)
    check(reference is not None and reference.get_linestyle() == "--",
          "the image reference is a dashed polygon (lines %r)" % list(lines))
    x, y = reference.get_data()
    for i, criterion in enumerate(spider.CRITERIA):
        want = references[criterion]
        r = math.hypot(x[i], y[i])
        if math.isnan(want):
            check(math.isnan(r), "%s has no reference and no point" % criterion)
        else:
            check(abs(r - min(1.0, max(0.0, want))) < 1e-12,
                  "reference %s: plotted %.15g, table %.15g" % (criterion, r, want))
    # Every axis label inside the picture, none over another.
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    box = figure.bbox
    labels = [t for t in ax.texts
              if any(t.get_text().replace("\n", " ").startswith(c) for c in spider.CRITERIA)]
    check(len(labels) == n, "one label per axis (%d)" % len(labels))
    extents = [t.get_window_extent(renderer) for t in labels]
    for t, e in zip(labels, extents):
        check(e.x0 >= box.x0 and e.x1 <= box.x1 and e.y0 >= box.y0 and e.y1 <= box.y1,
              "label %r inside the %dx%d picture (%s)" % (t.get_text(), width, height, e))
    for i in range(n):
        for j in range(i + 1, n):
            check(not extents[i].overlaps(extents[j]),
                  "labels %r and %r overlap" % (labels[i].get_text(), labels[j].get_text()))
    print("%dx%d: %d series and the reference plotted as the tables say; labels inside" % (
        width, height, len(tables)))

print("test_spider_values: OK")
