# Files of the Optimization stage, appended to the module's lists (see ../CMakeLists.txt).
# EnergyMeshOptimizer is the thin VTK filter; the energy terms, the corner matching and the
# descent loop are VTK-free and tested on their own.
list(APPEND classes Optimization/EnergyMeshOptimizer)
list(APPEND sources
  Optimization/CornerMatching.cxx
  Optimization/GradientEnergy.cxx
  Optimization/MeshOptimization.cxx
  Optimization/SpatialOrder.cxx
  Optimization/TriangleBlock.cxx
  Optimization/VolumeConstraint.cxx)
list(APPEND private_headers
  Optimization/ChunkGroupSums.h
  Optimization/CornerMatching.h
  Optimization/GradientEnergy.h
  Optimization/LineEnergy.h
  Optimization/MeshOptimization.h
  Optimization/PlanarityEnergy.h
  Optimization/SpatialOrder.h
  Optimization/TriangleBlock.h
  Optimization/TriangleQualityEnergy.h
  Optimization/TriangleSizeEnergy.h
  Optimization/Vec3.h
  Optimization/VolumeConstraint.h)
# The triangle kernel vectorises across triangles: square roots as instructions (no errno),
# selects that may be computed on every lane (no trapping math; CGAL's rounding-math flag
# undone), and no fused multiply-add, so each vector build gives the baseline's bits.
if (CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(Optimization/TriangleBlock.cxx
    PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-fno-rounding-math;-ffp-contract=off")
endif ()
