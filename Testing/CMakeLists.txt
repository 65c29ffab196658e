# Tests of TissueMesh. Every Testing/Cxx/Test*.cxx is a GoogleTest program of its own and every
# Testing/Python/test_*.py a pvpython script; both are found by name, so adding a test is
# adding a file. Tests that need the real meristem images read them from ../shared/data beside
# the source tree (or TISSUEMESH_SHARED_DATA) and report "skipped" when they are absent.
set(TISSUEMESH_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data"
  CACHE PATH "Folder holding the real meristem segmentations used by tests and benchmarks")
set(TISSUEMESH_SAMPLE_DATA "${CMAKE_SOURCE_DIR}/Data")
# 77 tells CTest that a test skipped itself (missing shared data, no display, ...).
set(TISSUEMESH_SKIP_CODE 77)

find_package(ParaView REQUIRED)  # for pvpython, paraview and the module's dependencies
find_program(PVPYTHON_EXECUTABLE NAMES pvpython HINTS "${ParaView_PREFIX_PATH}/bin" REQUIRED)
find_program(PARAVIEW_EXECUTABLE NAMES paraview HINTS "${ParaView_PREFIX_PATH}/bin")
find_program(XVFB_RUN_EXECUTABLE NAMES xvfb-run)

set(tissuemesh_test_env
  "TISSUEMESH_SHARED_DATA=${TISSUEMESH_SHARED_DATA}"
  "TISSUEMESH_SAMPLE_DATA=${TISSUEMESH_SAMPLE_DATA}"
  "TISSUEMESH_PLUGIN=$<TARGET_FILE:TissueMesh>"
  "TISSUEMESH_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "TISSUEMESH_BINARY_DIR=${CMAKE_BINARY_DIR}"
  "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/Python:${CMAKE_SOURCE_DIR}/Plugin/Python")

add_subdirectory(Cxx)
add_subdirectory(Python)
add_subdirectory(MPI)
add_subdirectory(GUI)
add_subdirectory(Example)
add_subdirectory(Fuzz)
if (TISSUEMESH_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks)
endif ()
