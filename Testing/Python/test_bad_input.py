"""Bad input, as a user tries it, on the `tissuemesh` command and on the filters' proxies.

Each command case must end with a non-zero exit status and exactly one line on stderr that
holds the expected words, within a time limit (no hang), with nothing left in the working
folder (no output folder, no partial folder). Each proxy case must report one error through
VTK naming the cause, leave the output empty, and leave pvpython running. A label in two
pieces must not pass silently: the command runs and warns, naming the label.
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

import tmtest

COMMAND = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
TIMEOUT = 120


def mha(path, dims, element="MET_USHORT", data=None, fmt="<H", values=None, cut=None,
        data_file="LOCAL"):
    """A MetaImage file; `values` (one per voxel, default 1 = exterior) packed with `fmt`."""
    count = dims[0] * dims[1] * dims[2]
    header = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
              "ElementSpacing = 1 1 1\nDimSize = %d %d %d\nElementType = %s\n"
              "ElementDataFile = %s\n" % (dims[0], dims[1], dims[2], element, data_file))
    if data is None:
        values = values if values is not None else [1] * min(count, 10 ** 6)
        data = struct.pack("<%d%s" % (len(values), fmt[-1]), *values)
    if cut is not None:
        data = data[:cut]
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        if data_file == "LOCAL":
            f.write(data)
    return path


def ball_labels(n=16, inner=None):
    """n^3 labels: exterior 1, a ball of label 2; `inner(x, y, z)` may give another label."""
    values = []
    for z in range(n):
        for y in range(n):
            for x in range(n):
                r2 = (x - n / 2 + 0.5) ** 2 + (y - n / 2 + 0.5) ** 2 + (z - n / 2 + 0.5) ** 2
                label = 2 if r2 <= (n / 2 - 2) ** 2 else 1
                if inner is not None:
                    label = inner(x, y, z, label)
                values.append(label)
    return values


def run(args):
    proc = subprocess.run([COMMAND] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=TIMEOUT)
    return proc.returncode, proc.stdout, proc.stderr


def command_cases(work, files):
    out = os.path.join(work, "out")
    image = files["ball"]
    return [
        ("missing file", [os.path.join(work, "absent.mha"), "-o", out], "does not exist"),
        ("empty folder as input", [files["folder"], "-o", out], "holds no image"),
        ("no reader for the suffix", [files["text"], "-o", out], "not a label image file"),
        ("empty .mha", [files["empty"], "-o", out], "incomplete"),
        (".mha cut at half", [files["cut"], "-o", out], "cut short"),
        ("DimSize larger than the data", [files["bigdim"], "-o", out], "cut short"),
        (".mhd without its .raw", [files["noraw"], "-o", out], "is missing"),
        (".mha DimSize 1e9^3", [files["hugemha"], "-o", out], "memory"),
        (".nrrd sizes 1e9^3", [files["hugenrrd"], "-o", out], "memory"),
        (".nrrd without magic", [files["badnrrd"], "-o", out], "not a NRRD"),
        (".vti extent 1e6^3", [files["hugevti"], "-o", out], "memory"),
        ("float image", [files["floats"], "-o", out], "not a label image"),
        ("negative labels", [files["negative"], "-o", out], "from 0 to 4294967295"),
        ("labels of 2^32", [files["large"], "-o", out], "from 0 to 4294967295"),
        ("64-bit MetaImage", [files["long"], "-o", out], "cannot read MET_LONG_LONG"),
        ("INR header without data", [files["inr"], "-o", out], "error"),
        ("only exterior voxels", [files["exterior"], "-o", out], "only the exterior"),
        ("one slice", [files["slice"], "-o", out], "needs a 3-D image"),
        ("huge --background-label", [image, "-o", out, "--background-label",
                                     "99999999999999999999"], "--background-label must be"),
        ("huge --random-seed", [image, "-o", out, "--random-seed", "99999999999999999999"],
         "--random-seed must be"),
        ("huge --seed (old spelling)", [image, "-o", out, "--seed", "99999999999999999999"],
         "--random-seed must be"),
        ("--iterations 10000000", [image, "-o", out, "--iterations", "10000000"],
         "--iterations must be between 0 and 100000"),
        ("--iterations abc", [image, "-o", out, "--iterations", "abc"], "not a whole number"),
        ("--maximum-step nan", [image, "-o", out, "--maximum-step", "nan"], "not a finite number"),
        ("--maximum-step 1e9", [image, "-o", out, "--maximum-step", "1e9"],
         "--maximum-step must be"),
        ("--max-step 1e9 (old spelling)", [image, "-o", out, "--max-step", "1e9"],
         "--maximum-step must be"),
        ("--planarity-weight nan", [image, "-o", out, "--planarity-weight", "nan"],
         "not a finite number"),
        ("--line-weight inf", [image, "-o", out, "--line-weight", "inf"], "not a finite number"),
        ("--quality-weight -1", [image, "-o", out, "--quality-weight", "-1"],
         "must not be negative"),
        ("--volume-constraint 5", [image, "-o", out, "--volume-constraint", "5"],
         "--volume-constraint must be between 0 and 1"),
        ("--length-unit -1", [image, "-o", out, "--length-unit", "-1"], "--length-unit must be"),
        ("--radius 0", [image, "-o", out, "--radius", "0"], "--radius must be positive"),
        ("--facet-distance -1", [image, "-o", out, "--facet-distance", "-1"],
         "--facet-distance must be"),
        ("--facet-distance 1e5", [image, "-o", out, "--facet-distance", "1e5"],
         "--facet-distance"),
        ("--facet-distance 0.01", [image, "-o", out, "--facet-distance", "0.01"],
         "--facet-distance must be 0 (automatic) or at least 0.05"),
        ("--threads -1", [image, "-o", out, "--threads", "-1"], "--threads must be"),
        ("--minimum-cell-voxels 0", [image, "-o", out, "--minimum-cell-voxels", "0"],
         "--minimum-cell-voxels must be"),
        ("--min-cell-voxels 0 (old spelling)", [image, "-o", out, "--min-cell-voxels", "0"],
         "--minimum-cell-voxels must be"),
        ("--minimum-cell-voxels huge", [image, "-o", out, "--minimum-cell-voxels", "100000000"],
         "--minimum-cell-voxels"),
        ("no output option", [image], "--output"),
    ]


def make_files(work):
    files = {}
    files["folder"] = os.path.join(work, "a-folder.mha")
    os.mkdir(files["folder"])
    files["text"] = os.path.join(work, "notes.xyz")
    open(files["text"], "w").write("hello\n")
    files["empty"] = os.path.join(work, "empty.mha")
    open(files["empty"], "wb").close()
    ball = ball_labels()
    files["sample"] = tmtest.sample_data("synthetic-meristem.inr.gz")
    files["ball"] = mha(os.path.join(work, "ball.mha"), (16, 16, 16), values=ball)
    files["cut"] = mha(os.path.join(work, "cut.mha"), (16, 16, 16), values=ball, cut=16 ** 3)
    files["slice"] = mha(os.path.join(work, "slice.mha"), (16, 16, 1), values=ball[8 * 256:9 * 256])
    files["bigdim"] = mha(os.path.join(work, "bigdim.mha"), (16, 16, 20), values=ball)
    files["noraw"] = mha(os.path.join(work, "noraw.mhd"), (16, 16, 16), values=ball,
                         data_file="noraw.raw")
    files["hugemha"] = mha(os.path.join(work, "huge.mha"), (10 ** 9,) * 3, data=b"")
    files["hugenrrd"] = os.path.join(work, "huge.nrrd")
    open(files["hugenrrd"], "w").write("NRRD0004\ntype: unsigned short\ndimension: 3\n"
                                       "sizes: 1000000000 1000000000 1000000000\n"
                                       "encoding: raw\nendian: little\n\n")
    files["badnrrd"] = os.path.join(work, "bad.nrrd")
    open(files["badnrrd"], "w").write("this is not a nrrd\n")
    files["hugevti"] = os.path.join(work, "huge.vti")
    open(files["hugevti"], "w").write(
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0">\n'
        '<ImageData WholeExtent="0 999999 0 999999 0 999999" Origin="0 0 0" Spacing="1 1 1">\n'
        '<Piece Extent="0 999999 0 999999 0 999999"><PointData></PointData></Piece>\n'
        '</ImageData>\n</VTKFile>\n')
    files["floats"] = mha(os.path.join(work, "floats.mha"), (16, 16, 16), element="MET_FLOAT",
                          fmt="<f", values=[float(v) for v in ball])
    files["negative"] = mha(os.path.join(work, "negative.mha"), (16, 16, 16),
                            element="MET_SHORT", fmt="<h",
                            values=[-5 if v == 2 else v for v in ball])
    files["long"] = mha(os.path.join(work, "long.mha"), (16, 16, 16),
                        element="MET_LONG_LONG", fmt="<q", values=ball)
    # Labels of 2^32 need 64 bits: an INR file (ParaView's MetaImage reader lacks 64-bit types).
    files["large"] = os.path.join(work, "large.inr")
    header = "#INRIMAGE-4#{\nXDIM=16\nYDIM=16\nZDIM=16\nVDIM=1\nTYPE=unsigned fixed\n" \
             "PIXSIZE=64 bits\nCPU=decm\n"
    header += "\n" * (252 - len(header)) + "##}\n"
    with open(files["large"], "wb") as f:
        f.write(header.encode("ascii"))
        f.write(struct.pack("<%dQ" % len(ball), *[2 ** 32 if v == 2 else v for v in ball]))
    files["inr"] = os.path.join(work, "header-only.inr")
    header = "#INRIMAGE-4#{\nXDIM=16\nYDIM=16\nZDIM=16\nVDIM=1\nTYPE=unsigned fixed\n" \
             "PIXSIZE=16 bits\nCPU=decm\n"
    header += "\n" * (252 - len(header)) + "##}\n"
    open(files["inr"], "w").write(header)
    files["exterior"] = mha(os.path.join(work, "exterior.mha"), (16, 16, 16),
                            values=[1] * 16 ** 3)
    # Label 2 in two pieces: two halves of the ball with a slab of label 3 between them.
    files["split"] = mha(os.path.join(work, "split.mha"), (16, 16, 16), values=ball_labels(
        inner=lambda x, y, z, label: 3 if label == 2 and 7 <= z <= 8 else label))
    return files


def check_command(work, name, args, expected):
    before = sorted(os.listdir(work))
    try:
        code, stdout, stderr = run(args)
    except subprocess.TimeoutExpired:
        return "%s: no answer within %d s" % (name, TIMEOUT)
    lines = [line for line in stderr.splitlines() if line.strip()]
    problems = []
    if code == 0:
        problems.append("exit status 0")
    if code < 0 or code >= 128:
        problems.append("killed by a signal (%d)" % code)
    if len(lines) != 1:
        problems.append("%d lines on stderr" % len(lines))
    elif expected not in lines[0]:
        problems.append("message lacks %r" % expected)
    elif "internal error" in lines[0] or re.search(r"\(0x[0-9a-fA-F]+\)", lines[0]) or \
            "Traceback" in stderr:
        problems.append("an internal error or VTK jargon")
    after = sorted(os.listdir(work))
    if after != before:
        problems.append("left %s" % sorted(set(after) - set(before)))
    print("%-32s exit %d: %s" % (name, code, lines[0] if lines else stderr.strip()[:200]))
    return "%s: %s (stderr: %r)" % (name, "; ".join(problems), stderr[-600:]) if problems else None


def check_interrupt(work, image, signum):
    before = sorted(os.listdir(work))
    proc = subprocess.Popen([COMMAND, image, "-o", os.path.join(work, "interrupted")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stdout:  # signal once the run is under way (the mesh is done)
        if line.startswith("[2/6]"):
            proc.send_signal(signum)
            break
    try:
        _, stderr = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        proc.kill()
        return "signal %d: no end within %d s" % (signum, TIMEOUT)
    lines = [line for line in stderr.splitlines() if line.strip()]
    after = sorted(os.listdir(work))
    print("signal %d: exit %d, %s" % (signum, proc.returncode, lines))
    if proc.returncode != 128 + signum or lines != ["tissuemesh: interrupted; nothing written"] \
            or after != before:
        return "signal %d: exit %d, stderr %r, left %s" % (
            signum, proc.returncode, stderr, sorted(set(after) - set(before)))
    return None


def proxy_cases(work, files):
    """(name, function returning the proxy to update, words the error must hold)."""
    from paraview import simple
    from paraview import servermanager as sm
    mesh_source = {}

    def image(path):
        return sm.sources.MetaImageReader(FileName=path) if hasattr(sm.sources,
                                                                     "MetaImageReader") \
            else simple.OpenDataFile(path)

    def mesh():
        if "mesh" not in mesh_source:
            mesh_source["mesh"] = simple.CellComplexMesher(Input=image(files["ball"]),
                                                           UseParallel=0)
        return mesh_source["mesh"]

    def optimiser(**properties):
        return lambda: simple.EnergyMeshOptimizer(Input=mesh(), **properties)

    nan, inf = float("nan"), float("inf")
    return [
        ("EnergyMeshOptimizer MaximumStep nan", optimiser(MaximumStep=nan), "MaximumStep"),
        ("EnergyMeshOptimizer MaximumStep 1e9", optimiser(MaximumStep=1e9), "MaximumStep"),
        ("EnergyMeshOptimizer PlanarityWeight nan", optimiser(PlanarityWeight=nan),
         "PlanarityWeight"),
        ("EnergyMeshOptimizer LineWeight inf", optimiser(LineWeight=inf), "LineWeight"),
        ("EnergyMeshOptimizer VolumeConstraint nan", optimiser(VolumeConstraint=nan),
         "VolumeConstraint"),
        ("EnergyMeshOptimizer LengthUnit inf", optimiser(LengthUnit=inf), "LengthUnit"),
        ("CellComplexMesher FacetDistance nan",
         lambda: simple.CellComplexMesher(Input=image(files["ball"]), FacetDistance=nan),
         "FacetDistance"),
        ("LabelGradientFilter Radius nan",
         lambda: simple.LabelGradientFilter(Input=image(files["ball"]), Radius=nan), "Radius"),
        ("LabelGradientFilter negative labels",
         lambda: simple.LabelGradientFilter(Input=image(files["negative"])), "label -5"),
        ("LabelGradientFilter labels of 2^32",
         lambda: simple.LabelGradientFilter(Input=simple.INRImageReader(FileName=files["large"])),
         "above 4294967295"),
        ("INRImageReader header without data",
         lambda: simple.INRImageReader(FileName=files["inr"]), ""),
    ]


def check_proxy(name, make, expected):
    from vtkmodules.vtkCommonCore import VTK_STRING
    from vtkmodules.util.misc import calldata_type
    proxy = make()
    algorithm = proxy.GetClientSideObject()
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message))

    tag = algorithm.AddObserver("ErrorEvent", on_error)
    executive = algorithm.GetExecutive()
    quiet = executive.AddObserver("ErrorEvent", lambda *_: None)
    algorithm.Update()
    algorithm.RemoveObserver(tag)
    executive.RemoveObserver(quiet)
    data = algorithm.GetOutputDataObject(0)
    problems = []
    if len(errors) != 1:
        problems.append("%d errors" % len(errors))
    elif expected not in errors[0]:
        problems.append("error lacks %r" % expected)
    if data is not None and data.GetNumberOfPoints() > 0:
        problems.append("the output is not empty")
    print("%-42s %s" % (name, errors[0].strip().splitlines()[-1] if errors else "no error"))
    return "%s: %s (%r)" % (name, "; ".join(problems), errors) if problems else None


def main():
    work = tempfile.mkdtemp(prefix="tissuemesh-bad-input-")
    failures = []
    cases = 0
    try:
        inputs = os.path.join(work, "inputs")
        os.mkdir(inputs)
        files = make_files(inputs)
        runs = os.path.join(work, "runs")
        os.mkdir(runs)
        for name, args, expected in command_cases(runs, files):
            cases += 1
            failure = check_command(runs, name, args, expected)
            if failure:
                failures.append(failure)

        # A label in two pieces is meshed as one cell, and the command says so.
        cases += 1
        out = os.path.join(runs, "split")
        code, stdout, stderr = run([files["split"], "-o", out, "--iterations", "2"])
        print("label in two pieces: exit %d\n%s" % (code, stdout))
        if code != 0 or "separate pieces" not in stdout or " 2(2)" not in stdout:
            failures.append("label in two pieces: exit %d, no warning naming label 2:\n%s%s" %
                            (code, stdout, stderr))
        shutil.rmtree(out, ignore_errors=True)

        # Ctrl-C and SIGTERM in the middle of a run: the promised line, the signal's exit
        # status, and no folder (partial or not) left.
        import signal
        for signum in (signal.SIGINT, signal.SIGTERM):
            cases += 1
            failure = check_interrupt(runs, files["sample"], signum)
            if failure:
                failures.append(failure)

        from paraview import simple
        tmtest.load_plugin(vars(simple))
        from vtkmodules.vtkCommonCore import vtkLogger
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        for name, make, expected in proxy_cases(work, files):
            cases += 1
            failure = check_proxy(name, make, expected)
            if failure:
                failures.append(failure)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("%d cases, %d failed" % (cases, len(failures)))
    for failure in failures:
        print("FAILED: " + failure)
    tmtest.check(cases >= 30, "the matrix has only %d cases" % cases)
    tmtest.check(not failures, "%d bad-input case(s) failed" % len(failures))
    print("passed")


if __name__ == "__main__":
    sys.exit(main())
