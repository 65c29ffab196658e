"""End-to-end tests of the `tissuemesh` command (build tree's bin/tissuemesh).

- the bundled sample: every output file exists and reads back, criteria in [0, 1], the
  optimised mesh better than the initial one where the optimisation acts on the junction-protected
  mesh (volumes, triangles), and the junction criteria at what protection gives;
- the real crop sam-crop-114cells (when ../shared/data is there): the same, on real data;
- the coarsening's switch and edge length reach the mesher;
- bad input: a missing file, an unreadable file, a non-label (float) image, an existing output
  folder (refused, left untouched; replaced with --force): one clear message, non-zero exit,
  nothing written.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import tmtest

COMMAND = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
OUTPUTS = ["mesh.vtp", "mesh.ply", "initial-mesh.vtp", "tetrahedra.vtu", "quality.json",
           "quality.csv", "cells.csv", "quality.png", "timings.json"]
SEVEN = ["Region consistency", "Interest point preservation", "Cell convexity",
         "Surface arrangement", "Triangle quality", "Size homogeneity", "Mesh lightness"]


def triangles_of(out):
    """The number of triangles of the mesh.vtp in the folder `out`."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "mesh.vtp"))
    reader.Update()
    return reader.GetOutput().GetNumberOfCells()


def run(*args):
    proc = subprocess.run([COMMAND] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


def check_run(image, out, expect_cells, improved, floors):
    code, stdout, stderr = run(image, "--output", out)
    print(stdout)
    tmtest.check(code == 0, "tissuemesh failed (%d): %s" % (code, stderr))
    stages = [line for line in stdout.splitlines() if line.startswith("[")]
    tmtest.check(len(stages) == 6, "expected one progress line per stage:\n%s" % stdout)
    # The filters' warnings (the crop's fragments, for one) in the command's own words.
    warnings = [line for line in stdout.splitlines() if line.lstrip().startswith("warning")]
    tmtest.check(not [w for w in warnings if "MinimumCellVoxels" in w or "BackgroundLabel" in w],
                 "a warning names a filter property instead of its option:\n%s" % stdout)
    for name in OUTPUTS:
        path = os.path.join(out, name)
        tmtest.check(os.path.isfile(path) and os.path.getsize(path) > 0, "missing " + path)
    tmtest.check(not [n for n in os.listdir(os.path.dirname(out)) if ".partial-" in n],
                 "a partial output folder was left behind")

    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "mesh.vtp"))
    reader.Update()
    mesh = reader.GetOutput()
    tmtest.check(mesh.GetNumberOfCells() > 0 and mesh.GetCellData().GetArray("CellLabels"),
                 "mesh.vtp does not read back as a labelled mesh")
    tets = vtkXMLUnstructuredGridReader()
    tets.SetFileName(os.path.join(out, "tetrahedra.vtu"))
    tets.Update()
    tmtest.check(tets.GetOutput().GetCellData().GetArray("Label") is not None,
                 "tetrahedra.vtu has no Label array")
    with open(os.path.join(out, "mesh.ply"), "rb") as f:
        header = f.read(600).split(b"end_header")[0].decode("ascii")
    tmtest.check("element face %d" % mesh.GetNumberOfCells() in header and
                 "property uint label0" in header, "mesh.ply header:\n" + header)

    quality = {q["criterion"]: q for q in json.load(open(os.path.join(out, "quality.json")))
               ["criteria"]}
    for name in SEVEN:
        q = quality[name]
        for key in ("initial", "optimised"):
            tmtest.check(q[key] is not None and 0.0 <= q[key] <= 1.0,
                         "%s %s = %r outside [0, 1]" % (name, key, q[key]))
    for name in improved:
        # A criterion the protected initial mesh already meets in full (corners on the image's
        # corners) cannot rise further.
        q = quality[name]
        tmtest.check(q["optimised"] > q["initial"] or q["initial"] == 1.0 == q["optimised"],
                     "%s did not improve: %.3f -> %.3f" % (name, q["initial"], q["optimised"]))
    for name, floor in floors.items():
        tmtest.check(quality[name]["optimised"] >= floor, "%s = %.3f, below %.2f" %
                     (name, quality[name]["optimised"], floor))
    cells = sum(1 for _ in open(os.path.join(out, "cells.csv"))) - 1
    tmtest.check(cells >= expect_cells, "cells.csv has %d rows, expected >= %d" %
                 (cells, expect_cells))
    timings = json.load(open(os.path.join(out, "timings.json")))["seconds"]
    for stage in ("read", "gradient", "mesh", "optimise", "quality", "write", "total"):
        tmtest.check(stage in timings, "timings.json lacks " + stage)


def check_fails(args, expected_text, work):
    before = sorted(os.listdir(work))
    code, stdout, stderr = run(*args)
    tmtest.check(code != 0, "expected a failure for %s" % (args,))
    tmtest.check(expected_text in stderr, "message for %s: %r" % (args, stderr))
    errors = [line for line in stderr.splitlines() if line.strip()]
    tmtest.check(len(errors) == 1, "expected one message for %s, got:\n%s" % (args, stderr))
    tmtest.check(sorted(os.listdir(work)) == before, "files were left behind by %s" % (args,))


def main():
    work = tempfile.mkdtemp(prefix="tissuemesh-test-")
    try:
        sample = tmtest.sample_data("synthetic-meristem.inr.gz")
        # The protected initial mesh already has the image's corners and junctions, and the
        # coarsening made its triangles even (size homogeneity 0.84 before and after); the
        # optimisation brings the cells to their image volumes and regularises the triangles.
        check_run(sample, os.path.join(work, "sample"), 100,
                  ["Region consistency", "Triangle quality"],
                  {"Interest point preservation": 0.99, "Surface arrangement": 0.9,
                   "Cell convexity": 0.85, "Size homogeneity": 0.8})

        # An existing folder is refused and left as it was; --force replaces an earlier run's
        # output, never a file the command did not write, nor a folder holding the input.
        marker = os.path.join(work, "sample", "marker.txt")
        open(marker, "w").write("keep")
        check_fails([sample, "-o", os.path.join(work, "sample")], "exists already", work)
        tmtest.check(os.path.exists(marker), "the existing folder was touched")
        check_fails([sample, "-o", os.path.join(work, "sample"), "--force"], "marker.txt", work)
        tmtest.check(os.path.exists(marker), "--force removed a file the command did not write")
        os.remove(marker)
        code, _, stderr = run(sample, "-o", os.path.join(work, "sample"), "--force",
                              "--iterations", "2")
        parameters = json.load(open(os.path.join(work, "sample", "timings.json")))["parameters"]
        tmtest.check(code == 0 and parameters["iterations"] == 2,
                     "--force did not replace an earlier run's output: " + stderr)
        # The coarsening's switch and length reach the mesher: without it the surface keeps the
        # refinement's small triangles along the junction lines; a longer edge, fewer triangles.
        default_triangles = triangles_of(os.path.join(work, "sample"))
        cases = ((["--no-coarsen-surface"], lambda n: n > 1.05 * default_triangles,
                  "more than 1.05 times"),
                 (["--surface-edge-length", "12"], lambda n: n < 0.8 * default_triangles,
                  "under 0.8 times"))
        for extra, compare, what in cases:
            out = os.path.join(work, "coarsening")
            code, _, stderr = run(sample, "-o", out, "--force", "--no-optimise", *extra)
            tmtest.check(code == 0, "tissuemesh %s failed: %s" % (" ".join(extra), stderr))
            n = triangles_of(out)
            tmtest.check(compare(n), "%s: %d triangles, expected %s the default's %d" % (
                " ".join(extra), n, what, default_triangles))
        experiment = os.path.join(work, "exp")
        os.mkdir(experiment)
        segmentation = os.path.join(experiment, "segmentation.inr.gz")
        shutil.copyfile(sample, segmentation)
        check_fails([segmentation, "-o", experiment, "--force"], "holds the input", work)
        tmtest.check(os.listdir(experiment) == ["segmentation.inr.gz"],
                     "--force touched the folder that holds the input")

        check_fails([os.path.join(work, "absent.inr.gz"), "-o", os.path.join(work, "x")],
                    "does not exist", work)
        unreadable = os.path.join(work, "broken.inr.gz")
        with open(unreadable, "wb") as f:
            f.write(b"#INRIMAGE-4#{\nXDIM=10\n")
        check_fails([unreadable, "-o", os.path.join(work, "y")], "error", work)

        from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
        from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
        wavelet = vtkRTAnalyticSource()
        writer = vtkXMLImageDataWriter()
        writer.SetInputConnection(wavelet.GetOutputPort())
        floats = os.path.join(work, "intensity.vti")
        writer.SetFileName(floats)
        writer.SetDataModeToBinary()  # appended XML is unreadable by Debian's ParaView 5.11
        writer.Write()
        check_fails([floats, "-o", os.path.join(work, "z")], "not a label image", work)

        crop = os.path.join(os.environ.get("TISSUEMESH_SHARED_DATA", ""),
                            "sam-crop-114cells.inr.gz")
        if os.path.exists(crop):
            check_run(crop, os.path.join(work, "crop"), 111,
                      ["Region consistency", "Triangle quality"],
                      {"Interest point preservation": 0.99, "Cell convexity": 0.8,
                       "Region consistency (Dice)": 0.93})
        else:
            print("sam-crop-114cells.inr.gz absent from TISSUEMESH_SHARED_DATA: real-data run "
                  "skipped")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("passed")


if __name__ == "__main__":
    sys.exit(main())
