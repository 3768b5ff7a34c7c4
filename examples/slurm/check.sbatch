#!/bin/bash
# The merge step of an eq-dataset job array (eq-dataset(1), "Slurm job arrays"), submitted by
# submit.sh with --dependency=afterok on the array, so that it runs once every task of it has
# succeeded:
#   sbatch --dependency=afterok:JOB check.sbatch STATUS_DIR rlds -O DIR ... FILES...
# runs `eq-dataset rlds -O DIR ... FILES... --check` over the whole set (every file
# canonicalized again and compared with what the tasks wrote: one line per file), its report
# in STATUS_DIR/check.out and its exit status in STATUS_DIR/check (0: every file is what
# canonicalizing it gives; 1: one differs; 2: one could not be checked, e.g. it is missing).
#SBATCH --job-name=eq-dataset-check
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
set -u
status_dir=$1
shift
eq-dataset "$@" --check >"$status_dir/check.out.tmp.$$"
status=$?
mv -f "$status_dir/check.out.tmp.$$" "$status_dir/check.out"
echo "$status" >"$status_dir/check.tmp.$$" && mv -f "$status_dir/check.tmp.$$" "$status_dir/check"
exit "$status"
