#!/bin/sh
# Run a command with an X display: the current one if it works, else a private Xvfb
# (Mesa llvmpipe renders there).
set -eu
if [ -n "${DISPLAY:-}" ] && xdpyinfo >/dev/null 2>&1; then
  exec "$@"
fi
exec xvfb-run -a -s "-screen 0 1280x1024x24 +extension GLX" "$@"
