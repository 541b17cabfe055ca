#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# Build and run the mesh benchmark (BenchmarkMeshConversion), then draw its plots.
#
#   Benchmarks/run_mesh.sh [extra options of BenchmarkMeshConversion]
#
# writes under the repository root (out/ is git-ignored):
#   out/benchmarks/mesh.json              every number (see BenchmarkMeshConversion.cxx)
#   out/benchmarks/mesh_<mesh>.png        time against error per method, one point per resolution
#   out/benchmarks/mesh_nonuniform.png    nonuniform 512^3 against uniform 1024^3 and 512^3
#   out/benchmarks/mesh_uptime.txt        `uptime` before and after the run
# Environment: BUILD (default build-meshbench). Defaults of the program: meshes M1, igea,
# fandisk; resolutions 128, 256, 512, 1024; bits 4, 5, 8; 3 runs after a warm-up round; the
# scaling pair (M1, M1x4) and the nonuniform comparison at 512. Extra options are passed on,
# e.g. `--qc-resolutions 128,256` to leave vtkQuadricClustering out at 512 and 1024 (what is
# left out, and why, is recorded in the JSON). vtkQuadricClustering at 1024 is skipped by the
# program itself on a machine with less memory than its dense bin array (45 to 73 GB here).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build-meshbench}
out=$root/out/benchmarks
mkdir -p "$out"

if [ ! -f "$build/build.ninja" ]; then
  cmake -G Ninja -S "$root" -B "$build"
fi
ninja -C "$build" -j2 BenchmarkMeshConversion

{
  echo "before: $(uptime)"
} > "$out/mesh_uptime.txt.tmp"
# Which sources were measured: the commit, and the tracked files changed on top of it.
state="commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
changed=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | awk '{print $2}' | tr '\n' ' ')
[ -n "$changed" ] && state="$state, modified: $changed"
# The result goes to a temporary file first, so that a failed run leaves no truncated JSON.
"$build/bin/BenchmarkMeshConversion" --source-state "$state" "$@" > "$out/mesh.json.tmp"
echo "after:  $(uptime)" >> "$out/mesh_uptime.txt.tmp"
mv "$out/mesh.json.tmp" "$out/mesh.json"
mv "$out/mesh_uptime.txt.tmp" "$out/mesh_uptime.txt"
echo "wrote $out/mesh.json" >&2
cat "$out/mesh_uptime.txt" >&2
/usr/bin/python3 "$root/Benchmarks/plot_mesh.py" "$out"
