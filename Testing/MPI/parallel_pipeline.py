"""The whole pipeline in ParaView's data-parallel mode (run by CTest as mpiexec -n 2 pvbatch).

Every rank builds reader -> LabelGradientFilter -> CellComplexMesher -> EnergyMeshOptimizer ->
TissueQualityMetrics through proxies, so each filter runs on every rank with its own piece.
Checks, on the bundled sample and on the real crop when present:
- no rank reports an error (ranks other than 0 get empty pieces and must accept them);
- summed over the ranks, each output holds what a one-process run of the same VTK algorithms
  holds (the same points, bit for bit, and the same criteria);
- every rank ends with the same verdict (a failure on one rank fails all).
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


def all_sum(value):
    from vtkmodules.vtkCommonCore import vtkIdTypeArray
    send, receive = vtkIdTypeArray(), vtkIdTypeArray()
    send.InsertNextValue(value)
    receive.SetNumberOfTuples(1)
    controller.AllReduce(send, receive, 2)  # vtkCommunicator::SUM_OP
    return receive.GetValue(0)


def check_image(path):
    problems = []
    stages = proxies(path)
    for name, proxy, port in stages:
        proxy.UpdatePipeline()
    errors = [chunk for chunk in (window.GetOutput() or "").split("ERROR")[1:]]
    if errors:
        problems.append("rank %d reported errors: %s" % (rank, errors[0][:300]))
    window.Initialize()
    reference = one_process(path) if rank == 0 else None
    for name, proxy, port in stages:
        data = proxy.GetClientSideObject().GetOutputDataObject(port)
        total = all_sum(size(data))
        if rank == 0:
            want = size(reference[name])
            say("%s %s: %d over %d ranks (rank 0: %d), one process: %d" %
                (os.path.basename(path), name, total, ranks, size(data), want))
            if total != want:
                problems.append("%s: %d items over the ranks, %d in one process" %
                                (name, total, want))
            elif digest(data) != digest(reference[name]):
                problems.append("%s differs from the one-process result" % name)
        elif size(data):
            problems.append("rank %d: %s is not empty (%d)" % (rank, name, size(data)))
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
        say("FAILED (rank %d): %s" % (rank, problem))
    failed = all_sum(len(problems))
    if ranks < 2 and rank == 0:
        say("FAILED: run under mpiexec -n 2 (or more)")
        return 1
    if rank == 0:
        say("passed" if failed == 0 else "%d problem(s) over the ranks" % failed)
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
