#!/bin/sh
# Installs FlexiFly into .venv and runs the main job on the built-in simulated office.
set -eu
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e .
.venv/bin/flexifly ask "where is my phone?"
