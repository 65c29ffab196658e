"""What the quality pvpython tests share: a small three-cell label image and its voxel-face
mesh (every voxel face between two labels, two triangles each), built with numpy in
programmable sources so that the tests need no other stage. The voxel-face mesh encloses exactly
the voxels of each cell, so region consistency and the Dice overlap are 1."""

IMAGE_SCRIPT = r"""
import numpy as np
from vtkmodules.util import numpy_support
nx, ny, nz = 16, 13, 12
i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
lab = np.where((i + (j + k) % 3) < 9, 5, np.where(j < 6, 9, 12))
# Three voxels of exterior all round: the tissue surface is away from the image border.
outside = (i < 3) | (j < 3) | (k < 3) | (i > 12) | (j > 9) | (k > 8)
lab = np.where(outside, 1, lab).astype(np.uint16)
out = self.GetOutput()
out.SetDimensions(nx, ny, nz)
out.SetSpacing(0.5, 0.5, 0.8)
out.SetOrigin(10, 20, 30)
a = numpy_support.numpy_to_vtk(lab.transpose(2, 1, 0).ravel(), deep=True)
a.SetName("ImageScalars")
out.GetPointData().SetScalars(a)
"""

IMAGE_INFO_SCRIPT = r"""
from paraview import util
util.SetOutputWholeExtent(self, [0, 15, 0, 12, 0, 11])
"""

MESH_SCRIPT = r"""
import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkCellArray
from vtkmodules.vtkCommonCore import vtkPoints, vtkIdTypeArray
image = self.GetInput()
nx, ny, nz = image.GetDimensions()
ox, oy, oz = image.GetOrigin()
sx, sy, sz = image.GetSpacing()
L = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).astype(np.int64)
L = L.reshape(nz, ny, nx).transpose(2, 1, 0).copy()
L[L == 0] = 1
P = np.pad(L, 1, constant_values=1)
n = (nx, ny, nz)
tris, labs = [], []
for axis in range(3):
    u, v = (axis + 1) % 3, (axis + 2) % 3
    sl_a = [slice(1, n[d] + 1) for d in range(3)]
    sl_b = [slice(1, n[d] + 1) for d in range(3)]
    sl_a[axis] = slice(0, n[axis] + 1)
    sl_b[axis] = slice(1, n[axis] + 2)
    a, b = P[tuple(sl_a)], P[tuple(sl_b)]
    f = np.argwhere(a != b)              # face index: corner plane f[axis], voxel (j, k) others
    c0 = f.copy()
    eu = np.zeros(3, dtype=np.int64); eu[u] = 1
    ev = np.zeros(3, dtype=np.int64); ev[v] = 1
    cs = [c0, c0 + eu, c0 + eu + ev, c0 + ev]
    ids = [c[:, 0] + (nx + 1) * (c[:, 1] + (ny + 1) * c[:, 2]) for c in cs]
    la, lb = a[a != b], b[a != b]
    tris += [np.stack([ids[0], ids[1], ids[2]], 1), np.stack([ids[0], ids[2], ids[3]], 1)]
    labs += [np.stack([la, lb], 1)] * 2
tris = np.concatenate(tris)
labs = np.concatenate(labs)
used, inverse = np.unique(tris.ravel(), return_inverse=True)
tris = inverse.reshape(-1, 3)
ci = used % (nx + 1)
cj = (used // (nx + 1)) % (ny + 1)
ck = used // ((nx + 1) * (ny + 1))
xyz = np.stack([ox + (ci - 0.5) * sx, oy + (cj - 0.5) * sy, oz + (ck - 0.5) * sz], 1)
out = self.GetOutput()
pts = vtkPoints()
pts.SetData(numpy_support.numpy_to_vtk(np.ascontiguousarray(xyz), deep=True))
out.SetPoints(pts)
cells = vtkCellArray()
offsets = numpy_support.numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(tris) + 1, 3, dtype=np.int64), deep=True)
conn = numpy_support.numpy_to_vtkIdTypeArray(tris.ravel().astype(np.int64), deep=True)
cells.SetData(offsets, conn)
out.SetPolys(cells)
cl = numpy_support.numpy_to_vtk(np.ascontiguousarray(labs), deep=True, array_type=16)
cl.SetName("CellLabels")
out.GetCellData().AddArray(cl)
"""


def three_cell_image():
    from paraview.simple import ProgrammableSource
    return ProgrammableSource(OutputDataSetType="vtkImageData", Script=IMAGE_SCRIPT,
                              ScriptRequestInformation=IMAGE_INFO_SCRIPT)


def voxel_face_mesh(image):
    from paraview.simple import ProgrammableFilter
    return ProgrammableFilter(Input=image, OutputDataSetType="vtkPolyData", Script=MESH_SCRIPT)


def criteria(proxy, port=0):
    """{criterion: (value, target, computed, note)} of a TissueQualityMetrics output."""
    from paraview import servermanager
    t = servermanager.Fetch(proxy, idx=port)
    rows = {}
    names = []
    for i in range(t.GetNumberOfRows()):
        name = t.GetColumnByName("Criterion").GetValue(i)
        names.append(name)
        rows[name] = (t.GetColumnByName("Value").GetValue(i), t.GetColumnByName("Target").GetValue(i),
                      t.GetColumnByName("Computed").GetValue(i), t.GetColumnByName("Note").GetValue(i))
    return names, rows, t


# Reading the charts back: pixels of a PNG, and how many are of a colour.
def pixels(path):
    """The RGB pixels (int) of the PNG at path, which must exist and not be trivially small."""
    import os
    import numpy as np
    from matplotlib.image import imread
    from tmtest import check
    check(os.path.exists(path) and os.path.getsize(path) > 1000, "%s written" % path)
    img = imread(path)
    if img.dtype != np.uint8:
        img = (img * 255).astype(np.uint8)
    return img[:, :, :3].astype(int)


def count_colour(img, rgb, tol=40):
    import numpy as np
    return int((np.abs(img - np.array(rgb)).sum(axis=2) < tol).sum())


def band_pixels(img):
    # The acceptable band: green at alpha 0.25 over white, about (202, 231, 202).
    return count_colour(img, (202, 231, 202), tol=30)
