"""`tissuemesh`: from a segmented label image to an optimised, scored tissue mesh.

Run with pvpython (the installed `tissuemesh` command does). See `tissuemesh --help`.
"""
import argparse
import os
import sys
import time

HELP = __doc__ + """
Writes into OUTPUT (a new folder; --force replaces the output of an earlier run, and refuses a
folder that holds the input or any file tissuemesh did not write):
  mesh.vtp          the optimised tissue mesh (inline binary XML, CellLabels per triangle)
  mesh.ply          the same mesh as binary PLY, with the two cell labels of each triangle
  initial-mesh.vtp  the mesh before optimisation
  tetrahedra.vtu    the labelled tetrahedra of the Delaunay refinement
  quality.json/csv  the quality criteria, initial and optimised, with their targets and the
                    value the image itself reaches (ImageReference); quality.json also
                    records the parameters, thread count and library version of the run
  cells.csv         per-cell measures of the optimised mesh (volumes, convexity, neighbours)
  quality.png       the spider chart of the criteria, initial and optimised overlaid
  timings.json      wall time of each stage
  .tissuemesh-manifest.json  the files this run wrote (what a later --force may replace)

FORMATS (--formats, besides the tables, the chart and the timings, which are always written):
  vtp     mesh.vtp, initial-mesh.vtp, tetrahedra.vtu (default)
  ply     mesh.ply (default)
  msh     gmsh 4.1: mesh.msh (the optimised walls) and tetrahedra.msh (the tetrahedra with the
          walls between them); one physical group per cell ("cell L walls", and "cell L" for
          its tetrahedra), each wall in the groups of both its cells, and "exterior"
  xdmf    XDMF + HDF5 for FEniCS/dolfinx: mesh.xdmf (triangles with label0, label1,
          interface), tetrahedra.xdmf (cell tag "cell"), tetrahedra-facets.xdmf (their walls)
  medit   mesh.mesh, tetrahedra.mesh: tetrahedra referenced by cell, triangles by interface
  obj     mesh.obj, MorphoNet's form: "g LABEL", then the cell's vertices and faces
  stl     stl/cell-LABEL.stl: one closed surface per cell
  interfaces.csv numbers the interfaces (cell pairs) that msh, xdmf and medit refer to.

SERIES (several images, or a folder of them, in natural name order: t2 before t10):
  OUTPUT/<image name>/  each image's files, exactly as for one image
  OUTPUT/summary.csv    one row per image in the order given: status and message, cells, cells
                        missing, each criterion initial and optimised, stage seconds, rank
  OUTPUT/criteria.png   each criterion across the images, initial and optimised
  An image that fails stops nothing (its row says why; the exit status is 1). Under MPI,
  `mpiexec -n N pvbatch --symmetric tissuemesh ...` (the build tree's bin/tissuemesh does this
  itself under `mpiexec -n N`) gives image i to rank i mod N, each rank its own pipeline;
  OUTPUT must be on a file system every rank sees.

The options of the previous release, --max-step, --seed, --min-cell-voxels and --fixed-step, are
still accepted in this one; they are --maximum-step, --random-seed, --minimum-cell-voxels and
--no-adaptive-step.
"""


def number(text):
    """A finite real number (argparse type): nan and inf are refused."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a number" % text)
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError("%r is not a finite number" % text)
    return value


def whole(text):
    """A whole number (argparse type); its range is checked by parse_args."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a whole number" % text)


# Ranges of the whole-number options that no proxy domain gives: labels are unsigned 32-bit ids
# (pipeline.MAXIMUM_LABEL), CGAL's random seed is a 32-bit int, and the thread count is the
# command's own.
INT_RANGES = {"background_label": (0, 2 ** 32 - 1), "random_seed": (0, 2 ** 31 - 1),
              "minimum_cell_voxels": (1, 2 ** 62), "threads": (0, 4096)}

# Spellings of earlier releases, still accepted (hidden from --help): old option -> new option.
OLD_SPELLINGS = {"--max-step": "--maximum-step", "--seed": "--random-seed",
                 "--min-cell-voxels": "--minimum-cell-voxels", "--fixed-step": "--no-adaptive-step"}


class Parser(argparse.ArgumentParser):
    """Reports a bad command line in one line (argparse's default adds the usage)."""

    def error(self, message):
        self.exit(2, "%s: error: %s (see %s --help)\n" % (self.prog, message, self.prog))


def stage_defaults(argv):
    """The stages' defaults for the options, from the plugin's proxies (loaded here, from
    --plugin if given); None when the plugin cannot be loaded (the run then fails in prepare)."""
    from tissuemesh import pipeline
    early = argparse.ArgumentParser(add_help=False)
    early.add_argument("--plugin")
    known, _ = early.parse_known_args(argv)
    try:
        pipeline.ensure_plugin(known.plugin)
    except pipeline.PipelineError:
        return None
    return pipeline.defaults()


def parse_args(argv):
    from tissuemesh.output_folder import MANIFEST
    from tissuemesh.pipeline import option_name
    from tissuemesh.exports import DEFAULT_FORMATS, FORMATS, ExportError, parse_formats
    d = stage_defaults(argv)

    def default(key):
        return d[key] if d is not None else None

    def shown(key):
        """The default as --help writes it."""
        return "; default %s" % d[key] if d is not None else "; default: the filter's"

    def option(group, name, key, **kwargs):
        """An option spelled like the property `name`, with its old spelling as a hidden alias."""
        flag = option_name(name)
        group.add_argument(flag, dest=key, default=default(key), **kwargs)
        for old, new in OLD_SPELLINGS.items():
            if new == flag:
                group.add_argument(old, dest=key, default=argparse.SUPPRESS,
                                   type=kwargs.get("type"), help=argparse.SUPPRESS)

    parser = Parser(
        prog="tissuemesh", description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", nargs="+", help="label image: .inr/.inr.gz (MARS, timagetk), "
                        ".h5/.hdf5 (PlantSeg), or any image ParaView reads (.mha/.mhd, .nrrd, "
                        ".vti, .tif); several images, or a folder of them, make a series (see "
                        "SERIES below)")
    parser.add_argument("-o", "--output", required=True, help="output folder (must not exist "
                        "unless --force)")
    parser.add_argument("--force", action="store_true", help="replace the output folder of an "
                        "earlier run (only the files that run wrote, named in its %s)" %
                        MANIFEST)
    g = parser.add_argument_group("image")
    option(g, "BackgroundLabel", "background_label", type=whole,
           help="label of the exterior (0 is exterior too), 0 to 2^32-1" +
           shown("background_label"))
    g.add_argument("--dataset", default="",
                   help="HDF5 images: the label dataset's path inside the file; default: the "
                   "first 3-D integer dataset whose name contains label, seg or cell")
    option(g, "Radius", "radius", type=number,
           help="radius of the label-counting ball and sigma of the smoothing of the "
           "pseudo-gradient, in voxels" + shown("radius"))
    g = parser.add_argument_group("initial mesh (CGAL Delaunay refinement)")
    option(g, "FacetDistance", "facet_distance", type=number,
           help="largest distance between triangles and cell boundaries, in voxels of the "
           "smallest spacing: 0, or from 0.05 to 10,000; 0 picks cbrt(mean cell volume)/(3 pi), "
           "about 150 triangles per cell" + shown("facet_distance"))
    option(g, "SurfaceEdgeLength", "surface_edge_length", type=number,
           help="edge length the surface is coarsened to, in voxels of the smallest spacing: 0, "
           "or up to 10,000; 0 picks 0.4 x cbrt(mean cell volume), about 165 triangles per "
           "cell" + shown("surface_edge_length"))
    option(g, "MinimumCellVoxels", "minimum_cell_voxels", type=whole,
           help="cells with fewer voxels are not meshed (and are listed)" +
           shown("minimum_cell_voxels"))
    option(g, "RandomSeed", "random_seed", type=whole,
           help="random seed of the refinement" + shown("random_seed"))
    g.add_argument("--no-protect-junctions", dest="protect_junctions", action="store_false",
                   help="do not make the image's junction lines (where three cells meet) chains "
                   "of mesh edges: a lighter mesh whose cell edges zigzag")
    g.add_argument("--no-coarsen-surface", dest="coarsen_surface", action="store_false",
                   help="keep the refinement's surface as it is, without coarsening it to "
                   "--surface-edge-length: more triangles (1.6 times on a 977-cell meristem), "
                   "small ones along the junction lines")
    g = parser.add_argument_group("optimisation (energy minimisation)")
    option(g, "Iterations", "iterations", type=whole,
           help="number of iterations, 0 to 100,000" + shown("iterations"))
    option(g, "MaximumStep", "maximum_step", type=number,
           help="largest move of a vertex per iteration, in voxels (at most 1000)" +
           shown("maximum_step"))
    g.add_argument("--adaptive-step", dest="adaptive_step", action="store_const", const=1,
                   default=default("adaptive_step"),
                   help="give each vertex its own step bound, at most --maximum-step, halved "
                   "where the vertex oscillates" + (
                       "" if d is None else "; default %s" % ("on" if d["adaptive_step"] else
                                                              "off")))
    for flag, shown_help in (("--no-adaptive-step", "move every vertex by the paper's fixed step "
                              "bound, --maximum-step"), ("--fixed-step", argparse.SUPPRESS)):
        g.add_argument(flag, dest="adaptive_step", action="store_const", const=0,
                       default=argparse.SUPPRESS, help=shown_help)
    option(g, "LengthUnit", "length_unit", type=number,
           help="length the energies are measured in, physical units; 0 uses the mean "
           "edge length of the initial mesh" + shown("length_unit"))
    option(g, "VolumeConstraint", "volume_constraint", type=number,
           help="fraction of each cell's volume error against the image removed after "
           "every step, 0 to 1 (0: volumes free, as in the paper)" + shown("volume_constraint"))
    for name, what in (("Gradient", "attraction to the image's cell interfaces"),
                       ("Planarity", "flatness of cell interfaces"),
                       ("Line", "straightness of cell edges"),
                       ("Quality", "equilateral triangles"),
                       ("Size", "equal triangle areas")):
        key = name.lower() + "_weight"
        option(g, name + "Weight", key, type=number,
               help="weight of %s" % what + shown(key).replace("%", "%%"))
    g.add_argument("--no-optimise", action="store_true",
                   help="stop after the initial mesh (it is scored and written as mesh.vtp)")
    g = parser.add_argument_group("output")
    g.add_argument("--formats", default=",".join(DEFAULT_FORMATS),
                   help="mesh formats to write, comma-separated, or all: %s (see FORMATS "
                   "below); default %%(default)s" % ",".join(FORMATS))
    g = parser.add_argument_group("run")
    g.add_argument("--threads", type=whole, default=0,
                   help="number of threads (0: all cores); the result is the same, bit for bit, "
                   "whatever the number; default %(default)s")
    g.add_argument("--parallel-meshing", action="store_true",
                   help="mesh with CGAL's parallel refinement (TBB): the mesh then differs "
                   "slightly from run to run, and with the junction lines protected it is no "
                   "faster on 2 cores")
    g.add_argument("--plugin", help="path of TissueMesh.so when the plugin is not installed")
    args = parser.parse_args(argv)
    if d is None:  # no plugin: prepare() reports it
        return finish(args)
    problems = []
    for key, (low, high) in INT_RANGES.items():
        if not low <= getattr(args, key) <= high:
            problems.append("%s must be between %d and %d" % (key_option(key), low, high))
    # The proxies' range domains, before any stage runs (the filters would refuse the same
    # values only when they run, or clamp them); test_xml_defaults checks them against the C++
    # clamps and limits. What a domain cannot say: the ball has a radius (its lower end is open),
    # and --facet-distance is 0 or at least 0.05 voxel (the mesher reports that gap itself).
    from tissuemesh import pipeline
    open_low = {"radius"}
    for key, (low, high) in pipeline.ranges().items():
        value = getattr(args, key)
        if ((low is None or value > low or (value == low and key not in open_low)) and
                (high is None or value <= high)):
            continue
        fmt = "%d" if isinstance(value, int) else "%g"
        if key in open_low and low == 0:
            problems.append(("%s must be positive" + ("" if high is None else " and at most " + fmt))
                            % ((key_option(key),) + (() if high is None else (high,))))
        elif low == 0 and value < 0:
            problems.append("%s must be 0 or larger: it must not be negative" % key_option(key))
        elif low is not None and high is not None:
            problems.append(("%s must be between " + fmt + " and " + fmt) %
                            (key_option(key), low, high))
        else:
            problems.append(("%s must be at " + ("least " if low is not None else "most ") + fmt)
                            % (key_option(key), low if low is not None else high))
    try:
        args.formats = parse_formats(args.formats)
    except ExportError as error:
        problems.append("--formats: %s" % error)
    if problems:
        parser.error("; ".join(problems))
    return finish(args)


def key_option(key):
    return "--" + key.replace("_", "-")


def finish(args):
    """One image keeps args.input a path; a series (several, or a folder) has them in
    args.inputs."""
    args.inputs = args.input
    args.input = args.inputs[0]
    return args


# The filters' property names, as the command's options (or, for the few the command does not
# set, in words), for messages that the filters word in their own terms.
def option_words():
    from tissuemesh.pipeline import PARAMETERS, option_name
    return ((("FacetDistance/FacetSize", "--facet-distance"),) +
            tuple((name, option_name(name)) for _, name in PARAMETERS) +
            (("FacetSize", "the facet size"), ("FacetAngle", "the facet angle")))


def command_words(message):
    """A filter's message with its property names replaced by the command's options."""
    import re
    text = str(message)
    for name, option in option_words():
        text = re.sub(r"\b%s\b" % re.escape(name), option, text)
    return text


def run_record(args, path, result):
    """What made the numbers of quality.json: input, parameters, threads and library version."""
    from vtkmodules.vtkCommonCore import vtkSMPTools
    return {"input": os.path.abspath(path), "parameters": result["params"],
            "optimised": not args.no_optimise, "threads": args.threads,
            "threads_used": vtkSMPTools.GetEstimatedNumberOfThreads(),
            "smp_backend": vtkSMPTools.GetBackend(), "version": result["version"],
            "surface_corners": result["surface_corners"], "refinement": result["refinement"]}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    from tissuemesh import imagefiles, interrupts, outputs, pipeline
    interrupts.install()
    if len(args.inputs) > 1 or os.path.isdir(args.input):
        from tissuemesh import series
        return series.main(args)

    start = time.perf_counter()
    folder = None
    try:
        imagefiles.check_input_path(args.input)
        folder = outputs.OutputFolder(args.output, overwrite=args.force, inputs=[args.input])
        prepare(args)
        result = process_image(args, args.input, folder, start)
        print("[6/6] %-9s %6.2f s  %s" % ("write", result["timings"]["write"], folder.path))
        print("done in %.2f s" % result["timings"]["total"])
        return 0
    except (pipeline.PipelineError, OSError, ValueError) as error:
        if folder is not None:
            folder.discard()
        print("tissuemesh: error: %s" % command_words(error), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        if folder is not None:
            folder.discard()
        print("tissuemesh: interrupted; nothing written", file=sys.stderr)
        return interrupts.exit_status()
    except Exception as error:  # an unexpected failure still leaves nothing half-written
        if folder is not None:
            folder.discard()
        print("tissuemesh: internal error: %s: %s" % (type(error).__name__, error),
              file=sys.stderr)
        return 2


def prepare(args):
    """What every image of a run shares: the plugin and the threads. The command is the
    application, so it chooses vtkSMPTools' backend (the library never does): threads
    (STDThread; Debian's ParaView starts on Sequential) unless VTK_SMP_BACKEND_IN_USE names
    another and --threads is not given."""
    from tissuemesh import pipeline
    pipeline.ensure_plugin(args.plugin)
    from vtkmodules.vtkCommonCore import vtkSMPTools
    if args.threads or not os.environ.get("VTK_SMP_BACKEND_IN_USE"):
        vtkSMPTools.SetBackend("STDThread")
    if args.threads:
        vtkSMPTools.Initialize(args.threads)


def print_stage_line(line):
    """A stage line as the command prints it: the filters' warnings name their properties, the
    command's user knows its options."""
    from tissuemesh import pipeline
    pipeline.print_progress(command_words(line) if line.lstrip().startswith("warning") else line)


def process_image(args, path, folder, start, log=None):
    """Runs the pipeline on the image `path` and writes every output into `folder` (an
    OutputFolder), which it commits; returns the pipeline's result with its timings. Raises on
    failure and leaves discarding `folder` to the caller. `log` takes the stage lines."""
    from tissuemesh import exports, outputs, pipeline
    from tissuemesh.pipeline import PARAMETERS, parameter_key
    params = {key: getattr(args, key) for key in (parameter_key(name) for _, name in PARAMETERS)}
    params["hdf5_dataset"] = args.dataset
    if args.parallel_meshing and args.threads != 1:
        params["use_parallel"] = 1
    if not args.protect_junctions:
        params["protect_junctions"] = 0
    if not args.coarsen_surface:
        params["coarsen_surface"] = 0
    result = pipeline.run(path, params, log=log or print_stage_line,
                          optimise=not args.no_optimise)

    t0 = time.perf_counter()
    if "vtp" in args.formats:
        outputs.write_xml(result["mesh"], folder.file("mesh.vtp"))
    if "ply" in args.formats:
        outputs.write_ply(result["mesh"], folder.file("mesh.ply"), args.background_label)
    if "vtp" in args.formats:
        outputs.write_xml(result["initial_mesh"], folder.file("initial-mesh.vtp"))
        outputs.write_xml(result["tetrahedra"], folder.file("tetrahedra.vtu"))
    exports.write_formats(args.formats, result, folder, args.background_label)
    outputs.write_quality(result["criteria"], folder.file("quality.json"),
                          folder.file("quality.csv"), record=run_record(args, path, result))
    outputs.write_table_csv(result["cells"], folder.file("cells.csv"))
    from tissuemesh import report
    report.chart_from_criteria(result["criteria"], folder.file("quality.png"),
                               title=os.path.basename(path))
    result["timings"]["write"] = time.perf_counter() - t0
    result["timings"]["total"] = time.perf_counter() - start
    outputs.write_json({"seconds": result["timings"], "input": os.path.abspath(path),
                        "parameters": result["params"]}, folder.file("timings.json"))
    folder.commit()
    return result
