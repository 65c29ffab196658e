# Shared code: the topology of a tissue mesh (cells, interfaces, junctions, corners), without
# VTK, the choice of a threaded vtkSMPTools backend, and huge-page work arrays.
list(APPEND sources Core/TissueTopology.cxx Core/TissueMeshSMP.cxx Core/LargeVector.cxx)
list(APPEND private_headers Core/TissueTopology.h Core/ScalarTypes.h Core/LabelVoxelCounts.h
  Core/LargeVector.h)
list(APPEND headers Core/TissueMeshSMP.h)
