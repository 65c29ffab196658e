"""The GUI's exports: the "TissueMesh export" macro (build tree's Plugin/Macros) on the mesher's
tissue mesh of the sample, read from a copy in a scratch folder: a new folder "<name> exports"
beside the image with every format, for the mesh and the mesher's tetrahedra, read back by
meshio with the cells' triangle and tetrahedron counts kept;
a second run makes a second folder and leaves the first alone."""
import os
import shutil
import tempfile

import meshio
import numpy as np

from tmtest import check, load_plugin, sample_data

load_plugin(globals())
from paraview import servermanager
from paraview.simple import RenameSource, SetActiveSource  # INRImageReader etc.: load_plugin
from vtkmodules.util.numpy_support import vtk_to_numpy

MACRO = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "Plugin", "Macros",
                     "TissueMesh export.py")

folder = tempfile.mkdtemp(prefix="tissuemesh-export-macro-")
try:
    image = os.path.join(folder, "sample.inr.gz")
    shutil.copy(sample_data("synthetic-meristem.inr.gz"), image)
    reader = INRImageReader(FileName=image)
    mesher = CellComplexMesher(Input=reader)
    RenameSource("Initial mesh", mesher)
    mesh = servermanager.Fetch(mesher)
    pairs = vtk_to_numpy(mesh.GetCellData().GetArray("CellLabels")).reshape(-1, 2)
    cells = vtk_to_numpy(mesh.GetFieldData().GetArray("Labels"))
    counts = {int(c): int(np.sum(pairs == c)) for c in cells}

    SetActiveSource(mesher)
    with open(MACRO) as f:
        code = compile(f.read(), MACRO, "exec")
    exec(code, {"__name__": "__main__"})
    out = os.path.join(folder, "Initial mesh exports")
    check(os.path.isdir(out), "the macro wrote no folder: %s" % os.listdir(folder))
    names = set(os.listdir(out))
    for name in ("mesh.msh", "mesh.xdmf", "mesh.h5", "mesh.mesh", "mesh.obj",
                 "mesh-interfaces.csv", ".tissuemesh-manifest.json"):
        check(name in names, "the macro did not write %s: %s" % (name, sorted(names)))
    stl = sorted(n for n in names if n.startswith("mesh-cell-"))
    check(len(stl) == len(cells), "%d STL files for %d cells" % (len(stl), len(cells)))
    msh = meshio.read(os.path.join(out, "mesh.msh"))
    for c in cells[:10]:
        got = sum(len(s) for s in msh.cell_sets["cell %d walls" % c] if s is not None)
        check(got == counts[int(c)], "mesh.msh: cell %d has %d triangles, expected %d" % (
            c, got, counts[int(c)]))
    x = meshio.read(os.path.join(out, "mesh.xdmf"))
    check(len(x.cells[0].data) == len(pairs), "mesh.xdmf: %d triangles" % len(x.cells[0].data))
    obj = meshio.read(os.path.join(out, "mesh.obj"))
    check(len(obj.cells) == len(cells), "mesh.obj: %d groups" % len(obj.cells))

    # The tetrahedra of the mesher come along: tetrahedra and cell tags kept.
    tets = servermanager.Fetch(mesher, idx=1)
    labels = vtk_to_numpy(tets.GetCellData().GetArray("Label"))
    for name in ("tetrahedra.msh", "tetrahedra.xdmf", "tetrahedra-facets.xdmf",
                 "tetrahedra.mesh", "tetrahedra-interfaces.csv"):
        check(name in names, "the macro did not write %s: %s" % (name, sorted(names)))
    xt = meshio.read(os.path.join(out, "tetrahedra.xdmf"))
    check(np.array_equal(xt.cell_data["cell"][0], labels), "tetrahedra.xdmf: other cell tags")
    mt = meshio.read(os.path.join(out, "tetrahedra.msh"))
    for c in cells[:10]:
        got = sum(len(s) for s, b in zip(mt.cell_sets["cell %d" % c], mt.cells)
                  if s is not None and b.type == "tetra")
        check(got == int(np.sum(labels == c)), "tetrahedra.msh: cell %d has %d tetrahedra" % (
            c, got))

    # Again: a new folder; the first one is untouched.
    before = {n: os.path.getmtime(os.path.join(out, n)) for n in os.listdir(out)}
    exec(code, {"__name__": "__main__"})
    check(os.path.isdir(out + " 2"), "no second folder: %s" % os.listdir(folder))
    check(before == {n: os.path.getmtime(os.path.join(out, n)) for n in os.listdir(out)},
          "the second run changed the first folder")
    print("export macro: %d cells written in 5 formats" % len(cells))
finally:
    shutil.rmtree(folder, ignore_errors=True)
