#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# Build and run the hybrid-rendering benchmark (BenchmarkHybridRendering) under a private Xvfb,
# then draw its plot and tables.
#
#   Benchmarks/run_rendering.sh [extra options of BenchmarkHybridRendering]
#
# writes out/benchmarks/rendering.json, rendering.png, rendering_table.md and
# rendering_uptime.txt (`uptime` before and after). Environment: BUILD (default build).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
out=$root/out/benchmarks
mkdir -p "$out"
if [ ! -f "$build/build.ninja" ]; then
  cmake -G Ninja -DCMAKE_BUILD_TYPE=Release -S "$root" -B "$build"
fi
ninja -C "$build" -j2 BenchmarkHybridRendering
echo "before: $(uptime)" > "$out/rendering_uptime.txt.tmp"
"$root/scripts/with-display.sh" "$build/bin/BenchmarkHybridRendering" "$@" > "$out/rendering.json.tmp"
echo "after:  $(uptime)" >> "$out/rendering_uptime.txt.tmp"
mv "$out/rendering.json.tmp" "$out/rendering.json"
mv "$out/rendering_uptime.txt.tmp" "$out/rendering_uptime.txt"
/usr/bin/python3 "$root/Benchmarks/plot_rendering.py" "$out"
