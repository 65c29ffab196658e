# Files of the Quality stage, appended to the module's lists (see ../CMakeLists.txt): the seven
# criteria as plain functions (one file per family, CGAL only in ConvexHullVolume.cxx) and the
# TissueQualityMetrics VTK class.
list(APPEND classes Quality/TissueQualityMetrics)
list(APPEND sources
  Quality/CellRasterizer.cxx
  Quality/ConvexHullVolume.cxx
  Quality/CornerCriteria.cxx
  Quality/TriangleCriteria.cxx
  Quality/VolumeCriteria.cxx)
list(APPEND private_headers Quality/QualityCriteria.h)
