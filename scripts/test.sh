#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds, runs every test with ctest
# (the Python module's pytest tests too, in the release presets).
# With CI=true it uses the `ci` preset (warnings are errors). Extra arguments go to ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
if [ "${LOGPSM_PRESET:-}" != "" ]; then preset="$LOGPSM_PRESET"; fi
# The Python module and its pytest tests build in the release presets (not under the
# sanitizers, whose runtime the interpreter would have to preload).
case "$preset" in
  release | ci)
    "$root/scripts/install-deps.sh"
    python="$("$root/scripts/python-env.sh")"
    export LOGPSM_CMAKE_ARGS="-DLOGPSM_PYTHON=ON -DPython_EXECUTABLE=$python"
    ;;
esac
"$root/scripts/build.sh" "$preset"
cd "$root"
ctest --preset "$preset" -j "$(nproc)" "$@"
