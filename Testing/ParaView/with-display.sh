#!/bin/sh
# Run a command with an X display: the caller's ($DISPLAY), or else a private Xvfb started here
# for this command only and stopped afterwards. Xvfb picks a free display number itself
# (-displayfd), so parallel runs by other people on the same machine cannot collide (as
# `xvfb-run -a` can, which probes lock files). ParaView 5.11 in Debian renders through GLX,
# so it needs an X server even with --force-offscreen-rendering.
#
#   Testing/ParaView/with-display.sh <command> [<argument>...]
set -eu
if [ -n "${DISPLAY:-}" ]; then
  exec "$@"
fi
if ! command -v Xvfb > /dev/null 2>&1; then
  echo "$0: no DISPLAY and no Xvfb (apt-get install xvfb)" >&2
  exit 1
fi
fifo_dir=$(mktemp -d)
trap 'rm -rf "$fifo_dir"' EXIT
mkfifo "$fifo_dir/display"
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3> "$fifo_dir/display" \
  > "$fifo_dir/xvfb.log" 2>&1 &
xvfb_pid=$!
number=$(head -n 1 < "$fifo_dir/display")
if [ -z "$number" ]; then
  echo "$0: Xvfb did not start:" >&2
  cat "$fifo_dir/xvfb.log" >&2
  exit 1
fi
trap 'kill "$xvfb_pid" 2> /dev/null; wait "$xvfb_pid" 2> /dev/null; rm -rf "$fifo_dir"' EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 143' TERM
status=0
DISPLAY=":$number" "$@" || status=$?
exit "$status"
