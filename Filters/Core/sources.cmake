# Shared code: the topology of a tissue mesh (cells, interfaces, junctions, corners), without
# VTK, the choice of a threaded vtkSMPTools backend, the parallel loops of the VTK-free code
# (ParallelRange.h; ThreadedFor runs them on threads), and large work arrays kept for reuse.
list(APPEND sources Core/TissueTopology.cxx Core/TissueMeshSMP.cxx Core/ThreadedFor.cxx
  Core/LargeVector.cxx Core/ImageCellComplex.cxx Core/ComplexLineGeometry.cxx
  Core/PieceRequest.cxx)
list(APPEND private_headers Core/TissueTopology.h Core/ScalarTypes.h Core/LabelVoxelCounts.h
  Core/LabelImageView.h Core/ImageCellComplex.h Core/ComplexLineGeometry.h Core/LargeVector.h Core/ParallelRange.h Core/ThreadedFor.h
  Core/PieceRequest.h)
list(APPEND headers Core/TissueMeshSMP.h)
