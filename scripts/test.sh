#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds, runs every test with ctest.
# With CI=true it uses the `ci` preset (warnings are errors). Extra arguments go to ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
if [ "${LOGPSM_PRESET:-}" != "" ]; then preset="$LOGPSM_PRESET"; fi
"$root/scripts/build.sh" "$preset"
cd "$root"
ctest --preset "$preset" -j "$(nproc)" "$@"
