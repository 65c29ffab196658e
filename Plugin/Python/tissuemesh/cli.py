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
  quality.json/csv  the seven quality criteria, initial and optimised, with their targets
  cells.csv         per-cell measures of the optimised mesh (volumes, convexity, neighbours)
  quality.png       the spider chart of the criteria, initial and optimised overlaid
  timings.json      wall time of each stage
  .tissuemesh-manifest.json  the files this run wrote (what a later --force may replace)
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


# Ranges of the whole-number options: those the filters take (a 32-bit background label and
# seed; at most 100,000 iterations).
INT_RANGES = {"background_label": ("--background-label", 0, 2 ** 31 - 1),
              "seed": ("--seed", 0, 2 ** 31 - 1),
              "iterations": ("--iterations", 0, 100000),
              "min_cell_voxels": ("--min-cell-voxels", 1, 2 ** 62),
              "threads": ("--threads", 0, 4096)}


class Parser(argparse.ArgumentParser):
    """Reports a bad command line in one line (argparse's default adds the usage)."""

    def error(self, message):
        self.exit(2, "%s: error: %s (see %s --help)\n" % (self.prog, message, self.prog))


def parse_args(argv):
    from tissuemesh.output_folder import MANIFEST
    from tissuemesh.pipeline import DEFAULTS as d
    parser = Parser(
        prog="tissuemesh", description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", help="label image: .inr/.inr.gz (MARS, timagetk), or any "
                        "image ParaView reads (.mha/.mhd, .nrrd, .vti, .tif)")
    parser.add_argument("-o", "--output", required=True, help="output folder (must not exist "
                        "unless --force)")
    parser.add_argument("--force", action="store_true", help="replace the output folder of an "
                        "earlier run (only the files that run wrote, named in its %s)" %
                        MANIFEST)
    g = parser.add_argument_group("image")
    g.add_argument("--background-label", type=whole, default=d["background_label"],
                   help="label of the exterior (0 is exterior too), 0 to 2^31-1; default "
                   "%(default)s")
    g.add_argument("--radius", type=number, default=d["radius"],
                   help="radius of the label-counting ball and sigma of the smoothing of the "
                   "pseudo-gradient, in voxels; default %(default)s")
    g = parser.add_argument_group("initial mesh (CGAL Delaunay refinement)")
    g.add_argument("--facet-distance", type=number, default=d["facet_distance"],
                   help="largest distance between triangles and cell boundaries, in voxels; 0 "
                   "picks cbrt(mean cell volume)/(3 pi), about 150 triangles per cell; default "
                   "%(default)s")
    g.add_argument("--min-cell-voxels", type=whole, default=d["minimum_cell_voxels"],
                   help="cells with fewer voxels are not meshed (and are listed); default "
                   "%(default)s")
    g.add_argument("--seed", type=whole, default=d["random_seed"],
                   help="random seed of the refinement; default %(default)s")
    g = parser.add_argument_group("optimisation (energy minimisation)")
    g.add_argument("--iterations", type=whole, default=d["iterations"],
                   help="number of iterations, 0 to 100,000; default %(default)s")
    g.add_argument("--max-step", type=number, default=d["maximum_step"],
                   help="largest move of a vertex per iteration, in voxels (at most 1000); default "
                   "%(default)s")
    g.add_argument("--fixed-step", action="store_true",
                   help="move every vertex by the paper's fixed step bound instead of one that "
                   "halves where the vertex oscillates")
    g.add_argument("--length-unit", type=number, default=d["length_unit"],
                   help="length the energies are measured in, physical units; 0 uses the mean "
                   "edge length of the initial mesh; default %(default)s")
    g.add_argument("--volume-constraint", type=number, default=d["volume_constraint"],
                   help="fraction of each cell's volume error against the image removed after "
                   "every step, 0 to 1 (0: volumes free, as in the paper); default %(default)s")
    for name, key, what in (("gradient", "gradient_weight", "attraction to the image's cell "
                             "interfaces"),
                            ("planarity", "planarity_weight", "flatness of cell interfaces"),
                            ("line", "line_weight", "straightness of cell edges"),
                            ("quality", "quality_weight", "equilateral triangles"),
                            ("size", "size_weight", "equal triangle areas")):
        g.add_argument("--%s-weight" % name, type=number, default=d[key],
                       help="weight of %s; default %%(default)s" % what)
    g.add_argument("--no-optimise", action="store_true",
                   help="stop after the initial mesh (it is scored and written as mesh.vtp)")
    g = parser.add_argument_group("run")
    g.add_argument("--threads", type=whole, default=0,
                   help="number of threads (0: all cores); default %(default)s")
    g.add_argument("--plugin", help="path of TissueMesh.so when the plugin is not installed")
    args = parser.parse_args(argv)
    problems = []
    for key, (option, low, high) in INT_RANGES.items():
        if not low <= getattr(args, key) <= high:
            problems.append("%s must be between %d and %d" % (option, low, high))
    if args.radius <= 0:
        problems.append("--radius must be positive")
    if args.facet_distance < 0:
        problems.append("--facet-distance must be 0 (automatic) or positive")
    if not 0 < args.max_step <= 1000:
        problems.append("--max-step must be positive and at most 1000 voxels")
    if args.length_unit < 0:
        problems.append("--length-unit must be 0 (automatic) or positive")
    if not 0 <= args.volume_constraint <= 1:
        problems.append("--volume-constraint must be between 0 and 1")
    for name in ("gradient", "planarity", "line", "quality", "size"):
        if getattr(args, name + "_weight") < 0:
            problems.append("--%s-weight must not be negative" % name)
    if problems:
        parser.error("; ".join(problems))
    return args


# The filters' property names, as the command's options (or, for the few the command does not
# set, in words), for messages that the filters word in their own terms.
OPTION_WORDS = (("FacetDistance/FacetSize", "--facet-distance"),
                ("BackgroundLabel", "--background-label"), ("FacetDistance", "--facet-distance"),
                ("MinimumCellVoxels", "--min-cell-voxels"), ("RandomSeed", "--seed"),
                ("Iterations", "--iterations"), ("MaximumStep", "--max-step"),
                ("LengthUnit", "--length-unit"), ("VolumeConstraint", "--volume-constraint"),
                ("GradientWeight", "--gradient-weight"), ("PlanarityWeight", "--planarity-weight"),
                ("LineWeight", "--line-weight"), ("QualityWeight", "--quality-weight"),
                ("SizeWeight", "--size-weight"), ("Radius", "--radius"),
                ("FacetSize", "the facet size"), ("FacetAngle", "the facet angle"))


def command_words(message):
    """A filter's message with its property names replaced by the command's options."""
    import re
    text = str(message)
    for name, option in OPTION_WORDS:
        text = re.sub(r"\b%s\b" % re.escape(name), option, text)
    return text


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    from tissuemesh import imagefiles, interrupts, outputs, pipeline
    interrupts.install()

    start = time.perf_counter()
    folder = None
    try:
        imagefiles.check_input_path(args.input)
        folder = outputs.OutputFolder(args.output, overwrite=args.force, inputs=[args.input])
        pipeline.ensure_plugin(args.plugin)
        if args.threads:
            from vtkmodules.vtkCommonCore import vtkSMPTools
            vtkSMPTools.SetBackend("STDThread")
            vtkSMPTools.Initialize(args.threads)
        params = {
            "background_label": args.background_label, "radius": args.radius,
            "facet_distance": args.facet_distance, "minimum_cell_voxels": args.min_cell_voxels,
            "random_seed": args.seed, "iterations": args.iterations,
            "maximum_step": args.max_step, "length_unit": args.length_unit,
            "adaptive_step": 0 if args.fixed_step else 1,
            "gradient_weight": args.gradient_weight, "volume_constraint": args.volume_constraint,
            "planarity_weight": args.planarity_weight, "line_weight": args.line_weight,
            "quality_weight": args.quality_weight, "size_weight": args.size_weight,
        }
        result = pipeline.run(args.input, params, optimise=not args.no_optimise)

        t0 = time.perf_counter()
        outputs.write_xml(result["mesh"], folder.file("mesh.vtp"))
        outputs.write_ply(result["mesh"], folder.file("mesh.ply"), args.background_label)
        outputs.write_xml(result["initial_mesh"], folder.file("initial-mesh.vtp"))
        outputs.write_xml(result["tetrahedra"], folder.file("tetrahedra.vtu"))
        outputs.write_quality(result["criteria"], folder.file("quality.json"),
                              folder.file("quality.csv"))
        outputs.write_table_csv(result["cells"], folder.file("cells.csv"))
        from tissuemesh import report
        report.chart_from_criteria(result["criteria"], folder.file("quality.png"),
                                   title=os.path.basename(args.input))
        result["timings"]["write"] = time.perf_counter() - t0
        result["timings"]["total"] = time.perf_counter() - start
        outputs.write_json({"seconds": result["timings"], "input": os.path.abspath(args.input),
                            "parameters": result["params"]}, folder.file("timings.json"))
        folder.commit()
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
