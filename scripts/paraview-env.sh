#!/bin/sh
# Run a command with ParaView 5.11's Python files in place, for that command's process tree only.
#
#   scripts/paraview-env.sh <command> [<argument>...]
#
# Why (DESIGN.md, "Rules for the work", the Debian trap): Debian's ParaView CMake package
# (paraview-dev) and pvpython need the files of python3-paraview (/usr/bin/pvpython,
# dist-packages/paraview/, ParaView's own dist-packages/vtkmodules/), but python3-paraview
# conflicts with python3-vtk9, which libvtk9-dev (the project's other build) depends on.
#
# What it does:
# - if python3-paraview's files are installed (no python3-vtk9 on this machine), nothing: it
#   runs the command as it is;
# - else it downloads the python3-paraview package of exactly the installed paraview version
#   (apt-get download, once) into a cache folder, unpacks it there (dpkg -x, once), and runs the
#   command in a private mount namespace (unshare -m) where an overlay shows the unpacked /usr
#   over the real one and ParaView's vtkmodules replaces VTK 9.1's. Nothing is installed or
#   changed outside the cache folder; other processes keep seeing Debian's VTK 9.1 Python.
#
# Needs root (mount namespaces and overlays). Re-runnable: a finished cache is reused, a broken
# one is unpacked again. Inside, /usr is read-only (no apt-get there) and
# OBUFFER_PARAVIEW_OVERLAY names the unpacked package.
#
# Environment: OBUFFER_CACHE_DIR (default /var/cache/obuffer).
set -eu

if [ "$#" -eq 0 ]; then
  echo "usage: $0 <command> [<argument>...]" >&2
  exit 2
fi

site=/usr/lib/python3/dist-packages
has_paraview_python() {
  [ -x /usr/bin/pvpython ] && [ -f "$site/paraview/simple.py" ] &&
    [ -f "$site/paraview/modules/vtkRemotingCore.so" ]
}

# Already inside the overlay, or python3-paraview really installed: nothing to do.
if [ -n "${OBUFFER_PARAVIEW_OVERLAY:-}" ] || has_paraview_python; then
  exec "$@"
fi

if [ "$(id -u)" != 0 ]; then
  echo "$0: python3-paraview's files are missing and the overlay needs root (unshare -m, mount)." >&2
  echo "$0: run as root, or install python3-paraview if python3-vtk9 is not needed here." >&2
  exit 1
fi

version=$(dpkg-query -W -f='${Version}' paraview 2>/dev/null || true)
if [ -z "$version" ]; then
  echo "$0: Debian's paraview package is not installed (apt-get install paraview paraview-dev)." >&2
  exit 1
fi

cache=${OBUFFER_CACHE_DIR:-/var/cache/obuffer}
pv="$cache/python3-paraview_$(echo "$version" | tr ':' '_')"
if [ ! -f "$pv/.complete" ]; then
  mkdir -p "$cache/download"
  deb=$(ls "$cache/download"/python3-paraview_*.deb 2>/dev/null |
    while read -r f; do
      [ "$(dpkg-deb -f "$f" Version 2>/dev/null)" = "$version" ] && echo "$f" && break
    done || true)
  if [ -z "$deb" ]; then
    echo "$0: downloading python3-paraview $version into $cache/download" >&2
    # The sandbox user _apt cannot write into a root-owned cache folder: download as root.
    if ! (cd "$cache/download" &&
      apt-get download -q -o APT::Sandbox::User=root "python3-paraview=$version"); then
      apt-get update -q
      (cd "$cache/download" &&
        apt-get download -q -o APT::Sandbox::User=root "python3-paraview=$version")
    fi
    deb=$(ls "$cache/download"/python3-paraview_*.deb |
      while read -r f; do
        [ "$(dpkg-deb -f "$f" Version)" = "$version" ] && echo "$f" && break
      done)
  fi
  rm -rf "$pv" "$pv.partial"
  dpkg-deb -x "$deb" "$pv.partial"
  touch "$pv.partial/.complete"
  mv "$pv.partial" "$pv"
fi

export OBUFFER_PARAVIEW_OVERLAY="$pv"
# An overlay with no upper layer is read-only; the real /usr is the lower layer under ParaView's
# files. vtkmodules exists in both, and overlays merge folders, so ParaView's is bound over it
# whole: VTK 9.1's compiled modules must not show through.
exec unshare -m sh -c '
  pv=$1; shift
  mount --make-rprivate / &&
  mount -t overlay overlay -o "lowerdir=$pv/usr:/usr" /usr &&
  mount --bind "$pv/usr/lib/python3/dist-packages/vtkmodules" /usr/lib/python3/dist-packages/vtkmodules &&
  exec "$@"' sh "$pv" "$@"
