#!/usr/bin/env bash
# `logpsm sweep --shard K/N`, `logpsm sweep merge` and the versioned formats, end to end
# (docs/sweeps.md, "Shards"; docs/outputs.md, "Format versions"): bad shard specifications and
# merges exit 2 with one line; scripts/slurm-sweep.sh parses, prints the right sbatch commands in
# --dry-run and, with --local, runs the shards and the merge to the unsharded sweep's rows;
# `logpsm --version` is the project's VERSION; a file of a future format version is refused by
# the resume, `logpsm report`, `logpsm explore`, the merge and `--config`; every JSON and CSV
# output carries its format record.
# Usage: sweep_shard_test.sh LOGPSM_BINARY SOURCE_DIR
set -uo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { passed=$((passed + 1)); }
fail() {
  failed=$((failed + 1))
  echo "FAILED: $1"
}
# expect_refusal NAME WANT COMMAND...: exit status 2, one line on stderr holding WANT.
expect_refusal() {
  local name="$1" want="$2"
  shift 2
  "$@" >"$work/$name.out" 2>"$work/$name.err"
  local status=$?
  if [ $status = 2 ] && [ "$(wc -l <"$work/$name.err")" = 1 ] && grep -qF -- "$want" "$work/$name.err"; then
    pass
  else
    fail "$name (status $status): want '$want' in: $(head -c 300 "$work/$name.err")"
  fi
}

sweep=(sweep --scene plane-poles --image 32x24 --texels 64x64,128x128 --algo standard,logp
  --lights 3 --seed 2 --threads 1 --quiet)

# The version is the one of project(logpsm VERSION ...).
want_version="$(sed -n 's/^project(logpsm VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")"
[ "$("$bin" --version)" = "logpsm $want_version" ] && pass || fail "--version: $("$bin" --version), want logpsm $want_version"

for spec in 0/2 3/2 1/0 a/b; do
  expect_refusal "shard_${spec/\//_of_}" "--shard $spec: " "$bin" "${sweep[@]}" --shard "$spec" --out "$work/bad"
done
[ ! -e "$work/bad" ] && pass || fail "a bad --shard wrote its folder"
expect_refusal shard_too_many "at most 3 shards" "$bin" "${sweep[@]}" --shard 4/4 --out "$work/bad"

# The whole sweep, and the same in three shards through the Slurm script's local mode.
"$bin" "${sweep[@]}" --out "$work/whole" >/dev/null 2>"$work/whole.err" && pass || fail "whole sweep: $(cat "$work/whole.err")"
bash -n "$src/scripts/slurm-sweep.sh" && pass || fail "slurm-sweep.sh does not parse"
"$src/scripts/slurm-sweep.sh" --shards 3 --out "$work/array" --logpsm "$bin" --dry-run -- "${sweep[@]:1}" >"$work/dry.out" 2>&1
if grep -qF -- "sbatch --parsable --array=1-3 " "$work/dry.out" &&
  grep -qF -- "--shard \${SLURM_ARRAY_TASK_ID}/3 --out $work/array/shard-\${SLURM_ARRAY_TASK_ID}" "$work/dry.out" &&
  grep -qF -- "--dependency=afterok:JOBID" "$work/dry.out" &&
  grep -qF -- "sweep merge $work/array/shard-1 $work/array/shard-2 $work/array/shard-3 --out $work/array/merged" "$work/dry.out" &&
  [ ! -e "$work/array" ]; then pass; else fail "slurm-sweep.sh --dry-run: $(cat "$work/dry.out")"; fi
expect_refusal slurm_out "is set by the script" "$src/scripts/slurm-sweep.sh" --shards 2 --out "$work/x" --dry-run -- --out y
if "$src/scripts/slurm-sweep.sh" --shards 3 --out "$work/array" --logpsm "$bin" --local -- "${sweep[@]:1}" >"$work/local.out" 2>&1; then pass; else fail "slurm-sweep.sh --local: $(tail -3 "$work/local.out")"; fi
grep -q "sweep merge: 3 shards, 12 runs (0 failed)" "$work/local.out" && pass || fail "merge summary: $(cat "$work/local.out")"
# The merged runs.csv holds the whole sweep's rows in its order, the timings aside.
if python3 - "$work/whole/runs.csv" "$work/array/merged/runs.csv" <<'EOF_PY'; then pass; else fail "merged runs.csv differs from the whole sweep's"; fi
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        lines = [l for l in f.read().splitlines() if not l.startswith("#")]
    table = list(csv.reader(lines))
    keep = [i for i, name in enumerate(table[0]) if not name.endswith("_s")]
    return [[r[i] for i in keep] for r in table]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
sys.exit(0 if a == b and len(a) == 13 else 1)
EOF_PY
cmp -s "$work/whole/cdf.csv" "$work/array/merged/cdf.csv" && pass || fail "merged cdf.csv differs"

# Merges that cannot be: a shard missing, twice, of another sweep, an unsharded folder.
a="$work/array"
expect_refusal merge_missing "shard 3/3 is missing" "$bin" sweep merge "$a/shard-1" "$a/shard-2" --out "$work/m"
expect_refusal merge_twice "shard 2/3 is given twice" "$bin" sweep merge "$a/shard-1" "$a/shard-2" "$a/shard-2" "$a/shard-3" --out "$work/m"
expect_refusal merge_unsharded "not a shard" "$bin" sweep merge "$work/whole" --out "$work/m"
"$bin" sweep --scene plane-poles --image 32x24 --texels 64x64,128x128 --algo standard,p \
  --lights 3 --seed 2 --threads 1 --quiet --shard 3/3 --out "$work/other3" >/dev/null 2>&1
expect_refusal merge_other "shards of different sweeps: algorithms is" "$bin" sweep merge "$a/shard-1" "$a/shard-2" "$work/other3" --out "$work/m"
[ ! -e "$work/m" ] && pass || fail "a refused merge wrote its folder"
expect_refusal merge_again "already holds a sweep" "$bin" sweep merge "$a/shard-1" "$a/shard-2" "$a/shard-3" --out "$a/merged"
expect_refusal resume_other_shard "holds shard 1/3, this run is shard 2/3" "$bin" "${sweep[@]}" --shard 2/3 --out "$a/shard-1"

# A runs.csv of a future format version: the resume and the report refuse it, naming the file,
# what it holds and what this logpsm reads.
cp -r "$work/whole" "$work/future"
sed -i '1s/version=1 /version=99 /' "$work/future/runs.csv"
expect_refusal resume_future "runs.csv: holds logpsm.runs version 99" "$bin" "${sweep[@]}" --out "$work/future"
expect_refusal report_future "reads logpsm.runs versions 1 to 1" "$bin" report --from "$work/future" --out "$work/future_report"
# The current files round-trip: the report reads the merged folder.
"$bin" report --from "$a/merged" --out "$work/report" >/dev/null 2>"$work/report.err" && [ -s "$work/report/index.html" ] && pass || fail "report of the merged sweep: $(cat "$work/report.err")"

# A merge refuses a shard whose sweep.json is of a newer format; `--config` a configuration of
# one; `logpsm explore` a runs.csv of one.
cp -r "$a/shard-3" "$work/future3"
python3 - "$work/future3/sweep.json" <<'EOF_PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["format"]["version"] = 99
json.dump(d, open(sys.argv[1], "w"))
EOF_PY
expect_refusal merge_future "sweep.json: holds logpsm.sweep version 99" "$bin" sweep merge "$a/shard-1" "$a/shard-2" "$work/future3" --out "$work/m"
[ ! -e "$work/m" ] && pass || fail "a merge refused for its format wrote its folder"
"$bin" config >"$work/config.json" 2>"$work/config.err" && pass || fail "logpsm config: $(cat "$work/config.err")"
sed 's/"version": 1,/"version": 99,/' "$work/config.json" >"$work/config_future.json"
expect_refusal config_future "holds logpsm.config version 99" "$bin" "${sweep[@]}" --config "$work/config_future.json" --out "$work/bad"
# The current configuration record is read back as it was written.
"$bin" "${sweep[@]}" --config "$work/config.json" --shard 1/3 --out "$work/with_config" >/dev/null 2>"$work/with_config.err" && pass || fail "--config of logpsm config's output: $(cat "$work/with_config.err")"
expect_refusal explore_future "runs.csv: holds logpsm.runs version 99" "$bin" explore --budget 'mismatch_fraction.mean<=1' --minimize atlas_bytes --from "$work/future" --out "$work/future_explore"

# Every JSON and CSV output names its format, its version and this logpsm: the sweep's folders
# (whole, a shard, merged), explore, hw --json, hw sweep, bench --json, config and analyze.
"$bin" explore --budget 'mismatch_fraction.mean<=1' --minimize atlas_bytes --from "$a/merged" --out "$work/explore" >/dev/null 2>&1
"$bin" hw --scene plane-poles --image 32x24 --texels 64x64 --algo standard --json >"$work/hw.json" 2>/dev/null
"$bin" hw sweep --scene plane-poles --image 32x24 --texels 64x64 --algo standard --param exp.entries=16,32 --csv "$work/hw_sweep.csv" >/dev/null 2>&1
"$bin" bench --workload fill-rate --leg 10 --mode linear --threads 1 --quick --kernel baseline --json >"$work/bench.json" 2>/dev/null
"$bin" analyze table4 --samples 5 --format csv --out "$work/table4.csv" >/dev/null 2>&1
"$bin" analyze curve --algo logp --steps 4 --out "$work/curve.csv" >/dev/null 2>&1
"$bin" analyze face --gamma 30 --face bottom --out "$work/face.csv" >/dev/null 2>&1
if python3 - "$want_version" "$work" <<'EOF_PY'; then pass; else fail "format records (above)"; fi
import json, os, re, sys
want_tool = "logpsm " + sys.argv[1]
work = sys.argv[2]
# file -> the format it must name; a folder: every .csv and .json under it, any logpsm format.
expected = {
    "whole": None, "array/shard-2": None, "array/merged": None, "explore": None,
    "hw.json": "logpsm.hw", "hw_sweep.csv": "logpsm.hw_sweep", "bench.json": "logpsm.bench",
    "config.json": "logpsm.config", "table4.csv": "logpsm.table4", "curve.csv": "logpsm.curve",
    "face.csv": "logpsm.face",
}
problems = []
def check(path, schema):
    if path.endswith(".csv"):
        first = open(path).readline().rstrip("\n")
        m = re.fullmatch(r"# schema=(\S+) version=(\d+) tool=(.*)", first)
        found = m and (m.group(1), int(m.group(2)), m.group(3))
    else:
        f = json.load(open(path)).get("format", {})
        found = (f.get("schema"), f.get("version"), f.get("tool"))
    if not found or not str(found[0]).startswith("logpsm.") or found[1] != 1 or \
            found[2] != want_tool or (schema and found[0] != schema):
        problems.append(f"{os.path.relpath(path, work)}: {found}")
checked = 0
for name, schema in expected.items():
    path = os.path.join(work, name)
    if os.path.isdir(path):
        files = [os.path.join(d, f) for d, _, fs in os.walk(path) for f in fs
                 if f.endswith((".csv", ".json")) and not f.startswith(".")]
        if not files:
            problems.append(f"{name}: no CSV or JSON file")
    elif os.path.isfile(path):
        files = [path]
    else:
        problems.append(f"{name}: not written")
        files = []
    for f in files:
        check(f, schema)
        checked += 1
for p in problems:
    print("  format record:", p)
sys.exit(1 if problems or checked < 20 else 0)
EOF_PY

echo "sweep shards: $passed passed, $failed failed"
[ $failed = 0 ]
