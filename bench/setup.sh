#!/usr/bin/env bash
# Creates bench/.venv (gitignored) and installs the pinned benchmark requirements.
# Usage: bash bench/setup.sh [--with-slycot]      (PYTHON=python3.11 to choose the interpreter)
#   --with-slycot  also install slycot (bench/requirements-slycot.txt), so that python-control is
#                  timed both with SLICOT's TB05AD and with its numpy fallback.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python="${PYTHON:-python3}"
with_slycot=0
for arg in "$@"; do
    case "$arg" in
        --with-slycot) with_slycot=1 ;;
        *) echo "usage: bash bench/setup.sh [--with-slycot]" >&2; exit 2 ;;
    esac
done
if [ ! -x "$here/.venv/bin/python" ]; then
    "$python" -m venv "$here/.venv"
fi
"$here/.venv/bin/python" -m pip install --quiet --upgrade pip
"$here/.venv/bin/python" -m pip install --quiet -r "$here/requirements.txt"
if [ "$with_slycot" = 1 ]; then
    "$here/.venv/bin/python" -m pip install --quiet --only-binary :all: -r "$here/requirements-slycot.txt"
fi
"$here/.venv/bin/python" - <<'PY'
import sys, control, numpy, scipy
try:
    import slycot
    sly = f"slycot {slycot.__version__}"
except ImportError:
    sly = "no slycot"
print(f"bench/.venv ready: Python {sys.version.split()[0]}, control {control.__version__}, "
      f"numpy {numpy.__version__}, scipy {scipy.__version__}, {sly}")
PY
