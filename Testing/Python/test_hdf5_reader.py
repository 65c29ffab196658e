"""HDF5LabelImageReader in pvpython, on files written here with h5py: File > Open offers .h5 and
.hdf5; a PlantSeg-like file (raw float stack beside a gzip-compressed segmentation, anisotropic
element_size_um) reads with the axes and spacing right and every value in place; every integer
type, either byte order; the automatic choice and DatasetName; one clear error each for a
missing dataset, a dataset that is not 3-D, a float dataset, a file without labels, a truncated
file and a file that is not HDF5; the command's read_image reads .h5 through the reader, and the
sample meristem stored as HDF5 reads as its INR original and meshes into the same cells."""
import os
import shutil
import tempfile

import h5py
import numpy as np

from tmtest import check, load_plugin, sample_data

load_plugin(globals())
from paraview import servermanager
from paraview.simple import Delete, OpenDataFile  # HDF5LabelImageReader: from load_plugin
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import VTK_STRING
from vtkmodules.util.misc import calldata_type

VTK_TYPES = {"int8": 15, "uint8": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7,
             "int64": 16, "uint64": 17}


def read(path, dataset=None):
    """Updates a reader on path; returns (image, errors, warnings, reader proxy)."""
    props = {"FileName": path}
    if dataset is not None:
        props["DatasetName"] = dataset
    proxy = HDF5LabelImageReader(**props)
    algorithm = proxy.GetClientSideObject()
    errors, warnings = [], []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message))

    @calldata_type(VTK_STRING)
    def on_warning(_obj, _event, message):
        warnings.append(str(message))

    tags = [algorithm.AddObserver("ErrorEvent", on_error),
            algorithm.AddObserver("WarningEvent", on_warning)]
    algorithm.Modified()  # the proxy's creation read the information already: again, observed
    algorithm.Update()
    for tag in tags:
        algorithm.RemoveObserver(tag)
    return algorithm.GetOutputDataObject(0), errors, warnings, proxy


def values_zyx(image):
    """The image's scalars as a z, y, x numpy array."""
    nx, ny, nz = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(nz, ny, nx)


def check_error(path, dataset, words, what):
    image, errors, _warnings, proxy = read(path, dataset)
    check(len(errors) == 1, "%s: expected one error, got %s" % (what, errors))
    for word in words:
        check(word in errors[0], "%s: %r not in the error: %s" % (what, word, errors[0]))
    check(image.GetNumberOfPoints() == 0, "%s: the output is not empty" % what)
    Delete(proxy)


folder = tempfile.mkdtemp(prefix="tissuemesh-hdf5-")
try:
    # File > Open lists the reader with both extensions.
    factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
    types = factory.GetSupportedFileTypes(servermanager.ActiveConnection.Session)
    check("HDF5 label image (PlantSeg) (*.h5 *.hdf5)" in types,
          "the reader factory does not offer .h5 and .hdf5: %s" % types)

    # A PlantSeg-like file: z, y, x of 7 x 6 x 5 voxels, each value telling its own position,
    # voxels 2 um deep, 0.5 um high, 0.25 um wide; "raw" (float) sorts before "segmentation".
    nz, ny, nx = 7, 6, 5
    z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    labels = (1 + x + 10 * y + 100 * z).astype(np.uint16)
    plantseg = os.path.join(folder, "plantseg.h5")
    with h5py.File(plantseg, "w") as f:
        f.create_dataset("predictions", data=np.random.default_rng(1).random((nz, ny, nx)))
        f.create_dataset("raw", data=(labels * 3).astype(np.uint16))  # integers, not labels
        seg = f.create_dataset("segmentation", data=labels, compression="gzip", chunks=(3, 3, 3))
        seg.attrs["element_size_um"] = np.array([2.0, 0.5, 0.25])
    image, errors, warnings, proxy = read(plantseg)
    check(not errors and not warnings, "PlantSeg-like file: %s %s" % (errors, warnings))
    check(image.GetDimensions() == (nx, ny, nz), "dimensions %s" % (image.GetDimensions(),))
    check(image.GetSpacing() == (0.25, 0.5, 2.0), "spacing %s" % (image.GetSpacing(),))
    check(image.GetOrigin() == (0.0, 0.0, 0.0), "origin %s" % (image.GetOrigin(),))
    scalars = image.GetPointData().GetScalars()
    check(scalars.GetName() == "segmentation" and scalars.GetDataType() == VTK_TYPES["uint16"],
          "array %s of type %d" % (scalars.GetName(), scalars.GetDataType()))
    check(np.array_equal(values_zyx(image), labels), "the values are not in x-fastest order")
    # The voxel at x=4, y=1, z=6 holds 1 + 4 + 10 + 600 and sits at (1.0, 0.5, 12.0).
    point = image.FindPoint(1.0, 0.5, 12.0)
    check(scalars.GetValue(point) == 615, "value at (1, 0.5, 12): %d" % scalars.GetValue(point))
    proxy.SMProxy.UpdatePropertyInformation()
    listed = proxy.SMProxy.GetProperty("DatasetNames")
    names = [listed.GetElement(i) for i in range(listed.GetNumberOfElements())]
    check(names == ["", "/raw", "/segmentation"], "dataset list %s" % names)
    Delete(proxy)

    # File > Open picks this reader; .hdf5 too.
    copy = os.path.join(folder, "plantseg.hdf5")
    shutil.copy(plantseg, copy)
    opened = OpenDataFile(copy)
    check(opened is not None and opened.GetXMLName() == "HDF5LabelImageReader",
          "OpenDataFile picked %s" % (opened.GetXMLName() if opened else None))
    opened.UpdatePipeline()
    check(opened.GetDataInformation().GetNumberOfPoints() == nx * ny * nz, "OpenDataFile points")
    Delete(opened)

    # Another dataset by name, with or without the leading slash.
    for name in ("raw", "/raw"):
        image, errors, _w, proxy = read(plantseg, name)
        check(not errors and np.array_equal(values_zyx(image), labels * 3), "DatasetName " + name)
        Delete(proxy)

    # Every integer type, both byte orders, extreme values; nested groups; the first label name
    # in name order ("cells" < "label"); no element_size_um: spacing 1 and one warning.
    for dtype in ("int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"):
        for order in ("<", ">"):
            t = np.dtype(dtype).newbyteorder(order)
            info = np.iinfo(t)
            values = np.arange(nz * ny * nx, dtype=np.int64).reshape(nz, ny, nx) % 50
            values = values.astype(t)
            values[0, 0, 0], values[-1, -1, -1] = info.min, info.max
            path = os.path.join(folder, "%s%s.h5" % (dtype, "be" if order == ">" else "le"))
            with h5py.File(path, "w") as f:
                f.create_dataset("volumes/cells", data=values)
                f.create_dataset("volumes/label", data=np.zeros((2, 2, 2), np.uint8))
            image, errors, warnings, proxy = read(path)
            what = "%s %s" % (dtype, order)
            check(not errors, "%s: %s" % (what, errors))
            check(len(warnings) == 1 and "element_size_um" in warnings[0],
                  "%s: warnings %s" % (what, warnings))
            check(image.GetPointData().GetScalars().GetDataType() == VTK_TYPES[dtype],
                  "%s: VTK type %d" % (what, image.GetPointData().GetScalars().GetDataType()))
            check(image.GetSpacing() == (1.0, 1.0, 1.0), "%s: spacing" % what)
            got = values_zyx(image)
            check(np.array_equal(got, values.astype(np.dtype(dtype))), "%s: values differ" % what)
            check(image.GetPointData().GetScalars().GetName() == "cells", "%s: read %s" % (
                what, image.GetPointData().GetScalars().GetName()))
            Delete(proxy)

    # element_size_um on the file instead of the dataset.
    on_root = os.path.join(folder, "root-spacing.h5")
    with h5py.File(on_root, "w") as f:
        f.create_dataset("label", data=labels)
        f.attrs["element_size_um"] = [3, 2, 1]
    image, errors, warnings, proxy = read(on_root)
    check(not errors and not warnings and image.GetSpacing() == (1.0, 2.0, 3.0),
          "element_size_um of the file: %s %s" % (image.GetSpacing(), errors + warnings))
    Delete(proxy)

    # Bad input: one clear error each, an empty output.
    check_error(plantseg, "nuclei", ["no dataset /nuclei", "/segmentation (7 x 6 x 5 uint16)"],
                "missing dataset")
    check_error(plantseg, "predictions", ["float64", "not integer labels"], "float dataset")
    flat = os.path.join(folder, "flat.h5")
    with h5py.File(flat, "w") as f:
        f.create_dataset("segmentation", data=np.ones((4, 5), np.uint16))
        f.create_dataset("stack", data=np.ones((2, 4, 5, 3), np.uint16))
    check_error(flat, "segmentation", ["4 x 5", "not a 3-D image"], "2-D dataset")
    check_error(flat, "stack", ["2 x 4 x 5 x 3", "not a 3-D image"], "4-D dataset")
    floats = os.path.join(folder, "probabilities.h5")
    with h5py.File(floats, "w") as f:
        f.create_dataset("segmentation", data=np.zeros((4, 5, 6), np.float32))
    check_error(floats, None, ["no 3-D integer dataset", "/segmentation (4 x 5 x 6 float32)"],
                "only a float segmentation")
    with open(plantseg, "rb") as f:
        data = f.read()
    truncated = os.path.join(folder, "truncated.h5")
    with open(truncated, "wb") as f:
        f.write(data[:len(data) // 2])
    check_error(truncated, None, ["damaged or truncated"], "truncated file")
    garbage = os.path.join(folder, "garbage.h5")
    with open(garbage, "wb") as f:
        f.write(b"not an image\n" * 100)
    check_error(garbage, None, ["not an HDF5 file"], "not HDF5")
    check_error(os.path.join(folder, "absent.h5"), None, ["does not exist"], "absent file")

    # The command reads .h5 through the reader: the sample meristem stored as PlantSeg would
    # (z, y, x, element_size_um) gives the same image and the same meshed cells.
    import tissuemesh.pipeline as pipeline
    sample = sample_data("synthetic-meristem.inr.gz")
    inr = pipeline.read_image(sample)
    inr.GetClientSideObject().Update()
    original = pipeline.output(inr)
    volume = values_zyx(original)
    sx, sy, sz = original.GetSpacing()
    as_h5 = os.path.join(folder, "synthetic-meristem.h5")
    with h5py.File(as_h5, "w") as f:
        d = f.create_dataset("segmentation", data=volume, compression="gzip")
        d.attrs["element_size_um"] = [sz, sy, sx]
    reader = pipeline.read_image(as_h5)
    check(reader.GetXMLName() == "HDF5LabelImageReader", "read_image used %s" % reader.GetXMLName())
    reader.GetClientSideObject().Update()
    again = pipeline.output(reader)
    check(again.GetDimensions() == original.GetDimensions() and
          again.GetSpacing() == original.GetSpacing() and
          np.array_equal(values_zyx(again), volume), "the HDF5 copy of the sample differs")
    quiet = lambda line: None
    from_inr = pipeline.run(sample, log=quiet, optimise=False)
    from_h5 = pipeline.run(as_h5, log=quiet, optimise=False)
    # The same cells meshed (the parallel mesher's triangles may differ from run to run).
    cells = [sorted(vtk_to_numpy(r["mesh"].GetFieldData().GetArray("Labels")).tolist())
             for r in (from_inr, from_h5)]
    check(cells[0] == cells[1] and len(cells[0]) > 10,
          "cells meshed: INR %d, HDF5 %d" % (len(cells[0]), len(cells[1])))
    # A dataset whose name says nothing (ilastik's "exported_data"): the pipeline names it.
    unnamed = os.path.join(folder, "exported.h5")
    with h5py.File(unnamed, "w") as f:
        d = f.create_dataset("exported_data", data=volume, compression="gzip")
        d.attrs["element_size_um"] = [sz, sy, sx]
    try:
        pipeline.run(unnamed, log=quiet, optimise=False)
        check(False, "an HDF5 file without a label-named dataset was read")
    except pipeline.PipelineError as error:
        check("exported_data" in str(error) and "no 3-D integer dataset" in str(error),
              "unnamed dataset: %s" % error)
    named = pipeline.run(unnamed, {"hdf5_dataset": "exported_data"}, log=quiet, optimise=False)
    check(sorted(vtk_to_numpy(named["mesh"].GetFieldData().GetArray("Labels")).tolist()) ==
          cells[0], "the named dataset meshes other cells")
    print("HDF5LabelImageReader: all checks passed")
finally:
    shutil.rmtree(folder, ignore_errors=True)
