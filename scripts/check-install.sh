#!/usr/bin/env bash
# Installs a built preset into a temporary prefix, builds examples/ against it with
# find_package(logpsm CONFIG) as another project would, and runs both examples: the hardware
# model on its own triangles (logpsm::hw) and a glTF scene against truth (logpsm::logpsm).
# Usage: scripts/check-install.sh [PRESET]   (default: release; .ci/run passes ci)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cmake --install "$root/build/$preset" --prefix "$scratch/prefix" >/dev/null
prefix="$scratch/prefix"
for file in "$prefix/include/logpsm/logpsm.h" "$prefix/include/logpsm/hw.h" \
            "$prefix/lib/cmake/logpsm/logpsmConfig.cmake" \
            "$prefix/lib/cmake/logpsm/logpsmConfigVersion.cmake" "$prefix/bin/logpsm"; do
  [ -e "$file" ] || { echo "check-install: ${file#"$prefix"/} was not installed" >&2; exit 1; }
done
cmake -S "$root/examples" -B "$scratch/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
cmake --build "$scratch/build" >/dev/null
hw_out="$("$scratch/build/rasterize_triangles")"
echo "$hw_out"
grep -q '^rasterized log, 1024 x 1024 texels$' <<<"$hw_out"
grep -qE '^cycles +[1-9][0-9]* \(bottleneck: [a-z_]+\)' <<<"$hw_out"
engine=/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb
scene="$engine"
[ -f "$engine" ] || scene=town
render_out="$("$scratch/build/render_gltf" "$scene" logp 262144)"
echo "$render_out"
grep -qE '^logp with 1 partition\(s\): mismatch [0-9.]+% of visible pixels' <<<"$render_out"
# Bad input: one message, exit status 2.
status=0
"$scratch/build/rasterize_triangles" -1 2>"$scratch/err" || status=$?
[ "$status" = 2 ] && grep -q 'k = -1' "$scratch/err"
echo "check-install: the installed package builds and runs both examples"
