#!/usr/bin/env bash
# Tests the declared lower bounds of pyproject.toml (not run by CI): a fresh virtual
# environment with the lowest versions every direct dependency allows
# (uv's --resolution lowest-direct), an empty kernel cache, the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
# shellcheck disable=SC1091
source "$work/venv/bin/activate"
export NUMBA_CACHE_DIR="$work/kernel-cache"
python -m pip install --quiet uv
uv pip install --resolution lowest-direct '.[test]'
pytest "$@"
