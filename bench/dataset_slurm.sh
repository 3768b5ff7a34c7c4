#!/usr/bin/env bash
# eq-dataset through a Slurm job array against one process, on this machine (as root; needs
# slurm-wlm and munge): a one-node cluster of 2 CPUs (examples/slurm/cluster.sh), the RLDS set
# of bench/dataset.sh as 8 shards, canonicalized (LIBERO step schema, both cameras) by
#   - one process, eq-dataset rlds -j 2 over the 8 shards, and
#   - examples/slurm/submit.sh -w 2: an array of 8 tasks, at most 2 at once, each eq-dataset
#     -j 1 on its shard (canon.sbatch), and no merge step (its --check would redo the work),
# alternating, EQ_BENCH_RUNS times each (default 3). Prints the medians: the whole set's wall
# time each way, and the array's overhead: from submission to the first task's start, the gap
# between a task's end and the start of the next one on its CPU, and in all (the array's wall
# time less the time its tasks ran, per CPU). Usage: bench/dataset_slurm.sh [BUILD_DIR]
# EQ_BENCH_DEMOS (default 50) scales the set.
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
py=/usr/bin/python3
runs=${EQ_BENCH_RUNS:-3}
demos=${EQ_BENCH_DEMOS:-50}
[ -x "$build/eq-dataset" ] || { echo "bench/dataset_slurm.sh: $build/eq-dataset is missing" >&2; exit 2; }
work=$(mktemp -d -p "${EQ_BENCH_WORK:-${TMPDIR:-/tmp}}")
trap 'bash "$src/examples/slurm/cluster.sh" stop "$work/cluster" 2>/dev/null; rm -rf "$work"' EXIT
start=$(bash "$src/examples/slurm/cluster.sh" start "$work/cluster" 2) ||
  { echo "bench/dataset_slurm.sh: Slurm does not start here" >&2; exit 2; }
eval "$start"
export PATH="$build:$PATH"
mkdir "$work/py"
protoc --python_out="$work/py" -I "$src/lib/eq/dataset/proto" \
  "$src"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto
echo "bench/dataset_slurm.sh: making $demos demos x 150 steps as 8 shards in $work ..." >&2
"$py" "$here/dataset_reference.py" make "$work/py" "$work/in" "$demos" 150 128 8
rm -f "$work/in/libero.hdf5"
shards=("$work"/in/rlds/libero_bench-train.tfrecord-*)
args=(rlds -i steps/observation/image -i steps/observation/wrist_image -s "$src/examples/libero_step.schema.json")
now() { date +%s.%N; }
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

: >"$work/one.t"
: >"$work/array.t"
for r in $(seq "$runs"); do
  rm -rf "$work/out" && mkdir "$work/out"
  t0=$(now)
  eq-dataset "${args[@]}" -j 2 -O "$work/out" "${shards[@]}"
  echo "$(now) $t0" | awk '{print $1 - $2}' >>"$work/one.t"

  rm -rf "$work/out" "$work/status" && mkdir "$work/out"
  t0=$(now)
  # The array alone: submit.sh's merge step is held back (a dependency that is never met) and
  # cancelled, so that the timing is the canonicalization's.
  read -r job check < <(bash "$src/examples/slurm/submit.sh" -w 2 "$work/status" 8 "${args[@]}" \
    -O "$work/out" "${shards[@]}" 2>/dev/null)
  scancel "$check"
  while [ -n "$(squeue -h -j "$job")" ]; do sleep 0.05; done
  t1=$(now)
  # Per task: start and end; the overheads.
  cat "$work/status"/task-* | awk -v t0="$t0" -v t1="$t1" '
    { start[NR] = $2; end[NR] = $3; busy += $3 - $2; if (NR == 1 || $2 < first) first = $2 }
    END {
      n = NR
      # The gap before each task after the first two: its start less the latest end before it.
      gaps = 0; k = 0
      for (i = 1; i <= n; ++i) {
        best = 0
        for (j = 1; j <= n; ++j) if (end[j] <= start[i] && end[j] > best) best = end[j]
        if (best > 0) { gaps += start[i] - best; ++k }
      }
      printf "%.3f %.3f %.3f %.3f\n", t1 - t0, first - t0, k ? gaps / k : 0, (t1 - t0) - busy / 2
    }' >>"$work/array.t"
  grep -v '^0 ' "$work/status"/task-* && { echo "a task failed" >&2; exit 1; }
done
one=$(median <"$work/one.t")
array=$(cut -d' ' -f1 "$work/array.t" | median)
first=$(cut -d' ' -f2 "$work/array.t" | median)
gap=$(cut -d' ' -f3 "$work/array.t" | median)
overall=$(cut -d' ' -f4 "$work/array.t" | median)
steps=$((demos * 150))
printf 'The set: %d steps in 8 RLDS shards; medians of %d alternating runs (%s)\n' "$steps" "$runs" "$(uptime | sed 's/.*load/load/')"
printf '  one process, eq-dataset -j 2:        %7.2f s  (%.0f steps/s)\n' "$one" "$(awk -v s="$steps" -v t="$one" 'BEGIN {print s / t}')"
printf '  Slurm array, 8 tasks, %%2, -j 1 each: %7.2f s  (%.0f steps/s, %.2fx the one process)\n' "$array" \
  "$(awk -v s="$steps" -v t="$array" 'BEGIN {print s / t}')" "$(awk -v a="$array" -v o="$one" 'BEGIN {print a / o}')"
printf '  submission to the first task start:  %7.2f s\n' "$first"
printf '  a task end to the next task start:   %7.2f s (mean gap on a CPU)\n' "$gap"
printf '  overhead in all (wall less busy/2):  %7.2f s\n' "$overall"
