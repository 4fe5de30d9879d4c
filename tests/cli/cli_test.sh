#!/usr/bin/env bash
# End-to-end checks of the logpsm executable: exit statuses, one clear message, no partial
# output on bad input, and the files a good run writes. Usage: cli_test.sh LOGPSM_BINARY
set -uo pipefail
bin="$1"
models="/usr/share/assimp/models/glTF2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
check() {  # check NAME EXPECTED_STATUS OUTPUT_DIR_SHOULD_EXIST(yes|no) -- command...
  local name="$1" want="$2" out_exists="$3"
  shift 4
  local out="$work/$name"
  "$@" --out "$out" >"$work/$name.stdout" 2>"$work/$name.stderr"
  local got=$?
  local ok=1
  [ "$got" = "$want" ] || ok=0
  if [ "$out_exists" = no ] && [ -e "$out" ]; then ok=0; fi
  if [ "$out_exists" = yes ] && [ ! -s "$out/report.json" ]; then ok=0; fi
  if [ "$want" = 2 ] && [ "$(wc -l <"$work/$name.stderr")" -ne 1 ]; then ok=0; fi
  if [ $ok = 1 ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAILED: $name (status $got, want $want)"
    sed 's/^/  stderr: /' "$work/$name.stderr" | head -5
  fi
}
small=(--image 96x64 --texels 256x256)
check good_plane_poles 0 yes -- "$bin" render --scene plane-poles "${small[@]}" --algo standard,zp2+logp,fp+logp
check good_point_light 0 yes -- "$bin" render --scene plane-poles "${small[@]}" --point-light 2,5,1 --algo fp+p
check good_gltf_no_camera 0 yes -- "$bin" render --scene "$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" "${small[@]}" --algo logp
check good_gltf_camera 0 yes -- "$bin" render --scene "$models/cameras/Cameras.gltf" "${small[@]}" --algo standard
check bad_algorithm 2 no -- "$bin" render --scene plane-poles "${small[@]}" --algo lgop
check bad_point_light_algorithm 2 no -- "$bin" render --scene plane-poles "${small[@]}" --point-light 2,5,1 --algo logp
check bad_index_out_of_range 2 no -- "$bin" render --scene "$models/IndexOutOfRange/IndexOutOfRange.gltf" "${small[@]}"
check bad_infinite_positions 2 no -- "$bin" render --scene "$models/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb" "${small[@]}"
check bad_missing_file 2 no -- "$bin" render --scene "$work/none.gltf" "${small[@]}"
check bad_texels 2 no -- "$bin" render --scene plane-poles --texels 0
check bad_image 2 no -- "$bin" render --scene plane-poles --image 100000x10
check bad_fn 2 no -- "$bin" render --scene plane-poles "${small[@]}" --fn -3
check bad_view_file 2 no -- "$bin" render --scene plane-poles "${small[@]}" --view "$work/none.json"
check bad_memory 2 no -- "$bin" render --scene plane-poles --image 16384x16384
check bad_camera_away 2 no -- "$bin" render --scene plane-poles "${small[@]}" --camera-pos 0,1000,0 --camera-dir 0,1,0
# The glTF camera is used when no view is given.
if grep -q '"near"' "$work/good_gltf_camera/report.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: camera report"; fi
# No temporary files are left next to the outputs.
if find "$work" -name '.*.tmp-*' | grep -q .; then failed=$((failed + 1)); echo "FAILED: temp files left"; else passed=$((passed + 1)); fi
echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
