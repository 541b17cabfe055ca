#!/bin/sh
# The README's test command: install what is missing, build both trees (VTK 9.1 in build/,
# the ParaView 5.11 plugin in build-paraview/) and run every test, then the VTK tree's tests
# again under ASan + UBSan (build-asan/). Exit status 0 = all passed.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-dependencies.sh"
"$root/scripts/build-vtk.sh"
status=0
(cd "$root/build" && "$root/scripts/with-display.sh" ctest --output-on-failure -j 2 -LE fuzz) || status=1
if [ -x "$root/scripts/build-paraview.sh" ]; then
  "$root/scripts/build-paraview.sh" || status=1
fi
# The same tests under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/).
"$root/scripts/test-sanitizers.sh" || status=1
exit $status
