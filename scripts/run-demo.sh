#!/bin/sh
# The README's main job: install what is missing, build, then convert and render the bundled
# data, writing images and a short report into out/.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-dependencies.sh"
"$root/scripts/build-vtk.sh"
mkdir -p "$root/out"
PYTHONPATH="$root/build/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}" \
  "$root/scripts/with-display.sh" /usr/bin/python3 "$root/Examples/Python/obuffer_demo.py" \
  --data "$root/Testing/Data" --out "$root/out"
echo "Report: $root/out/report.txt"
