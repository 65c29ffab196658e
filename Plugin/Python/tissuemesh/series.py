"""Many images, one command: `tissuemesh IMAGE IMAGE ... -o OUT` or `tissuemesh FOLDER -o OUT`.

Each image gets the single-image run (cli.process_image) into OUT/<image name>/, exactly the
files one image gets; OUT also holds `summary.csv` (one row per image, in the order given) and
`criteria.png` (each criterion across the images, initial and optimised).

Run alone, the images are processed one after the other. Under MPI (`mpiexec -n N pvbatch
--symmetric tissuemesh-command ...`, which the build tree's and the installed `tissuemesh` start
by themselves under `mpiexec -n N tissuemesh ...`), image i goes to rank i mod N; each rank runs
its own pipeline, and rank 0 gathers the rows and writes the summary. OUT must then be on a
file system every rank sees (as a cluster's shared home or scratch is).

An image that fails stops nothing: its folder is not written, its row carries the message, and
the exit status is 1. One line per finished image says how many are done and how many left.
"""
import csv
import math
import os
import re
import sys
import time

#: File name endings of the images a folder is searched for (longest first where they overlap).
IMAGE_SUFFIXES = (".inr.gz", ".inr", ".h5", ".hdf5", ".mha", ".mhd", ".nrrd", ".nhdr", ".vti",
                  ".tiff", ".tif")

STAGES = ("read", "gradient", "mesh", "optimise", "quality", "write", "total")
_PROGRESS = ".progress"


class SeriesError(ValueError):
    """The series cannot start (no image, two images with one name, ...)."""


def image_name(path):
    """The image's file name without its image suffix: OUT/<this>/ holds its outputs."""
    base = os.path.basename(os.path.normpath(path))
    for suffix in IMAGE_SUFFIXES:
        if base.lower().endswith(suffix) and len(base) > len(suffix):
            return base[:-len(suffix)]
    return base


def _natural_key(text):
    """Sorts t2 before t10, as a time series is numbered."""
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", text)]


def collect_images(inputs):
    """The images of `inputs` (files, and the images of folders in natural name order), in the
    order given. Raises SeriesError when there is none or two share a name."""
    images = []
    for item in inputs:
        if os.path.isdir(item):
            found = [os.path.join(item, n) for n in os.listdir(item)
                     if n.lower().endswith(IMAGE_SUFFIXES) and not n.startswith(".") and
                     os.path.isfile(os.path.join(item, n))]
            if not found:
                raise SeriesError("folder %s holds no image (%s)" % (
                    item, ", ".join(IMAGE_SUFFIXES)))
            images.extend(sorted(found, key=lambda p: _natural_key(os.path.basename(p))))
        else:
            images.append(item)
    seen = {}
    for path in images:
        name = image_name(path)
        if name in seen:
            raise SeriesError("two images would write into the same folder %s: %s and %s" % (
                name, seen[name], path))
        seen[name] = path
    return images


class Ranks:
    """This process's rank among the MPI processes that share the series (1 without MPI)."""

    def __init__(self):
        self.rank, self.size, self.comm, self.note = 0, 1, None, None
        try:
            from vtkmodules.vtkParallelCore import vtkMultiProcessController
            from paraview.modules.vtkRemotingCore import vtkProcessModule
        except ImportError:
            return
        controller = vtkMultiProcessController.GetGlobalController()
        processes = controller.GetNumberOfProcesses() if controller else 1
        if processes <= 1:
            return
        module = vtkProcessModule.GetProcessModule()
        if module is None or not module.GetSymmetricMPIMode():
            # pvbatch without --symmetric runs the script on rank 0 only: the others serve
            # ParaView's parallel pipeline and would never answer.
            self.note = ("pvbatch runs this script on rank 0 only; add --symmetric to spread the "
                         "images over the %d ranks" % processes)
            return
        from mpi4py import MPI
        self.comm = MPI.COMM_WORLD
        self.rank, self.size = self.comm.Get_rank(), self.comm.Get_size()

    def mine(self, count):
        return [i for i in range(count) if i % self.size == self.rank]

    def bcast(self, value):
        return self.comm.bcast(value, root=0) if self.comm else value

    def gather(self, value):
        return self.comm.gather(value, root=0) if self.comm else [value]

    def finish(self, status):
        """Under MPI, ends this process with `status` once every rank is done. pvbatch turns a
        script's sys.exit into an exit without MPI_Finalize, which makes mpiexec kill the other
        ranks and report a crash; finalising here and leaving at once keeps the status."""
        if self.comm is None:
            return status
        from mpi4py import MPI
        self.comm.Barrier()
        for stream in (sys.__stdout__, sys.__stderr__, sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        MPI.Finalize()
        os._exit(status)


def _say(line, stream=None):
    stream = stream or sys.__stdout__ or sys.stdout
    stream.write(line + "\n")
    stream.flush()


def _row(name, path, rank):
    return {"image": name, "path": os.path.abspath(path), "status": "failed", "message": "",
            "cells": None, "cells missing": None, "criteria": [], "seconds": {}, "rank": rank}


def _fill_row(row, result):
    mesh = result["mesh"]
    labels = mesh.GetFieldData().GetArray("Labels")
    missing = mesh.GetFieldData().GetArray("MissingLabels")
    row["cells"] = labels.GetNumberOfTuples() if labels is not None else 0
    row["cells missing"] = missing.GetNumberOfTuples() if missing is not None else 0
    initial = {r["criterion"]: r for r in result["criteria"]["initial"]}
    for r in result["criteria"]["optimised"]:
        first = initial.get(r["criterion"], {})
        row["criteria"].append((r["criterion"],
                                first.get("value") if first.get("computed") else None,
                                r["value"] if r["computed"] else None))
    row["seconds"] = {k: result["timings"].get(k) for k in STAGES}
    row["status"] = "ok"


def _process(args, index, path, staging, rank, total):
    """One image of the series into staging/<name>/; returns its summary row."""
    from tissuemesh import cli, output_folder, pipeline
    name = image_name(path)
    row = _row(name, path, rank)
    start = time.perf_counter()
    folder = None
    try:
        if not os.path.isfile(path):
            raise pipeline.PipelineError("input file %s does not exist" % path)
        folder = output_folder.OutputFolder(os.path.join(staging, name), inputs=[path])
        result = cli.process_image(args, path, folder, start, log=lambda line: None)
        _fill_row(row, result)
    except (pipeline.PipelineError, OSError, ValueError) as error:
        row["message"] = str(error)
    except KeyboardInterrupt:
        if folder is not None:
            folder.discard()
        raise
    except Exception as error:  # one image's failure must not stop the others
        row["message"] = "internal error: %s: %s" % (type(error).__name__, error)
    if row["status"] != "ok" and folder is not None:
        folder.discard()
    row["seconds"]["total"] = time.perf_counter() - start
    done = _count_done(staging, index)
    what = ("%d cells" % row["cells"]) + (
        ", %d not meshed" % row["cells missing"] if row["cells missing"] else "") \
        if row["status"] == "ok" else "FAILED: " + row["message"]
    _say("[%d done, %d left] %s (rank %d, %.1f s): %s" % (
        done, total - done, name, rank, row["seconds"]["total"], what))
    return row


def _count_done(staging, index):
    """Marks image `index` done and counts the images every rank has finished (a file per
    image in the series' staging folder, which every rank sees)."""
    progress = os.path.join(staging, _PROGRESS)
    os.makedirs(progress, exist_ok=True)
    with open(os.path.join(progress, str(index)), "w"):
        pass
    return len(os.listdir(progress))


def _remove_progress(staging):
    progress = os.path.join(staging, _PROGRESS)
    if os.path.isdir(progress):
        for entry in os.listdir(progress):
            if entry.isdigit():
                os.remove(os.path.join(progress, entry))
        os.rmdir(progress)


def _discard(folder):
    """Removes the series' staging folder: the images' folders (their own files only), then the
    series' files."""
    from tissuemesh import output_folder
    if folder is None or not os.path.isdir(folder.staging):
        return
    _remove_progress(folder.staging)
    for entry in os.listdir(folder.staging):
        path = os.path.join(folder.staging, entry)
        if os.path.isdir(path) and not os.path.islink(path) and \
                os.path.isfile(os.path.join(path, output_folder.MANIFEST)) and \
                not output_folder.foreign_entries(path):
            output_folder._remove_owned(path)
            os.rmdir(path)
    folder.discard()


def _criteria_names(rows):
    names = []
    for row in rows:
        for criterion, _initial, _optimised in row["criteria"]:
            if criterion not in names:
                names.append(criterion)
    return names


def _text(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def write_summary(rows, path):
    """summary.csv: image, status, message, cells, cells missing, each criterion initial and
    optimised, the seconds of each stage, the rank."""
    names = _criteria_names(rows)
    header = ["image", "path", "status", "message", "cells", "cells missing"]
    for criterion in names:
        header += ["%s initial" % criterion, "%s optimised" % criterion]
    header += ["seconds %s" % stage for stage in STAGES] + ["rank"]
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            values = {c: (i, o) for c, i, o in row["criteria"]}
            line = [row["image"], row["path"], row["status"], row["message"],
                    _text(row["cells"]), _text(row["cells missing"])]
            for criterion in names:
                initial, optimised = values.get(criterion, (None, None))
                line += [_text(initial), _text(optimised)]
            line += [_text(row["seconds"].get(stage)) for stage in STAGES] + [row["rank"]]
            writer.writerow(line)


def write_chart(rows, path, title=None):
    """criteria.png: one panel per criterion, its initial and optimised values across the images
    in the series' order, and its target; a failed image leaves a gap."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from tissuemesh.spider import CRITERIA, DEFAULT_TARGET
    names = [n for n in CRITERIA if n in _criteria_names(rows)] or list(CRITERIA)
    columns = 4
    lines = int(math.ceil(len(names) / float(columns)))
    width = max(12.0, 0.35 * len(rows) * columns)
    figure = Figure(figsize=(width, 3.2 * lines + 0.8), dpi=100)
    FigureCanvasAgg(figure)
    x = list(range(len(rows)))
    labels = [row["image"] for row in rows]
    for k, criterion in enumerate(names):
        axes = figure.add_subplot(lines, columns, k + 1)
        for which, style, label in ((1, "o--", "initial mesh"), (2, "o-", "optimised mesh")):
            y = []
            for row in rows:
                values = {c[0]: c for c in row["criteria"]}
                value = values.get(criterion, (None, None, None))[which]
                y.append(float("nan") if value is None else value)
            axes.plot(x, y, style, label=label, markersize=4)
        axes.axhline(DEFAULT_TARGET, color="green", linestyle=":", linewidth=1, label="target")
        axes.set_title(criterion, fontsize=10)
        axes.set_ylim(0.0, 1.05)
        axes.set_xticks(x)
        axes.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
        if k == 0:
            axes.legend(fontsize=7, loc="lower left")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, format="png")


def main(args):
    """The series: returns the exit status (0 all images done, 1 one failed or the series could
    not start, 130 interrupted); under MPI, every rank leaves with it from here."""
    ranks = Ranks()
    return ranks.finish(_series(args, ranks))


def _series(args, ranks):
    from tissuemesh import cli, output_folder
    start = time.perf_counter()
    setup = {"error": None, "staging": None, "images": []}
    folder = None
    if ranks.rank == 0:
        try:
            setup["images"] = collect_images(args.inputs)
            folder = output_folder.OutputFolder(args.output, overwrite=args.force,
                                                inputs=setup["images"])
            setup["staging"] = folder.staging
        except (SeriesError, OSError) as error:
            setup["error"] = str(error)
        if ranks.note:
            _say("tissuemesh: note: %s" % ranks.note, sys.stderr)
    setup = ranks.bcast(setup)
    if setup["error"]:
        if ranks.rank == 0:
            _say("tissuemesh: error: %s" % setup["error"], sys.stderr)
        return 1
    images = setup["images"]
    rows = []
    try:
        cli.prepare(args)
        if ranks.rank == 0:
            _say("series: %d images on %d rank%s into %s" % (
                len(images), ranks.size, "s" if ranks.size > 1 else "", os.path.abspath(
                    args.output)))
        for index in ranks.mine(len(images)):
            rows.append((index, _process(args, index, images[index], setup["staging"],
                                         ranks.rank, len(images))))
    except KeyboardInterrupt:
        _discard(folder)
        _say("tissuemesh: interrupted; nothing written", sys.stderr)
        return 130
    except Exception as error:  # the plugin did not load: every image would fail alike
        rows = [(i, dict(_row(image_name(p), p, ranks.rank), message=str(error)))
                for i, p in enumerate(images) if i % ranks.size == ranks.rank]
    gathered = ranks.gather(rows)
    if ranks.rank != 0:
        return 0  # rank 0 reports for everyone
    ordered = [row for _, row in sorted((item for part in gathered for item in part),
                                        key=lambda item: item[0])]
    try:
        _remove_progress(folder.staging)
        for row in ordered:
            if row["status"] == "ok":
                folder.file(row["image"])  # the image's own folder, with its own manifest
        write_summary(ordered, folder.file("summary.csv"))
        write_chart(ordered, folder.file("criteria.png"), title="%d images" % len(ordered))
        folder.commit()
    except Exception as error:
        _discard(folder)
        _say("tissuemesh: error: the series' summary could not be written: %s" % error,
             sys.stderr)
        return 1
    failed = [row for row in ordered if row["status"] != "ok"]
    _say("series done in %.1f s: %d images, %d failed%s; summary %s" % (
        time.perf_counter() - start, len(ordered), len(failed),
        (" (" + ", ".join(row["image"] for row in failed) + ")") if failed else "",
        os.path.join(folder.path, "summary.csv")))
    return 1 if failed else 0
