"""TissueQualityMetrics from pvpython: the proxy, its properties and two named outputs, on a
voxel-face mesh of a small three-cell image (exact volumes), with and without the image."""
import math

import tmtest
from tmtest import check
from paraview.simple import OutputPort

tmtest.load_plugin(globals())
import tmquality
from tissuemesh.spider import CRITERIA

image = tmquality.three_cell_image()
mesh = tmquality.voxel_face_mesh(image)
image.UpdatePipeline()  # so that the Scalars domain sees the image's arrays
mesh.UpdatePipeline()

if "LabelGradientFilter" in globals():
    g = LabelGradientFilter(Input=image)  # noqa: F405
    q = TissueQualityMetrics(Input=mesh, Image=image, Corners=OutputPort(g, 1))  # noqa: F405
else:
    print("LabelGradientFilter is not in this build: the corner criterion is checked as absent")
    g = None
    q = TissueQualityMetrics(Input=mesh, Image=image)  # noqa: F405

# Documented defaults.
check(q.BackgroundLabel == 1, "BackgroundLabel default %r" % q.BackgroundLabel)
check(abs(q.TargetValue - 0.8) < 1e-12, "TargetValue default %r" % q.TargetValue)
check(q.ComputeDice == 1, "ComputeDice default")
check("ImageScalars" in list(q.Scalars), "Scalars property: %r" % (q.Scalars,))
check(q.GetProperty("Image") is not None and q.GetProperty("Corners") is not None, "inputs")
q.UpdatePipeline()
for port in (0, 1):
    kind = q.GetDataInformation(port).GetDataSetTypeAsString()
    check(kind == "vtkTable", "port %d is a table, not %s" % (port, kind))
port_names = [q.SMProxy.GetOutputPortName(i) for i in range(q.SMProxy.GetNumberOfOutputPorts())]
check(port_names == ["Criteria", "Cells", "Mesh"], "output port names %r" % port_names)

names, rows, table = tmquality.criteria(q)
check(tuple(names[:7]) == CRITERIA, "the seven rows in order: %r" % names[:7])
for name in names[:7]:
    value, target, computed, note = rows[name]
    print("%-45s %8.4f  target %.2f  computed %d  %s" % (name, value, target, computed, note))
    check(target == 0.8, "%s target" % name)
    if computed:
        check(0.0 <= value <= 1.0, "%s in [0, 1]: %r" % (name, value))
    else:
        check(math.isnan(value) and note, "%s not computed must be NaN with a note" % name)
check(abs(rows["Region consistency"][0] - 1.0) < 1e-12, "voxel mesh volumes are exact")
check(abs(rows["Region consistency (Dice)"][0] - 1.0) < 1e-12, "voxel mesh Dice is exact")
check(rows["Cell coverage"][0] == 1.0, "all three cells meshed")
for name in ("Cell convexity", "Surface arrangement", "Triangle quality", "Size homogeneity",
             "Mesh lightness"):
    check(rows[name][2] == 1, "%s computed" % name)
if g is not None:
    check(rows["Interest point preservation"][2] == 1, "corners connected: point criterion computed")
else:
    check(rows["Interest point preservation"][2] == 0, "no corners: not computed")

from paraview import servermanager
cells = servermanager.Fetch(q, idx=1)
check(cells.GetNumberOfRows() == 3, "three cells, got %d" % cells.GetNumberOfRows())
labels = sorted(int(cells.GetColumnByName("Label").GetValue(i)) for i in range(3))
check(labels == [5, 9, 12], "labels %r" % labels)
for i in range(3):
    mv = cells.GetColumnByName("MeshVolume").GetValue(i)
    iv = cells.GetColumnByName("ImageVolume").GetValue(i)
    check(abs(mv - iv) < 1e-9 * iv, "cell %d: mesh volume %r = image volume %r" % (i, mv, iv))

# Without the image: the image rows are marked not computed, the others stay.
q2 = TissueQualityMetrics(Input=mesh)  # noqa: F405
names2, rows2, _ = tmquality.criteria(q2)
check(rows2["Region consistency"][2] == 0 and math.isnan(rows2["Region consistency"][0]),
      "no image: region consistency not computed")
check("no label image" in rows2["Region consistency"][3], "the note says why")
check(abs(rows2["Cell convexity"][0] - rows["Cell convexity"][0]) < 1e-15, "convexity unchanged")
print("test_tissue_quality: OK")
