#!/usr/bin/env bash
# The README's main-job command: a fresh virtual environment, the package, the main job --
# the paper reproduced end to end (tdsuspension reproduce). Extra arguments go to it, e.g.
# --out DIR, --quick, --seed S.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${TDSUSPENSION_VENV:-.venv}"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -e .   # editable, like scripts/test.sh: one .venv serves both
exec "$venv/bin/tdsuspension" reproduce "$@"
