#!/usr/bin/env bash
# The README's documentation command: a fresh virtual environment, the package with its
# docs extra, the Sphinx site built into docs/_build/html with warnings as errors (the
# tutorials are executed on the way). Open docs/_build/html/index.html; it reads offline.
# Extra arguments go to sphinx-build.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${TDSUSPENSION_VENV:-.venv}"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -e ".[docs]"
exec "$venv/bin/python" -m sphinx -b html -W --keep-going "$@" docs docs/_build/html
