#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# Build and run the foundation benchmarks, then draw their plots.
#
#   Benchmarks/run_foundation.sh
#
# writes under the repository root (out/ is git-ignored):
#   out/benchmarks/point_conversion_cold.json  .png   glibc's default heap (fresh pages each run)
#   out/benchmarks/point_conversion_warm.json  .png   a heap that keeps freed pages
#   out/benchmarks/position_storage.json       .png
#   out/benchmarks/position_entropy_bound.json .md   the least any lossless file can take
#   out/benchmarks/conversion_identity_t1.json, _t2.json  fingerprints on 1 and 2 threads
# Environment: BUILD (default build-bench), SIZES (default 1000000,2000000,5000000,10000000),
# RUNS (default 5), HEAPS (default "cold warm"). The full run takes about half an hour on the
# 2-core benchmark machine, most of it in vtkStaticPointLocator with bins equal to a 1024 grid.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build-bench}
sizes=${SIZES:-1000000,2000000,5000000,10000000}
runs=${RUNS:-5}
heaps=${HEAPS:-cold warm}
out=$root/out/benchmarks
mkdir -p "$out"

if [ ! -f "$build/build.ninja" ]; then
  cmake -G Ninja -S "$root" -B "$build"
fi
ninja -C "$build" -j2 BenchmarkPointConversion CheckConversionIdentity
storage=no
if ninja -C "$build" -j2 BenchmarkPositionStorage 2>/dev/null; then
  storage=yes
else
  echo "BenchmarkPositionStorage is not available (OpenVDB not found): skipped" >&2
fi

# Each result goes to a temporary file first, so that a failed run leaves no truncated JSON.
run() {
  target=$1
  shift
  "$@" > "$target.tmp"
  mv "$target.tmp" "$target"
  echo "wrote $target" >&2
}

run "$out/conversion_identity_t1.json" "$build/bin/CheckConversionIdentity" --threads 1
run "$out/conversion_identity_t2.json" "$build/bin/CheckConversionIdentity" --threads 2
# The fingerprints must be equal; the environment (threads, load, timings) may differ.
if ! /usr/bin/python3 -c '
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for d in (a, b):
    d.pop("environment", None)
    d.pop("source_state", None)
sys.exit(a != b)' "$out/conversion_identity_t1.json" "$out/conversion_identity_t2.json"; then
  echo "WARNING: the conversion output differs between 1 and 2 threads" >&2
else
  echo "conversion output identical on 1 and 2 threads" >&2
fi
for heap in $heaps; do
  run "$out/point_conversion_$heap.json" "$build/bin/BenchmarkPointConversion" \
    --sizes "$sizes" --runs "$runs" --heap "$heap"
done
if [ "$storage" = yes ]; then
  mkdir -p "$out/tmp"
  run "$out/position_storage.json" "$build/bin/BenchmarkPositionStorage" --sizes "$sizes" \
    --tmp "$out/tmp"
  rmdir "$out/tmp" 2>/dev/null || true
  # The least bytes any lossless file of the mesh-sampled sets can take, beside the target.
  /usr/bin/python3 "$root/Benchmarks/position_entropy_bound.py" "$out" --data "$root/Testing/Data" \
    --check
fi
/usr/bin/python3 "$root/Benchmarks/plot_foundation.py" "$out"
