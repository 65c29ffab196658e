"""INRImageReader and INRImageWriter in pvpython: the reader factory offers .inr and .inr.gz,
OpenDataFile and INRImageReader(FileName=...) read the real crop (grid, type, labels), SaveData
writes it back byte for byte, and a broken file gives an empty output."""
import gzip
import os
import shutil
import tempfile

from tmtest import check, load_plugin, shared_data

load_plugin(globals())
from paraview import servermanager
from paraview.simple import Delete, OpenDataFile, SaveData  # INRImageReader: from load_plugin

VTK_UNSIGNED_SHORT = 5
crop = shared_data("sam-crop-114cells.inr.gz")


def check_crop(reader, what):
    reader.UpdatePipeline()
    info = reader.GetDataInformation()
    check(info.GetExtent() == (0, 159, 0, 159, 0, 119), "%s: extent %s" % (what, info.GetExtent()))
    check(info.GetNumberOfPoints() == 160 * 160 * 120, "%s: %d points" % (what, info.GetNumberOfPoints()))
    scalars = reader.PointData["ImageScalars"]
    check(scalars is not None, "%s: no ImageScalars array" % what)
    check(scalars.GetRange() == (1.0, 115.0), "%s: range %s" % (what, scalars.GetRange()))
    check(scalars.GetNumberOfComponents() == 1, "%s: components" % what)
    check(scalars.GetDataType() == VTK_UNSIGNED_SHORT, "%s: type %d" % (what, scalars.GetDataType()))
    bounds = info.GetBounds()
    check(bounds == (0.0, 159.0, 0.0, 159.0, 0.0, 119.0), "%s: bounds %s" % (what, bounds))


# File > Open lists the reader with both extensions.
factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
types = factory.GetSupportedFileTypes(servermanager.ActiveConnection.Session)
check("INRImage label image (MARS, timagetk) (*.inr *.inr.gz)" in types,
      "the reader factory does not offer .inr and .inr.gz: %s" % types)

# Through the factory (as File > Open does) and by name.
reader = OpenDataFile(crop)
check(reader is not None and reader.GetXMLName() == "INRImageReader",
      "OpenDataFile picked %s" % (reader.GetXMLName() if reader else None))
check_crop(reader, "OpenDataFile")
named = INRImageReader(FileName=crop)
check_crop(named, "INRImageReader(FileName=...)")

with gzip.open(crop, "rb") as f:
    original = f.read()

folder = tempfile.mkdtemp(prefix="tissuemesh-inr-")
try:
    # The writer through SaveData, plain and compressed: the same header and voxels as the file
    # read, byte for byte, and readable again.
    plain = os.path.join(folder, "crop.inr")
    zipped = os.path.join(folder, "crop.inr.gz")
    SaveData(plain, proxy=reader)
    SaveData(zipped, proxy=reader, CompressionLevel=9)
    with open(plain, "rb") as f:
        check(f.read() == original, "SaveData .inr is not the original bytes")
    with open(zipped, "rb") as f:
        check(f.read(2) == b"\x1f\x8b", "SaveData .inr.gz is not gzip")
    with gzip.open(zipped, "rb") as f:
        check(f.read() == original, "SaveData .inr.gz does not decompress to the original bytes")
    for path in (plain, zipped):
        again = OpenDataFile(path)
        check_crop(again, "re-read " + os.path.basename(path))
        Delete(again)

    # Big-endian through the writer's ByteOrder: other bytes, same image.
    big = os.path.join(folder, "big.inr")
    SaveData(big, proxy=reader, ByteOrder="BigEndian")
    with open(big, "rb") as f:
        data = f.read()
    check(b"CPU=sun" in data[:256] and data != original, "ByteOrder=BigEndian not written")
    again = INRImageReader(FileName=big)
    check_crop(again, "big-endian")

    # A broken file: an error (printed) and an empty output, no crash.
    broken = os.path.join(folder, "broken.inr")
    with open(broken, "wb") as f:
        f.write(original[:256 + 1000])
    bad = INRImageReader(FileName=broken)
    bad.UpdatePipeline()
    check(bad.GetDataInformation().GetNumberOfPoints() == 0, "a truncated file gave points")
finally:
    shutil.rmtree(folder, ignore_errors=True)
print("INR reader and writer: OK")
