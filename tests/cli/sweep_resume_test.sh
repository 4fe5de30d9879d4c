#!/usr/bin/env bash
# An interrupted `logpsm sweep` resumes and ends with the same results as an uninterrupted run
# (docs/sweeps.md, "Resuming"; docs/robustness.md). A real sweep (town, 6 lights x 4 algorithms x
# 2 budgets = 48 runs, about 3 s) is killed once with each of SIGKILL, SIGTERM and SIGINT after
# some rows are in runs.csv (the row count is polled, so the kill lands mid-way however fast the
# machine is), then rerun with the same command into the same folder. Checked against the
# uninterrupted run: one row per key, none missing; every column but the timings equal; the last
# histogram of every run, cdf.csv and curve.csv equal; the printed totals and table equal; the
# same image files, byte for byte.
# Usage: sweep_resume_test.sh LOGPSM_BINARY
set -uo pipefail
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
pass() { passed=$((passed + 1)); }
fail() {
  failed=$((failed + 1))
  echo "FAILED: $1"
}
sweep=(sweep --scene town --algo standard,p,logp,fpcs+logp --texels 256x256,512x512 --lights 6
  --seed 1 --image 160x120 --threads 1)
total=48

rows() {  # complete data lines in a runs.csv (a partial last line has no newline; the format
  # line and the header are not rows)
  if [ -f "$1" ]; then echo $(($(wc -l <"$1") - 2)); else echo 0; fi
}

ref="$work/reference"
if "$bin" "${sweep[@]}" --out "$ref" >"$work/reference.stdout" 2>"$work/reference.stderr"; then
  pass
else
  fail "reference sweep"
  cat "$work/reference.stderr"
fi
[ "$(rows "$ref/runs.csv")" = $total ] && pass || fail "reference sweep has $(rows "$ref/runs.csv") rows, want $total"

# compare OUT_DIR STDOUT_FILE: the resumed folder against the reference.
compare() {
  python3 - "$ref" "$1" "$work/reference.stdout" "$2" <<'EOF'
import csv, filecmp, os, re, sys
ref, out, ref_stdout, out_stdout = sys.argv[1:5]
timing = {"eye_s", "truth_s", "plan_s", "transform_s", "raster_s", "lookup_s", "metrics_s",
          "raster_lookup_s"}
problems = []

def table(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if not (r and r[0].startswith("#"))]
    return rows[0], rows[1:]

header, ref_rows = table(os.path.join(ref, "runs.csv"))
out_header, out_rows = table(os.path.join(out, "runs.csv"))
if out_header != header:
    problems.append("runs.csv header differs")
def keyed(rows, name):
    d = {}
    for r in rows:
        if len(r) != len(header):
            problems.append(f"{name}: a row of {len(r)} fields: {','.join(r)[:80]}")
            continue
        k = tuple(r[:5])
        if k in d:
            problems.append(f"{name}: duplicate row {k}")
        d[k] = r
    return d
ref_by_key, out_by_key = keyed(ref_rows, "reference"), keyed(out_rows, "resumed")
missing = set(ref_by_key) - set(out_by_key)
extra = set(out_by_key) - set(ref_by_key)
if missing: problems.append(f"{len(missing)} rows missing, e.g. {sorted(missing)[0]}")
if extra: problems.append(f"{len(extra)} rows not in the reference, e.g. {sorted(extra)[0]}")
compared = 0
for k in set(ref_by_key) & set(out_by_key):
    for i, name in enumerate(header):
        if name in timing: continue
        compared += 1
        if ref_by_key[k][i] != out_by_key[k][i]:
            problems.append(f"{k} {name}: {out_by_key[k][i]} (reference {ref_by_key[k][i]})")
            break

# The histogram that counts for a run is its last line (a kill may leave an earlier copy).
def last_histograms(d):
    h, rows = table(os.path.join(d, "histograms.csv"))
    last = {}
    for r in rows: last[tuple(r[:6])] = r[6]
    return last
if last_histograms(ref) != last_histograms(out):
    problems.append("histograms differ")
for f in ("cdf.csv", "curve.csv"):
    if not filecmp.cmp(os.path.join(ref, f), os.path.join(out, f), shallow=False):
        problems.append(f"{f} differs")

# The same files; the images byte for byte, their report.json but for its timings.
def files(d):
    return sorted(os.path.relpath(os.path.join(r, n), d) for r, _, ns in os.walk(d) for n in ns)
if files(ref) != files(out):
    problems.append(f"files differ: {sorted(set(files(ref)) ^ set(files(out)))[:5]}")
for f in files(ref):
    if not f.startswith("images/") or not os.path.exists(os.path.join(out, f)): continue
    if f.endswith("report.json"):
        import json
        a, b = (json.load(open(os.path.join(d, f))) for d in (ref, out))
        def strip(j):
            if isinstance(j, dict): return {k: strip(v) for k, v in j.items() if k != "timings_s"}
            if isinstance(j, list): return [strip(v) for v in j]
            return j
        if strip(a) != strip(b): problems.append(f"{f}: differs beyond its timings")
    elif not filecmp.cmp(os.path.join(ref, f), os.path.join(out, f), shallow=False):
        problems.append(f"{f} differs")

# The printed totals: "N runs in all", failures in all, and the table of the distributions over
# the lights (it has no timing column: it is compared whole).
def summary(path):
    text = open(path).read().splitlines()
    first = re.search(r"(\d+) runs in all", text[0])
    failed = re.search(r"(\d+) of them failed", text[0])
    body = [l.split() for l in text[1:]
            if l and not l.startswith(("wrote", "time per stage", "note:"))]
    header = [i for i, r in enumerate(body) if r[:3] == ["scene", "view", "algorithm"]]
    if len(header) != 1 or len(body) - header[0] - 1 != 8:
        problems.append("unexpected table layout: want a header and 8 rows")
    return (first and first.group(1), failed and failed.group(1), body)
ref_summary = summary(ref_stdout)
if None in ref_summary[:2] or len(ref_summary[2]) < 2:
    problems.append("the reference summary lacks its totals")
if ref_summary != summary(out_stdout):
    problems.append("printed summary differs:\n" + open(out_stdout).read())
for p in problems[:10]: print("  " + p)
print(f"  {len(out_by_key)} rows, {compared} values compared")
sys.exit(1 if problems else 0)
EOF
}

# interrupt SIGNAL MIN_ROWS: start the sweep, wait until runs.csv holds MIN_ROWS rows, send
# SIGNAL, check it died of it mid-way, rerun to completion and compare.
interrupt() {
  local sig="$1" min="$2" out="$work/killed-$1"
  # Job control on: a background job of a non-interactive shell ignores SIGINT otherwise.
  set -m
  "$bin" "${sweep[@]}" --out "$out" >/dev/null 2>"$work/killed-$sig.stderr" &
  local pid=$!
  set +m
  while kill -0 "$pid" 2>/dev/null && [ "$(rows "$out/runs.csv")" -lt "$min" ]; do sleep 0.005; done
  if [ "$sig" = TERM ]; then
    # A second sweep into the folder while the first writes it is refused (it would append
    # the rows neither has finished twice).
    "$bin" "${sweep[@]}" --out "$out" >/dev/null 2>"$work/second.stderr"
    local second=$?
    if [ $second = 2 ] && grep -q "another logpsm sweep is writing" "$work/second.stderr"; then
      pass
    else
      fail "a second sweep into a folder being written: status $second, $(cat "$work/second.stderr")"
    fi
  fi
  kill -s "$sig" "$pid" 2>/dev/null
  { wait "$pid"; } 2>/dev/null  # the shell's "Killed" notice is expected
  local status=$? before
  before="$(rows "$out/runs.csv")"
  if [ "$status" -gt 128 ] && [ "$before" -lt $total ]; then
    pass
  else
    fail "SIG$sig: the sweep was not interrupted mid-way (status $status, $before rows)"
  fi
  if "$bin" "${sweep[@]}" --out "$out" >"$work/resumed-$sig.stdout" 2>"$work/resumed-$sig.stderr"; then
    pass
  else
    fail "SIG$sig: resumed sweep"
    cat "$work/resumed-$sig.stderr"
  fi
  echo "SIG$sig: killed with $before of $total rows in runs.csv, $(rows "$out/runs.csv") after resuming"
  head -1 "$work/resumed-$sig.stdout"
  if compare "$out" "$work/resumed-$sig.stdout"; then pass; else fail "SIG$sig: resumed sweep differs from the uninterrupted one"; fi
  if find "$out" -name '.*.tmp-*' | grep -q .; then fail "SIG$sig: temporary files left"; else pass; fi
}
# Within light 0 (whose largest budget also writes the images), between lights, and late.
interrupt KILL 3
interrupt TERM 20
interrupt INT 37
echo "sweep resume: $passed passed, $failed failed"
[ "$failed" = 0 ]
