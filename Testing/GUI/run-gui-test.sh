#!/usr/bin/env bash
# usage: run-gui-test.sh PARAVIEW PVPYTHON OUT.png
# Starts the ParaView GUI on a virtual display with a fresh settings folder, runs
# show-synthetic-tissue.py inside it, then checks the screenshot with check-screenshot.py.
set -u
paraview=$1; pvpython=$2; out=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -f "$out"
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
HOME=$home TISSUEMESH_SCREENSHOT=$out timeout 240 xvfb-run -a -s "-screen 0 1280x1024x24" \
  "$paraview" --script="$here/show-synthetic-tissue.py" --exit
status=$?
if [ ! -s "$out" ]; then
  echo "FAILED: the GUI run (exit code $status) wrote no screenshot at $out"
  exit 1
fi
"$pvpython" "$here/check-screenshot.py" "$out"
