#!/usr/bin/env bash
# Installs missing dependencies, then configures and builds a CMake preset (default: release).
# Usage: scripts/build.sh [release|debug|asan|ci|ci-asan] [extra ninja targets...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
shift || true
"$root/scripts/install-deps.sh"
cd "$root"
# LOGPSM_CMAKE_ARGS (scripts/test.sh sets it): extra configure arguments; the preset is then
# configured again (cheap) so that they reach an existing build tree too.
if [ ! -f "build/$preset/build.ninja" ] || [ -n "${LOGPSM_CMAKE_ARGS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --preset "$preset" ${LOGPSM_CMAKE_ARGS:-} >/dev/null
fi
cmake --build --preset "$preset" -- "$@"
