#!/usr/bin/env bash
# Installs missing dependencies, then configures and builds a CMake preset (default: release).
# Usage: scripts/build.sh [release|debug|asan|ci|ci-asan] [extra ninja targets...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
shift || true
"$root/scripts/install-deps.sh"
cd "$root"
if [ ! -f "build/$preset/build.ninja" ]; then
  cmake --preset "$preset" >/dev/null
fi
cmake --build --preset "$preset" -- "$@"
