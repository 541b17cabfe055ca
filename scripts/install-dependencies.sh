#!/bin/sh
# Install the Debian 12 packages the project builds, tests and runs with, when missing.
# Safe to re-run: it installs nothing that is already there.
set -eu
packages="cmake ninja-build g++ clang-14 libclang-rt-14-dev pkg-config git
  libvtk9-dev python3-vtk9 python3-numpy python3-matplotlib
  paraview paraview-dev qtbase5-dev qttools5-dev libqt5svg5-dev qtxmlpatterns5-dev-tools
  libtet1.5-dev libopenvdb-dev libboost-iostreams-dev libtbb-dev libgtest-dev zlib1g-dev
  xvfb xauth x11-utils mesa-utils libgl1-mesa-dri"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "Installing:$missing"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
fi
