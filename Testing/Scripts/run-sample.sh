#!/usr/bin/env bash
# Everything from a bare Debian 12 to the main job: packages, build, then the whole pipeline on
# the bundled synthetic meristem, written to ./sample-output (or the folder given as $1).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=${1:-$src/sample-output}
bash "$here/install-dependencies.sh"
bash "$here/build.sh"
"${TISSUEMESH_BUILD_DIR:-$src/build}/bin/tissuemesh" "$src/Data/synthetic-meristem.inr.gz" \
  --output "$out" --force
