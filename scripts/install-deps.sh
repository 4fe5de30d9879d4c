#!/usr/bin/env bash
# Installs the Debian 12 packages logpsm needs, only those that are missing (python3-dev and
# python3-venv: the Python module, built in a virtual environment; scripts/python-env.sh).
# Runs as root (or through sudo when it exists); non-interactive.
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config
          libglm-dev libopenexr-dev libimath-dev zlib1g-dev libtinygltf-dev nlohmann-json3-dev
          libstb-dev libembree-dev libtbb-dev libgtest-dev libbenchmark-dev libcli11-dev
          assimp-testmodels python3-dev python3-venv)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "installing: ${missing[*]}" >&2
as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
