#!/bin/bash
# One task of an eq-dataset job array (eq-dataset(1), "Slurm job arrays"), submitted by
# submit.sh:
#   sbatch --array=0-7%2 canon.sbatch STATUS_DIR rlds -O DIR ... FILES... --num-shards 8
# runs `eq-dataset rlds -O DIR ... FILES... --num-shards 8 --resume --shard-index slurm`, the
# shard whose index is this task's ID, and then writes its exit status to
# STATUS_DIR/task-<ID>: one line "STATUS START END" (START and END in seconds since the
# epoch), renamed into place. A task that is cancelled or killed writes no 0 there, which is
# how submit.sh knows what to submit again (Slurm keeps no record of finished tasks without an
# accounting store). eq-dataset is taken from PATH, as sbatch exported it.
#SBATCH --job-name=eq-dataset
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
set -u
status_dir=$1
shift
start=$(date +%s.%N)
eq-dataset "$@" --resume --shard-index slurm
status=$?
end=$(date +%s.%N)
task="$status_dir/task-$SLURM_ARRAY_TASK_ID"
echo "$status $start $end" >"$task.tmp.$$" && mv -f "$task.tmp.$$" "$task"
exit "$status"
