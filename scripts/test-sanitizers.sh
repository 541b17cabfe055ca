#!/bin/sh
# Build the VTK tree with AddressSanitizer and UndefinedBehaviorSanitizer into build-asan/
# (or $OBUFFER_ASAN_BUILD_DIR) and run its tests (all but the fuzzers, which have their own
# build). Part of scripts/test.sh. Exit status 0 = all passed.
#
# Leak detection is off: VTK's and Mesa's singletons outlive main. The Python tests load the
# instrumented modules into Debian's uninstrumented python3, so the sanitizer runtimes are
# preloaded for them.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${OBUFFER_ASAN_BUILD_DIR:-$root/build-asan}
jobs=${OBUFFER_JOBS:-$(nproc)}
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DOBUFFER_ENABLE_SANITIZERS=ON -DOBUFFER_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j "$jobs"
export ASAN_OPTIONS=detect_leaks=0
export UBSAN_OPTIONS=print_stacktrace=1
status=0
(cd "$build" && "$root/scripts/with-display.sh" ctest --output-on-failure -j 2 -LE fuzz -E '^Python\.') || status=1
preload="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)"
(cd "$build" && LD_PRELOAD="$preload" "$root/scripts/with-display.sh" ctest --output-on-failure -R '^Python\.') || status=1
exit $status
