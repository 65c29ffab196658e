"""The whole pipeline in ParaView's data-parallel mode (run by CTest as mpiexec -n 2 pvbatch).

Rank 0 runs this script; it builds reader -> LabelGradientFilter -> CellComplexMesher ->
EnergyMeshOptimizer -> TissueQualityMetrics as proxies, which pvbatch creates on every rank, so
each filter runs on every rank with its own piece. Checks, on the bundled sample and on the real
crop when present:
- summed over the ranks (ParaView's data information), each output holds what a one-process
  run of the same VTK algorithms holds, all of it on rank 0, the same bits (points, voxels,
  criteria);
- no error on rank 0 (here) nor on the other ranks, whose logger prints to stderr: CTest fails
  the test on any "ERR|" or "returned failure" line (FAIL_REGULAR_EXPRESSION).
"""
import os
import sys

from paraview import simple
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow, vtkLogger
from vtkmodules.vtkParallelCore import vtkMultiProcessController

import tmtest

controller = vtkMultiProcessController.GetGlobalController()
rank = controller.GetLocalProcessId()
ranks = controller.GetNumberOfProcesses()
simple.LoadPlugin(os.environ["TISSUEMESH_PLUGIN"], remote=False, ns=vars(simple))
window = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(window)
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
MESHER = dict(UseParallel=0)


def say(text):
    """Prints to the real standard output (pvbatch sends print() to VTK's output window)."""
    sys.__stdout__.write(text + "\n")
    sys.__stdout__.flush()  # the sequential refinement is reproducible bit for bit


def proxies(path):
    reader = simple.INRImageReader(FileName=path)
    gradient = simple.LabelGradientFilter(Input=reader)
    mesher = simple.CellComplexMesher(Input=reader, **MESHER)
    optimiser = simple.EnergyMeshOptimizer(Input=mesher, Gradient=simple.OutputPort(gradient, 0),
                                           Corners=simple.OutputPort(gradient, 1))
    quality = simple.TissueQualityMetrics(Input=optimiser, Image=reader,
                                          Corners=simple.OutputPort(gradient, 1))
    return [("reader", reader, 0), ("gradient", gradient, 0), ("corners", gradient, 1),
            ("mesh", mesher, 0), ("tetrahedra", mesher, 1), ("optimised", optimiser, 0),
            ("criteria", quality, 0), ("cells", quality, 1)]


def one_process(path):
    """The same algorithms connected directly and updated as one piece."""
    from paraview import servermanager as sm
    reader = sm.sources.INRImageReader(FileName=path).GetClientSideObject()
    gradient = sm.filters.LabelGradientFilter().GetClientSideObject()
    mesher = sm.filters.CellComplexMesher(**MESHER).GetClientSideObject()
    optimiser = sm.filters.EnergyMeshOptimizer().GetClientSideObject()
    quality = sm.filters.TissueQualityMetrics().GetClientSideObject()
    gradient.SetInputConnection(reader.GetOutputPort())
    mesher.SetInputConnection(reader.GetOutputPort())
    optimiser.SetInputConnection(0, mesher.GetOutputPort(0))
    optimiser.SetInputConnection(1, gradient.GetOutputPort(0))
    optimiser.SetInputConnection(2, gradient.GetOutputPort(1))
    quality.SetInputConnection(0, optimiser.GetOutputPort(0))
    quality.SetInputConnection(1, reader.GetOutputPort())
    quality.SetInputConnection(2, gradient.GetOutputPort(1))
    quality.Update()
    outputs = {"reader": (reader, 0), "gradient": (gradient, 0), "corners": (gradient, 1),
               "mesh": (mesher, 0), "tetrahedra": (mesher, 1), "optimised": (optimiser, 0),
               "criteria": (quality, 0), "cells": (quality, 1)}
    return {name: a.GetOutputDataObject(port) for name, (a, port) in outputs.items()}


def size(data):
    return data.GetNumberOfRows() if data.IsA("vtkTable") else data.GetNumberOfPoints()


def digest(data):
    """Points (or table values) as bytes: equal bytes, equal result."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    if data.IsA("vtkTable"):
        column = data.GetColumnByName("Value") or data.GetColumn(data.GetNumberOfColumns() - 1)
        return vtk_to_numpy(column).tobytes() if column is not None and data.GetNumberOfRows() \
            else b""
    if data.IsA("vtkImageData"):
        scalars = data.GetPointData().GetScalars()
        return vtk_to_numpy(scalars).tobytes() if scalars is not None else b""
    points = data.GetPoints()
    return vtk_to_numpy(points.GetData()).tobytes() if points is not None else b""


def total_size(proxy, port, data):
    """Points (or rows) of an output summed over the ranks, from ParaView's data information."""
    info = proxy.GetDataInformation(port)
    if data.IsA("vtkTable"):
        return info.DataInformation.GetNumberOfRows()
    return info.GetNumberOfPoints()


def check_image(path):
    problems = []
    stages = proxies(path)
    for name, proxy, port in stages:
        proxy.UpdatePipeline()
    errors = [chunk for chunk in (window.GetOutput() or "").split("ERROR")[1:]]
    if errors:
        problems.append("rank 0 reported errors: %s" % errors[0][:300])
    reference = one_process(path)
    for name, proxy, port in stages:
        data = proxy.GetClientSideObject().GetOutputDataObject(port)
        total, want = total_size(proxy, port, data), size(reference[name])
        say("%s %s: %d over %d ranks (rank 0: %d), one process: %d" %
            (os.path.basename(path), name, total, ranks, size(data), want))
        if total != want:
            problems.append("%s: %d items over the ranks, %d in one process" % (name, total, want))
        elif size(data) != total:
            problems.append("%s: rank 0 holds %d of %d items" % (name, size(data), total))
        elif digest(data) != digest(reference[name]):
            problems.append("%s differs from the one-process result" % name)
    return problems


def main():
    images = [tmtest.sample_data("synthetic-meristem.inr.gz")]
    crop = os.path.join(os.environ.get("TISSUEMESH_SHARED_DATA", ""), "sam-crop-114cells.inr.gz")
    if os.path.exists(crop):
        images.append(crop)
    elif rank == 0:
        say("sam-crop-114cells.inr.gz absent: the real-data case is skipped")
    problems = []
    for path in images:
        problems += check_image(path)
    for problem in problems:
        say("FAILED: %s" % problem)
    if ranks < 2:
        say("FAILED: run under mpiexec -n 2 (or more)")
        return 1
    say("passed" if not problems else "%d problem(s)" % len(problems))
    return 0 if not problems else 1


if __name__ == "__main__":
    try:
        status = main()
    except Exception:  # pvbatch sends tracebacks to VTK's output window, which is captured
        import traceback
        sys.__stderr__.write(traceback.format_exc())
        status = 1
    if status:  # on success the script just ends: pvbatch then shuts the other ranks down
        sys.exit(status)
