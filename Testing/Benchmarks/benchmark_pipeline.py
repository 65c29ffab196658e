"""Whole-pipeline benchmark: TissueMesh against raw CGAL Mesh_3 and the peer everyone already
has in VTK.

    pvpython Testing/Benchmarks/benchmark_pipeline.py [--data DIR] [--tissuemesh CMD]
                                                      [--runs N] [--skip-peer]

For each real meristem image (sam-crop-114cells, sam-977cells from ../shared/data) it runs,
--runs times (default 3), one after the other:
  - the reference: plain CGAL Mesh_3 reading and meshing the image, sequential, with the mesher's
    default criteria and no junction protection (`RawMesh3`, built beside the benchmarks);
  - the `tissuemesh` command (read, pseudo-gradient, mesh, optimise, score, write), in a process
    of its own so that its peak memory is its own: each stage, the time in no stage, the whole
    process;
  - the same pipeline built from proxies, as the GUI macro builds it: each stage's
    UpdatePipeline() and then the data information of its outputs, which ParaView gathers for
    the Information panel and the domains (array ranges of the 63 M-voxel image);
and prints the ratios of each to the reference of the same run. Then, once,
  - the peer: vtkDiscreteFlyingEdges3D + vtkWindowedSincPolyDataFilter (20 iterations), and the
    same decimated with vtkQuadricDecimation to TissueMesh's triangle count, in a second process;
and scores every mesh with the same TissueQualityMetrics. It prints markdown tables.

Peer meshes are one closed surface per cell (shared walls are duplicated, once per side), not a
conformal complex: each triangle is labelled (cell, PEER_OTHER_SIDE), oriented outward from the
cell, so that the cell volumes, convexity, triangle and lightness criteria are measured exactly
as for TissueMesh. Such meshes have no vertex shared by four cells, so the corner and surface
arrangement criteria cannot find corners there; the table says so.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))
DATASETS = ["sam-crop-114cells", "sam-977cells"]
PEER_OTHER_SIDE = -1  # a label absent from every image: the other side of a peer triangle
CRITERIA = ["Region consistency", "Interest point preservation", "Cell convexity",
            "Surface arrangement", "Triangle quality", "Size homogeneity", "Mesh lightness"]


# ----------------------------------------------------------------------------------------------
# Peer process
def label_peer_triangles(mesh):
    """CellLabels (cell, PEER_OTHER_SIDE) for a per-label surface, each cell oriented outward."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    points = vtk_to_numpy(mesh.GetPoints().GetData()).astype(float)
    tris = vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    label = np.rint(vtk_to_numpy(mesh.GetPointData().GetScalars())).astype(np.int64)[tris[:, 0]]
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    signed = np.einsum("ij,ij->i", a - a.mean(axis=0), np.cross(b - a, c - a)) / 6.0
    uniq, inverse = np.unique(label, return_inverse=True)
    per_cell = np.bincount(inverse, weights=signed)
    outward = per_cell[inverse] >= 0
    labels = np.empty((len(tris), 2), dtype=np.int64)
    labels[:, 0] = np.where(outward, label, PEER_OTHER_SIDE)
    labels[:, 1] = np.where(outward, PEER_OTHER_SIDE, label)
    array = numpy_to_vtk(labels, deep=True)
    array.SetName("CellLabels")
    mesh.GetCellData().AddArray(array)
    return len(uniq)


def score(mesh, reader, gradient, simple, pipeline):
    producer = simple.TrivialProducer()
    producer.GetClientSideObject().SetOutput(mesh)
    q = simple.TissueQualityMetrics(Input=producer, Image=reader,
                                    Corners=simple.OutputPort(gradient, 1))
    start = time.perf_counter()
    q.UpdatePipeline()
    rows = pipeline.criteria_rows(pipeline.output(q, 0))
    return {r["criterion"]: (r["value"] if r["computed"] else None) for r in rows}, \
        time.perf_counter() - start


def run_peer(image_path, target_triangles, out_json):
    from paraview import simple
    from tissuemesh import pipeline
    from vtkmodules.vtkFiltersCore import vtkQuadricDecimation, vtkWindowedSincPolyDataFilter
    from vtkmodules.vtkFiltersGeneral import vtkDiscreteFlyingEdges3D
    from vtkmodules.vtkCommonDataModel import vtkPolyData
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy as np
    pipeline.ensure_plugin()
    result = {}
    reader = pipeline.read_image(image_path)
    reader.UpdatePipeline()
    image = pipeline.output(reader)
    gradient = simple.LabelGradientFilter(Input=reader)
    gradient.UpdatePipeline()
    values = vtk_to_numpy(image.GetPointData().GetScalars())
    labels = np.unique(values)
    labels = labels[labels > 1]

    start = time.perf_counter()
    fe = vtkDiscreteFlyingEdges3D()
    fe.SetInputData(image)
    fe.SetNumberOfContours(len(labels))
    for i, lab in enumerate(labels):
        fe.SetValue(i, float(lab))
    fe.ComputeNormalsOff()
    fe.ComputeGradientsOff()
    fe.ComputeScalarsOn()
    fe.Update()
    t_fe = time.perf_counter() - start
    start = time.perf_counter()
    smooth = vtkWindowedSincPolyDataFilter()
    smooth.SetInputConnection(fe.GetOutputPort())
    smooth.SetNumberOfIterations(20)
    smooth.SetPassBand(0.001)
    smooth.NormalizeCoordinatesOn()
    smooth.NonManifoldSmoothingOn()
    smooth.BoundarySmoothingOff()
    smooth.FeatureEdgeSmoothingOff()
    smooth.Update()
    t_smooth = time.perf_counter() - start
    smoothed = vtkPolyData()
    smoothed.DeepCopy(smooth.GetOutput())
    ncells = label_peer_triangles(smoothed)
    crit, t_score = score(smoothed, reader, gradient, simple, pipeline)
    result["peer"] = {"seconds": {"flying_edges": t_fe, "windowed_sinc": t_smooth,
                                  "total": t_fe + t_smooth, "score": t_score},
                      "vertices": smoothed.GetNumberOfPoints(),
                      "triangles": smoothed.GetNumberOfCells(),
                      "triangles_per_cell": smoothed.GetNumberOfCells() / max(ncells, 1),
                      "criteria": crit}

    start = time.perf_counter()
    decimate = vtkQuadricDecimation()
    decimate.SetInputConnection(smooth.GetOutputPort())
    reduction = 1.0 - float(target_triangles) / max(smooth.GetOutput().GetNumberOfCells(), 1)
    decimate.SetTargetReduction(min(max(reduction, 0.0), 0.999))
    decimate.VolumePreservationOn()
    # Carry the label (point scalars) through: each surface has one label, so the interpolated
    # value stays exact; the other attributes are absent.
    decimate.AttributeErrorMetricOn()
    decimate.ScalarsAttributeOn()
    for off in ("VectorsAttributeOff", "NormalsAttributeOff", "TCoordsAttributeOff",
                "TensorsAttributeOff"):
        getattr(decimate, off)()
    decimate.Update()
    t_dec = time.perf_counter() - start
    decimated = vtkPolyData()
    decimated.DeepCopy(decimate.GetOutput())
    ncells = label_peer_triangles(decimated)
    crit, t_score = score(decimated, reader, gradient, simple, pipeline)
    result["peer_decimated"] = {"seconds": {"decimation": t_dec,
                                            "total": t_fe + t_smooth + t_dec, "score": t_score},
                                "vertices": decimated.GetNumberOfPoints(),
                                "triangles": decimated.GetNumberOfCells(),
                                "triangles_per_cell": decimated.GetNumberOfCells() /
                                max(ncells, 1),
                                "criteria": crit}
    with open(out_json, "w") as f:
        json.dump(result, f, indent=2)


# ----------------------------------------------------------------------------------------------
# Proxy pipeline process
PROXY_STAGES = ["read", "gradient", "mesh", "optimise", "quality (initial)", "quality"]


def run_proxies(image_path, out_json):
    """The pipeline as the GUI macro builds it: proxies connected to proxies; for each stage the
    time to create it (its domains read the input's data information), UpdatePipeline() and the
    data information of each output port."""
    from paraview import simple
    from tissuemesh import pipeline
    pipeline.ensure_plugin()
    seconds = {}

    def stage(name, create, ports):
        start = time.perf_counter()
        proxy = create()
        created = time.perf_counter()
        proxy.UpdatePipeline()
        updated = time.perf_counter()
        for port in range(ports):
            proxy.GetDataInformation(port).GetNumberOfPoints()
        seconds[name] = {"create": created - start, "update": updated - created,
                         "information": time.perf_counter() - updated}
        return proxy

    reader = stage("read", lambda: simple.INRImageReader(FileName=image_path), 1)
    # As the pipeline macro makes it: no arrows.
    gradient = stage("gradient", lambda: simple.LabelGradientFilter(
        Input=reader, ComputeGradientVectors=0), 3)
    mesher = stage("mesh", lambda: simple.CellComplexMesher(Input=reader), 2)
    optimised = stage("optimise", lambda: simple.EnergyMeshOptimizer(
        Input=mesher, Gradient=simple.OutputPort(gradient, 0),
        Corners=simple.OutputPort(gradient, 1)), 1)
    stage("quality (initial)", lambda: simple.TissueQualityMetrics(
        Input=mesher, Image=reader, Corners=simple.OutputPort(gradient, 1),
        ComputeImageReference=0), 3)
    stage("quality", lambda: simple.TissueQualityMetrics(
        Input=optimised, Image=reader, Corners=simple.OutputPort(gradient, 1)), 3)
    with open(out_json, "w") as f:
        json.dump(seconds, f, indent=2)


# ----------------------------------------------------------------------------------------------
# Orchestration
def fmt(x, digits=2):
    return "n/a" if x is None else ("%.*f" % (digits, x))


def run_child(argv, env=None):
    """Runs argv to its end: (output, exit status, wall seconds, peak memory of that process in
    MiB)."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env)
    text = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    proc.stdout.close()
    return text, proc.returncode, time.perf_counter() - start, usage.ru_maxrss / 1024.0


def child_env(tissuemesh):
    """The environment of a pvpython child: the package on its path, the plugin named."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(SOURCE, "Plugin", "Python")] +
        ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env.setdefault("TISSUEMESH_PLUGIN", os.path.join(
        os.path.dirname(os.path.abspath(tissuemesh)), "..", "lib", "paraview-5.11",
        "plugins", "TissueMesh", "TissueMesh.so"))
    return env


def parse_raw(text):
    """The seconds of RawMesh3's one line."""
    import re
    m = re.search(r"read ([0-9.]+) s, mesh ([0-9.]+) s, read\+mesh ([0-9.]+) s", text)
    return {"read": float(m.group(1)), "mesh": float(m.group(2)),
            "total": float(m.group(3))} if m else None


def timed_run(args, image, out, raw_mesh3, pvpython, work, name, index):
    """One run of the reference, the command and the proxy pipeline, one after the other."""
    run = {}
    if raw_mesh3:
        text, status, wall, peak = run_child([raw_mesh3, image])
        if status != 0 or parse_raw(text) is None:
            print(text)
            raise RuntimeError("RawMesh3 failed on %s" % image)
        run["raw"] = dict(parse_raw(text), wall=wall, peak=peak)
    text, status, wall, peak = run_child([args.tissuemesh, image, "--output", out, "--force"])
    if index == 0:
        print(text)
    if status != 0:
        print(text)
        raise RuntimeError("tissuemesh failed on %s" % name)
    run["wall"], run["peak"] = wall, peak
    run["timings"] = json.load(open(os.path.join(out, "timings.json")))["seconds"]
    if not args.skip_proxies:
        proxy_json = os.path.join(work, "%s-proxies-%d.json" % (name, index))
        text, status, wall, peak = run_child(
            [pvpython, os.path.abspath(__file__), "--proxies", image, proxy_json],
            env=child_env(args.tissuemesh))
        if status != 0:
            print(text)
            raise RuntimeError("the proxy pipeline failed on %s" % name)
        run["proxies"] = json.load(open(proxy_json))
        run["proxies_wall"], run["proxies_peak"] = wall, peak
    return run


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--data", default=os.environ.get("TISSUEMESH_SHARED_DATA",
                                                         os.path.join(SOURCE, "..", "shared",
                                                                      "data")))
    parser.add_argument("--tissuemesh", default=os.path.join(SOURCE, "build", "bin",
                                                             "tissuemesh"),
                        help="the tissuemesh command to run (default: the build tree's)")
    parser.add_argument("--datasets", nargs="*", default=DATASETS)
    parser.add_argument("--runs", type=int, default=3,
                        help="runs of the reference, the command and the proxy pipeline")
    parser.add_argument("--raw-mesh3", default=os.path.join(SOURCE, "build", "bin", "RawMesh3"),
                        help="the raw CGAL Mesh_3 reference (default: the build tree's)")
    parser.add_argument("--skip-proxies", action="store_true",
                        help="leave out the pipeline built from proxies")
    parser.add_argument("--skip-peer", action="store_true")
    parser.add_argument("--peer-cache", metavar="DIR",
                        help="reuse NAME-peer.json from DIR (a previous run's work folder, "
                        "printed at the end) instead of running the peer again; the table says "
                        "so")
    parser.add_argument("--peer", nargs=3, metavar=("IMAGE", "TRIANGLES", "JSON"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--proxies", nargs=2, metavar=("IMAGE", "JSON"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.peer:
        run_peer(args.peer[0], int(args.peer[1]), args.peer[2])
        return 0
    if args.proxies:
        run_proxies(args.proxies[0], args.proxies[1])
        return 0
    raw_mesh3 = args.raw_mesh3 if os.path.exists(args.raw_mesh3) else None
    if raw_mesh3 is None:
        print("no reference: %s is absent (built when CGAL's ImageIO is found)" %
              args.raw_mesh3)
    # Inside pvpython, sys.executable names a vtkpython that Debian does not ship.
    pvpython = shutil.which("pvpython") or "pvpython"

    rows = []
    work = tempfile.mkdtemp(prefix="tissuemesh-bench-")
    for name in args.datasets:
        image = os.path.join(args.data, name + ".inr.gz")
        if not os.path.exists(image):
            print("skipping %s: %s is absent" % (name, image))
            continue
        out = os.path.join(work, name)
        try:
            runs = [timed_run(args, image, out, raw_mesh3, pvpython, work, name, i)
                    for i in range(max(1, args.runs))]
        except RuntimeError as error:
            print(error)
            return 1
        # The criteria and the mesh are those of the last run (the same in every run).
        wall, peak = runs[-1]["wall"], runs[-1]["peak"]
        timings = json.load(open(os.path.join(out, "timings.json")))["seconds"]
        quality = json.load(open(os.path.join(out, "quality.json")))["criteria"]
        cells = sum(1 for _ in open(os.path.join(out, "cells.csv"))) - 1
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, "mesh.vtp"))
        reader.Update()
        mesh = reader.GetOutput()
        entry = {"name": name, "wall": wall, "peak": peak, "timings": timings, "runs": runs,
                 "quality": {q["criterion"]: q for q in quality},
                 "vertices": mesh.GetNumberOfPoints(), "triangles": mesh.GetNumberOfCells(),
                 "cells": cells}
        cached = os.path.join(args.peer_cache, name + "-peer.json") if args.peer_cache else None
        if cached and os.path.exists(cached):
            entry["peer"] = json.load(open(cached))
            entry["peer_cached"] = cached
        elif not args.skip_peer:
            peer_json = os.path.join(work, name + "-peer.json")
            text, status, entry["peer_wall"], entry["peer_peak"] = run_child(
                [pvpython, os.path.abspath(__file__), "--peer", image,
                 str(mesh.GetNumberOfCells()), peer_json], env=child_env(args.tissuemesh))
            if status != 0:
                print(text)
                print("the peer run failed on %s" % name)
                return 1
            entry["peer"] = json.load(open(peer_json))
        rows.append(entry)

    print_tables(rows)
    print("work folder (outputs, peer results): %s" % work)
    return 0


def span(values, digits=2, unit=" s"):
    values = [v for v in values if v is not None]
    if not values:
        return "n/a"
    lo, hi = min(values), max(values)
    return ("%.*f%s" % (digits, lo, unit)) if fmt(lo, digits) == fmt(hi, digits) else \
        ("%.*f-%.*f%s" % (digits, lo, digits, hi, unit))


def proxy_total(run):
    return sum(sum(s.values()) for s in run["proxies"].values()) if "proxies" in run else None


def print_runs(rows):
    stages = ["read", "gradient", "mesh", "optimise", "quality", "write"]
    for r in rows:
        print("\n## %s: %d runs, each against raw CGAL Mesh_3 in the same run\n" %
              (r["name"], len(r["runs"])))
        print("| run | raw CGAL read+mesh | " + " | ".join(stages) +
              " | in no stage | pvpython start | **command process** | peak memory |"
              " **proxy pipeline** (of it data information) | command / raw | proxies / raw |"
              " mesh / raw mesh |")
        print("|" + "---|" * (len(stages) + 11))
        for i, run in enumerate(r["runs"]):
            t = run["timings"]
            raw = run.get("raw")
            in_stages = sum(t.get(s, 0.0) for s in stages)
            proxies = proxy_total(run)
            info = sum(s["information"] for s in run["proxies"].values()) \
                if "proxies" in run else None
            ratio = (lambda x, y: None if x is None or y is None else x / y)
            print("| %d | %s | " % (i + 1, fmt(raw["wall"] if raw else None)) +
                  " | ".join(fmt(t.get(s)) for s in stages) +
                  " | %s | %s | **%s** | %.0f MiB | **%s** (%s) | %s | %s | %s |" % (
                      fmt(t["total"] - in_stages), fmt(run["wall"] - t["total"]),
                      fmt(run["wall"]), run["peak"], fmt(proxies), fmt(info),
                      fmt(ratio(run["wall"], raw and raw["wall"])),
                      fmt(ratio(proxies, raw and raw["wall"])),
                      fmt(ratio(t.get("mesh"), raw and raw["mesh"]))))
        runs = r["runs"]
        if any("proxies" in run for run in runs):
            print("\nProxy pipeline by stage (create + update + data information), per run:\n")
            print("| stage | create | update | data information |\n|---|---|---|---|")
            for stage in PROXY_STAGES:
                print("| %s | %s | %s | %s |" % (stage, *[span(
                    [run["proxies"][stage][k] for run in runs if "proxies" in run])
                    for k in ("create", "update", "information")]))
        raws = [run["raw"]["wall"] for run in runs if "raw" in run]
        print("\nOver the runs: raw CGAL %s; command process %s (%s the reference), peak "
              "%s; proxy pipeline %s (%s the reference).\n" % (
                  span(raws), span([run["wall"] for run in runs]),
                  span([run["wall"] / run["raw"]["wall"] for run in runs if "raw" in run],
                       2, "x"),
                  span([run["peak"] for run in runs], 0, " MiB"),
                  span([proxy_total(run) for run in runs]),
                  span([proxy_total(run) / run["raw"]["wall"] for run in runs
                        if "raw" in run and "proxies" in run], 2, "x")))


def print_tables(rows):
    print_runs(rows)
    print("\n## TissueMesh pipeline (`tissuemesh` command, one process per image)\n")
    print("| image | read | gradient | mesh | optimise | quality | write | total (command) |"
          " process wall | peak memory | vertices | triangles/cells |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        t = r["timings"]
        print("| %s | %s s | %s s | %s s | %s s | %s s | %s s | %s s | %s s | %.0f MiB | %d | %.0f |"
              % (r["name"], fmt(t.get("read")), fmt(t.get("gradient")), fmt(t.get("mesh")),
                 fmt(t.get("optimise")), fmt(t.get("quality")), fmt(t.get("write")),
                 fmt(t.get("total")), fmt(r["wall"]), r["peak"], r["vertices"],
                 r["triangles"] / max(r["cells"], 1)))
    print("\n## Criteria (0..1, 1 best) side by side\n")
    for r in rows:
        print("### %s\n" % r["name"])
        head = "| criterion | target | TissueMesh initial | TissueMesh optimised |"
        line = "|---|---|---|---|"
        if "peer" in r:
            head += " FE+WindowedSinc | FE+WindowedSinc+Decimation |"
            line += "---|---|"
        print(head)
        print(line)
        for c in CRITERIA:
            q = r["quality"].get(c, {})
            text = "| %s | %s | %s | %s |" % (c, fmt(q.get("target")), fmt(q.get("initial")),
                                              fmt(q.get("optimised")))
            if "peer" in r:
                text += " %s | %s |" % (fmt(r["peer"]["peer"]["criteria"].get(c)),
                                        fmt(r["peer"]["peer_decimated"]["criteria"].get(c)))
            print(text)
        if "peer" in r:
            p, d = r["peer"]["peer"], r["peer"]["peer_decimated"]
            both = [c for c in CRITERIA if r["quality"].get(c, {}).get("optimised") is not None
                    and d["criteria"].get(c) is not None]
            better = sum(1 for c in both if r["quality"][c]["optimised"] > d["criteria"][c])
            if r.get("peer_cached"):
                print("\n(peer results reused from %s, an earlier run on the same machine)" %
                      r["peer_cached"])
            print("\n| mesh | time | triangles | triangles/cell |\n|---|---|---|---|")
            print("| TissueMesh (whole command) | %s s | %d | %.0f |" %
                  (fmt(r["timings"]["total"]), r["triangles"], r["triangles"] /
                   max(r["cells"], 1)))
            print("| FE + WindowedSinc | %s s | %d | %.0f |" %
                  (fmt(p["seconds"]["total"]), p["triangles"], p["triangles_per_cell"]))
            print("| FE + WindowedSinc + QuadricDecimation | %s s | %d | %.0f |" %
                  (fmt(d["seconds"]["total"]), d["triangles"], d["triangles_per_cell"]))
            print("\nTime ratio peer / TissueMesh: %.1fx (smoothed), %.1fx (decimated). "
                  "TissueMesh better than the decimated peer on %d of the %d criteria computed "
                  "for both (n/a: the peer's cells are not closed, or it has no vertex shared "
                  "by four cells).\n" %
                  (p["seconds"]["total"] / r["timings"]["total"],
                   d["seconds"]["total"] / r["timings"]["total"], better, len(both)))


if __name__ == "__main__":
    sys.exit(main())
