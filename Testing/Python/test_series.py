"""A series of images in one command, on 1 rank and under `mpiexec -n 2 pvbatch --symmetric`:
three small images (the bundled sample, a crop of it as .mha, a relabelling of it written by
the project's INR writer) and a broken file. Both runs: every image's folder holds exactly the
files of a single-image run, the broken image has no folder but a row with its message, the
exit status is 1, one progress line per image with the counts done and left, summary.csv in the
order given and criteria.png; the two summaries are equal but for the times and the ranks (with
--threads 1 the pipeline is bit-reproducible), and the 2-rank run used both ranks. A folder of
images is a series too, in natural name order."""
import csv
import os
import shutil
import subprocess
import tempfile

import numpy as np

import tmtest
from tmtest import check, load_plugin, sample_data

load_plugin(globals())
from paraview.simple import SaveData  # INRImageReader: from load_plugin
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkMetaImageWriter

BINARY = os.environ["TISSUEMESH_BINARY_DIR"]
SOURCE = os.environ["TISSUEMESH_SOURCE_DIR"]
COMMAND = os.path.join(BINARY, "bin", "tissuemesh")
SCRIPT = os.path.join(SOURCE, "Plugin", "Python", "tissuemesh-command")
SINGLE = sorted(["mesh.vtp", "mesh.ply", "initial-mesh.vtp", "tetrahedra.vtu", "quality.json",
                 "quality.csv", "cells.csv", "quality.png", "timings.json",
                 ".tissuemesh-manifest.json"])


def image_from(array, spacing):
    image = vtkImageData()
    nz, ny, nx = array.shape
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(spacing)
    scalars = numpy_to_vtk(np.ascontiguousarray(array).ravel(), deep=1)
    scalars.SetName("labels")
    image.GetPointData().SetScalars(scalars)
    return image


def clean_environment():
    """This pvpython's environment without its MPI singleton's variables, which would make a
    child mpiexec believe it runs inside this process's MPI job."""
    return {k: v for k, v in os.environ.items()
            if not k.startswith(("OMPI_", "PMIX_", "PMI_", "OPAL_", "ORTE_"))}


def run(command, env=None):
    proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=900, env=env or clean_environment())
    return proc.returncode, proc.stdout, proc.stderr


def read_summary(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def check_series(out, stdout, stderr, code, names, what):
    check(code == 1, "%s: exit status %d with a broken image (expected 1): %s" % (
        what, code, stderr[-2000:]))
    check("Traceback" not in stdout + stderr, "%s: a traceback:\n%s" % (what, stderr))
    progress = [line for line in stdout.splitlines() if " done, " in line and " left] " in line]
    check(len(progress) == len(names), "%s: %d progress lines for %d images:\n%s\n%s" % (
        what, len(progress), len(names), stdout, stderr[-3000:]))
    done = sorted(int(line.split()[0].lstrip("[")) for line in progress)
    check(done == list(range(1, len(names) + 1)), "%s: done counts %s" % (what, done))
    for line in progress:
        n_done, n_left = int(line.split()[0].lstrip("[")), int(line.split()[2])
        check(n_done + n_left == len(names), "%s: counts do not add up: %s" % (what, line))
    entries = sorted(os.listdir(out))
    good = names[:-1]
    check(entries == sorted([".tissuemesh-manifest.json", "criteria.png", "summary.csv"] + good),
          "%s: OUT holds %s" % (what, entries))
    for name in good:
        inner = sorted(os.listdir(os.path.join(out, name)))
        check(inner == SINGLE, "%s: %s/ holds %s" % (what, name, inner))
    rows = read_summary(os.path.join(out, "summary.csv"))
    check([r["image"] for r in rows] == names, "%s: summary rows %s" % (
        what, [r["image"] for r in rows]))
    for row in rows[:-1]:
        check(row["status"] == "ok" and int(row["cells"]) > 10 and row["message"] == "",
              "%s: row %s" % (what, row))
        check(row["Region consistency optimised"] and
              0 < float(row["Region consistency optimised"]) <= 1, "%s: criteria %s" % (
                  what, row))
        check(float(row["seconds total"]) > 0 and float(row["seconds mesh"]) > 0,
              "%s: stage times %s" % (what, row))
    broken = rows[-1]
    check(broken["status"] == "failed" and "broken" in broken["message"].lower() or
          "cannot read" in broken["message"].lower(), "%s: broken row %s" % (what, broken))
    check(os.path.getsize(os.path.join(out, "criteria.png")) > 10000, "%s: chart" % what)
    return rows


def comparable(rows):
    return [{k: v for k, v in row.items() if not k.startswith("seconds") and k != "rank"}
            for row in rows]


folder = tempfile.mkdtemp(prefix="tissuemesh-series-")
try:
    images = os.path.join(folder, "images")
    os.mkdir(images)
    sample = os.path.join(images, "t1-sample.inr.gz")
    shutil.copy(sample_data("synthetic-meristem.inr.gz"), sample)
    reader = INRImageReader(FileName=sample)
    reader.UpdatePipeline()
    from paraview import servermanager
    original = servermanager.Fetch(reader)
    nx, ny, nz = original.GetDimensions()
    volume = vtk_to_numpy(original.GetPointData().GetScalars()).reshape(nz, ny, nx)

    # A crop (about half the cells, some cut by the new border), as MetaImage.
    crop = os.path.join(images, "t2-crop.mha")
    writer = vtkMetaImageWriter()
    writer.SetInputData(image_from(volume[:, :, : nx * 5 // 8], original.GetSpacing()))
    writer.SetFileName(crop)
    writer.SetCompression(True)
    writer.Write()
    # The same cells under other labels (the exterior stays 1), through the INR writer.
    relabelled_path = os.path.join(images, "t10-relabelled.inr.gz")
    relabelled = volume.astype(np.uint16)
    cells = relabelled > 1
    relabelled[cells] = 1000 + 7 * relabelled[cells]
    source = servermanager.sources.TrivialProducer()
    source.GetClientSideObject().SetOutput(image_from(relabelled, original.GetSpacing()))
    SaveData(relabelled_path, proxy=source)
    broken = os.path.join(folder, "t11-broken.inr")
    with open(broken, "wb") as f:
        f.write(b"#INRIMAGE-4#{\nXDIM=10\n" + b"\n" * 100)

    paths = [sample, crop, relabelled_path, broken]
    names = ["t1-sample", "t2-crop", "t10-relabelled", "t11-broken"]

    one = os.path.join(folder, "one-rank")
    code, out1, err1 = run([COMMAND] + paths + ["-o", one, "--threads", "1"])
    print(out1)
    rows1 = check_series(one, out1, err1, code, names, "1 rank")
    check(set(r["rank"] for r in rows1) == {"0"}, "1 rank: ranks %s" % [r["rank"] for r in rows1])

    mpiexec = shutil.which("mpiexec")
    check(mpiexec is not None, "mpiexec is not installed (Debian's mpi-default-bin)")
    launcher = [mpiexec, "-n", "2"]
    version = " ".join(run([mpiexec, "--version"])[1:]).lower()
    if "open-mpi" in version or "openrte" in version or "open mpi" in version:
        launcher += ["--oversubscribe"] + (["--allow-run-as-root"] if os.getuid() == 0 else [])
    env = clean_environment()
    env["PYTHONPATH"] = os.path.join(SOURCE, "Plugin", "Python") + os.pathsep + \
        env.get("PYTHONPATH", "")
    two = os.path.join(folder, "two-ranks")
    code, out2, err2 = run(launcher + ["pvbatch", "--symmetric", SCRIPT] + paths +
                           ["-o", two, "--threads", "1"], env=env)
    print(out2)
    rows2 = check_series(two, out2, err2, code, names, "2 ranks")
    check([r["rank"] for r in rows2] == ["0", "1", "0", "1"], "2 ranks: ranks %s" % (
        [r["rank"] for r in rows2],))
    a, b = comparable(rows1), comparable(rows2)
    for r1, r2 in zip(a, b):
        r1.pop("path"), r2.pop("path")
        check(r1 == r2, "the 2-rank summary differs from the 1-rank one:\n%s\n%s" % (r1, r2))
    # Each image's results are the 1-rank run's, bit for bit.
    for name in names[:-1]:
        for result in ("quality.csv", "cells.csv"):
            with open(os.path.join(one, name, result)) as f1, \
                    open(os.path.join(two, name, result)) as f2:
                check(f1.read() == f2.read(), "%s/%s differs between the runs" % (name, result))

    # A folder is a series in natural name order (t2 before t10); an existing output folder is
    # refused without --force, and replaced with it.
    code, out3, err3 = run([COMMAND, images, "-o", one, "--threads", "1"])
    check(code == 1 and "exists already" in err3 and "Traceback" not in err3,
          "existing series folder: %d %s" % (code, err3))
    code, out3, err3 = run([COMMAND, images, "-o", one, "--threads", "1", "--force"])
    check(code == 0, "folder series failed: %s" % err3)
    rows3 = read_summary(os.path.join(one, "summary.csv"))
    check([r["image"] for r in rows3] == names[:-1], "folder order %s" % [r["image"]
                                                                         for r in rows3])
    check(sorted(os.listdir(one)) == sorted([".tissuemesh-manifest.json", "criteria.png",
                                             "summary.csv"] + names[:-1]),
          "--force left %s" % os.listdir(one))
    print("series: 1 and 2 ranks agree on %d images" % len(names))
finally:
    shutil.rmtree(folder, ignore_errors=True)
