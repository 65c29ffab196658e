# libFuzzer harness of the INR reader's VTK-free core. The project is compiled with the
# default C++ compiler (g++ on Debian) but libFuzzer comes with clang, so the harness is built
# by calling clang++ directly on the two VTK-free sources (INRFormat.cxx and FuzzINR.cxx), with
# the system zlib. CTest runs it for a bounded number of inputs from the seeds in corpus/.
if (NOT TISSUEMESH_BUILD_FUZZERS)
  return ()
endif ()

set(fuzz_skip_message "")
find_program(TISSUEMESH_FUZZ_CXX NAMES clang++ clang++-16 clang++-15 clang++-14
  DOC "clang++ with libFuzzer, for the fuzz harnesses")
find_package(ZLIB)
set(fuzz_flags -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
if (NOT TISSUEMESH_FUZZ_CXX)
  set(fuzz_skip_message "clang++ is not installed (Debian: apt-get install clang)")
elseif (NOT ZLIB_FOUND)
  set(fuzz_skip_message "zlib development files are missing (Debian: zlib1g-dev)")
else ()
  # libFuzzer and the sanitizer runtimes are a separate Debian package (libclang-rt-NN-dev).
  set(probe "${CMAKE_CURRENT_BINARY_DIR}/probe")
  file(WRITE "${probe}.cxx"
    "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND "${TISSUEMESH_FUZZ_CXX}" ${fuzz_flags} "${probe}.cxx" -o "${probe}"
    RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
  if (NOT probe_result EQUAL 0)
    set(fuzz_skip_message
      "${TISSUEMESH_FUZZ_CXX} cannot link -fsanitize=fuzzer,address,undefined (Debian: apt-get install libclang-rt-14-dev)")
  endif ()
endif ()

if (fuzz_skip_message)
  message(STATUS "TissueMesh: fuzz harness not built: ${fuzz_skip_message}")
  add_test(NAME Fuzz.INR COMMAND sh -c "echo 'SKIPPED: fuzz harness not built: ${fuzz_skip_message}'; exit ${TISSUEMESH_SKIP_CODE}")
  set_tests_properties(Fuzz.INR PROPERTIES SKIP_RETURN_CODE ${TISSUEMESH_SKIP_CODE})
  return ()
endif ()

set(io_dir "${CMAKE_SOURCE_DIR}/Filters/IO")
set(fuzzer "${CMAKE_CURRENT_BINARY_DIR}/FuzzINR")
set(zlib_includes)
foreach (dir IN LISTS ZLIB_INCLUDE_DIRS)
  list(APPEND zlib_includes "-I${dir}")
endforeach ()
add_custom_command(
  OUTPUT "${fuzzer}"
  COMMAND "${TISSUEMESH_FUZZ_CXX}" ${fuzz_flags} -DTISSUEMESH_INR_STANDALONE
    "-I${io_dir}" ${zlib_includes}
    "${CMAKE_CURRENT_SOURCE_DIR}/FuzzINR.cxx" "${io_dir}/INRFormat.cxx"
    ${ZLIB_LIBRARIES} -o "${fuzzer}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/FuzzINR.cxx" "${io_dir}/INRFormat.cxx" "${io_dir}/INRFormat.h"
  COMMENT "Building the INR fuzz harness with ${TISSUEMESH_FUZZ_CXX}"
  VERBATIM)
add_custom_target(TissueMeshFuzzers ALL DEPENDS "${fuzzer}")

# Bounded: 50000 inputs or 60 s, whichever comes first. A crash, a sanitizer report, a leak
# or an allocation over 512 MB fails the test; the input that caused it is kept in
# <build>/Testing/Fuzz/artifacts.
set(TISSUEMESH_FUZZ_RUNS 50000 CACHE STRING "Inputs the fuzz test tries")
set(TISSUEMESH_FUZZ_SECONDS 60 CACHE STRING "Time limit of the fuzz test (seconds)")
add_test(NAME Fuzz.INR
  COMMAND "${CMAKE_COMMAND}"
    "-DFUZZER=${fuzzer}"
    "-DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}"
    "-DRUNS=${TISSUEMESH_FUZZ_RUNS}"
    "-DSECONDS=${TISSUEMESH_FUZZ_SECONDS}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/RunFuzzer.cmake")
set_tests_properties(Fuzz.INR PROPERTIES TIMEOUT 300)
