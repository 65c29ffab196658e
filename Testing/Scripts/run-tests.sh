#!/usr/bin/env bash
# Everything from a bare Debian 12 to a full test run: packages, build, every test.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
bash "$here/install-dependencies.sh"
bash "$here/build.sh"
cd "${TISSUEMESH_BUILD_DIR:-$src/build}"
ctest --output-on-failure --parallel "${TISSUEMESH_JOBS:-$(nproc)}" "$@"
