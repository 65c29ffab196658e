"""Opening a label image file, and refusing damaged or absurd ones before any reader runs.

ParaView's image readers report a short or missing data file only as text on the terminal
(MetaIO prints to standard output) and hand on an image that is zero-filled or uninitialised,
and they allocate whatever size a header announces (std::bad_alloc for a DimSize of 1e9^3, or a
loop that never ends for such a NRRD). So the header of each format the command opens through
ParaView is read here first: its sizes must be whole numbers, the image must fit in memory, and
an uncompressed payload must be in the file. After reading, any error a reader reported, or an
image whose values do not fill its extent, is a failure too (check_read).

The plugin's INR and HDF5 readers do these checks themselves. `.tif`/`.tiff` go to VTK's TIFF reader,
which reads a multi-page TIFF as a 3-D image (ParaView's default for them is a 2-D raster reader).
"""
import os
import re

SUFFIXES = (".inr", ".inr.gz", ".h5", ".hdf5", ".mha", ".mhd", ".nrrd", ".nhdr", ".vti", ".tif",
            ".tiff")
SUPPORTED = ".inr/.inr.gz, .h5/.hdf5, .mha/.mhd, .nrrd/.nhdr, .vti, .tif/.tiff"

# Bytes per voxel of each MetaImage and NRRD element type.
_META_TYPES = {"MET_CHAR": 1, "MET_UCHAR": 1, "MET_SHORT": 2, "MET_USHORT": 2, "MET_INT": 4,
               "MET_UINT": 4, "MET_LONG": 4, "MET_ULONG": 4, "MET_LONG_LONG": 8,
               "MET_ULONG_LONG": 8, "MET_FLOAT": 4, "MET_DOUBLE": 8}
_NRRD_TYPES = {}
for _names, _size in ((("signed char", "int8", "int8_t", "char"), 1),
                      (("uchar", "unsigned char", "uint8", "uint8_t"), 1),
                      (("short", "short int", "signed short", "signed short int", "int16",
                        "int16_t"), 2),
                      (("ushort", "unsigned short", "unsigned short int", "uint16",
                        "uint16_t"), 2),
                      (("int", "signed int", "int32", "int32_t"), 4),
                      (("uint", "unsigned int", "uint32", "uint32_t"), 4),
                      (("longlong", "long long", "long long int", "signed long long",
                        "signed long long int", "int64", "int64_t"), 8),
                      (("ulonglong", "unsigned long long", "unsigned long long int", "uint64",
                        "uint64_t"), 8),
                      (("float",), 4), (("double",), 8)):
    for _name in _names:
        _NRRD_TYPES[_name] = _size

# 64-bit integers, which ParaView 5.11's vtkMetaImageReader does not know ("Unknown data type")
# and then frees an invalid pointer.
_META_UNREADABLE = ("MET_LONG_LONG", "MET_ULONG_LONG")
# A compressed payload cannot inflate by more than this (zlib's limit is about 1032).
_MAXIMUM_INFLATE = 1040
_HEADER_BYTES = 1 << 16


class ImageFileError(ValueError):
    """The file cannot be a readable label image; the message says why, in the user's terms."""


def kind(path):
    """'inr', 'hdf5', 'tiff', or None (another format, opened by ParaView's choice of reader)."""
    lower = path.lower()
    if lower.endswith(".inr") or lower.endswith(".inr.gz"):
        return "inr"
    if lower.endswith(".h5") or lower.endswith(".hdf5"):
        return "hdf5"
    if lower.endswith(".tif") or lower.endswith(".tiff"):
        return "tiff"
    return None


def memory_bytes():
    """Physical memory of the machine (0 when unknown)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 0


def check_input_path(path):
    """Refuses a path that is not a readable regular file, naming what it is instead."""
    if os.path.isdir(path):
        raise ImageFileError("%s is a folder, not an image file" % path)
    if not os.path.exists(path):
        raise ImageFileError("input file %s does not exist" % path)
    if not os.path.isfile(path):
        raise ImageFileError("%s is not a regular file" % path)
    if not os.access(path, os.R_OK):
        raise ImageFileError("input file %s is not readable" % path)


def _human(n):
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return ("%d %s" % (n, unit)) if unit == "bytes" else ("%.1f %s" % (n, unit))
        n /= 1024.0
    return "%d bytes" % n


def _whole_numbers(text, path, what, count=None):
    words = text.split()
    values = []
    for word in words:
        if not re.fullmatch(r"[+]?\d+", word):
            raise ImageFileError("%s: %s %r is not a list of whole numbers" % (path, what, text))
        values.append(int(word))
    if not values or (count is not None and len(values) != count):
        raise ImageFileError("%s: %s %r should hold %s whole numbers" %
                             (path, what, text, count or "some"))
    return values


def _check_size(path, dims, voxel_bytes, header_name):
    """The voxel count and the payload must be possible: positive sizes that fit in memory."""
    if any(d < 1 for d in dims):
        raise ImageFileError("%s: the header's %s %s has a size below 1" %
                             (path, header_name, " ".join(map(str, dims))))
    count = 1
    for d in dims:
        count *= d
    need = count * voxel_bytes
    memory = memory_bytes()
    if count >= 2 ** 62 or (memory and need > memory):
        raise ImageFileError(
            "%s: the header announces %s voxels (%s), more than this machine's memory (%s); "
            "the header is damaged or the image too large" %
            (path, "x".join(map(str, dims)), _human(need), _human(memory) if memory else "?"))
    return need


def _check_payload(path, data_path, offset, need, compressed, compressed_size=None):
    """The data file must hold the payload the header announces."""
    if not os.path.isfile(data_path):
        raise ImageFileError("%s: its data file %s is missing" % (path, data_path))
    available = os.path.getsize(data_path) - offset
    if compressed:
        if compressed_size is not None and compressed_size > available:
            raise ImageFileError("%s is cut short: %s of compressed data announced, %s present"
                                 % (path, _human(compressed_size), _human(max(available, 0))))
        if need > max(available, 0) * _MAXIMUM_INFLATE + 4096:
            raise ImageFileError("%s: the header announces %s of voxels, more than %s of "
                                 "compressed data can hold" %
                                 (path, _human(need), _human(max(available, 0))))
    elif available < need:
        raise ImageFileError("%s is cut short: the header announces %s of voxels, the file holds "
                             "%s" % (path, _human(need), _human(max(available, 0))))


def _read_header(path):
    with open(path, "rb") as f:
        return f.read(_HEADER_BYTES)


def check_metaimage(path):
    head = _read_header(path)
    fields = {}
    offset = None
    position = 0
    for raw in head.split(b"\n"):
        line_end = position + len(raw) + 1
        line = raw.decode("latin-1").strip()
        position = line_end
        if not line:
            continue
        if "=" not in line:
            raise ImageFileError("%s is not a MetaImage file (line %r)" % (path, line[:40]))
        key, value = (part.strip() for part in line.split("=", 1))
        fields[key.lower()] = value
        if key.lower() == "elementdatafile":
            offset = position
            break
    if offset is None or "dimsize" not in fields:
        raise ImageFileError("%s: the MetaImage header is incomplete (no DimSize or "
                             "ElementDataFile)" % path)
    ndims = _whole_numbers(fields.get("ndims", "3"), path, "NDims", 1)[0]
    dims = _whole_numbers(fields["dimsize"], path, "DimSize", ndims)
    element = fields.get("elementtype", "").upper()
    if element not in _META_TYPES:
        raise ImageFileError("%s: unknown MetaImage ElementType %r" % (path, element))
    if element in _META_UNREADABLE:
        raise ImageFileError("%s: ParaView's MetaImage reader cannot read %s voxels (it "
                             "corrupts memory); store the labels as MET_UINT, or as .inr" %
                             (path, element))
    channels = _whole_numbers(fields.get("elementnumberofchannels", "1"), path,
                              "ElementNumberOfChannels", 1)[0]
    need = _check_size(path, dims, _META_TYPES[element] * max(channels, 1), "DimSize")
    compressed = fields.get("compresseddata", "false").lower() == "true"
    compressed_size = None
    if compressed and "compresseddatasize" in fields:
        compressed_size = _whole_numbers(fields["compresseddatasize"], path,
                                         "CompressedDataSize", 1)[0]
    data = fields["elementdatafile"]
    if data.upper() == "LOCAL":
        _check_payload(path, path, offset, need, compressed, compressed_size)
    elif data.upper() == "LIST" or "%" in data or " " in data.strip():
        return  # a list of slice files: each slice is checked by the reader only
    else:
        data_path = os.path.join(os.path.dirname(path), data)
        header_size = int(fields.get("headersize", "0") or 0) if \
            re.fullmatch(r"-?\d+", fields.get("headersize", "0") or "0") else 0
        _check_payload(path, data_path, max(header_size, 0), need, compressed,
                       compressed_size)


def check_nrrd(path):
    head = _read_header(path)
    if not head.startswith(b"NRRD"):
        raise ImageFileError("%s is not a NRRD file (no NRRD magic)" % path)
    end = head.find(b"\n\n")
    if end < 0:
        end = head.find(b"\r\n\r\n")
        offset = end + 4
    else:
        offset = end + 2
    if end < 0:
        raise ImageFileError("%s: the NRRD header does not end within %d bytes" %
                             (path, _HEADER_BYTES))
    fields = {}
    for line in head[:end].decode("latin-1").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip().lower()] = value.lstrip("=").strip()
    if "sizes" not in fields or "type" not in fields:
        raise ImageFileError("%s: the NRRD header has no sizes or type" % path)
    dims = _whole_numbers(fields["sizes"], path, "sizes")
    element = fields["type"].lower()
    if element not in _NRRD_TYPES:
        raise ImageFileError("%s: unknown NRRD type %r" % (path, element))
    need = _check_size(path, dims, _NRRD_TYPES[element], "sizes")
    encoding = fields.get("encoding", "raw").lower()
    data = fields.get("data file", fields.get("datafile"))
    if data is not None and (data.upper().startswith("LIST") or " " in data.strip()):
        return
    data_path = os.path.join(os.path.dirname(path), data) if data else path
    skip = fields.get("byte skip", "0")
    if data is not None:
        offset = int(skip) if re.fullmatch(r"\d+", skip) else 0
    if encoding == "raw":
        _check_payload(path, data_path, offset, need, False)
    elif encoding in ("gzip", "gz", "bzip2", "bz2"):
        _check_payload(path, data_path, offset, need, True)
    elif not os.path.isfile(data_path):
        raise ImageFileError("%s: its data file %s is missing" % (path, data_path))


def check_vti(path):
    head = _read_header(path).decode("latin-1")
    match = re.search(r"<ImageData[^>]*WholeExtent\s*=\s*\"([^\"]*)\"", head)
    if match is None:
        if "<VTKFile" not in head:
            raise ImageFileError("%s is not a VTK XML image file" % path)
        return
    words = match.group(1).split()
    if len(words) != 6 or not all(re.fullmatch(r"[+-]?\d+", w) for w in words):
        raise ImageFileError("%s: WholeExtent %r is not six whole numbers" %
                             (path, match.group(1)))
    e = [int(w) for w in words]
    dims = [e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1]
    _check_size(path, dims, 1, "WholeExtent")


def check_header(path):
    """Refuses a file whose header announces an impossible image or a payload it lacks."""
    lower = path.lower()
    try:
        if lower.endswith((".mha", ".mhd")):
            check_metaimage(path)
        elif lower.endswith((".nrrd", ".nhdr")):
            check_nrrd(path)
        elif lower.endswith(".vti"):
            check_vti(path)
    except OSError as error:
        raise ImageFileError("cannot read %s: %s" % (path, error.strerror or error))


def check_read(image, path, error_text):
    """After the reader ran: `error_text` is what VTK reported meanwhile (None if nothing)."""
    if error_text:
        raise ImageFileError("cannot read %s: %s" % (path, error_text))
    if hasattr(image, "GetDimensions"):
        dims = image.GetDimensions()
        count = dims[0] * dims[1] * dims[2]
        scalars = image.GetPointData().GetScalars()
        if scalars is not None and count and scalars.GetNumberOfTuples() != count:
            raise ImageFileError("cannot read %s: %d voxel values for a %dx%dx%d image" %
                                 (path, scalars.GetNumberOfTuples(), dims[0], dims[1], dims[2]))
