#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time on its seed corpus.
# Usage: fuzz/run.sh BUILD_DIR TARGET SECONDS [ARTIFACT_DIR [LIBFUZZER_FLAGS...]]
#   TARGET: gltf_loader_fuzz or view_spec_fuzz (built by the `fuzz` preset).
# Dictionary: fuzz/<kind>.dict. Seeds (read only): fuzz/corpus/<kind>/, tests/fuzz_regressions/<kind>/, and for the glTF loader
# the glTF files of Debian's assimp-testmodels (/usr/share/assimp/models/glTF2), for the view
# specs data/views/. New corpus entries go to a temporary folder that is removed afterwards.
# A crash, sanitizer error, leak, timeout (> 10 s on one input) or memory blow-up (> 2 GB) ends
# the run with a non-zero status and leaves the input in ARTIFACT_DIR (default: a temporary
# folder), whose path is printed as "crashing input: PATH".
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$1" target="$2" seconds="$3"
artifacts="${4:-$(mktemp -d)}"
shift 4 2>/dev/null || shift $#
case "$target" in
  gltf_loader_fuzz) kind=gltf seeds=(/usr/share/assimp/models/glTF2) ;;
  view_spec_fuzz) kind=view_spec seeds=("$root/data/views") ;;
  *) echo "run.sh: unknown target '$target'" >&2; exit 2 ;;
esac
for d in "$root/fuzz/corpus/$kind" "$root/tests/fuzz_regressions/$kind"; do
  [ -d "$d" ] && seeds+=("$d")
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
dict="$root/fuzz/${kind}.dict"
"$build/fuzz/$target" -max_total_time="$seconds" -max_len=262144 -timeout=10 -dict="$dict" \
  -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/$target-" "$@" \
  "$work" "${seeds[@]}" >"$work.log" 2>&1
status=$?
grep -E "^#[0-9]+ *DONE|^stat::number_of_executed_units|^Done [0-9]+ runs" "$work.log" || true
if [ $status != 0 ]; then
  tail -60 "$work.log"
  for f in "$artifacts/$target"-*; do
    [ -e "$f" ] && echo "crashing input: $f"
  done
  echo "$target: FAILED (status $status)"
else
  echo "$target: no crash in $seconds s"
fi
rm -f "$work.log"
exit $status
