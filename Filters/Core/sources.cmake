# Shared code: the topology of a tissue mesh (cells, interfaces, junctions, corners), without
# VTK, and the choice of a threaded vtkSMPTools backend.
list(APPEND sources Core/TissueTopology.cxx Core/TissueMeshSMP.cxx)
list(APPEND private_headers Core/TissueTopology.h Core/ScalarTypes.h Core/LabelVoxelCounts.h)
list(APPEND headers Core/TissueMeshSMP.h)
