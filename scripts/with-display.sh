#!/bin/sh
# Run a command with an X display: the current one if it works, else a private Xvfb
# (Mesa llvmpipe renders there). -noreset: by default Xvfb resets when its last client
# disconnects, and a client connecting during the reset is dropped ("bad X server
# connection"), which the parallel ctest run hit once in a while.
set -eu
if [ -n "${DISPLAY:-}" ] && xdpyinfo >/dev/null 2>&1; then
  exec "$@"
fi
exec xvfb-run -a -s "-screen 0 1280x1024x24 +extension GLX -noreset" "$@"
