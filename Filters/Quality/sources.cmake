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
  Quality/TriangleCriteria.cxx
  Quality/VolumeCriteria.cxx)
list(APPEND private_headers Quality/ImageReference.h Quality/QualityCriteria.h
  Quality/QualityImage.h Quality/TissueQuality.h)

# The library's version for the records of a run (quality.json): git describe when configured.
find_package(Git QUIET)
set(TISSUEMESH_GIT_DESCRIBE "${PROJECT_VERSION}")
if (GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --tags
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" OUTPUT_VARIABLE _describe
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _describe_failed)
  if (NOT _describe_failed AND _describe)
    set(TISSUEMESH_GIT_DESCRIBE "${PROJECT_VERSION}-${_describe}")
  endif ()
endif ()
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/Quality/TissueMeshVersion.h.in"
  "${CMAKE_CURRENT_BINARY_DIR}/Quality/TissueMeshVersion.h" @ONLY)
