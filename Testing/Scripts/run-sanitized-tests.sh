#!/usr/bin/env bash
# The tests again, on a build with AddressSanitizer and UndefinedBehaviorSanitizer in
# ./build-sanitize (or $TISSUEMESH_SANITIZE_BUILD_DIR): every C++ test, and every pvpython and
# MPI test, which run the plugin's C++ code in ParaView. A finding aborts the process it is in,
# so the test fails, and Sanitizers.reports fails if any ParaView process, including one a test
# started, wrote a report (Testing/CMakeLists.txt sets the sanitizers' options).
# Scope, for CI's time budget: on a 2-core machine the sanitized build takes about 16 minutes
# with 1 job (15 of CPU time: about 8 with 2) and the tests about 12 with 1 job. Left out: the
# benchmarks, the fuzzer (built with sanitizers of its own in the normal configuration), the GUI
# test and the installed example program (the same filters as the pvpython tests, in other
# processes); the determinism test meshes each image once per thread count instead of 5 times
# (1 and 2 threads must still agree; the normal run repeats).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=${TISSUEMESH_SANITIZE_BUILD_DIR:-$src/build-sanitize}
bash "$here/install-dependencies.sh"
TISSUEMESH_BUILD_DIR=$build bash "$here/build.sh" -DTISSUEMESH_SANITIZE=ON \
  -DTISSUEMESH_BUILD_BENCHMARKS=OFF -DTISSUEMESH_BUILD_FUZZERS=OFF
cd "$build"
ctest --output-on-failure --parallel "${TISSUEMESH_JOBS:-$(nproc)}" \
  -R '^(Cxx|Python|MPI)\.' "$@"
