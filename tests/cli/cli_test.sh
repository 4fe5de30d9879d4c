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
for name in hard_fn_gamma0 hard_gamma180; do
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
echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
