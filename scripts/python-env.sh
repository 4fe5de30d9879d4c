#!/usr/bin/env bash
# Prints the Python interpreter of the project's test environment (build/python-venv), making
# it first when missing: a virtual environment of python3 with the module's build and test
# tools from PyPI (nanobind, numpy, pytest, dask[distributed]; docs/python.md). The Debian
# packages a venv and the extension need (python3-venv, python3-dev) come from
# scripts/install-deps.sh. Everything it prints besides the path goes to stderr.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/build/python-venv"
if [ ! -x "$venv/bin/python" ]; then
  echo "making the Python test environment build/python-venv" >&2
  python3 -m venv "$venv" >&2
fi
if ! "$venv/bin/python" -c "import nanobind, numpy, pytest, distributed" 2>/dev/null; then
  echo "installing nanobind, numpy, pytest and dask[distributed] into build/python-venv" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check \
    "nanobind>=2.0" "numpy>=1.21" "pytest>=7" "dask[distributed]>=2023.1" >&2
fi
echo "$venv/bin/python"
