#!/usr/bin/env bash
# Submits an eq-dataset run as a Slurm job array, one task per shard, and its merge step
# (eq-dataset(1), "Slurm job arrays"):
#
#   submit.sh [-w WORKERS] STATUS_DIR NUM_SHARDS FORMAT -O DIR [OPTIONS] FILE...
#
# e.g. submit.sh -w 2 status 8 rlds -O canon -i steps/observation/image rlds/*.tfrecord-*
#
# The array runs canon.sbatch for every shard 0..NUM_SHARDS-1 that has not finished yet (no
# STATUS_DIR/task-<ID> starting with 0), at most WORKERS at once (sbatch --array=...%WORKERS;
# default: as many as Slurm gives), each task `eq-dataset FORMAT ... --num-shards NUM_SHARDS
# --resume --shard-index slurm`. The merge step, check.sbatch, runs `eq-dataset FORMAT ...
# --check` over the whole set once every task has succeeded (--dependency=afterok); when one
# fails, Slurm drops it (--kill-on-invalid-dep=yes). So the same command run again after a
# failure (a cancelled or killed task, a lost node) submits only the failed and unfinished
# shards, and a new merge step: datatrove's "skip completed ranks". Options of sbatch itself
# (partition, time limit, account) come from its SBATCH_* variables.
#
# Prints the array's job ID and the merge step's on stdout ("ARRAY CHECK"; ARRAY is "-" when
# every shard had finished), what it submits on stderr. Exits 2 on bad usage or when sbatch
# fails (its message on stderr).
set -u
here=$(cd "$(dirname "$0")" && pwd)
me=${0##*/}
die() { echo "$me: $*" >&2; exit 2; }
workers=
if [ "${1:-}" = -w ]; then
  workers=${2:-}
  shift 2 || die "-w needs a number of workers"
  case $workers in '' | *[!0-9]* | 0) die "-w '$workers' is not a number of workers" ;; esac
fi
[ $# -ge 4 ] || die "usage: $me [-w WORKERS] STATUS_DIR NUM_SHARDS FORMAT -O DIR [OPTIONS] FILE..."
status_dir=$1
shards=$2
shift 2
case $shards in '' | *[!0-9]* | 0) die "NUM_SHARDS '$shards' is not a number of shards" ;; esac
mkdir -p "$status_dir" || die "cannot make $status_dir"
status_dir=$(cd "$status_dir" && pwd)

# The shards without a successful task, as an array spec of ranges: "0-7", "3,5", "0-2,6".
pending=()
for ((i = 0; i < shards; ++i)); do
  read -r status _ 2>/dev/null <"$status_dir/task-$i" && [ "$status" = 0 ] && continue
  pending+=("$i")
done
spec=
for ((k = 0; k < ${#pending[@]}; ++k)); do
  first=${pending[$k]}
  while ((k + 1 < ${#pending[@]} && pending[k + 1] == pending[k] + 1)); do
    k=$((k + 1))
  done
  last=${pending[$k]}
  range=$first
  [ "$last" != "$first" ] && range=$first-$last
  spec=${spec:+$spec,}$range
done

rm -f "$status_dir/check" "$status_dir/check.out"
array=-
dependency=()
if [ -n "$spec" ]; then
  for i in "${pending[@]}"; do
    rm -f "$status_dir/task-$i"
  done
  array=$(sbatch --parsable --array="$spec${workers:+%$workers}" \
    --output="$status_dir/slurm-%A_%a.out" \
    "$here/canon.sbatch" "$status_dir" "$@" --num-shards "$shards") ||
    die "sbatch refused the array"
  array=${array%%;*}
  echo "$me: job $array: shards $spec of $shards${workers:+, $workers at once}" >&2
  dependency=(--dependency="afterok:$array" --kill-on-invalid-dep=yes)
else
  echo "$me: all $shards shards are finished" >&2
fi
check=$(sbatch --parsable "${dependency[@]}" --output="$status_dir/slurm-%j.out" \
  "$here/check.sbatch" "$status_dir" "$@") || die "sbatch refused the merge step"
check=${check%%;*}
echo "$me: job $check: eq-dataset --check over the set${dependency:+, after job $array}" >&2
echo "$array $check"
