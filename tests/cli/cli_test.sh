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
check bad_memory 2 no -- env LOGPSM_MEMORY_LIMIT_GB=8 "$bin" render --scene plane-poles --image 16384x16384
check bad_camera_away 2 no -- "$bin" render --scene plane-poles "${small[@]}" --camera-pos 0,1000,0 --camera-dir 0,1,0
# The glTF camera is used when no view is given.
if grep -q '"near"' "$work/good_gltf_camera/report.json"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: camera report"; fi
# No temporary files are left next to the outputs.
if find "$work" -name '.*.tmp-*' | grep -q .; then failed=$((failed + 1)); echo "FAILED: temp files left"; else passed=$((passed + 1)); fi

# --- Robustness cases (docs/robustness.md) ---
pass() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAILED: $1"; }
# The hard cases in CLI form: a finished render, and no non-finite number in the report.
check hard_fn_gamma0 0 yes -- "$bin" render --scene plane-poles "${small[@]}" --fn 100000 --gamma 0 --algo standard,logp,zp5+logp,fpcs+logp
check hard_gamma180 0 yes -- "$bin" render --scene plane-poles "${small[@]}" --fn 10 --gamma 180 --algo p,fp+logp,bound
# Extreme depth ranges: planned from the near plane far / 1e5 (docs/parameterizations.md); the
# precision limits of the plan's geometry are refused with a message naming the limit.
check hard_fn_1e16 0 yes -- "$bin" render --scene plane-poles "${small[@]}" --fn 1e16 --algo standard,p,logp,fp+logp
check bad_fov_precision 2 no -- "$bin" render --scene plane-poles "${small[@]}" --fov 1e-9
check bad_far_precision 2 no -- "$bin" render --scene plane-poles "${small[@]}" --far 1e300
for name in bad_fov_precision bad_far_precision; do
  if grep -q "precision limit" "$work/$name.stderr"; then pass; else fail "$name: message does not name the limit"; fi
done
for name in hard_fn_gamma0 hard_gamma180 hard_fn_1e16; do
  # Non-finite numbers (NaN, Infinity) or the report's stand-in for them (+-1e300).
  if python3 -c '
import json, math, sys
def walk(v):
    if isinstance(v, dict): return any(walk(x) for x in v.values())
    if isinstance(v, list): return any(walk(x) for x in v)
    return isinstance(v, float) and (not math.isfinite(v) or abs(v) >= 1e300)
sys.exit(1 if walk(json.load(open(sys.argv[1]))) else 0)' "$work/$name/report.json"; then pass; else fail "$name: non-finite report"; fi
done
# An empty glTF scene is refused with a clear message.
mkdir -p "$work/scenes"
echo '{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}]}' >"$work/scenes/empty.gltf"
check bad_empty_scene 2 no -- "$bin" render --scene "$work/scenes/empty.gltf" "${small[@]}"
if grep -q "no triangles" "$work/bad_empty_scene.stderr"; then pass; else fail "empty scene message"; fi
# Runs beyond the memory limit are refused up front, saying how much they need (a set limit, so
# that the result does not depend on this machine's memory): 2.7e8 pixels at 192 bytes, 2.7e8
# texels at 9 bytes.
check bad_memory_image 2 no -- env LOGPSM_MEMORY_LIMIT_GB=8 "$bin" render --scene plane-poles --image 16384x16384 --algo standard
check bad_memory_texels 2 no -- env LOGPSM_MEMORY_LIMIT_GB=2 "$bin" render --scene plane-poles --image 96x64 --texels 16384x16384 --algo standard,p,logp
check bad_texels_cap 2 no -- "$bin" render --scene plane-poles --image 96x64 --texels 65536x65536
for name in bad_memory_image bad_memory_texels; do
  if grep -qE "needs about [0-9.]+ GB" "$work/$name.stderr"; then pass; else fail "$name: no size in message"; fi
done
# A scene too large for the memory limit is refused before it is triangulated (glTF: from the
# accessor counts) or, procedural, before its BVH is built, by every subcommand that loads one;
# one message with the size and the limit's source, no output.
engine="$models/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"
tiny=(env LOGPSM_MEMORY_LIMIT_GB=0.02)
check bad_memory_scene_gltf 2 no -- "${tiny[@]}" "$bin" render --scene "$engine" "${small[@]}" --algo logp
check bad_memory_scene_town 2 no -- "${tiny[@]}" "$bin" render --scene town "${small[@]}" --algo logp
check bad_memory_scene_sweep 2 no -- "${tiny[@]}" "$bin" sweep --scene "$engine" --image 96x64 --texels 256x256 --algo logp --lights 1
check bad_memory_scene_hw 2 no -- "${tiny[@]}" "$bin" hw --scene town "${small[@]}" --algo logp
for name in bad_memory_scene_gltf bad_memory_scene_town bad_memory_scene_sweep bad_memory_scene_hw; do
  if grep -qE "scene .* needs about [0-9.]+ GB of memory, more than the limit of 0.02 GB \(set by LOGPSM_MEMORY_LIMIT_GB=0.02\)" "$work/$name.stderr"; then pass; else fail "$name: message"; fi
done
grep -q "up to 121496 triangles" "$work/bad_memory_scene_gltf.stderr" && pass || fail "engine: triangle bound"
# bench --workload scene-map loads its scene the same way (it has no --out).
if "${tiny[@]}" "$bin" bench --workload scene-map --scene town --quick >/dev/null 2>"$work/bench.stderr"; then
  fail "bench scene-map: not refused"
elif grep -q "scene town (157948 triangles) needs about" "$work/bench.stderr"; then pass; else fail "bench scene-map: message"; fi
# The whole run, after the scene: a sweep's lights at once, hw's traced maps (40 bytes a texel).
check bad_memory_sweep_jobs 2 no -- env LOGPSM_MEMORY_LIMIT_GB=0.2 "$bin" sweep --scene plane-poles --image 64x48 --texels 4096x4096 --algo standard,logp --lights 2 --jobs 2
check bad_memory_hw_texels 2 no -- env LOGPSM_MEMORY_LIMIT_GB=0.5 "$bin" hw --scene plane-poles "${small[@]/256x256/4096x4096}" --algo logp
for name in bad_memory_sweep_jobs bad_memory_hw_texels; do
  if grep -qE "this (sweep|run) needs about [0-9.]+ GB of memory" "$work/$name.stderr"; then pass; else fail "$name: message"; fi
done
# A limit the engine fits in: the estimate is not far above what it needs (measured 56 MB peak).
check good_memory_limit 0 yes -- env LOGPSM_MEMORY_LIMIT_GB=0.1 "$bin" render --scene "$engine" "${small[@]}" --algo logp
check bad_memory_limit_value 2 no -- env LOGPSM_MEMORY_LIMIT_GB=lots "$bin" render --scene plane-poles "${small[@]}"
# A 5 MB file that instances a 20,000-triangle mesh 100,000 times (2e9 triangles, about 850 GB)
# is refused by the default limit at once: from the counts, before any triangle is decoded.
python3 - "$work/scenes/instanced.glb" <<'EOF_PY'
import json, struct, sys
n = 100
pos = b"".join(struct.pack("<3f", i / n, (i * j % 7) * 0.01, j / n) for j in range(n + 1) for i in range(n + 1))
idx = b"".join(struct.pack("<6I", a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2)
               for a in (j * (n + 1) + i for j in range(n) for i in range(n)))
doc = {"asset": {"version": "2.0"}, "scenes": [{"nodes": list(range(100000))}],
       "nodes": [{"mesh": 0, "translation": [k % 300, 0, k // 300]} for k in range(100000)],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
       "buffers": [{"byteLength": len(pos) + len(idx)}],
       "bufferViews": [{"buffer": 0, "byteLength": len(pos)},
                       {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": (n + 1) ** 2, "type": "VEC3"},
                     {"bufferView": 1, "componentType": 5125, "count": 6 * n * n, "type": "SCALAR"}]}
js = json.dumps(doc).encode()
js += b" " * (-len(js) % 4)
binary = pos + idx
with open(sys.argv[1], "wb") as f:
    f.write(struct.pack("<4sII", b"glTF", 2, 28 + len(js) + len(binary)))
    f.write(struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(binary), b"BIN\0") + binary)
EOF_PY
start=$(date +%s)
check bad_memory_instanced 2 no -- "$bin" render --scene "$work/scenes/instanced.glb" "${small[@]}" --algo logp
if grep -q "up to 2000000000 triangles" "$work/bad_memory_instanced.stderr" && [ $(($(date +%s) - start)) -lt 20 ]; then pass; else fail "instanced scene: not refused up front"; fi
# Nothing half-written: a render killed (SIGKILL) while it writes leaves, under final names,
# only complete files (each identical to the same file of an uninterrupted run; report.json
# parses); stray temporary files are all it may leave, and a rerun into the same folder
# succeeds. Uninterrupted reference run first.
big=(--scene plane-poles --image 640x480 --texels 512x512 --algo standard,p,logp,zp4+logp --threads 1)
ref="$work/killed_reference"
if "$bin" render "${big[@]}" --quiet --out "$ref" >/dev/null 2>&1; then pass; else fail "reference run"; fi
killed="$(mktemp -d)"
attempt=0
for delay in 0.01 0.1 0.3 0.5 0.8 1.2; do
  attempt=$((attempt + 1))
  out="$killed/out$attempt"
  "$bin" render "${big[@]}" --quiet --out "$out" >/dev/null 2>&1 &
  pid=$!
  # Kill once writing has started (the output folder exists), a little later each time.
  while kill -0 "$pid" 2>/dev/null && [ ! -e "$out" ]; do sleep 0.002; done
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  [ -e "$out" ] || continue
  bad=0
  while IFS= read -r f; do
    rel="${f#"$out"/}"
    case "$(basename "$rel")" in .*.tmp-*) continue ;; esac
    if [ "$rel" = report.json ]; then
      python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$f" 2>/dev/null || bad=1
    elif ! cmp -s "$f" "$ref/$rel"; then
      bad=1
    fi
    [ $bad = 0 ] || { echo "  half-written: $rel (attempt $attempt)"; break; }
  done < <(find "$out" -type f)
  if [ $bad = 0 ]; then pass; else fail "killed render left a partial file"; fi
done
if "$bin" render "${big[@]}" --quiet --out "$killed/out1" >/dev/null 2>&1 && cmp -s "$killed/out1/standard/frame.exr" "$ref/standard/frame.exr"; then pass; else fail "rerun after kill"; fi
# The rerun removed what the killed run left (its writer is gone).
if find "$killed/out1" -name '.*.tmp-*' | grep -q .; then fail "rerun after kill left temporaries"; else pass; fi
rm -rf "$killed"
# analyze curve --plot: the plot pair (NAME.svg, NAME.png) next to the CSV; a name that does not
# end in .svg is refused before anything is written.
curve="$work/curve"
mkdir -p "$curve"
if "$bin" analyze curve --algo logp --steps 8 --out "$curve/c.csv" --plot "$curve/c.svg" >/dev/null 2>&1 &&
   [ -s "$curve/c.csv" ] && [ -s "$curve/c.svg" ] && [ -s "$curve/c.png" ]; then pass; else fail "analyze curve --plot"; fi
"$bin" analyze curve --algo logp --steps 8 --out "$curve/d.csv" --plot "$curve/d.png" >/dev/null 2>"$curve/err"
status=$?
if [ $status = 2 ] && [ "$(wc -l <"$curve/err")" = 1 ] && [ ! -e "$curve/d.csv" ] && [ ! -e "$curve/d.png" ]; then
  pass
else
  fail "analyze curve --plot NAME.png (status $status)"
fi
# bench --kernel: the instruction set the JSON names is the requested one or narrower; an unknown
# name is refused with one line, before any workload runs.
if "$bin" bench --workload fill-rate --leg 10 --mode linear --threads 1 --quick --kernel baseline --json >"$work/bench_base.json" 2>/dev/null &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d["kernel"] == "baseline" and d["workloads"]["fill_rate"][0]["mtris_per_s"] > 0 else 1)' "$work/bench_base.json"; then
  pass
else
  fail "bench --kernel baseline"
fi
"$bin" bench --workload fill-rate --quick --kernel sse9 >/dev/null 2>"$work/bench_kernel.err"
status=$?
if [ $status = 2 ] && [ "$(wc -l <"$work/bench_kernel.err")" = 1 ] && grep -q -- "--kernel: 'sse9'" "$work/bench_kernel.err"; then pass; else fail "bench --kernel sse9 (status $status)"; fi
# bench map-traffic: one row per thread count, the first the reference of the speed-ups; in a
# whole run each two-thread fill-rate target carries the map traffic's own speed-up (the ratio
# of its medians, recomputed here from the JSON).
if "$bin" bench --quick --min-reps 1 --min-time 0 --json >"$work/bench_all.json" 2>/dev/null &&
   python3 - "$work/bench_all.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
rows = d["workloads"]["map_traffic"]
assert [r["threads"] for r in rows] == [1, 2], rows
assert all(r["median_s"] > 0 and r["gbytes_per_s"] > 0 for r in rows), rows
assert rows[0]["speedup_over_first_thread_count"] == 1.0, rows
alone = "%.2fx" % (rows[0]["median_s"] / rows[1]["median_s"])
two = [t for t in d["targets"] if t["what"].startswith("2 threads / 1 thread")]
assert len(two) == 4, two
for t in two:
    assert t["measured"].endswith("(the map's traffic alone: " + alone + ")"), (t, alone)
PY
then pass; else fail "bench map-traffic rows and the two-thread targets' note"; fi

# --- The input contract (docs/robustness.md, "The input contract") ---
# refuse NAME TEXT -- command...: exit status 2, one line on stderr containing TEXT (the flag or
# key, its range), no output; and before any heavy work: under a memory limit the town does not
# fit in, a check made after the scene was generated would give the memory message instead.
refuse() {
  local name="$1" want="$2"
  shift 3
  check "$name" 2 no -- env LOGPSM_MEMORY_LIMIT_GB=0.02 "$@"
  if grep -qF -- "$want" "$work/$name.stderr"; then pass; else fail "$name: want '$want' in: $(head -c 300 "$work/$name.stderr")"; fi
}
r0=("$bin" render --scene town --image 32x24)
r=("${r0[@]}" --texels 64x64 --algo logp)
refuse in_exp_entries_0 "--exp-entries (sets exp.entries) = 0 entries: must be in [1, 2^20]" -- "${r[@]}" --exp-entries 0
refuse in_exp_entries_neg "--exp-entries (sets exp.entries) = -1" -- "${r[@]}" --exp-entries -1
refuse in_exp_entries_big "--exp-entries (sets exp.entries) = 1048577" -- "${r[@]}" --exp-entries 1048577
refuse in_exp_bits_0 "--exp-bits (sets exp.bits) = 0 bits: must be in [4, 52]" -- "${r[@]}" --exp-bits 0
refuse in_exp_bits_53 "--exp-bits (sets exp.bits) = 53" -- "${r[@]}" --exp-bits 53
refuse in_subtexel_neg "--subtexel-bits (sets setup.subtexel_bits) = -1 bits: must be in [1, 16]" -- "${r[@]}" --subtexel-bits -1
refuse in_subtexel_0 "--subtexel-bits (sets setup.subtexel_bits) = 0" -- "${r[@]}" --subtexel-bits 0
refuse in_subtexel_17 "--subtexel-bits (sets setup.subtexel_bits) = 17" -- "${r[@]}" --subtexel-bits 17
refuse in_tile_0 "--tile (sets raster.bin_size) = 0 texels: must be a power of two in [8, 128]" -- "${r[@]}" --tile 0
refuse in_tile_3 "--tile (sets raster.bin_size) = 3" -- "${r[@]}" --tile 3
refuse in_tile_256 "--tile (sets raster.bin_size) = 256" -- "${r[@]}" --tile 256
refuse in_exp_entries_text "--exp-entries (sets exp.entries) = \"1e3\": not an integer" -- "${r[@]}" --exp-entries 1e3
refuse in_exp_mode "--exp-mode (sets exp.mode)" -- "${r[@]}" --exp-mode cubic
refuse in_depth_bits "--depth-bits (sets depth.bits) = 16 bits: must be 24 or 32" -- "${r[@]}" --depth-bits 16
refuse in_threads_neg "--threads (sets raster.threads) = -1 threads: must be in [0, 1024]" -- "${r[@]}" --threads -1
refuse in_bias_constant_nan "--bias-constant (sets shadow.bias_constant) = \"nan\": not a finite number (LSB, [0, 2^20])" -- "${r[@]}" --bias-constant nan
refuse in_bias_slope_nan "--bias-slope (sets shadow.bias_slope) = \"nan\": not a finite number (1, [0, 64])" -- "${r[@]}" --bias-slope nan
refuse in_bias_slope_neg "--bias-slope (sets shadow.bias_slope) = \"-0.1\": out of range (1, [0, 64])" -- "${r[@]}" --bias-slope -0.1
refuse in_alpha_nan "--alpha (sets shadow.alpha) = \"nan\": not a finite number (1, (0, 1))" -- "${r[@]}" --alpha nan
refuse in_alpha_1 "--alpha (sets shadow.alpha) = \"1\": out of range (1, (0, 1))" -- "${r[@]}" --alpha 1
refuse in_gamma_nan "--gamma (sets light.gamma) = \"nan\": not a finite number (degrees, [0, 180], empty = the view's)" -- "${r[@]}" --gamma nan
refuse in_gamma_200 "--gamma (sets light.gamma) = \"200\": out of range (degrees, [0, 180], empty = the view's)" -- "${r[@]}" --gamma 200
refuse in_azimuth_inf "--azimuth (sets light.azimuth) = \"inf\": not a finite number (degrees, finite, empty = the view's (60))" -- "${r[@]}" --gamma 30 --azimuth inf
refuse in_fov_nan "--fov (sets view.fov) = \"nan\": not a finite number (degrees, (0, 180), empty = the view's)" -- "${r[@]}" --fov nan
refuse in_fov_180 "--fov (sets view.fov) = \"180\": out of range (degrees, (0, 180), empty = the view's)" -- "${r[@]}" --fov 180
refuse in_near_neg "--near (sets view.near) = \"-1\": out of range (m, > 0, empty = the view's)" -- "${r[@]}" --near -1
refuse in_far_nan "--far (sets view.far) = \"nan\": not a finite number (m, > 0, empty = the view's)" -- "${r[@]}" --far nan
refuse in_fn_1 "--fn (sets view.far_over_near) = \"1\": out of range (1, > 1, empty = the view's)" -- "${r[@]}" --fn 1
refuse in_camera_pos_nan "--camera-pos (sets camera.position) = \"nan,0,0\": not three finite numbers X,Y,Z (m, X,Y,Z finite)" -- "${r[@]}" --camera-pos nan,0,0
refuse in_camera_dir_zero "--camera-dir (camera.direction): [0, 0, 0] is a zero vector" -- "${r[@]}" --camera-dir 0,0,0
refuse in_light_dir_zero "--light-dir (light.direction): [0, 0, 0] is a zero vector" -- "${r[@]}" --light-dir 0,0,0
refuse in_texels_0 "--texels (sets shadow.texels) = \"0\": out of range (texels, N or WxH, 1..2^28 texels)" -- "${r0[@]}" --texels 0 --algo logp
refuse in_seed_neg "--seed (sets scene.seed) = \"-1\": not an integer ([0, 2^64-1])" -- "${r[@]}" --seed -1
refuse in_image_0 "--image (sets view.image) = \"0\": out of range (pixels, WxH, 1..16384 each, empty = the view's)" -- "$bin" render --scene town --image 0x24 --texels 64x64 --algo logp
refuse in_algo_twice "--algo (sets run.algorithms) names standard twice" -- "${r0[@]}" --texels 64x64 --algo standard,standard
refuse in_algo_zp0 "--algo: 'zp0': K = 0 z-partitions, must be in 1..64" -- "${r0[@]}" --texels 64x64 --algo zp0
refuse in_algo_zp65 "--algo: 'zp65+logp': K = 65 z-partitions, must be in 1..64" -- "${r0[@]}" --texels 64x64 --algo zp65+logp
# A view file's values, checked before the scene is loaded, named by their keys.
echo '{"camera": {"fov": 0}}' >"$work/fov0.json"
echo '{"light": {"gamma": 1e999}}' >"$work/gamma_inf.json"
refuse in_view_fov "fov0.json: camera.fov: 0 must be in (0, 180) degrees" -- "${r[@]}" --view "$work/fov0.json"
refuse in_view_inf "gamma_inf.json: light.gamma: a number is out of the range of a double" -- "${r[@]}" --view "$work/gamma_inf.json"
# hw: --set and --hw-config through the same checks, their own flags too.
h0=("$bin" hw --scene town --image 32x24 --texels 64x64)
h=("${h0[@]}" --algo logp)
echo '{"exp": {"bits": 53}}' >"$work/bits53.json"
refuse in_hw_set "config: exp.entries = 0 entries: must be in [1, 2^20]" -- "${h[@]}" --set exp.entries=0
refuse in_hw_config "bits53.json: config: exp.bits = 53 bits: must be in [4, 52]" -- "${h[@]}" --hw-config "$work/bits53.json"
refuse in_hw_alpha "--alpha (sets shadow.alpha) = \"nan\": not a finite number (1, (0, 1))" -- "${h[@]}" --alpha nan
refuse in_hw_algo "--algo: 'zp0': K = 0 z-partitions, must be in 1..64" -- "${h0[@]}" --algo zp0
# The timing model's keys (include/logpsm/hw/timing.h) through the same checks.
refuse in_hw_timing_engines "config: timing.raster_engines = 0 engines: must be in [1, 256]" -- "${h[@]}" --set timing.raster_engines=0
refuse in_hw_timing_clock "config: timing.clock_mhz = 0 MHz: must be in (0, 10^5]" -- "${h[@]}" --set timing.clock_mhz=0
refuse in_hw_timing_schedule "timing.exp_schedule = \"per_row\": expected per_map or per_bin" -- "${h[@]}" --set timing.exp_schedule=per_row
refuse in_render_timing_dram "config: timing.dram_bytes_per_clock = 0 bytes/clock: must be in [1, 2^20]" -- "${r[@]}" --set timing.dram_bytes_per_clock=0
env LOGPSM_MEMORY_LIMIT_GB=0.02 "$bin" hw sweep --scene town --image 32x24 --texels 64x64 --param exp.entries=0,16 --csv "$work/hw_sweep.csv" >/dev/null 2>"$work/hw_sweep.err"
status=$?
if [ $status = 2 ] && [ "$(wc -l <"$work/hw_sweep.err")" = 1 ] && grep -qF "hw config: exp.entries = 0 entries: must be in [1, 2^20]" "$work/hw_sweep.err" && [ ! -e "$work/hw_sweep.csv" ]; then pass; else fail "hw sweep --param exp.entries=0 (status $status)"; fi
# sweep
sw0=("$bin" sweep --scene town --image 32x24 --texels 64x64)
sw=("${sw0[@]}" --algo logp)
refuse in_sweep_gamma_nan "--gamma (sets lights.gammas) = \"nan\": not a finite number (degrees, each in [0, 180])" -- "${sw[@]}" --gamma 30,nan
refuse in_sweep_lights_0 "--lights = 0: must be in [1, 100000] light directions" -- "${sw[@]}" --lights 0
refuse in_sweep_alpha "--alpha (sets shadow.alpha) = \"nan\": not a finite number (1, (0, 1))" -- "${sw[@]}" --lights 1 --alpha nan
refuse in_sweep_threads "--threads (sets raster.threads) = -1 threads: must be in [0, 1024]" -- "${sw[@]}" --lights 1 --threads -1
refuse in_sweep_jobs "--jobs = 0: must be a whole number in [1, 256] lights at once" -- "${sw[@]}" --lights 1 --jobs 0
refuse in_sweep_azimuth "--azimuth (sets light.azimuth) = \"nan\": not a finite number (degrees, finite, empty = the view's (60))" -- "${sw[@]}" --gamma 30 --azimuth nan
refuse in_sweep_algo "--algo (sets run.algorithms) names logp twice" -- "${sw0[@]}" --algo logp,logp --lights 1
# analyze and bench (bench has no --out: run by hand).
refuse in_analyze_fn "--fn = nan: not a finite number; must be in (1, 1e+12]" -- "$bin" analyze table4 --fn nan
refuse in_analyze_gamma "--gamma = nan: not a finite number; must be in [0, 180] degrees" -- "$bin" analyze face --gamma nan
"$bin" bench --workload exp-unit --quick --min-time nan >/dev/null 2>"$work/bench_min_time.err"
status=$?
if [ $status = 2 ] && [ "$(wc -l <"$work/bench_min_time.err")" = 1 ] && grep -qF -- "--min-time = nan: not a finite number; must be in [0, 3600] s" "$work/bench_min_time.err"; then pass; else fail "bench --min-time nan (status $status)"; fi
# An output folder that cannot be created is refused before any work, naming --out.
touch "$work/a_file"
for target in /proc/logpsm_x "$work/a_file/sub" "$work/a_file"; do
  env LOGPSM_MEMORY_LIMIT_GB=0.02 "${r[@]}" --out "$target" >/dev/null 2>"$work/out.err"
  status=$?
  if [ $status = 2 ] && [ "$(wc -l <"$work/out.err")" = 1 ] && grep -qF -- "--out $target" "$work/out.err"; then pass; else fail "--out $target (status $status): $(cat "$work/out.err")"; fi
done
[ -f "$work/a_file" ] && pass || fail "--out below a file changed the file"
# A finished run removes the stale temporaries of the files it wrote (".NAME.tmp-PID-N" whose
# process is gone), and nothing else.
sh -c 'exit 0' &
dead=$!
wait $dead
stale="$work/stale"
mkdir -p "$stale/standard"
touch "$stale/.report.json.tmp-$dead-123" "$stale/standard/.md.png.tmp-$dead-7" \
  "$stale/.report.json.tmp-$$-5" "$stale/.notes.txt.tmp-$dead-1" "$stale/.report.json.tmp-x" "$stale/keep.txt"
"$bin" render --scene plane-poles --image 32x24 --texels 64x64 --algo standard --quiet --out "$stale" >/dev/null 2>&1
left="$(cd "$stale" && find . -name '.*' -type f | sort | tr '\n' ' ')"
if [ "$left" = "./.notes.txt.tmp-$dead-1 ./.report.json.tmp-$$-5 ./.report.json.tmp-x " ] && [ -e "$stale/keep.txt" ]; then pass; else fail "render stale temporaries: left '$left'"; fi
swst="$work/sweep_stale"
mkdir -p "$swst/plots"
touch "$swst/.runs.csv.tmp-$dead-1" "$swst/plots/.pareto.svg.tmp-$dead-2" "$swst/plots/.pareto.svg.tmp-1-3" "$swst/other.tmp-$dead-4"
"$bin" sweep --scene plane-poles --image 32x24 --texels 64x64 --algo standard --lights 1 --quiet --out "$swst" >/dev/null 2>&1
left="$(cd "$swst" && find . -name '*.tmp-*' -type f | sort | tr '\n' ' ')"
if [ "$left" = "./other.tmp-$dead-4 ./plots/.pareto.svg.tmp-1-3 " ]; then pass; else fail "sweep stale temporaries: left '$left'"; fi
# Loader warnings: one line per kind on stderr (a count, not one per triangle), and in
# report.json. A scene with LINES and POINTS primitives, a skin and morph targets next to a
# triangle; and the engine's 11154 zero-area triangles (good_gltf_no_camera above).
python3 - "$work/scenes/warn.gltf" <<'EOF_PY'
import base64, json, struct, sys
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
ibm = struct.pack("<16f", 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)
uri = "data:application/octet-stream;base64," + base64.b64encode(pos + ibm).decode()
tri = {"attributes": {"POSITION": 0}}
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2]}],
       "nodes": [{"mesh": 0}, {"mesh": 1, "skin": 0}, {"mesh": 2}],
       "skins": [{"joints": [0], "inverseBindMatrices": 1}],
       "meshes": [{"primitives": [tri, {"attributes": {"POSITION": 0}, "mode": 1},
                                  {"attributes": {"POSITION": 0}, "mode": 0}]},
                  {"primitives": [{"attributes": {"POSITION": 0}, "mode": 1}]},
                  {"primitives": [{"attributes": {"POSITION": 0}, "targets": [{"POSITION": 0}]}]}],
       "buffers": [{"byteLength": len(pos) + len(ibm), "uri": uri}],
       "bufferViews": [{"buffer": 0, "byteLength": len(pos)},
                       {"buffer": 0, "byteOffset": len(pos), "byteLength": len(ibm)}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                      "min": [0, 0, 0], "max": [1, 1, 0]},
                     {"bufferView": 1, "componentType": 5126, "count": 1, "type": "MAT4"}]}
json.dump(doc, open(sys.argv[1], "w"))
EOF_PY
"$bin" render --scene "$work/scenes/warn.gltf" --image 32x24 --texels 64x64 --algo standard --out "$work/warn" >/dev/null 2>"$work/warn.err"
status=$?
if [ $status = 0 ] && grep -qF "warning: scene warn.gltf: mode LINES ignored: 2 times (mesh 0 primitive 1, mesh 1 primitive 0)" "$work/warn.err" &&
   grep -qF "mesh 0 primitive 2: mode POINTS ignored" "$work/warn.err" && grep -qF "skin not applied" "$work/warn.err" &&
   grep -qF "morph targets not applied" "$work/warn.err" && [ "$(grep -c warning "$work/warn.err")" = 4 ]; then pass; else fail "loader warnings on stderr (status $status): $(cat "$work/warn.err")"; fi
if python3 -c 'import json,sys; w=json.load(open(sys.argv[1]))["warnings"]; sys.exit(0 if len(w) == 4 and any("mode LINES ignored: 2 times" in x for x in w) else 1)' "$work/warn/report.json" 2>/dev/null; then pass; else fail "loader warnings in report.json"; fi
"$bin" render --scene "$work/scenes/warn.gltf" --image 32x24 --texels 64x64 --algo standard --quiet --out "$work/warn_quiet" >/dev/null 2>"$work/warn_quiet.err"
[ ! -s "$work/warn_quiet.err" ] && pass || fail "--quiet printed warnings"
if python3 -c 'import json,sys; w=json.load(open(sys.argv[1]))["warnings"]; sys.exit(0 if w == ["scene 2CylinderEngine.glb: dropped 11154 zero-area triangles (repeated vertex indices)"] else 1)' "$work/good_gltf_no_camera/report.json" 2>/dev/null; then pass; else fail "engine warning in report.json"; fi
"$bin" hw --scene "$work/scenes/warn.gltf" --image 32x24 --texels 64x64 --algo standard --json >"$work/warn_hw.json" 2>/dev/null
if python3 -c 'import json,sys; sys.exit(0 if len(json.load(open(sys.argv[1]))["warnings"]) == 4 else 1)' "$work/warn_hw.json" 2>/dev/null; then pass; else fail "hw warnings in its JSON"; fi
# report.json: texels_total is what the plan allocated (sum of r_s r_t), the budget its own field,
# and a budget the 16384-texels-per-side cap cut says so (alpha 0.999 asks for r_t = 32768).
"$bin" render --scene plane-poles --image 32x24 --texels 1024x1024 --alpha 0.999 --algo standard,logp --out "$work/cap" >/dev/null 2>"$work/cap.err"
status=$?
if [ $status = 0 ] && python3 - "$work/cap/report.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["inputs"]["texel_budget"] == 1048576, d["inputs"]
for a in d["algorithms"]:
    total = sum(p["resolution"][0] * p["resolution"][1] for p in a["partitions"])
    assert a["texels_total"] == total and a["texel_budget"] == 1048576, a["texels_total"]
    assert a["texels_total"] < 1048576 and a["texel_cap"]["cut"] and a["texel_cap"]["partitions"] == ["frustum"], a["texel_cap"]
    assert a["partitions"][0]["resolution_capped"] == [False, True]
assert len(d["warnings"]) == 2 and all("16384" in w for w in d["warnings"]), d["warnings"]
PY
then pass; else fail "texel cap in report.json (status $status)"; fi
[ "$(grep -c "16384-texels-per-side cap" "$work/cap.err")" = 2 ] && pass || fail "texel cap warning on stderr: $(cat "$work/cap.err")"
if python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); a=d["algorithms"][0]; sys.exit(0 if not a["texel_cap"]["cut"] and a["texels_total"] == sum(p["resolution"][0]*p["resolution"][1] for p in a["partitions"]) and d["warnings"] == [] else 1)' "$work/good_plane_poles/report.json"; then pass; else fail "texels_total without the cap"; fi
# The timing model (docs/hardware-model.md, "Timing model"): report.json has each algorithm's
# frame cycles; `hw --json` a timing object per side, and timing keys change cycles, never maps.
if python3 - "$work/good_plane_poles/report.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for a in d["algorithms"]:
    t = a["timing"]
    assert t["total_cycles"] > 0 and t["maps_per_second"] > 0, t
    assert t["bottleneck"] in t["cycles"], t
    assert t["total_cycles"] == sum(p["timing"]["total_cycles"] for p in a["partitions"]), t
PY
then pass; else fail "timing in report.json"; fi
"$bin" hw --scene town --image 32x24 --texels 128x128 --algo logp --json >"$work/timing_a.json" 2>/dev/null
"$bin" hw --scene town --image 32x24 --texels 128x128 --algo logp --json --set timing.raster_engines=1 --set timing.exp_schedule=per_bin >"$work/timing_b.json" 2>/dev/null
if python3 - "$work/timing_a.json" "$work/timing_b.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
for pa, pb in zip(a["partitions"], b["partitions"]):
    for side in ("linear", "log"):
        for k in ("counters", "compression", "depth_traffic", "storage"):
            assert pa[side][k] == pb[side][k], (side, k)
        ta, tb = pa[side]["timing"], pb[side]["timing"]
        # One engine instead of four: traversal cycles at least three times as many.
        assert tb["cycles"]["traversal"] >= 3 * ta["cycles"]["traversal"] > 0, (ta, tb)
    assert pa["linear"]["timing"]["cycles"]["exp_unit"] == 0
    assert pb["log"]["timing"]["exp_schedule"] == "per_bin"
t = a["total"]
assert set(t["log"]["timing_by_exp_schedule"]) == {"per_map", "per_bin"}
assert t["log"]["cost"]["state_bits"]["exp_table"]["bits"] == 257 * 24
assert t["linear"]["cost"]["state_bits"]["row_table"]["bits"] == 0
PY
then pass; else fail "hw --json timing: keys change cycles, never maps"; fi
echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
