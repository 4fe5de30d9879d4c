#!/usr/bin/env bash
# The documented Python install on this machine: `pip install .` from the repository root into
# a fresh virtual environment, then the module's pytest tests against the installed package
# (the CLI of build/PRESET is their reference).
# Usage: scripts/check-pip-install.sh [PRESET]   (default: release; .ci/run passes ci)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
python3 -m venv "$scratch/venv"
"$scratch/venv/bin/pip" install -q --disable-pip-version-check "$root"
"$scratch/venv/bin/pip" install -q --disable-pip-version-check "pytest>=7" "dask[distributed]>=2023.1"
cd "$scratch"  # not the source tree: the tests must import the installed package
LOGPSM_CLI="$root/build/$preset/apps/logpsm" \
  "$scratch/venv/bin/python" -m pytest -q -p no:cacheprovider "$root/python/tests"
echo "check-pip-install: pip install . works and the installed module passes its tests"
