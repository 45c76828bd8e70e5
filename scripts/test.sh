#!/usr/bin/env bash
# The README's test command, and what CI runs (.ci/run calls this file, so the two
# cannot drift): a fresh virtual environment, the package with its test extras, the
# whole test suite (slow cross-checks included). Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${TDSUSPENSION_VENV:-.venv}"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -e ".[test]"
exec "$venv/bin/python" -m pytest "$@"
