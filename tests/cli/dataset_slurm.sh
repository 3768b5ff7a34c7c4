#!/usr/bin/env bash
# eq-dataset as Slurm job arrays (eq-dataset(1), "Slurm job arrays"), on a real one-node
# cluster started here (examples/slurm/cluster.sh: munged, slurmctld and slurmd as root, a
# generated slurm.conf and munge key in a temporary folder, 2 CPUs, free ports on 127.0.0.1),
# through examples/slurm/submit.sh, canon.sbatch and check.sbatch as a user runs them:
#   - an RLDS set of 8 shards and an HDF5 set of 3 files, each one array (sbatch --array, %2),
#     waited for with squeue: the outputs equal a single-process run byte for byte, at most 2
#     tasks ran at once, and the merge step (--dependency=afterok) ran eq-dataset --check over
#     each set and found every file the same;
#   - the RLDS array again with shard 3 held mid-shard (its file is a FIFO that has delivered
#     one record) and that task cancelled (scancel JOB_3): nothing under its shard's name, its
#     status file missing while the 7 others say 0, and the merge step dropped by Slurm; the
#     same submit.sh line again submits shard 3 alone, rewrites no other file, and ends with
#     the single run's bytes and a merge step that passes.
# The cluster is stopped and its folder removed whatever happens. Exits 77 (with the reason)
# only when Slurm cannot run here: not root, slurm-wlm or munge not installed, or a daemon
# does not start; or when eq-dataset lacks a format or the fixtures' Python packages are
# missing. Costs about 25 s, most of it Slurm's scheduler (a task starts about 1 s after a slot
# frees; the first about 3 s after the cluster starts).
set -u
here=$(cd "$(dirname "$0")" && pwd)
slurm=$EQ_SOURCE_DIR/examples/slurm
py=/usr/bin/python3
tmp=$(mktemp -d)
feeder=
cleanup() {
  [ -n "$feeder" ] && kill "$feeder" 2>/dev/null
  bash "$slurm/cluster.sh" stop "$tmp/cluster" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 143' TERM INT HUP
fail=0
skip() { echo "$1" >&2; exit 77; }
check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

for format in rlds hdf5; do
  "$EQ_BIN/eq-dataset" --list-formats 2>/dev/null | grep -qx "$format" ||
    skip "eq-dataset was built without $format (libprotobuf-dev, protobuf-compiler, libhdf5-dev)"
done
command -v protoc >/dev/null || skip "protoc is not installed"
"$py" -c 'import google.protobuf, numpy, PIL, h5py' 2>/dev/null ||
  skip "python3-protobuf, python3-numpy, python3-pil or python3-h5py is not installed"
[ "$(id -u)" -eq 0 ] || skip "the one-node Slurm cluster runs as root, and this is not root"
for c in sbatch squeue scancel sinfo; do
  command -v "$c" >/dev/null || skip "$c is not installed (slurm-wlm)"
done
for c in munged slurmctld slurmd; do
  command -v "$c" >/dev/null || [ -x "/usr/sbin/$c" ] || skip "$c is not installed (slurm-wlm, munge)"
done
start=$(bash "$slurm/cluster.sh" start "$tmp/cluster" 2 2>"$tmp/cluster.err") ||
  skip "Slurm does not start here: $(cat "$tmp/cluster.err")"
eval "$start"  # SLURM_CONF
# The tasks find eq-dataset on PATH (sbatch exports the environment, sanitizer settings too).
export PATH="$EQ_BIN:$PATH"

cd "$tmp" || exit 1
mkdir py
protoc --python_out=py -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$here/rlds_fixture.py" set py rlds 8 || exit 1
"$py" "$here/hdf5_fixture.py" set h5 3 || exit 1
mkdir stage
for f in rlds/*; do ln -s "$tmp/$f" stage/; done
rlds=(rlds -i steps/observation/image -i steps/observation/wrist_image
      -s "$EQ_SOURCE_DIR/examples/libero_step.schema.json")
hdf5=(hdf5 -i obs/agentview_rgb -i obs/eye_in_hand_rgb
      -s "$EQ_SOURCE_DIR/examples/libero_hdf5_step.schema.json")
mkdir one one-h5
eq-dataset "${rlds[@]}" -j 2 -O one rlds/libero-train.tfrecord-* || { echo "FAIL single rlds run"; exit 1; }
eq-dataset "${hdf5[@]}" -j 2 -O one-h5 h5/*.hdf5 || { echo "FAIL single hdf5 run"; exit 1; }

# Waits until none of the jobs is in the queue (30 s at most).
wait_jobs() {  # JOB...
  local ids _
  ids=$(IFS=,; echo "$*")
  for _ in $(seq 300); do
    [ -z "$(squeue -h -j "$ids" 2>/dev/null)" ] && return 0
    sleep 0.1
  done
  echo "FAIL jobs $ids still queued after 30 s: $(squeue -h -j "$ids" | tr '\n' ';')"
  fail=1
  return 1
}
# The largest number of tasks whose [start, end] intervals overlap (status files).
most_at_once() {  # STATUS_DIR
  cat "$1"/task-* | awk '{print $2, 1; print $3, -1}' | sort -g -k1,1 -k2,2 |
    awk '{n += $2; if (n > m) m = n} END {print m}'
}
same_as() {  # REFERENCE DIR LABEL
  diff -r -x '.*.tmp.*' "$1" "$2" >"$tmp/diff" ||
    { echo "FAIL $3: differs from the single run: $(head -n 3 "$tmp/diff")"; fail=1; }
}
passed_check() {  # STATUS_DIR FILES LABEL
  check "$3: merge step status" 0 "$(cat "$1/check" 2>/dev/null)"
  check "$3: merge step lines" "$2" "$(grep -c 'the same as canonicalizing' "$1/check.out" 2>/dev/null)"
}

# The two sets as arrays of at most 2 tasks at once, and their merge steps.
mkdir many many-h5 killed
read -r rlds_job rlds_check < <(bash "$slurm/submit.sh" -w 2 st-rlds 8 "${rlds[@]}" -O many \
  rlds/libero-train.tfrecord-* 2>submit-rlds.err) || { echo "FAIL submit.sh: $(cat submit-rlds.err)"; exit 1; }
read -r h5_job h5_check < <(bash "$slurm/submit.sh" -w 2 st-h5 3 "${hdf5[@]}" -O many-h5 \
  h5/*.hdf5 2>submit-h5.err) || { echo "FAIL submit.sh: $(cat submit-h5.err)"; exit 1; }
wait_jobs "$rlds_job" "$rlds_check" "$h5_job" "$h5_check"
same_as one many "rlds array"
same_as one-h5 many-h5 "hdf5 array"
check "rlds tasks succeeded" "0 0 0 0 0 0 0 0" "$(cat st-rlds/task-{0..7} 2>/dev/null | cut -d' ' -f1 | tr '\n' ' ' | sed 's/ $//')"
check "hdf5 tasks succeeded" "0 0 0" "$(cat st-h5/task-{0..2} 2>/dev/null | cut -d' ' -f1 | tr '\n' ' ' | sed 's/ $//')"
[ "$(most_at_once st-rlds)" -le 2 ] || { echo "FAIL more than 2 rlds tasks at once (%2)"; fail=1; }
passed_check st-rlds 8 "rlds"
passed_check st-h5 3 "hdf5"

# Shard 3 held mid-shard and its task cancelled.
held=libero-train.tfrecord-00003-of-00008
length=$(od -An -t u8 -N 8 "rlds/$held")
mkfifo fifo
ln -sfn "$tmp/fifo" "stage/$held"
(exec 3<>fifo; head -c "$((16 + length))" "rlds/$held" >&3; exec sleep 60) &
feeder=$!
read -r job merge < <(bash "$slurm/submit.sh" -w 2 st-killed 8 "${rlds[@]}" -O killed \
  stage/libero-train.tfrecord-* 2>submit-killed.err) || { echo "FAIL submit.sh: $(cat submit-killed.err)"; exit 1; }
for _ in $(seq 300); do  # until the task has begun its output
  ls -A killed | grep -q -F ".$held.tmp." && break
  sleep 0.1
done
sleep 0.3  # the first record is worked; the task waits for the second
scancel "${job}_3"
wait_jobs "$job"
kill "$feeder" 2>/dev/null
wait "$feeder" 2>/dev/null
feeder=
check "cancelled task: outputs under its name" "" "$(ls killed | grep -F "$held")"
check "cancelled task: status files" "task-0 task-1 task-2 task-4 task-5 task-6 task-7" \
  "$(cd st-killed && ls task-* | tr '\n' ' ' | sed 's/ $//')"
wait_jobs "$merge"  # Slurm drops it (the dependency can never be met)
check "merge step after a failed task: not run" "" "$(ls st-killed | grep '^check')"
before=$(cd killed && stat -c '%n %i' libero-* | sort)

# The same line again: shard 3 alone, then the merge step.
ln -sfn "$tmp/rlds/$held" "stage/$held"
read -r job merge < <(bash "$slurm/submit.sh" -w 2 st-killed 8 "${rlds[@]}" -O killed \
  stage/libero-train.tfrecord-* 2>submit-again.err) || { echo "FAIL submit.sh: $(cat submit-again.err)"; exit 1; }
check "resubmitted shards" "submit.sh: job $job: shards 3 of 8, 2 at once" "$(head -n 1 submit-again.err)"
wait_jobs "$job" "$merge"
after=$(cd killed && stat -c '%n %i' libero-* | grep -v -F "$held" | sort)
check "resubmission rewrote only shard 3" "$before" "$after"
same_as one killed "resubmitted rlds array"
passed_check st-killed 8 "resubmitted rlds"

[ "$fail" -eq 0 ] && echo "dataset_slurm: all checks passed"
exit "$fail"
