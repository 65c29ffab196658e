# Files of the Quality stage, appended to the module's lists (see ../CMakeLists.txt): the seven
# criteria as plain functions (one file per family, CGAL only in ConvexHullVolume.cxx) and the
# TissueQualityMetrics VTK class.
list(APPEND classes Quality/TissueQualityMetrics)
list(APPEND sources
  Quality/CellRasterizer.cxx
  Quality/ConvexHullVolume.cxx
  Quality/CornerCriteria.cxx
  Quality/ImageReference.cxx
  Quality/TissueQuality.cxx
  Quality/TissueQualityImageRows.cxx
  Quality/TriangleCriteria.cxx
  Quality/VolumeCriteria.cxx)
list(APPEND private_headers Quality/ImageReference.h Quality/QualityCriteria.h
  Quality/TissueQuality.h Quality/TissueQualityRows.h)

# The library's version for the records of a run (quality.json): git describe of the tree, written
# when the build is configured and again at every build (TissueMeshVersion.cmake).
find_package(Git QUIET)
set(tissuemesh_version_header "${CMAKE_CURRENT_BINARY_DIR}/Quality/TissueMeshVersion.h")
set(tissuemesh_version_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${tissuemesh_version_header}
  -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND "${CMAKE_COMMAND}" ${tissuemesh_version_args}
  -P "${CMAKE_CURRENT_SOURCE_DIR}/Quality/TissueMeshVersion.cmake")
add_custom_target(TissueMeshVersion
  COMMAND "${CMAKE_COMMAND}" ${tissuemesh_version_args}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/Quality/TissueMeshVersion.cmake"
  BYPRODUCTS "${tissuemesh_version_header}"
  COMMENT "git describe for TissueMeshVersion.h")
