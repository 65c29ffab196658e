#!/usr/bin/env bash
# usage: run-gui-repeat-test.sh PARAVIEW MACRO CROP
# Starts the ParaView GUI on a virtual display with a fresh settings folder and runs
# repeat-pipeline-macro.py inside it: the pipeline macro 20 times on the crop. Exit 77 (skipped)
# when the crop is absent.
set -u
paraview=$1; macro=$2; crop=$3
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -f "$crop" ]; then
  echo "skipped: $crop is absent (the real meristem data, ../shared/data)"
  exit 77
fi
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
result=$home/result.txt
HOME=$home TISSUEMESH_MACRO=$macro TISSUEMESH_CROP=$crop TISSUEMESH_GUI_RESULT=$result \
  timeout 900 xvfb-run -a -s "-screen 0 1280x1024x24" \
  "$paraview" --script="$here/repeat-pipeline-macro.py" --exit
status=$?
if [ ! -s "$result" ]; then
  echo "FAILED: the GUI run (exit code $status) wrote no result"
  exit 1
fi
cat "$result"
grep -q '^passed' "$result"
