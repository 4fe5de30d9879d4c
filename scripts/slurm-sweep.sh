#!/usr/bin/env bash
# A `logpsm sweep` as a Slurm job array: one array task per shard (`logpsm sweep ... --shard K/N`),
# then one job, started once every task has succeeded, that merges the shards into the folder
# one unsharded sweep writes (`logpsm sweep merge`). docs/sweeps.md, "Shards".
#
#   scripts/slurm-sweep.sh --shards N --out DIR [--logpsm PATH] [--sbatch "OPTIONS"]
#                          [--dry-run | --local] -- SWEEP FLAGS...
#
# SWEEP FLAGS are those of `logpsm sweep` without --out and --shard (this script sets them).
# Shard K writes DIR/shard-K (a failed task is resumed by submitting again: its finished runs are
# skipped), the merge DIR/merged; Slurm's output goes to DIR/logs. --sbatch passes options to
# both sbatch calls (e.g. "--partition=cpu --time=04:00:00 --cpus-per-task=8").
#   --dry-run  print the two sbatch commands, submit nothing
#   --local    no Slurm: run the N shards one after the other on this machine, then the merge
set -euo pipefail

usage() {
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

shards="" out="" logpsm="logpsm" sbatch_options="" mode=submit
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --logpsm) logpsm="${2:-}"; shift 2 ;;
    --sbatch) sbatch_options="${2:-}"; shift 2 ;;
    --dry-run) mode=dry-run; shift ;;
    --local) mode=local; shift ;;
    --) shift; break ;;
    *) echo "slurm-sweep.sh: unknown option '$1'" >&2; usage ;;
  esac
done
sweep=("$@")
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm-sweep.sh: --shards N needs a whole number N >= 1, got '$shards'" >&2
  exit 2
fi
if [ -z "$out" ]; then
  echo "slurm-sweep.sh: --out DIR is required" >&2
  exit 2
fi
for flag in "${sweep[@]}"; do
  case "$flag" in
    --out | --out=* | --shard | --shard=*)
      echo "slurm-sweep.sh: $flag is set by the script (use its --out DIR)" >&2
      exit 2
      ;;
  esac
done

merge_inputs=()
for ((k = 1; k <= shards; k++)); do merge_inputs+=("$out/shard-$k"); done

if [ "$mode" = local ]; then
  for ((k = 1; k <= shards; k++)); do
    "$logpsm" sweep "${sweep[@]}" --shard "$k/$shards" --out "$out/shard-$k"
  done
  exec "$logpsm" sweep merge "${merge_inputs[@]}" --out "$out/merged"
fi

# The commands the jobs run, quoted for the shell sbatch --wrap starts. The array task's shard
# is ${SLURM_ARRAY_TASK_ID}, expanded by that shell, not here.
printf -v flags '%q ' "${sweep[@]}"
printf -v exe '%q' "$logpsm"
printf -v dir '%q' "$out"
task="$exe sweep ${flags}--shard \${SLURM_ARRAY_TASK_ID}/$shards --out $dir/shard-\${SLURM_ARRAY_TASK_ID}"
printf -v inputs '%q ' "${merge_inputs[@]}"
merge="$exe sweep merge ${inputs}--out $dir/merged"
read -r -a extra <<<"$sbatch_options"

array=(sbatch --parsable --array="1-$shards" --job-name=logpsm-sweep
  --output="$out/logs/shard-%a.out" "${extra[@]}" --wrap "$task")
# show ARGS...: one command line, each argument single-quoted when the shell would need it.
show() {
  local sep=""
  for a in "$@"; do
    if [[ "$a" =~ ^[A-Za-z0-9_./:=%,+@-]+$ ]]; then
      printf '%s%s' "$sep" "$a"
    else
      printf "%s'%s'" "$sep" "${a//\'/\'\\\'\'}"
    fi
    sep=" "
  done
  echo
}
if [ "$mode" = dry-run ]; then
  show "${array[@]}"
  show sbatch --parsable --dependency=afterok:JOBID --job-name=logpsm-merge \
    --output="$out/logs/merge.out" "${extra[@]}" --wrap "$merge"
  exit 0
fi

mkdir -p "$out/logs"
job="$("${array[@]}")"
job="${job%%;*}" # --parsable prints "jobid[;cluster]"
merge_job=(sbatch --parsable --dependency="afterok:$job" --job-name=logpsm-merge
  --output="$out/logs/merge.out" "${extra[@]}" --wrap "$merge")
merged="$("${merge_job[@]}")"
echo "submitted: shards as array job $job (1-$shards), the merge as job ${merged%%;*} -> $out/merged"
