"""Writing the pipeline's results: meshes, tables, the chart and the timings.

The files go into an `OutputFolder` (output_folder.py), which puts them in place only when the
run is complete and never replaces anything an earlier run did not write.
"""
import csv
import json

from tissuemesh.output_folder import OutputFolder, OutputFolderError  # noqa: F401


def write_xml(data, path):
    """Inline-binary XML (.vtp/.vtu/.vti): appended mode cannot be read back by Debian's
    ParaView 5.11 with the patched expat, inline binary can."""
    from vtkmodules.vtkIOXML import (vtkXMLImageDataWriter, vtkXMLPolyDataWriter,
                                     vtkXMLUnstructuredGridWriter)
    writers = {"vtkPolyData": vtkXMLPolyDataWriter,
               "vtkUnstructuredGrid": vtkXMLUnstructuredGridWriter,
               "vtkImageData": vtkXMLImageDataWriter}
    writer = writers[data.GetClassName()]()
    writer.SetInputData(data)
    writer.SetFileName(path)
    writer.SetDataModeToBinary()
    writer.SetCompressorTypeToZLib()
    # Level 1: half the time of zlib's default level for files 3 % larger (tetrahedra.vtu of the
    # 977-cell meristem: 0.18 s instead of 0.35 s).
    writer.GetCompressor().SetCompressionLevel(1)
    if not writer.Write():
        raise IOError("could not write %s" % path)


def write_ply(mesh, path, background_label):
    """Binary PLY: vertices, and per face its vertex ids and the two labels of CellLabels (the
    face normal points from label0 to label1; the exterior is background_label)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy as np
    points = vtk_to_numpy(mesh.GetPoints().GetData()).astype("<f8")
    polys = mesh.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    connectivity = vtk_to_numpy(polys.GetConnectivityArray())
    if len(offsets) > 1 and not np.all(np.diff(offsets) == 3):
        raise ValueError("the mesh has non-triangle polygons")
    triangles = connectivity.reshape(-1, 3).astype("<i4")
    labels = vtk_to_numpy(mesh.GetCellData().GetArray("CellLabels")).reshape(-1, 2)
    if labels.size and (labels.min() < 0 or labels.max() > 0xFFFFFFFF):
        raise ValueError("labels outside 0..2^32-1 cannot be stored in PLY")
    header = "\n".join([
        "ply", "format binary_little_endian 1.0",
        "comment TissueMesh tissue mesh: each face separates cell label0 from cell label1",
        "comment the face normal points from label0 to label1; exterior label %d" %
        background_label,
        "element vertex %d" % len(points),
        "property double x", "property double y", "property double z",
        "element face %d" % len(triangles),
        "property list uchar int vertex_indices",
        "property uint label0", "property uint label1",
        "end_header"]) + "\n"
    face = np.zeros(len(triangles), dtype=[("n", "u1"), ("v", "<i4", 3),
                                           ("l0", "<u4"), ("l1", "<u4")])
    face["n"] = 3
    face["v"] = triangles
    face["l0"] = labels[:, 0]
    face["l1"] = labels[:, 1]
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(points.tobytes())
        f.write(face.tobytes())


def table_rows(table):
    """A vtkTable as a header and a list of rows (numbers stay numbers)."""
    columns = [table.GetColumn(i) for i in range(table.GetNumberOfColumns())]
    header = [c.GetName() for c in columns]
    rows = []
    for r in range(table.GetNumberOfRows()):
        row = []
        for c in columns:
            value = c.GetValue(r) if hasattr(c, "GetValue") else c.GetVariantValue(r)
            row.append(value)
        rows.append(row)
    return header, rows


def write_table_csv(table, path):
    header, rows = table_rows(table)
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)


def write_quality(criteria, json_path, csv_path, record=None):
    """quality.json and quality.csv: each criterion, initial and optimised, with its target, the
    value the image itself reaches (ImageReference) and the optimised row's note. `record`
    (parameters, threads, version, spurious corners, refinement) goes into quality.json beside
    the criteria, so that a number can be traced to the run that made it."""
    names = [row["criterion"] for row in criteria["optimised"]]
    initial = {row["criterion"]: row for row in criteria["initial"]}
    doc = []
    for row in criteria["optimised"]:
        first = initial.get(row["criterion"], {})
        doc.append({
            "criterion": row["criterion"],
            "initial": first.get("value") if first.get("computed", False) else None,
            "optimised": row["value"] if row["computed"] else None,
            "target": row["target"],
            "image_reference": row.get("image_reference"),
            "count": row.get("count"),
            "note": row.get("note", ""),
        })
    with open(json_path, "w") as f:
        json.dump(dict(record or {}, criteria=doc), f, indent=2)
    with open(csv_path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["Criterion", "Initial", "Optimised", "Target", "ImageReference"])
        for entry in doc:
            writer.writerow([entry["criterion"], entry["initial"], entry["optimised"],
                             entry["target"], entry["image_reference"]])
    return names


def write_json(obj, path):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2)
