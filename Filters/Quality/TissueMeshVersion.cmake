# Writes TissueMeshVersion.h with `git describe` of the source tree, at every build (run with
# cmake -P by the TissueMeshVersion target); the file changes only when the description does, so
# that an unchanged tree recompiles nothing. Inputs: SOURCE_DIR, OUTPUT, GIT_EXECUTABLE,
# PROJECT_VERSION.
set(TISSUEMESH_GIT_DESCRIBE "${PROJECT_VERSION}")
if (GIT_EXECUTABLE)
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --tags
    WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE _describe
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _describe_failed)
  if (NOT _describe_failed AND _describe)
    set(TISSUEMESH_GIT_DESCRIBE "${PROJECT_VERSION}-${_describe}")
  endif ()
endif ()
configure_file("${SOURCE_DIR}/Filters/Quality/TissueMeshVersion.h.in" "${OUTPUT}" @ONLY)
