"""Exports for simulation and analysis tools, with every cell's label kept.

Two meshes leave a run: the tissue mesh (triangles, each between the two cells of its
`CellLabels`, its normal pointing from the first to the second) and the labelled tetrahedra of
the Delaunay refinement (`Label`). The tetrahedra fill the refinement's surface, whose triangles
are their faces; the mesher then coarsens that surface and the optimiser moves its walls, so the
volume exports hold the tetrahedra with the walls computed from them (a conformal complex, finer
than the tissue mesh), and the surface exports the coarsened, optimised walls.

Each *interface* (a pair of cells that share a wall, or a cell and the exterior) gets a number,
1, 2, ... in the order of its sorted label pair; `interfaces.csv` lists them.

- gmsh `.msh` 4.1 (`mesh.msh`, `tetrahedra.msh`): one elementary surface per interface, holding
  its triangles once; one physical group per cell in dimension 2 (`cell <label> walls`: the
  walls around the cell), and, for the tetrahedra, in dimension 3 (`cell <label>`: its
  tetrahedra, one elementary volume per cell; names differ across dimensions because meshio
  keys groups by name). A wall's surface belongs to the physical groups of both its
  cells, so each triangle carries its two cells without being duplicated; the tissue's outer
  surface is also the physical group `exterior`. Physical tags are the cell labels. Written
  here: meshio 7.0's writer gives an entity one physical tag only.
- XDMF + HDF5 (`mesh.xdmf`, `tetrahedra.xdmf`, `tetrahedra-facets.xdmf`, each with its `.h5`),
  through meshio, for FEniCS/dolfinx: the tetrahedra with the cell tag `cell` (the label); the
  triangles with `label0`, `label1` (the two cells, exterior as the background label) and
  `interface`.
- medit `.mesh` (`mesh.mesh`, `tetrahedra.mesh`), through meshio: tetrahedra referenced by
  their cell label, triangles by their interface number.
- OBJ (`mesh.obj`), MorphoNet's form: per cell `g <label>`, then its own vertices and its
  triangles, oriented outward.
- STL (`stl/cell-<label>.stl`), binary, through meshio: one closed surface per cell, outward.
"""
import csv
import os

import numpy as np

FORMATS = ("vtp", "ply", "msh", "xdmf", "medit", "obj", "stl")
DEFAULT_FORMATS = ("vtp", "ply")


class ExportError(ValueError):
    """A mesh cannot be exported in a format; the message says why."""


def parse_formats(text):
    """The formats named in a comma-separated list ("all" names every one), in FORMATS order."""
    names = [n.strip().lower() for n in text.split(",") if n.strip()]
    if "all" in names:
        return list(FORMATS)
    unknown = [n for n in names if n not in FORMATS]
    if unknown or not names:
        raise ExportError("unknown format%s %s; choose from %s or all" % (
            "s" if len(unknown) > 1 else "", ", ".join(unknown) or "(none)", ",".join(FORMATS)))
    return [f for f in FORMATS if f in names]


# ---------------------------------------------------------------------------------------------
# The meshes as arrays.

class Surface:
    """Triangles between cells: points (n, 3), triangles (m, 3), pairs (m, 2) int64 (normal from
    pairs[:, 0] to pairs[:, 1]), the cells (every label of the input) and the exterior label."""

    def __init__(self, points, triangles, pairs, cells, background):
        self.points = np.asarray(points, dtype=np.float64)
        self.triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        self.pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        self.cells = np.asarray(cells, dtype=np.int64)
        self.background = int(background)

    def is_exterior(self, labels):
        return (labels == self.background) | (labels == 0)

    def cell_surface(self, cell):
        """The triangles around `cell`, oriented outward (its own vertex numbering kept)."""
        first = self.pairs[:, 0] == cell
        second = self.pairs[:, 1] == cell
        return np.concatenate([self.triangles[first], self.triangles[second][:, ::-1]])

    def triangle_counts(self):
        """{cell: number of triangles around it} for every cell (0 for a cell not meshed)."""
        counts = {int(c): 0 for c in self.cells}
        for column in (0, 1):
            labels, n = np.unique(self.pairs[:, column], return_counts=True)
            for label, k in zip(labels, n):
                if int(label) in counts:
                    counts[int(label)] += int(k)
        return counts


class Volume:
    """Tetrahedra (k, 4) with their cell label (k,), and the walls between labels from them."""

    def __init__(self, points, tetrahedra, labels, cells, background):
        self.points = np.asarray(points, dtype=np.float64)
        self.tetrahedra = np.asarray(tetrahedra, dtype=np.int64).reshape(-1, 4)
        self.labels = np.asarray(labels, dtype=np.int64)
        self.surface = _walls_of(self.points, self.tetrahedra, self.labels, cells, background)


def _walls_of(points, tets, labels, cells, background):
    """The faces between tetrahedra of different labels, and those on the complex's boundary
    (exterior), each once, oriented out of the tetrahedron that carries pairs[:, 0]."""
    # Face i of a tetrahedron is opposite vertex i; these orders face away from it when the
    # tetrahedron is positively oriented.
    local = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])
    faces = tets[:, local].reshape(-1, 3)
    owner = np.repeat(np.arange(len(tets)), 4)
    a, b, c, d = (points[tets[:, i]] for i in range(4))
    positive = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) > 0
    faces = np.where(np.repeat(positive, 4)[:, None], faces, faces[:, ::-1])
    key = np.sort(faces, axis=1)
    order = np.lexsort((key[:, 2], key[:, 1], key[:, 0]))
    key, faces, owner = key[order], faces[order], owner[order]
    same_as_next = np.all(key[1:] == key[:-1], axis=1)
    first = np.ones(len(key), dtype=bool)
    first[1:] = ~same_as_next
    starts = np.flatnonzero(first)
    count = np.diff(np.append(starts, len(key)))
    if np.any(count > 2):
        raise ExportError("the tetrahedra are not a valid mesh: a face is shared by more than "
                          "two tetrahedra")
    inner = count == 2
    label_a = labels[owner[starts]]
    label_b = np.where(inner, labels[owner[np.minimum(starts + 1, len(key) - 1)]], background)
    keep = ~inner | (label_a != label_b)
    tri = faces[starts][keep]
    pairs = np.stack([label_a[keep], label_b[keep]], axis=1)
    return Surface(points, tri, pairs, cells, background)


def surface_from_polydata(mesh, background):
    """A Surface from a tissue mesh (vtkPolyData of triangles with CellLabels)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    polys = mesh.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    if len(offsets) > 1 and not np.all(np.diff(offsets) == 3):
        raise ExportError("the mesh has polygons that are not triangles")
    labels = mesh.GetCellData().GetArray("CellLabels")
    if labels is None or labels.GetNumberOfComponents() != 2:
        raise ExportError("the mesh has no CellLabels array (two cell labels per triangle)")
    cells = mesh.GetFieldData().GetArray("Labels")
    pairs = vtk_to_numpy(labels).reshape(-1, 2)
    points = vtk_to_numpy(mesh.GetPoints().GetData()) if mesh.GetPoints() else np.zeros((0, 3))
    triangles = vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)
    cell_ids = vtk_to_numpy(cells) if cells is not None else _cells_of_pairs(pairs, background)
    return Surface(points, triangles, pairs, cell_ids, background)


def volume_from_grid(grid, background, cells=None):
    """A Volume from labelled tetrahedra (vtkUnstructuredGrid with the cell array Label)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    label = grid.GetCellData().GetArray("Label")
    if label is None:
        raise ExportError("the tetrahedra have no Label array")
    types = vtk_to_numpy(grid.GetCellTypesArray()) if grid.GetNumberOfCells() else np.zeros(0)
    if np.any(types != 10):  # VTK_TETRA
        raise ExportError("the volume mesh has cells that are not tetrahedra")
    points = vtk_to_numpy(grid.GetPoints().GetData()) if grid.GetPoints() else np.zeros((0, 3))
    tets = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    labels = vtk_to_numpy(label).astype(np.int64)
    if cells is None:
        cells = np.unique(labels)
    return Volume(points, tets, labels, cells, background)


def _cells_of_pairs(pairs, background):
    labels = np.unique(pairs)
    return labels[(labels != background) & (labels != 0)]


def interface_numbers(*surfaces):
    """{(label0, label1) sorted: number from 1} over the interfaces of `surfaces`."""
    pairs = np.concatenate([np.sort(s.pairs, axis=1) for s in surfaces]) if surfaces else \
        np.zeros((0, 2), np.int64)
    unique = np.unique(pairs, axis=0) if len(pairs) else pairs
    return {(int(a), int(b)): i + 1 for i, (a, b) in enumerate(unique)}


def _interface_of(surface, numbers):
    """Each triangle's interface number (numbers: sorted label pair -> number)."""
    if not len(surface.pairs):
        return np.zeros(0, np.int64)
    ordered = np.sort(surface.pairs, axis=1)
    unique, inverse = np.unique(ordered, axis=0, return_inverse=True)
    table = np.array([numbers[(int(a), int(b))] for a, b in unique], dtype=np.int64)
    return table[inverse.reshape(-1)]


def _tag_type(*arrays):
    """int32 when every value fits (dolfinx's meshtags are int32), else int64."""
    info = np.iinfo(np.int32)
    fits = all(len(a) == 0 or (a.min() >= info.min and a.max() <= info.max) for a in arrays)
    return np.int32 if fits else np.int64


# ---------------------------------------------------------------------------------------------
# Writers.

def write_interfaces_csv(path, numbers, background):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["Interface", "Label0", "Label1", "Exterior"])
        for (a, b), n in sorted(numbers.items(), key=lambda item: item[1]):
            writer.writerow([n, a, b, int(a in (0, background) or b in (0, background))])


def write_msh(path, surface, numbers, volume_labels=None, tetrahedra=None):
    """gmsh MSH 4.1 (ASCII): interfaces as elementary surfaces that belong to the physical
    groups of both their cells; with `tetrahedra` (k, 4) and `volume_labels` (k,), one
    elementary volume and one physical volume per cell. Physical tag = cell label."""
    cells = [int(c) for c in surface.cells]
    interface = _interface_of(surface, numbers)
    used = sorted(set(int(i) for i in interface))
    pair_of = {n: p for p, n in numbers.items()}
    exterior_tag = _exterior_tag(surface)
    volumes = []
    if tetrahedra is not None:
        volumes = sorted(set(int(c) for c in volume_labels))
    points = surface.points
    lines = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$PhysicalNames"]
    walled = set()
    for n in used:
        walled.update(pair_of[n])
    names = ["2 %d \"cell %d walls\"" % (c, c) for c in cells if c in walled]
    has_exterior = any(surface.is_exterior(np.array(pair_of[n])).any() for n in used)
    if has_exterior:
        names.append("2 %d \"exterior\"" % exterior_tag)
    names += ["3 %d \"cell %d\"" % (c, c) for c in volumes]
    lines += [str(len(names))] + names + ["$EndPhysicalNames", "$Entities"]
    lines.append("0 0 %d %d" % (len(used), len(volumes)))
    lo = points.min(axis=0) if len(points) else np.zeros(3)
    hi = points.max(axis=0) if len(points) else np.zeros(3)
    box = "%.17g %.17g %.17g %.17g %.17g %.17g" % (tuple(lo) + tuple(hi))
    around = {c: [] for c in volumes}
    for n in used:
        a, b = pair_of[n]
        tags = [t if not surface.is_exterior(np.array([t]))[0] else exterior_tag for t in (a, b)]
        lines.append("%d %s %d %s 0" % (n, box, len(tags), " ".join(map(str, tags))))
        for t in (a, b):
            if t in around:
                around[t].append(n)
    for c in volumes:
        lines.append("%d %s 1 %d %d %s" % (c, box, c, len(around[c]),
                                           " ".join(map(str, around[c]))))
    lines.append("$EndEntities")
    # Nodes: one block, classified on the first entity (gmsh needs every node in a block).
    node_dim, node_tag = (3, volumes[0]) if volumes else (2, used[0] if used else 1)
    n = len(points)
    lines += ["$Nodes", "1 %d 1 %d" % (n, n), "%d %d 0 %d" % (node_dim, node_tag, n)]
    lines += [_rows(np.arange(1, n + 1)[:, None], "%d"), _rows(points, "%.17g"), "$EndNodes"]
    # The triangles of an interface all face the same way: out of its cell on the outer
    # surface, else from the smaller label to the larger. Elements are grouped by entity with
    # one stable sort (not one pass per interface).
    inner = {}
    for number in used:
        a, b = pair_of[number]
        inner[number] = b if surface.is_exterior(np.array([a]))[0] else a
    inner_of = np.array([inner[int(i)] for i in interface], dtype=np.int64) if len(interface) \
        else np.zeros(0, np.int64)
    flip = surface.pairs[:, 0] != inner_of
    oriented = np.where(flip[:, None], surface.triangles[:, ::-1], surface.triangles) + 1
    blocks = list(_grouped(interface, oriented, 2, 2))
    if volumes:
        blocks += list(_grouped(np.asarray(volume_labels), np.asarray(tetrahedra) + 1, 3, 4))
    total = sum(len(nodes) for _, _, nodes in blocks)
    lines += ["$Elements", "%d %d 1 %d" % (len(blocks), total, total)]
    tag = 1
    for dim, entity, nodes in blocks:
        lines.append("%d %d %d %d" % (dim, entity, 2 if dim == 2 else 4, len(nodes)))
        lines.append(_rows(np.column_stack([np.arange(tag, tag + len(nodes)), nodes]), "%d"))
        tag += len(nodes)
    lines.append("$EndElements")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def _grouped(keys, rows, dim, _type):
    """(dim, key, rows of that key) for each key in increasing order, rows in their order."""
    order = np.argsort(keys, kind="stable")
    keys, rows = keys[order], rows[order]
    values, starts = np.unique(keys, return_index=True)
    ends = np.append(starts[1:], len(keys))
    for value, start, end in zip(values, starts, ends):
        yield dim, int(value), rows[start:end]


def _rows(array, fmt):
    """The rows of a 2-D array as text lines (without the last newline)."""
    import io
    buffer = io.StringIO()
    np.savetxt(buffer, array, fmt=fmt, delimiter=" ")
    return buffer.getvalue().rstrip("\n")


def _exterior_tag(surface):
    """The physical tag of the exterior group: the background label, unless it is 0 or a cell."""
    taken = set(int(c) for c in surface.cells)
    if surface.background > 0 and surface.background not in taken:
        return surface.background
    return (max(taken) + 1) if taken else 1


def _triangle_tags(surface, numbers):
    kind = _tag_type(surface.pairs)
    return {"label0": surface.pairs[:, 0].astype(kind), "label1": surface.pairs[:, 1].astype(kind),
            "interface": _interface_of(surface, numbers).astype(np.int32)}


def write_xdmf(path, surface, numbers):
    """XDMF + HDF5 of triangles with cell data label0, label1, interface (meshio)."""
    import meshio
    tags = _triangle_tags(surface, numbers)
    mesh = meshio.Mesh(surface.points, [("triangle", surface.triangles)],
                       cell_data={k: [v] for k, v in tags.items()})
    meshio.xdmf.write(path, mesh)


def write_xdmf_tetrahedra(path, volume):
    """XDMF + HDF5 of the tetrahedra with the cell tag `cell` (meshio)."""
    import meshio
    mesh = meshio.Mesh(volume.points, [("tetra", volume.tetrahedra)],
                       cell_data={"cell": [volume.labels.astype(_tag_type(volume.labels))]})
    meshio.xdmf.write(path, mesh)


def write_medit(path, surface, numbers, volume=None):
    """medit .mesh: triangles referenced by interface number; tetrahedra by cell label."""
    import meshio
    interface = _interface_of(surface, numbers)
    cells = [("triangle", surface.triangles)]
    refs = [interface]
    if volume is not None:
        cells.append(("tetra", volume.tetrahedra))
        refs.append(volume.labels)
    for ref in refs:
        if len(ref) and (ref.min() < np.iinfo(np.int32).min or ref.max() > np.iinfo(np.int32).max):
            raise ExportError("medit references are 32-bit: a label does not fit")
    mesh = meshio.Mesh(surface.points, cells,
                       cell_data={"medit:ref": [r.astype(np.int32) for r in refs]})
    meshio.medit.write(path, mesh)


def write_obj(path, surface):
    """OBJ in MorphoNet's form: for each cell `g <label>`, its vertices, its faces (outward)."""
    lines = ["# TissueMesh: one group per cell, named by its label (MorphoNet's form)"]
    offset = 0
    for cell in surface.cells:
        tri = surface.cell_surface(cell)
        if not len(tri):
            continue
        used, local = np.unique(tri, return_inverse=True)
        lines.append("g %d" % cell)
        lines += ["v %.9g %.9g %.9g" % tuple(p) for p in surface.points[used]]
        faces = local.reshape(-1, 3) + 1 + offset
        lines += ["f %d %d %d" % tuple(f) for f in faces]
        offset += len(used)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_stl_cells(folder_path, surface, prefix=""):
    """One binary STL per cell, `<prefix>cell-<label>.stl`, its closed surface oriented outward;
    returns the names written."""
    import meshio
    names = []
    for cell in surface.cells:
        tri = surface.cell_surface(cell)
        if not len(tri):
            continue
        used, local = np.unique(tri, return_inverse=True)
        name = "%scell-%d.stl" % (prefix, cell)
        mesh = meshio.Mesh(surface.points[used], [("triangle", local.reshape(-1, 3))])
        meshio.stl.write(os.path.join(folder_path, name), mesh, binary=True)
        names.append(name)
    return names


# ---------------------------------------------------------------------------------------------
# What the command writes for each format.

def write_formats(formats, result, folder, background):
    """Writes the exports of `formats` (besides vtp and ply, which the command writes itself)
    into `folder` (an OutputFolder): the optimised tissue mesh result["mesh"] and the
    tetrahedra result["tetrahedra"]."""
    wanted = [f for f in formats if f not in ("vtp", "ply")]
    if not wanted:
        return
    surface = surface_from_polydata(result["mesh"], background)
    volume = None
    if any(f in wanted for f in ("msh", "xdmf", "medit")):
        volume = volume_from_grid(result["tetrahedra"], background, surface.cells)
    numbers = interface_numbers(surface, *( [volume.surface] if volume is not None else []))
    if volume is not None:
        write_interfaces_csv(folder.file("interfaces.csv"), numbers, background)
    if "msh" in wanted:
        write_msh(folder.file("mesh.msh"), surface, numbers)
        write_msh(folder.file("tetrahedra.msh"), volume.surface, numbers, volume.labels,
                  volume.tetrahedra)
    if "xdmf" in wanted:
        for name, write in (("mesh", lambda p: write_xdmf(p, surface, numbers)),
                            ("tetrahedra", lambda p: write_xdmf_tetrahedra(p, volume)),
                            ("tetrahedra-facets",
                             lambda p: write_xdmf(p, volume.surface, numbers))):
            folder.file(name + ".h5")  # meshio writes it beside the .xdmf
            write(folder.file(name + ".xdmf"))
    if "medit" in wanted:
        write_medit(folder.file("mesh.mesh"), surface, numbers)
        write_medit(folder.file("tetrahedra.mesh"), volume.surface, numbers, volume)
    if "obj" in wanted:
        write_obj(folder.file("mesh.obj"), surface)
    if "stl" in wanted:
        from tissuemesh.output_folder import OutputFolder
        stl = OutputFolder(folder.file("stl"))
        try:
            for name in write_stl_cells(stl.staging, surface):
                stl.file(name)
            stl.commit()
        except BaseException:
            stl.discard()
            raise


def write_file(fmt, data, path, background):
    """One export from a VTK data set, for ParaView's writers: `data` is a tissue mesh
    (vtkPolyData with CellLabels) or labelled tetrahedra (vtkUnstructuredGrid with Label).
    Files other than `path` go beside it: STEM-interfaces.csv (msh, xdmf, medit),
    STEM-facets.xdmf (xdmf of tetrahedra), STEM-cell-LABEL.stl (stl)."""
    stem = path[:-len(os.path.splitext(path)[1])] if os.path.splitext(path)[1] else path
    if data is None:
        raise ExportError("no input")
    if data.IsA("vtkPolyData"):
        surface, volume = surface_from_polydata(data, background), None
    elif data.IsA("vtkUnstructuredGrid"):
        volume = volume_from_grid(data, background)
        surface = volume.surface
    else:
        raise ExportError("the input is a %s, not a tissue mesh or labelled tetrahedra" %
                          data.GetClassName())
    if fmt in ("obj", "stl") and volume is not None:
        raise ExportError("%s holds surfaces: give it the tissue mesh, not tetrahedra" % fmt)
    numbers = interface_numbers(surface)
    if fmt in ("msh", "xdmf", "medit"):
        write_interfaces_csv(stem + "-interfaces.csv", numbers, background)
    if fmt == "msh":
        if volume is None:
            write_msh(path, surface, numbers)
        else:
            write_msh(path, surface, numbers, volume.labels, volume.tetrahedra)
    elif fmt == "xdmf":
        if volume is None:
            write_xdmf(path, surface, numbers)
        else:
            write_xdmf_tetrahedra(path, volume)
            write_xdmf(stem + "-facets.xdmf", surface, numbers)
    elif fmt == "medit":
        write_medit(path, surface, numbers, volume)
    elif fmt == "obj":
        write_obj(path, surface)
    elif fmt == "stl":
        folder, name = os.path.split(stem)
        write_stl_cells(folder or ".", surface, prefix=name + "-")
    else:
        raise ExportError("unknown format %s" % fmt)
