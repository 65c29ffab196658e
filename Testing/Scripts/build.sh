#!/usr/bin/env bash
# Configures and builds TissueMesh in ./build (or $TISSUEMESH_BUILD_DIR) with the plugin, the
# tests and the benchmarks. Assumes the Debian packages are installed (install-dependencies.sh).
# Arguments are extra CMake options for the first configuration of the build folder.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${TISSUEMESH_BUILD_DIR:-$src/build}
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  # Debian's python3 is the one with ParaView's modules; another python3 may be first on PATH.
  cmake -S "$src" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DPython3_EXECUTABLE=/usr/bin/python3 "$@"
fi
cmake --build "$build" --parallel "${TISSUEMESH_JOBS:-$(nproc)}"
