"""The TissueMesh pipeline in pvpython: label image -> optimised, scored tissue mesh.

    image --> LabelGradientFilter --(field, corners)--+
      |                                               v
      +--> CellComplexMesher --(mesh)--> EnergyMeshOptimizer --> TissueQualityMetrics
                                 |                                      ^
                                 +---------- TissueQualityMetrics ------+ (initial vs optimised)

`run()` creates each filter as a server-manager proxy (so that it has the plugin's documented
defaults) but connects and updates the VTK algorithms themselves, one stage at a time, so that
each stage can be timed and its errors reported by name, and ParaView gathers no data
information the command does not need. It runs in the built-in session that pvpython starts by
default. The stages run in the order that keeps the least memory at once (mesh before gradient;
the field released before the quality stage).
"""
import os
import sys
import time

from paraview import simple

# The stage properties that run() takes as parameters, in the order of quality.json's record.
# Each is the key snake_case(property) of run()'s parameters and the command's option
# --kebab-case(property); its default is the proxy's (the plugin's XML, which
# test_xml_defaults checks against the C++ default). The label of the exterior is given to every
# stage; the mesher's proxy holds its default.
PARAMETERS = (("CellComplexMesher", "BackgroundLabel"), ("LabelGradientFilter", "Radius"),
              ("CellComplexMesher", "FacetDistance"), ("CellComplexMesher", "SurfaceEdgeLength"),
              ("CellComplexMesher", "MinimumCellVoxels"),
              ("CellComplexMesher", "RandomSeed"), ("EnergyMeshOptimizer", "Iterations"),
              ("EnergyMeshOptimizer", "MaximumStep"), ("EnergyMeshOptimizer", "AdaptiveStep"),
              ("EnergyMeshOptimizer", "LengthUnit"), ("EnergyMeshOptimizer", "GradientWeight"),
              ("EnergyMeshOptimizer", "VolumeConstraint"),
              ("EnergyMeshOptimizer", "PlanarityWeight"), ("EnergyMeshOptimizer", "LineWeight"),
              ("EnergyMeshOptimizer", "QualityWeight"), ("EnergyMeshOptimizer", "SizeWeight"))


def parameter_key(name):
    """run()'s parameter key of a property: MinimumCellVoxels -> minimum_cell_voxels."""
    import re
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def option_name(name):
    """The command's option of a property: MinimumCellVoxels -> --minimum-cell-voxels."""
    return "--" + parameter_key(name).replace("_", "-")


def _parameter_properties():
    """(key, server-manager property) of each of PARAMETERS, on new proxies (the plugin must be
    loaded)."""
    from paraview import servermanager
    proxies = {}
    for stage, name in PARAMETERS:
        if stage not in proxies:
            proxies[stage] = getattr(servermanager.filters, stage)()
        yield parameter_key(name), proxies[stage].GetProperty(name)


def defaults():
    """run()'s parameters with their defaults, read from new proxies, in the order of
    PARAMETERS."""
    return {key: prop.GetData() for key, prop in _parameter_properties()}


def ranges():
    """{key: (lowest, highest)} of the parameters whose proxy property has a range domain (None
    for an open end): the XML's ranges, which test_xml_defaults checks against the C++ clamps."""
    found = {}
    for key, prop in _parameter_properties():
        domain = prop.SMProperty.GetDomain("range")
        if domain is None or not hasattr(domain, "GetMinimumExists"):
            continue
        found[key] = (domain.GetMinimum(0) if domain.GetMinimumExists(0) else None,
                      domain.GetMaximum(0) if domain.GetMaximumExists(0) else None)
    return found


PROXIES = ("INRImageReader", "HDF5LabelImageReader", "LabelGradientFilter", "CellComplexMesher",
           "EnergyMeshOptimizer", "TissueQualityMetrics")


# Cell labels are unsigned 32-bit ids (as segmentation tools and mesh.ply store them); 0 and
# the background label are the exterior.
MAXIMUM_LABEL = 2 ** 32 - 1


def abbreviate_lists(text, keep=20):
    """Shortens each run of more than `keep` space-separated numbers (or number(count) items)
    in a message to its first `keep` items and the count of the others."""
    import re

    def shorten(match):
        items = match.group(0).split(" ")
        return " ".join(items[:keep]) + " ... (%d more)" % (len(items) - keep)
    return re.sub(r"-?\d+(\(\d+\))?( -?\d+(\(\d+\))?){%d,}" % keep, shorten, text)


class PipelineError(RuntimeError):
    """A stage failed; the message names the stage and says why."""


def plugin_loaded():
    return all(hasattr(simple, name) for name in PROXIES)


def ensure_plugin(path=None):
    """Loads the TissueMesh plugin unless ParaView already did (installed plugins load at start)."""
    if plugin_loaded():
        return
    candidates = [path, os.environ.get("TISSUEMESH_PLUGIN")]
    here = os.path.dirname(os.path.abspath(__file__))
    for up in ("..", "../..", "../../.."):
        for libdir in ("lib", "lib/x86_64-linux-gnu", "lib64"):
            candidates.append(os.path.join(here, up, libdir, "paraview-5.11", "plugins",
                                           "TissueMesh", "TissueMesh.so"))
    for candidate in candidates:
        if candidate and os.path.exists(candidate):
            simple.LoadPlugin(os.path.abspath(candidate), remote=False, ns=vars(simple))
            if plugin_loaded():
                return
    raise PipelineError("the TissueMesh plugin is not loaded and was not found; set "
                        "TISSUEMESH_PLUGIN to the path of TissueMesh.so or pass --plugin")


class _ErrorCollector:
    """Collects the VTK error messages of one algorithm (instead of printing them)."""

    def __init__(self, proxy):
        from vtkmodules.vtkCommonCore import VTK_STRING
        from vtkmodules.util.misc import calldata_type
        self.messages = []
        self.algorithm = proxy.GetClientSideObject()

        @calldata_type(VTK_STRING)
        def on_error(_obj, _event, message):
            self.messages.append(_clean_vtk_message(message))

        self.tags = [(self.algorithm, self.algorithm.AddObserver("ErrorEvent", on_error))]
        self.warnings = []
        self.executive_messages = []

        # The executive adds a generic "returned failure for request" error of its own; keep it
        # only as a fallback when the algorithm said nothing.
        @calldata_type(VTK_STRING)
        def on_executive_error(_obj, _event, message):
            self.executive_messages.append(_clean_vtk_message(message))

        executive = self.algorithm.GetExecutive()
        self.tags.append((executive, executive.AddObserver("ErrorEvent", on_executive_error)))

        @calldata_type(VTK_STRING)
        def on_warning(_obj, _event, message):
            self.warnings.append(_clean_vtk_message(message))

        self.tags.append((self.algorithm, self.algorithm.AddObserver("WarningEvent", on_warning)))

    def close(self):
        for obj, tag in self.tags:
            obj.RemoveObserver(tag)


class captured_vtk_output:
    """Context manager: VTK's messages go to a string instead of the terminal, so that a failure
    is reported once, by the pipeline, with the filter's own words (see last_error())."""

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow
        # ParaView also logs errors to stderr through vtkLogger: silence that sink meanwhile.
        self.verbosity = vtkLogger.GetCurrentVerbosityCutoff()
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
        self.previous = vtkOutputWindow.GetInstance()
        self.previous.Register(None)
        self.window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self.window)
        return self

    def last_error(self):
        """The text of the last error VTK reported, without its file/line/object prefix."""
        text = self.window.GetOutput()
        errors = [chunk for chunk in text.split("ERROR: ") if chunk.strip()]
        if "ERROR: " not in text or not errors:
            return None
        message = errors[-1].strip().splitlines()[-1]
        return message.split("): ", 1)[-1].strip()

    def error_since(self, position):
        """The last error reported after `position` characters of output, or None."""
        text = (self.window.GetOutput() or "")[position:]
        errors = [chunk for chunk in text.split("ERROR: ")[1:] if chunk.strip()]
        if not errors:
            return None
        return _plain_message(errors[-1])

    def __exit__(self, *exc):
        from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow
        vtkOutputWindow.SetInstance(self.previous)
        vtkLogger.SetStderrVerbosity(self.verbosity)
        self.previous.UnRegister(None)
        return False


def _plain_message(text):
    """The words of a VTK message: without its "ERROR: In file, line N" line and without the
    "ClassName (0x55...): " prefixes that VTK and ParaView put before the text."""
    import re
    lines = [line.strip() for line in str(text).strip().splitlines()]
    lines = [line for line in lines if line and not re.match(r"(ERROR|Warning|Generic Warning)?"
                                                              r":? ?In .*, line \d+$", line)]
    text = " ".join(lines) if lines else str(text).strip()
    prefix = re.compile(r"^(ERROR: |Warning: )?[\w:]+ \(0x[0-9a-fA-F]+\): ")
    while prefix.match(text):
        text = prefix.sub("", text, count=1)
    own = re.compile(r"^(CellComplexMesher|LabelGradientFilter|EnergyMeshOptimizer|"
                     r"TissueQualityMetrics|INRImageReader): ")
    return own.sub("", text)


def _clean_vtk_message(message):
    """Keeps the text of a vtkErrorMacro message, without the file/line/object prefix."""
    return _plain_message(message)


class _CapturedStderr:
    """Context manager: what C++ code writes to file descriptor 2 meanwhile goes to a temporary
    file. CGAL prints each of its warnings as ten lines ("CGAL warning: check violation!",
    expression, file, line, explanation); cgal_warnings() gives one line each, and any other text
    is passed on to the terminal as it was."""

    def __enter__(self):
        import tempfile
        sys.stderr.flush()
        self.file = tempfile.TemporaryFile()
        self.saved = os.dup(2)
        os.dup2(self.file.fileno(), 2)
        return self

    def __exit__(self, *exc):
        os.dup2(self.saved, 2)
        os.close(self.saved)
        self.file.seek(0)
        self.text = self.file.read().decode("utf-8", "replace")
        self.file.close()
        other = self._other_text()
        if other.strip():
            sys.stderr.write(other)
            sys.stderr.flush()
        return False

    def _blocks(self):
        import re
        return list(re.finditer(r"CGAL warning: (?P<what>[^\n]*)\n(?P<body>(?:(?:Expr|File|Line|"
                                r"Explanation|Refer)[^\n]*\n?)*)", self.text))

    def _other_text(self):
        text = self.text
        for block in reversed(self._blocks()):
            text = text[:block.start()] + text[block.end():]
        return text

    def cgal_warnings(self):
        found = []
        for block in self._blocks():
            explanation = [line.split(":", 1)[1].strip() for line in
                           block.group("body").splitlines() if line.startswith("Explanation")]
            line = explanation[0] if explanation and explanation[0] else block.group("what")
            if line not in found:
                found.append(line)
        return found


def _update(proxy, stage, log):
    """Updates one proxy's algorithm, raising PipelineError with its own message on failure."""
    collector = _ErrorCollector(proxy)
    stderr = _CapturedStderr()
    try:
        start = time.perf_counter()
        from tissuemesh import interrupts
        with stderr, interrupts.deferred():
            proxy.GetClientSideObject().Update()
        elapsed = time.perf_counter() - start
    finally:
        collector.close()
    for warning in stderr.cgal_warnings():
        log("  warning (%s): CGAL: %s" % (stage, warning))
    for warning in collector.warnings:
        log("  warning (%s): %s" % (stage, abbreviate_lists(warning)))
    if collector.messages:
        raise PipelineError("%s failed: %s" % (stage, abbreviate_lists(collector.messages[0])))
    if collector.executive_messages:
        raise PipelineError("%s failed (no message from the filter)" % stage)
    return elapsed


def _select_labels(proxy, array):
    """Names the label array explicitly (the image's own scalars), where the filter asks."""
    if array and proxy.GetProperty("SelectInputScalars") is not None:
        proxy.SetPropertyWithName("SelectInputScalars", array)


def output(proxy, port=0):
    """The VTK data object of a proxy's output port (built-in session)."""
    return proxy.GetClientSideObject().GetOutputDataObject(port)


def new_filter(name, inputs=(), **properties):
    """A TissueMesh filter as a proxy with `properties`, its VTK algorithm connected to
    `inputs` (a list of (proxy, output port), one per input port) without ParaView's domains."""
    from paraview import servermanager
    from tissuemesh import interrupts
    group = servermanager.filters if hasattr(servermanager.filters, name) else \
        servermanager.sources
    # A signal that lands inside ParaView's proxy constructor leaves a half-built proxy whose
    # deletion fails noisily: it is raised once the proxy is whole.
    with interrupts.deferred():
        proxy = getattr(group, name)(**properties)
    algorithm = proxy.GetClientSideObject()
    for port, (upstream, upstream_port) in enumerate(inputs):
        if upstream is not None:
            algorithm.SetInputConnection(
                port, upstream.GetClientSideObject().GetOutputPort(upstream_port))
    return proxy


def read_image(path, messages=None, dataset=""):
    """A reader proxy for a label image: INR and HDF5 (PlantSeg) through the plugin, TIFF through
    VTK's 3-D TIFF reader, other formats through ParaView. The file's header is checked first
    (imagefiles.check_header). `messages` is unused and kept for callers. `dataset` names an
    HDF5 file's label dataset; empty, the reader picks the first 3-D integer dataset whose name
    suggests labels."""
    from tissuemesh import imagefiles
    try:
        imagefiles.check_input_path(path)
        imagefiles.check_header(path)
    except imagefiles.ImageFileError as error:
        raise PipelineError(str(error))
    if not path.lower().endswith(imagefiles.SUFFIXES):
        raise PipelineError("%s: not a label image file the command reads (%s)" %
                            (path, imagefiles.SUPPORTED))
    what = imagefiles.kind(path)
    if what == "inr":
        return new_filter("INRImageReader", FileName=path)
    if what == "hdf5":
        return new_filter("HDF5LabelImageReader", FileName=path, DatasetName=dataset or "")
    from tissuemesh import interrupts
    if what == "tiff":
        from paraview import servermanager
        with interrupts.deferred():  # as in new_filter
            return servermanager.sources.TIFFReader(FileName=path)
    try:
        with interrupts.deferred():
            reader = simple.OpenDataFile(path)
    except RuntimeError:
        reader = None
    if reader is None or reader.GetXMLName() in UNFIT_READERS:
        raise PipelineError("%s: ParaView has no reader for this kind of file; label images are "
                            "%s" % (path, imagefiles.SUPPORTED))
    return reader


# Readers that ParaView picks for files it cannot otherwise place (they read no label image).
UNFIT_READERS = ("PLOT3DReader", "GDALRasterReader")


def _check_label_image(image, path, messages=None):
    from vtkmodules.vtkCommonDataModel import vtkImageData
    if not isinstance(image, vtkImageData):
        raise PipelineError("%s is not an image (read as %s)" % (path, image.GetClassName()))
    scalars = image.GetPointData().GetScalars()
    if scalars is None and image.GetPointData().GetNumberOfArrays() > 0:
        scalars = image.GetPointData().GetArray(0)
    if scalars is None or image.GetNumberOfPoints() == 0 or scalars.GetNumberOfTuples() == 0:
        reason = messages.last_error() if messages is not None else None
        raise PipelineError("cannot read %s: %s" % (path, reason) if reason else
                            "%s holds no voxel values" % path)
    if _is_floating(scalars):
        raise PipelineError("%s is not a label image: its voxels are %s, not integers" %
                            (path, scalars.GetDataTypeAsString()))
    if scalars.GetNumberOfComponents() != 1:
        raise PipelineError("%s is not a label image: %d values per voxel" %
                            (path, scalars.GetNumberOfComponents()))
    dims = image.GetDimensions()
    if min(dims) < 2:
        raise PipelineError("%s is %d x %d x %d voxels: a tissue needs a 3-D image, with at least "
                            "2 voxels along each axis" % ((path,) + tuple(dims)))
    return scalars


def label_range(scalars):
    """The smallest and largest label, as whole numbers. numpy scans the voxels: ParaView's own
    readers (MetaImage, NRRD, TIFF) leave the range to VTK's generic scan, which Debian's VTK
    runs unoptimised, and which returns doubles, inexact above 2^53."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    try:
        values = vtk_to_numpy(scalars)
    except (TypeError, ValueError, AttributeError, AssertionError):  # bits, or another layout
        lo, hi = scalars.GetRange()
        return int(lo), int(hi)
    return int(values.min()), int(values.max())


def return_free_memory():
    """Gives the free pages of the C heap back to the system (glibc's malloc_trim): the mesher
    frees about 110 MB of CGAL's work memory on a 63 M-voxel image, which the field, mapped on
    its own, cannot reuse. Elsewhere it does nothing."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def print_progress(line):
    """Writes a progress line to the process's real standard output: pvpython routes Python's
    sys.stdout through VTK's output window, which run() captures."""
    stream = sys.__stdout__ or sys.stdout
    stream.write(line + "\n")
    stream.flush()


def run(path, params=None, log=print_progress, optimise=True):
    """Runs every stage on the label image at `path`.

    Returns a dict with the proxies, their VTK outputs and the wall time of each stage.
    """
    with captured_vtk_output() as messages:
        return _run(path, params, log, optimise, messages)


def _run(path, params, log, optimise, messages):
    p = defaults()
    p.update(params or {})
    timings = {}
    total = 0.0

    def stage_line(index, name, seconds, text):
        log("[%d/6] %-9s %6.2f s  %s" % (index, name, seconds, text))

    # hdf5_dataset is no stage property: "" = automatic
    reader = read_image(path, messages, p.get("hdf5_dataset", ""))
    before = len(messages.window.GetOutput() or "")
    t = _update(reader, "reading", log)
    image = output(reader)
    from tissuemesh import imagefiles
    try:
        imagefiles.check_read(image, path, messages.error_since(before))
    except imagefiles.ImageFileError as error:
        raise PipelineError(str(error))
    scalars = _check_label_image(image, path, messages)
    lo, hi = label_range(scalars)
    if lo < 0 or hi > MAXIMUM_LABEL:
        raise PipelineError("%s holds label %d: cell labels must be whole numbers from 0 to %d"
                            % (path, lo if lo < 0 else hi, MAXIMUM_LABEL))
    dims = image.GetDimensions()
    timings["read"] = t
    stage_line(1, "read", t, "%s: %dx%dx%d voxels, labels %d..%d" %
               (os.path.basename(path), dims[0], dims[1], dims[2], lo, hi))

    labels_array = ["POINTS", scalars.GetName()] if scalars.GetName() else None
    # The mesher runs before the gradient: its transient memory (about 340 MB on a 63 M-voxel
    # image) then comes before the field (4 bytes per voxel) exists, not on top of it.
    mesher = new_filter("CellComplexMesher", [(reader, 0)], FacetDistance=p["facet_distance"],
                        SurfaceEdgeLength=p["surface_edge_length"],
                        BackgroundLabel=p["background_label"],
                        MinimumCellVoxels=p["minimum_cell_voxels"],
                        RandomSeed=p["random_seed"],
                        **({"UseParallel": p["use_parallel"]} if "use_parallel" in p else {}),
                        **({"ProtectJunctions": p["protect_junctions"]}
                           if "protect_junctions" in p else {}),
                        **({"CoarsenSurface": p["coarsen_surface"]}
                           if "coarsen_surface" in p else {}))
    _select_labels(mesher, labels_array)
    t = _update(mesher, "meshing", log)
    timings["mesh"] = t
    initial = output(mesher, 0)
    labels = initial.GetFieldData().GetArray("Labels")
    missing = initial.GetFieldData().GetArray("MissingLabels")
    ncells = labels.GetNumberOfTuples() if labels is not None else 0
    nmissing = missing.GetNumberOfTuples() if missing is not None else 0
    lines = initial.GetFieldData().GetArray("JunctionLabels")
    stage_line(2, "mesh", t, "%d vertices, %d triangles, %d cells%s%s" % (
        initial.GetNumberOfPoints(), initial.GetNumberOfCells(), ncells - nmissing,
        (", %d junction lines protected" % lines.GetNumberOfTuples()) if lines is not None else "",
        (" (%d of the image's %d cells not meshed: see MissingLabels)" % (nmissing, ncells))
        if nmissing else ""))
    return_free_memory()

    # The junction lines of port 2 and the field's vectors are for looking at: the mesher finds
    # its own lines, and the optimiser reads the field alone (the vectors would take 0.75 GB on
    # a 63 M-voxel image).
    gradient = new_filter("LabelGradientFilter", [(reader, 0)], Radius=p["radius"],
                          BackgroundLabel=p["background_label"], ComputeJunctionLines=0,
                          ComputeGradientVectors=0)
    _select_labels(gradient, labels_array)
    t = _update(gradient, "the pseudo-gradient", log)
    timings["gradient"] = t
    corners = output(gradient, 1)
    stage_line(3, "gradient", t, "pseudo-gradient field and %d image cell corners" %
               corners.GetNumberOfPoints())

    if optimise:
        optimiser = new_filter(
            "EnergyMeshOptimizer", [(mesher, 0), (gradient, 0), (gradient, 1)],
            Iterations=p["iterations"], MaximumStep=p["maximum_step"],
            AdaptiveStep=p["adaptive_step"], LengthUnit=p["length_unit"], GradientWeight=p["gradient_weight"],
            VolumeConstraint=p["volume_constraint"], PlanarityWeight=p["planarity_weight"],
            LineWeight=p["line_weight"], QualityWeight=p["quality_weight"],
            SizeWeight=p["size_weight"], BackgroundLabel=p["background_label"])
        t = _update(optimiser, "optimisation", log)
        timings["optimise"] = t
        stage_line(4, "optimise", t, "%d iterations" % p["iterations"])
        final_proxy = optimiser
    else:
        timings["optimise"] = 0.0
        stage_line(4, "optimise", 0.0, "skipped")
        final_proxy = mesher
    # Nothing reads the field from here on: its memory goes back before the quality stage (the
    # corners, port 1, stay; a later request of port 0 would compute it again).
    output(gradient, 0).ReleaseData()

    t0 = time.perf_counter()
    # What the image itself reaches is the same for both meshes: measured once, with the final.
    quality_initial = new_filter("TissueQualityMetrics", [(mesher, 0), (reader, 0), (gradient, 1)],
                                 BackgroundLabel=p["background_label"], ComputeImageReference=0)
    _select_labels(quality_initial, labels_array)
    _update(quality_initial, "quality (initial mesh)", log)
    quality_final = new_filter("TissueQualityMetrics",
                               [(final_proxy, 0), (reader, 0), (gradient, 1)],
                               BackgroundLabel=p["background_label"])
    _select_labels(quality_final, labels_array)
    _update(quality_final, "quality (optimised mesh)", log)
    t = time.perf_counter() - t0
    timings["quality"] = t
    criteria = {"initial": criteria_rows(output(quality_initial, 0)),
                "optimised": criteria_rows(output(quality_final, 0))}
    marks = {"initial": corner_counts(output(quality_initial, 0)),
               "optimised": corner_counts(output(quality_final, 0))}
    refinement = refinement_of(initial)
    short = ("region", "corners", "convexity", "angles", "triangles", "sizes", "lightness")
    stage_line(5, "quality", t, "optimised: " + ", ".join(
        "%s %s" % (name, ("%.2f" % row["value"]) if row["computed"] else "n/a")
        for name, row in zip(short, criteria["optimised"][:7])) + summary_notes(
            marks["optimised"], refinement))

    return {
        "params": p,
        "image": image,
        "corners": corners,
        "initial_mesh": initial,
        "mesh": output(final_proxy, 0),
        "tetrahedra": output(mesher, 1),
        "criteria": criteria,
        "surface_corners": marks,
        "refinement": refinement,
        "cells": output(quality_final, 1),
        "cells_initial": output(quality_initial, 1),
        "timings": timings,
        "version": library_version(output(quality_final, 0)),
        "proxies": {"reader": reader, "gradient": gradient, "mesher": mesher,
                    "final": final_proxy, "quality": quality_final},
    }


def criteria_rows(table):
    """The criteria table (TissueQualityMetrics port 0) as a list of dicts."""
    rows = []
    names = table.GetColumnByName("Criterion")
    values = table.GetColumnByName("Value")
    targets = table.GetColumnByName("Target")
    computed = table.GetColumnByName("Computed")
    counts = table.GetColumnByName("Count")
    notes = table.GetColumnByName("Note")
    references = table.GetColumnByName("ImageReference")
    for i in range(table.GetNumberOfRows()):
        reference = float(references.GetValue(i)) if references is not None else float("nan")
        rows.append({
            "criterion": names.GetValue(i),
            "value": float(values.GetValue(i)),
            "target": float(targets.GetValue(i)),
            "computed": bool(computed.GetValue(i)) if computed is not None else True,
            "count": int(counts.GetValue(i)) if counts is not None else None,
            "note": notes.GetValue(i) if notes is not None else "",
            "image_reference": None if reference != reference else reference,
        })
    return rows


def _is_floating(array):
    from vtkmodules.vtkCommonCore import VTK_DOUBLE, VTK_FLOAT
    return array.GetDataType() in (VTK_FLOAT, VTK_DOUBLE)


def _field_value(data, name, default=None):
    array = data.GetFieldData().GetAbstractArray(name) if data is not None else None
    if array is None or array.GetNumberOfTuples() == 0:
        return default
    if array.IsA("vtkStringArray"):
        return array.GetVariantValue(0).ToString()
    value = array.GetVariantValue(0).ToDouble()
    return value if _is_floating(array) else int(value)


def corner_counts(table):
    """Surface corners the arrangement counted as spurious or folded, and those on the image
    box it left out."""
    return {"spurious": _field_value(table, "SpuriousCorners", 0),
            "folded": _field_value(table, "FoldedCorners", 0),
            "image_box": _field_value(table, "BoxCorners", 0)}


def refinement_of(mesh):
    """The mesher's refinement rounds after the first and the triangles they added, and the
    sizes it used (automatic ones resolved), in voxels of the smallest spacing."""
    return {"extra_rounds": _field_value(mesh, "RefinementRounds", 0),
            "triangles_added": _field_value(mesh, "RefinementTriangles", 0),
            "facet_distance": _field_value(mesh, "FacetDistanceUsed", 0.0),
            "surface_edge_length": _field_value(mesh, "SurfaceEdgeLengthUsed", 0.0)}


def library_version(table):
    return _field_value(table, "TissueMeshVersion", "unknown")


def summary_notes(corners, refinement):
    """What the criteria line must say beside the values."""
    text = "; surface corners: %d spurious (angle 0), %d folded, %d on the image box left out" % (
        corners["spurious"], corners["folded"], corners["image_box"])
    if refinement["extra_rounds"]:
        text += "; %d extra refinement round(s) added %d triangles" % (
            refinement["extra_rounds"], refinement["triangles_added"])
    return text
