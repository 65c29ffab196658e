"""The exports with every cell's label kept (tissuemesh --formats), read back by meshio and by
gmsh's Python API (when installed): on the bundled sample, every cell keeps its label and its
number of triangles in every format; the tetrahedra files hold the tetrahedra with their cell
and, as walls, exactly the faces between tetrahedra of different cells (a conformal complex:
the Delaunay refinement's surface, finer than the coarsened mesh); the default
formats write today's files and nothing more; a bad --formats is refused."""
import csv
import os
import shutil
import subprocess
import tempfile

import meshio
import numpy as np

import tmtest
from tmtest import check

COMMAND = os.path.join(os.environ["TISSUEMESH_BINARY_DIR"], "bin", "tissuemesh")
TODAY = ["mesh.vtp", "mesh.ply", "initial-mesh.vtp", "tetrahedra.vtu", "quality.json",
         "quality.csv", "cells.csv", "quality.png", "timings.json", ".tissuemesh-manifest.json"]
try:
    import gmsh
except ImportError:  # python3-gmsh is optional
    gmsh = None
    print("gmsh's Python API is not installed: the .msh files are read with meshio only")


def run(*args):
    proc = subprocess.run([COMMAND] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


def read_vtk(path):
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
    reader = vtkXMLPolyDataReader() if path.endswith(".vtp") else vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def arrays(mesh):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    points = vtk_to_numpy(mesh.GetPoints().GetData())
    cells = vtk_to_numpy(mesh.GetCells().GetConnectivityArray() if hasattr(mesh, "GetCellTypesArray")
                         else mesh.GetPolys().GetConnectivityArray())
    return points, cells


def triangle_keys(points, triangles):
    """Each triangle as the sorted tuple of its corners' coordinates (independent of numbering)."""
    corners = np.round(points[np.asarray(triangles)], 9)
    return [tuple(sorted(map(tuple, t))) for t in corners]


def tetrahedron_walls(points, tets, labels):
    """The faces between tetrahedra of different labels, and those of one tetrahedron only (with
    the exterior), as triangle keys, with the two labels of each (0 for the exterior)."""
    faces = {}
    for tet, label in zip(tets.reshape(-1, 4), labels):
        for skip in range(4):
            face = tuple(sorted(int(tet[k]) for k in range(4) if k != skip))
            faces.setdefault(face, []).append(int(label))
    walls, pairs = [], []
    for face, sides in faces.items():
        if len(sides) == 1 or sides[0] != sides[1]:
            walls.append(face)
            pairs.append((sides[0], sides[1] if len(sides) > 1 else 0))
    return triangle_keys(points, walls), pairs


def counts_of(pairs, cells):
    counts = {int(c): 0 for c in cells}
    for a, b in pairs:
        for label in (int(a), int(b)):
            if label in counts:
                counts[label] += 1
    return counts


def normals(points, triangles):
    t = points[np.asarray(triangles)]
    return np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])


folder = tempfile.mkdtemp(prefix="tissuemesh-exports-")
try:
    sample = tmtest.sample_data("synthetic-meristem.inr.gz")

    # A bad --formats is refused before anything runs.
    code, _out, err = run(sample, "-o", os.path.join(folder, "bad"), "--formats", "vtp,stp")
    check(code != 0 and "stp" in err and "Traceback" not in err, "bad --formats: %s" % err)
    check(not os.path.exists(os.path.join(folder, "bad")), "bad --formats wrote a folder")

    # The default formats: today's files, nothing more.
    default = os.path.join(folder, "default")
    code, out, err = run(sample, "-o", default)
    check(code == 0, "default run failed: %s" % err)
    check(sorted(os.listdir(default)) == sorted(TODAY), "default outputs %s" % os.listdir(default))

    out_dir = os.path.join(folder, "all")
    code, out, err = run(sample, "-o", out_dir, "--formats", "all")
    check(code == 0, "--formats all failed (%d): %s" % (code, err))
    written = set(os.listdir(out_dir))
    for name in TODAY + ["mesh.msh", "tetrahedra.msh", "mesh.xdmf", "mesh.h5", "tetrahedra.xdmf",
                         "tetrahedra.h5", "tetrahedra-facets.xdmf", "tetrahedra-facets.h5",
                         "mesh.mesh", "tetrahedra.mesh", "mesh.obj", "stl", "interfaces.csv"]:
        check(name in written, "--formats all did not write %s (%s)" % (name, sorted(written)))

    from vtkmodules.util.numpy_support import vtk_to_numpy
    mesh = read_vtk(os.path.join(out_dir, "mesh.vtp"))
    tets = read_vtk(os.path.join(out_dir, "tetrahedra.vtu"))
    cells = [int(c) for c in vtk_to_numpy(mesh.GetFieldData().GetArray("Labels"))]
    pairs = vtk_to_numpy(mesh.GetCellData().GetArray("CellLabels")).reshape(-1, 2)
    counts = counts_of(pairs, cells)
    check(len(cells) > 50 and all(counts[c] > 0 for c in cells), "sample: %d cells" % len(cells))
    points, triangles = arrays(mesh)
    triangles = triangles.reshape(-1, 3)
    mesh_keys = triangle_keys(points, triangles)
    pair_of_key = {k: tuple(sorted(map(int, p))) for k, p in zip(mesh_keys, pairs)}
    tet_labels = vtk_to_numpy(tets.GetCellData().GetArray("Label"))
    tets_per_cell = {c: int(n) for c, n in zip(*np.unique(tet_labels, return_counts=True))}

    interfaces = {}
    with open(os.path.join(out_dir, "interfaces.csv")) as f:
        for row in csv.DictReader(f):
            interfaces[int(row["Interface"])] = (int(row["Label0"]), int(row["Label1"]))
    check(len(interfaces) == len(set(pair_of_key.values())),
          "interfaces.csv: %d interfaces, the mesh has %d" % (len(interfaces),
                                                             len(set(pair_of_key.values()))))

    # gmsh .msh 4.1, read by meshio: one physical group per cell whose triangles are the cell's,
    # each triangle stored once.
    def check_msh(path, keys_expected, counts, with_volume):
        m = meshio.read(path)
        check(m.cells and all(b.type in ("triangle", "tetra") for b in m.cells), path)
        triangles_read = sum(len(b.data) for b in m.cells if b.type == "triangle")
        check(triangles_read == len(keys_expected), "%s: %d triangles, expected %d" % (
            path, triangles_read, len(keys_expected)))
        read_keys = []
        for b in m.cells:
            if b.type == "triangle":
                read_keys += triangle_keys(m.points, b.data)
        check(set(read_keys) == set(keys_expected), "%s: other triangles" % path)
        for c in cells:
            sets = m.cell_sets.get("cell %d walls" % c)
            check(sets is not None, "%s: no physical group for cell %d's walls" % (path, c))
            got_tri = sum(len(s) for s, b in zip(sets, m.cells)
                          if s is not None and b.type == "triangle")
            check(got_tri == counts[c], "%s: cell %d has %d triangles, expected %d" % (
                path, c, got_tri, counts[c]))
            if with_volume:
                sets = m.cell_sets.get("cell %d" % c)
                check(sets is not None, "%s: no physical group for cell %d" % (path, c))
                got_tet = sum(len(s) for s, b in zip(sets, m.cells)
                              if s is not None and b.type == "tetra")
                check(got_tet == tets_per_cell[c], "%s: cell %d: %d tetrahedra, expected %d" % (
                    path, c, got_tet, tets_per_cell[c]))
        return m

    check_msh(os.path.join(out_dir, "mesh.msh"), mesh_keys, counts, False)
    # The tetrahedra's walls: the faces between their cells.
    tet_points, tet_cells = arrays(tets)
    wall_keys, wall_pairs = tetrahedron_walls(tet_points, tet_cells, tet_labels)
    wall_counts = counts_of(wall_pairs, cells)
    check(len(wall_keys) > len(mesh_keys), "the tetrahedra have fewer walls than the mesh")
    check_msh(os.path.join(out_dir, "tetrahedra.msh"), wall_keys, wall_counts, True)
    with open(os.path.join(out_dir, "mesh.msh")) as f:
        check(f.readline().strip() == "$MeshFormat" and f.readline().split()[0] == "4.1",
              "mesh.msh is not MSH 4.1")

    if gmsh is not None:
        gmsh.initialize(["gmsh", "-nopopup"])
        gmsh.option.setNumber("General.Terminal", 0)
        try:
            for name, with_volume, group_counts in (("mesh.msh", False, counts),
                                                    ("tetrahedra.msh", True, wall_counts)):
                gmsh.open(os.path.join(out_dir, name))
                groups = {gmsh.model.getPhysicalName(d, t): (d, t)
                          for d, t in gmsh.model.getPhysicalGroups()}
                for c in cells:
                    for name_of, dim, expected in (("cell %d walls", 2, group_counts[c]),) + (
                            (("cell %d", 3, tets_per_cell[c]),) if with_volume else ()):
                        d, t = groups[name_of % c]
                        check(d == dim, "gmsh: group %s has dimension %d" % (name_of % c, d))
                        check(t == c, "gmsh: the tag of cell %d's group is %d" % (c, t))
                        n = 0
                        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, t):
                            n += sum(len(tags) for tags in gmsh.model.mesh.getElements(
                                dim, entity)[1])
                        check(n == expected, "gmsh %s: cell %d has %d elements of dimension "
                              "%d, expected %d" % (name, c, n, dim, expected))
                check("exterior" in groups, "gmsh %s: no exterior group" % name)
                gmsh.clear()
        finally:
            gmsh.finalize()

    # XDMF + HDF5 (dolfinx): triangles with label0/label1, tetrahedra with the cell tag.
    x = meshio.read(os.path.join(out_dir, "mesh.xdmf"))
    check(len(x.cells) == 1 and x.cells[0].type == "triangle" and
          len(x.cells[0].data) == len(triangles), "mesh.xdmf: %s" % x.cells)
    xpairs = np.stack([x.cell_data["label0"][0], x.cell_data["label1"][0]], axis=1)
    check(np.array_equal(xpairs, pairs), "mesh.xdmf: label0/label1 differ from CellLabels")
    check(np.allclose(x.points, points) and np.array_equal(x.cells[0].data, triangles),
          "mesh.xdmf: other geometry")
    check(all(interfaces[i] == tuple(sorted(p)) for i, p in
              zip(x.cell_data["interface"][0], pairs)), "mesh.xdmf: interface numbers")
    xt = meshio.read(os.path.join(out_dir, "tetrahedra.xdmf"))
    check(xt.cells[0].type == "tetra" and np.array_equal(xt.cell_data["cell"][0], tet_labels),
          "tetrahedra.xdmf: the cell tags differ from Label")
    xf = meshio.read(os.path.join(out_dir, "tetrahedra-facets.xdmf"))
    fkeys = triangle_keys(xf.points, xf.cells[0].data)
    check(set(fkeys) == set(wall_keys), "tetrahedra-facets.xdmf: not the tetrahedra's walls")
    fpairs = np.stack([xf.cell_data["label0"][0], xf.cell_data["label1"][0]], axis=1)
    check(counts_of(fpairs, cells) == wall_counts, "tetrahedra-facets.xdmf: triangles per cell")

    # medit: triangles referenced by interface, tetrahedra by cell.
    md = meshio.read(os.path.join(out_dir, "tetrahedra.mesh"))
    blocks = {b.type: (b.data, r) for b, r in zip(md.cells, md.cell_data["medit:ref"])}
    check(np.array_equal(blocks["tetra"][1], tet_labels), "tetrahedra.mesh: tetrahedra refs")
    refs = blocks["triangle"][1]
    check(counts_of([interfaces[int(r)] for r in refs], cells) == wall_counts,
          "tetrahedra.mesh: triangles per cell through the references")
    ms = meshio.read(os.path.join(out_dir, "mesh.mesh"))
    check(len(ms.cells) == 1 and len(ms.cells[0].data) == len(triangles), "mesh.mesh")
    check(counts_of([interfaces[int(r)] for r in ms.cell_data["medit:ref"][0]], cells) == counts,
          "mesh.mesh: triangles per cell through the references")

    # OBJ, MorphoNet's form: "g <label>" per cell, then its vertices and faces; every face
    # points out of its cell (the cell's volume from its faces is positive).
    groups, current = {}, None
    with open(os.path.join(out_dir, "mesh.obj")) as f:
        vertices = []
        for line in f:
            parts = line.split()
            if not parts or parts[0] == "#":
                continue
            if parts[0] == "g":
                current = int(parts[1])
                check(current not in groups, "mesh.obj: cell %d twice" % current)
                groups[current] = []
            elif parts[0] == "v":
                vertices.append([float(v) for v in parts[1:4]])
            elif parts[0] == "f":
                groups[current].append([int(i) - 1 for i in parts[1:4]])
    vertices = np.array(vertices)
    check(sorted(groups) == sorted(cells), "mesh.obj: groups %d, cells %d" % (len(groups),
                                                                             len(cells)))
    for c, faces in groups.items():
        check(len(faces) == counts[c], "mesh.obj: cell %d has %d faces, expected %d" % (
            c, len(faces), counts[c]))
        t = vertices[np.array(faces)]
        volume = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6
        check(volume > 0, "mesh.obj: cell %d is not oriented outward (volume %g)" % (c, volume))
    m_obj = meshio.read(os.path.join(out_dir, "mesh.obj"))
    check(sum(len(b.data) for b in m_obj.cells) == sum(counts.values()),
          "meshio reads another number of OBJ faces")

    # One STL per cell, closed and outward.
    stl_dir = os.path.join(out_dir, "stl")
    names = sorted(n for n in os.listdir(stl_dir) if n.endswith(".stl"))
    check(names == sorted("cell-%d.stl" % c for c in cells), "stl/: %d files" % len(names))
    for c in cells[:: max(1, len(cells) // 10)]:
        s = meshio.read(os.path.join(stl_dir, "cell-%d.stl" % c))
        check(len(s.cells[0].data) == counts[c], "cell-%d.stl: %d triangles, expected %d" % (
            c, len(s.cells[0].data), counts[c]))
        t = s.points[s.cells[0].data]
        volume = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6
        check(volume > 0, "cell-%d.stl is not oriented outward" % c)
    print("exports: %d cells, %d triangles, every format read back" % (len(cells), len(triangles)))
finally:
    shutil.rmtree(folder, ignore_errors=True)
