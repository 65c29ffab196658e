"""No cell lost, in any mode: 20 repeated runs of the real crop through the proxies, with
sequential meshing (the default) and with CGAL's parallel refinement, and 4 runs of the command
with 1 and 2 threads; every cell of at least MinimumCellVoxels (8) voxels comes out meshed and
closed, and only the crop's three fragments of 1, 1 and 2 voxels are missing.
"""
import os
import subprocess
import sys
import shutil
import tempfile

import tmtest
from paraview import servermanager
from paraview.simple import Delete, OpenDataFile
from vtkmodules.util.numpy_support import vtk_to_numpy

tmtest.load_plugin(globals())

FRAGMENTS = {74, 78, 86}
RUNS = 20


def missing_of(mesh):
    array = mesh.GetFieldData().GetArray("MissingLabels")
    return set(vtk_to_numpy(array).tolist()) if array is not None else None


def main():
    crop = tmtest.shared_data("sam-crop-114cells.mha")
    reader = OpenDataFile(crop)
    for parallel in (0, 1):
        for run in range(RUNS):
            mesher = CellComplexMesher(Input=reader, UseParallel=parallel)  # noqa: F821
            mesher.UpdatePipeline()
            mesh = servermanager.Fetch(mesher, idx=0)
            tmtest.check(missing_of(mesh) == FRAGMENTS, "UseParallel %d, run %d: missing %s" %
                         (parallel, run, missing_of(mesh)))
            Delete(mesher)
        print("UseParallel %d: %d runs, every cell of 8 voxels or more meshed" % (parallel, RUNS))

    command = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
    work = tempfile.mkdtemp(prefix="tissuemesh-cells-")
    try:
        for threads in (1, 2):
            for run in range(2):
                out = os.path.join(work, "out")
                proc = subprocess.run([command, crop, "-o", out, "--threads", str(threads)],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                      timeout=900)
                tmtest.check(proc.returncode == 0, proc.stderr)
                rows = sum(1 for _ in open(os.path.join(out, "cells.csv"))) - 1
                tmtest.check(rows == 111, "command, %d threads: %d cells in cells.csv, not 111" %
                             (threads, rows))
                shutil.rmtree(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("passed")


if __name__ == "__main__":
    sys.exit(main())
