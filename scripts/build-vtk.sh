#!/bin/sh
# Configure and build the VTK 9.1 tree (modules, Python package, tests, examples, benchmarks)
# into build/ (or $OBUFFER_BUILD_DIR). Extra arguments go to cmake.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${OBUFFER_BUILD_DIR:-$root/build}
jobs=${OBUFFER_JOBS:-$(nproc)}
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j "$jobs"
