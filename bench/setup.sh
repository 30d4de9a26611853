#!/usr/bin/env bash
# Creates bench/.venv (gitignored) and installs the pinned benchmark requirements.
# Usage: bash bench/setup.sh            (PYTHON=python3.11 to choose the interpreter)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python="${PYTHON:-python3}"
if [ ! -x "$here/.venv/bin/python" ]; then
    "$python" -m venv "$here/.venv"
fi
"$here/.venv/bin/python" -m pip install --quiet --upgrade pip
"$here/.venv/bin/python" -m pip install --quiet -r "$here/requirements.txt"
"$here/.venv/bin/python" - <<'PY'
import sys, control, numpy, scipy
print(f"bench/.venv ready: Python {sys.version.split()[0]}, control {control.__version__}, "
      f"numpy {numpy.__version__}, scipy {scipy.__version__}")
PY
