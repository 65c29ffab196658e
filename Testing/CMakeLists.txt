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

# Under TISSUEMESH_SANITIZE every finding aborts its process (a signal, so that a finding inside
# a program a Python test starts, such as the command, never passes for one of its own exit
# codes). The Python tests run in Debian's uninstrumented pvpython, which can load the
# instrumented plugin only with the ASan runtime preloaded (libubsan then comes in as the
# plugin's dependency); Python and ParaView leak on exit by design, so only the C++ tests check
# for leaks. The C++ tests print their reports, which CTest shows; the ParaView processes write
# theirs into a folder that Sanitizers.reports, run after the tests, requires to be empty
# (Sanitizers/Reports.cmake; Sanitizers/Python/sitecustomize.py sends libubsan's reports there).
# Sanitizers/ubsan.supp lists the known findings in code that is not ours.
set(tissuemesh_cxx_test_env ${tissuemesh_test_env})
function(tissuemesh_sanitizer_reports)  # test names: their reports are checked after them
  if (TISSUEMESH_SANITIZE)
    set_tests_properties(${ARGN} PROPERTIES FIXTURES_REQUIRED SanitizerReports)
  endif ()
endfunction ()
if (TISSUEMESH_SANITIZE)
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so
    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  if (NOT IS_ABSOLUTE "${asan_runtime}" OR NOT EXISTS "${asan_runtime}")
    message(FATAL_ERROR "TISSUEMESH_SANITIZE: ${CMAKE_CXX_COMPILER} has no libasan.so")
  endif ()
  set(ubsan_options "halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/Sanitizers/ubsan.supp")
  list(APPEND tissuemesh_cxx_test_env "ASAN_OPTIONS=abort_on_error=1:detect_leaks=1"
    "UBSAN_OPTIONS=${ubsan_options}")
  set(reports "${CMAKE_CURRENT_BINARY_DIR}/SanitizerReports")
  # The Python, MPI, GUI and install tests all run in ParaView's processes. The determinism
  # test runs each image once per thread count here: 1 and 2 threads must still agree.
  list(APPEND tissuemesh_test_env "ASAN_OPTIONS=abort_on_error=1:detect_leaks=0:log_path=${reports}/asan"
    "UBSAN_OPTIONS=${ubsan_options}:log_path=${reports}/ubsan"
    "LD_PRELOAD=${asan_runtime}" "TISSUEMESH_DETERMINISM_RUNS=1")
  list(TRANSFORM tissuemesh_test_env REPLACE "^PYTHONPATH="
    "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/Sanitizers/Python:")
  add_test(NAME Sanitizers.clear
    COMMAND "${CMAKE_COMMAND}" -DREPORTS=${reports} -DMODE=clear -P "${CMAKE_CURRENT_SOURCE_DIR}/Sanitizers/Reports.cmake")
  add_test(NAME Sanitizers.reports
    COMMAND "${CMAKE_COMMAND}" -DREPORTS=${reports} -DMODE=check -P "${CMAKE_CURRENT_SOURCE_DIR}/Sanitizers/Reports.cmake")
  set_tests_properties(Sanitizers.clear PROPERTIES FIXTURES_SETUP SanitizerReports)
  set_tests_properties(Sanitizers.reports PROPERTIES FIXTURES_CLEANUP SanitizerReports)
endif ()

add_subdirectory(Cxx)
add_subdirectory(Python)
add_subdirectory(MPI)
add_subdirectory(GUI)
add_subdirectory(Example)
add_subdirectory(Fuzz)
if (TISSUEMESH_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks)
endif ()
