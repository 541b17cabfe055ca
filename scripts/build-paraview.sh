#!/bin/sh
# Build the ParaView 5.11 plugin OBuffer against Debian's ParaView and run its tests.
#
#   scripts/build-paraview.sh [<ctest argument>...]
#
# 1. installs the Debian packages the build needs and lacks (apt-get install -y
#    --no-install-recommends; needs root, and only when something is missing);
# 2. enters scripts/paraview-env.sh, which shows python3-paraview's files for this process tree
#    when the Debian trap hides them (python3-vtk9 installed for the VTK build), and there
# 3. configures build-paraview/ (-DOBUFFER_BUILD_PARAVIEW_PLUGIN=ON -DBUILD_SHARED_LIBS=ON,
#    Ninja), builds it with 2 jobs, and runs ctest with a private Xvfb (the rendering tests
#    compare with baselines made under Xvfb + Mesa llvmpipe, so the caller's DISPLAY is not
#    used).
# Re-runnable: each step reuses what the previous run left. Works from a clean clone.
#
# Environment: OBUFFER_PARAVIEW_BUILD_DIR (default <repository>/build-paraview), OBUFFER_JOBS
# (default 2), OBUFFER_CACHE_DIR (see paraview-env.sh).
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
build=${OBUFFER_PARAVIEW_BUILD_DIR:-$root/build-paraview}
jobs=${OBUFFER_JOBS:-2}

elapsed() {
  echo $(($(date +%s) - $1))
}

if [ -z "${OBUFFER_BUILD_PARAVIEW_INSIDE:-}" ]; then
  # ---- 1. Debian packages (outside the overlay: /usr is read-only in there) ----------------
  # ParaView's CMake package looks for the libraries its VTK was built with (find_package of
  # FFMPEG, GLEW, TIFF, ... in vtk-module-find-packages), so their -dev packages are needed
  # even though the plugin links none of them directly.
  packages="cmake ninja-build g++ pkg-config
    paraview paraview-dev libopenmpi-dev
    qtbase5-dev qttools5-dev libqt5svg5-dev qtxmlpatterns5-dev-tools
    libutfcpp-dev libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libswresample-dev
    zlib1g-dev libpng-dev libjpeg-dev libtiff-dev libfreetype-dev libfontconfig-dev
    libexpat1-dev liblzma-dev liblz4-dev libdouble-conversion-dev libeigen3-dev python3-dev
    libx11-dev libxext-dev libxt-dev libice-dev libsm-dev
    libgl-dev libopengl-dev libglx-dev libglew-dev
    xvfb libgl1-mesa-dri"
  installed() {
    [ "$(dpkg-query -W -f='${db:Status-Abbrev}' "$1" 2> /dev/null)" = "ii " ]
  }
  # Without python3-vtk9 there is no trap: python3-paraview installs normally (installing
  # libvtk9-dev later replaces it, and paraview-env.sh takes over).
  if ! installed python3-vtk9 && ! installed python3-paraview; then
    packages="$packages python3-paraview"
  fi
  missing=""
  for package in $packages; do
    installed "$package" || missing="$missing $package"
  done
  if [ -n "$missing" ]; then
    if [ "$(id -u)" != 0 ]; then
      echo "$0: missing Debian packages:$missing; run as root or install them." >&2
      exit 1
    fi
    echo "== installing:$missing"
    # shellcheck disable=SC2086 # one word per package
    if ! DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing; then
      apt-get update
      DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing
    fi
  fi

  # ---- 2. into the overlay (a no-op when python3-paraview's files are really there) --------
  OBUFFER_BUILD_PARAVIEW_INSIDE=1
  export OBUFFER_BUILD_PARAVIEW_INSIDE
  exec "$root/scripts/paraview-env.sh" "$0" "$@"
fi

# ---- 3. configure, build, test ---------------------------------------------------------------
echo "== ParaView: $(pvpython --version 2> /dev/null || echo 'pvpython not found')"
echo "== overlay: ${OBUFFER_PARAVIEW_OVERLAY:-none (python3-paraview installed)}"

start=$(date +%s)
cmake -G Ninja -S "$root" -B "$build" \
  -DOBUFFER_BUILD_PARAVIEW_PLUGIN=ON -DBUILD_SHARED_LIBS=ON
configured=$(date +%s)
echo "== configure: $(elapsed "$start") s"

cmake --build "$build" -j "$jobs"
built=$(date +%s)
echo "== build: $(elapsed "$configured") s"

status=0
env -u DISPLAY "$root/Testing/ParaView/with-display.sh" \
  ctest --test-dir "$build" --output-on-failure "$@" || status=$?
echo "== test: $(elapsed "$built") s (ctest exit status $status)"
echo "== total: $(elapsed "$start") s; plugin: $build/lib/paraview-plugins/OBuffer/OBuffer.so"
exit "$status"
