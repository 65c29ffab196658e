# Files of the Meshing stage, appended to the module's lists (see ../CMakeLists.txt).
# CellComplexMesher (VTK class) calls the VTK-free CellComplexMeshing; the CGAL Mesh_3
# instantiation is confined to CellComplexMeshingCGAL.cxx (slow to compile).
list(APPEND classes Meshing/CellComplexMesher)
list(APPEND sources Meshing/CellComplexMeshing.cxx Meshing/CellComplexMeshingCGAL.cxx Meshing/JunctionFeatures.cxx
  Meshing/SurfaceCoarsening.cxx Meshing/TetrahedraSurface.cxx)
list(APPEND private_headers Meshing/CellComplexMeshing.h Meshing/CellComplexMeshingCGAL.h
  Meshing/JunctionFeatures.h Meshing/SurfaceCoarsening.h Meshing/TetrahedraSurface.h)
