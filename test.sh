#!/usr/bin/env bash
# Every test of relkin, Rust and Python, on a machine with the Rust toolchain
# and Python 3 (README, "Quick start"). It creates the virtual environment
# .venv with the Python packages the interop tests use (pddlgym, pddl,
# maturin, pytest), builds and installs the relkin Python package into it,
# and runs
#   cargo test --workspace --release     (with RELKIN_PYTHON=.venv/bin/python)
#   pytest python/tests                   (when the Python package exists)
# Extra arguments go to cargo test, e.g. ./test.sh -p relkin-plan.
set -euo pipefail
cd "$(dirname "$0")"

PY=${PYTHON:-python3}
VENV=${RELKIN_VENV:-.venv}
if [ ! -x "$VENV/bin/python" ]; then
  echo "== creating $VENV"
  "$PY" -m venv "$VENV"
fi
# Installed once; a stamp records the requirement list.
REQS="pip>=23 maturin>=1.5,<2 pytest pddlgym==0.0.7 pddl"
STAMP="$VENV/.relkin-requirements"
if [ "$(cat "$STAMP" 2>/dev/null)" != "$REQS" ]; then
  echo "== installing $REQS"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check $REQS
  echo "$REQS" > "$STAMP"
fi
export RELKIN_PYTHON="$PWD/$VENV/bin/python"

if [ -f python/pyproject.toml ]; then
  echo "== building and installing the relkin Python package (maturin)"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
fi

echo "== cargo test --workspace --release"
cargo test --workspace --release "$@"

if [ -d python/tests ] && [ $# -eq 0 ]; then
  echo "== pytest python/tests"
  "$VENV/bin/python" -m pytest -q python/tests
fi
