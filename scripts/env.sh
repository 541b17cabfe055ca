# Source this file to use the VTK build's Python package:  . scripts/env.sh
# then: /usr/bin/python3 -c "from obuffer import vtkPolyDataToOBuffer"
_obuffer_root=$(cd "$(dirname "${BASH_SOURCE:-$0}")/.." && pwd)
export PYTHONPATH="$_obuffer_root/build/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}"
unset _obuffer_root
