# Shared code: the topology of a tissue mesh (cells, interfaces, junctions, corners), without
# VTK, the parallel loops of the VTK-free code (ParallelRange.h; ThreadedFor runs them on
# vtkSMPTools), the
# label image (a typed view, and the untyped buffer the stages take), the image's cell complex (corners and junction lines, see README.md) and
# the cached value ranges of large output arrays, and the allocation of large per-voxel buffers.
list(APPEND sources Core/TissueTopology.cxx Core/ThreadedFor.cxx
  Core/ImageCellComplex.cxx Core/ComplexWindows.cxx Core/ComplexLineTracing.cxx
  Core/ComplexLineGeometry.cxx Core/CornerWallFit.cxx Core/PieceRequest.cxx Core/ArrayRanges.cxx Core/TissueMeshInput.cxx
  Core/LargeBuffer.cxx)
list(APPEND private_headers Core/TissueTopology.h Core/ScalarTypes.h Core/LabelScalar.h Core/LabelVoxelCounts.h
  Core/LabelImageView.h Core/LabelImageBuffer.h Core/ImageCellComplex.h Core/ComplexWindows.h
  Core/ComplexLineTracing.h Core/ComplexLineGeometry.h Core/CornerWallFit.h Core/ParallelRange.h Core/StageCallbacks.h Core/ThreadedFor.h
  Core/PieceRequest.h Core/ArrayRanges.h Core/TissueMeshInput.h Core/LargeBuffer.h)
