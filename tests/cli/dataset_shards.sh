#!/usr/bin/env bash
# eq-dataset --shard-index I --num-shards N (eq-dataset(1), "Shards"), on one machine: every
# split of an RLDS set of 8 shards and of an HDF5 set of 3 files writes the bytes of a single
# run; a part is the files at I, I+N, ... in file-name order whatever the order and paths of
# the arguments; --shard-index slurm reads a job array's task from the environment (offset
# arrays included); bad shard options and a missing Slurm variable are one line, exit 2, with
# nothing written; two runs on one shard at once leave the first finished output whole (the
# second keeps it with --resume, refuses without); a task killed mid-shard leaves nothing under
# its shard's name, and --resume redoes that shard only (the others' files are not rewritten).
# tests/cli/dataset_slurm.sh does the same through a real Slurm cluster.
set -u
here=$(cd "$(dirname "$0")" && pwd)
tool="$EQ_BIN/eq-dataset"
py=/usr/bin/python3
tmp=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
skip() { echo "$1" >&2; exit 77; }
for format in rlds hdf5; do
  "$tool" --list-formats 2>/dev/null | grep -qx "$format" ||
    skip "eq-dataset was built without $format (libprotobuf-dev, protobuf-compiler, libhdf5-dev)"
done
command -v protoc >/dev/null || skip "protoc is not installed"
"$py" -c 'import google.protobuf, numpy, PIL, h5py' 2>/dev/null ||
  skip "python3-protobuf, python3-numpy, python3-pil or python3-h5py is not installed"

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}
rlds=(rlds -i steps/observation/image -i steps/observation/wrist_image
      -s "$EQ_SOURCE_DIR/examples/libero_step.schema.json")
hdf5=(hdf5 -i obs/agentview_rgb -i obs/eye_in_hand_rgb
      -s "$EQ_SOURCE_DIR/examples/libero_hdf5_step.schema.json")
mkdir "$tmp/py"
protoc --python_out="$tmp/py" -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$here/rlds_fixture.py" set "$tmp/py" "$tmp/rlds" 8 || exit 1
"$py" "$here/hdf5_fixture.py" set "$tmp/h5" 3 || exit 1
shards=("$tmp"/rlds/libero-train.tfrecord-*)
files=("$tmp"/h5/task_*.hdf5)
names() { (cd "$1" && ls | grep -v -e '\.eq\.jsonl$' -e '\.json$' | tr '\n' ' '); }

mkdir "$tmp/one" "$tmp/one-h5"
"$tool" "${rlds[@]}" -O "$tmp/one" "${shards[@]}" || { echo "FAIL the single rlds run"; exit 1; }
"$tool" "${hdf5[@]}" -O "$tmp/one-h5" "${files[@]}" || { echo "FAIL the single hdf5 run"; exit 1; }

# Every split writes the single run's bytes: data, records and metadata (N above the number
# of files leaves parts empty, which succeed and say so).
for n in 3 11; do
  mkdir "$tmp/split$n"
  for ((i = 0; i < n; ++i)); do
    "$tool" "${rlds[@]}" --shard-index "$i" --num-shards "$n" -O "$tmp/split$n" "${shards[@]}" \
      2>>"$tmp/split$n.err" || { echo "FAIL rlds shard $i of $n"; fail=1; }
  done
  diff -r "$tmp/one" "$tmp/split$n" >/dev/null || { echo "FAIL rlds split in $n differs"; fail=1; }
done
check "empty parts said" 3 "$(grep -c 'holds none of the 8 files: nothing to do' "$tmp/split11.err")"
mkdir "$tmp/split-h5"
for i in 0 1; do
  "$tool" "${hdf5[@]}" -j 2 --shard-index "$i" --num-shards 2 -O "$tmp/split-h5" "${files[@]}" ||
    { echo "FAIL hdf5 shard $i of 2"; fail=1; }
done
diff -r "$tmp/one-h5" "$tmp/split-h5" >/dev/null || { echo "FAIL hdf5 split in 2 differs"; fail=1; }

# A part is chosen in file-name order, whatever the order and the paths of the arguments.
mkdir "$tmp/stage" "$tmp/part"
for s in "${shards[@]}"; do ln -s "$s" "$tmp/stage/"; done
reversed=()
for ((k = ${#shards[@]} - 1; k >= 0; --k)); do
  [ $((k % 2)) = 0 ] && reversed+=("$tmp/stage/${shards[$k]##*/}") || reversed+=("${shards[$k]}")
done
"$tool" "${rlds[@]}" --shard-index 1 --num-shards 3 -O "$tmp/part" "${reversed[@]}" || fail=1
check "part 1 of 3" "libero-train.tfrecord-00001-of-00008 libero-train.tfrecord-00004-of-00008 libero-train.tfrecord-00007-of-00008 " \
  "$(names "$tmp/part")"

# --shard-index slurm: an offset array (--array=1-8): task 2 is shard 1 of 8; with
# --num-shards the task ID is the shard (--array=3,5 redoes shards 3 and 5).
slurm_task() {  # OUT ID COUNT MIN MAX [OPTIONS...]
  local out=$1 id=$2 count=$3 min=$4 max=$5
  shift 5
  mkdir -p "$out"
  env SLURM_ARRAY_TASK_ID="$id" SLURM_ARRAY_TASK_COUNT="$count" SLURM_ARRAY_TASK_MIN="$min" \
    SLURM_ARRAY_TASK_MAX="$max" SLURM_ARRAY_TASK_STEP=1 \
    "$tool" "${rlds[@]}" --shard-index slurm "$@" -O "$out" "${shards[@]}"
}
slurm_task "$tmp/offset" 2 8 1 8 || fail=1
check "slurm offset array" "libero-train.tfrecord-00001-of-00008 " "$(names "$tmp/offset")"
slurm_task "$tmp/listed" 5 2 3 5 --num-shards 8 || fail=1
check "slurm listed task" "libero-train.tfrecord-00005-of-00008 " "$(names "$tmp/listed")"
cmp -s "$tmp/one/libero-train.tfrecord-00005-of-00008" "$tmp/listed/libero-train.tfrecord-00005-of-00008" ||
  { echo "FAIL slurm listed task's bytes"; fail=1; }

# Bad shard options: one line on stderr, exit 2, stdout empty, nothing written.
bad() {  # NAME EXPECTED-LINE ENV... -- OPTIONS...
  local name=$1 expected=$2 vars=()
  shift 2
  while [ "$1" != -- ]; do vars+=("$1"); shift; done
  shift
  rm -rf "$tmp/bad" && mkdir "$tmp/bad"
  env -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_COUNT -u SLURM_ARRAY_TASK_MIN \
    -u SLURM_ARRAY_TASK_MAX -u SLURM_ARRAY_TASK_STEP "${vars[@]}" \
    "$tool" "${rlds[@]}" "$@" -O "$tmp/bad" "${shards[@]}" >"$tmp/bad.out" 2>"$tmp/bad.err"
  check "$name: status" 2 $?
  check "$name: stderr" "eq-dataset: $expected" "$(cat "$tmp/bad.err")"
  check "$name: stdout" "" "$(cat "$tmp/bad.out")"
  check "$name: outputs" "" "$(ls -A "$tmp/bad")"
}
bad "index out of range" "--shard-index 3 is out of range: with --num-shards 3 the shards are 0 to 2" \
  -- --shard-index 3 --num-shards 3
bad "N = 0" "--num-shards 0: a dataset is split into 1 or more shards" \
  -- --shard-index 0 --num-shards 0
bad "N not a number" "--num-shards 'two' is not a number of shards" -- --shard-index 0 --num-shards two
bad "index not a number" "--shard-index '-1' is not a shard number (or 'slurm')" \
  -- --shard-index=-1 --num-shards 4
bad "index without N" "--shard-index 2 needs --num-shards N" -- --shard-index 2
bad "N without index" "--num-shards 4 needs --shard-index I (or --shard-index slurm)" -- --num-shards 4
bad "no Slurm task" "--shard-index slurm: SLURM_ARRAY_TASK_ID is not set (this is not a task of a Slurm job array: sbatch --array=...)" \
  -- --shard-index slurm
bad "no Slurm count" "--shard-index slurm: SLURM_ARRAY_TASK_COUNT is not set (this is not a task of a Slurm job array: sbatch --array=...)" \
  SLURM_ARRAY_TASK_ID=1 -- --shard-index slurm
bad "Slurm task out of range" "--shard-index slurm: SLURM_ARRAY_TASK_ID 8 is out of range: with --num-shards 8 the task IDs are the shards, 0 to 7" \
  SLURM_ARRAY_TASK_ID=8 -- --shard-index slurm --num-shards 8
bad "Slurm list array" "--shard-index slurm: the job array (task 5 of 2, IDs 3 to 5 by 1) is not one range of task IDs; give --num-shards N and use the shard indices as task IDs" \
  SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=3 SLURM_ARRAY_TASK_MAX=5 -- --shard-index slurm

# Shard 3 held in the middle: it comes through a FIFO that has delivered its first record.
held_name=libero-train.tfrecord-00003-of-00008
held_file=$tmp/rlds/$held_name
length=$(od -An -t u8 -N 8 "$held_file")
mkfifo "$tmp/fifo"
mkdir "$tmp/held"
for s in "${shards[@]}"; do ln -s "$s" "$tmp/held/"; done
ln -sfn "$tmp/fifo" "$tmp/held/$held_name"
hold() {  # OUT OPTIONS...: starts the held run (pid), feeds it the first record on fd 3
  local out=$1
  shift
  mkdir -p "$out"
  "$tool" "${rlds[@]}" "$@" --shard-index 3 --num-shards 8 -O "$out" "$tmp"/held/libero-* \
    2>"$tmp/held.err" &
  pid=$!
  exec 3>"$tmp/fifo"
  head -c "$((16 + length))" "$held_file" >&3
}
release() {  # feeds the held run the rest of its shard and waits for it: its exit status
  tail -c "+$((17 + length))" "$held_file" >&3
  exec 3>&-
  local status=0
  wait "$pid" || status=$?
  pid=
  return "$status"
}
temporaries() { find "$1" -name '.*.tmp.*' | wc -l; }

# Two runs on one shard at once, with --resume: the second finishes first; the first, at its
# end, keeps the second's outputs (one line on stderr) and succeeds; the bytes are the single
# run's, and no temporary file is left.
hold "$tmp/twice" --resume
"$tool" "${rlds[@]}" --resume --shard-index 3 --num-shards 8 -O "$tmp/twice" "${shards[@]}" ||
  { echo "FAIL the second run on shard 3"; fail=1; }
ino=$(stat -c %i "$tmp/twice/$held_name")
release
check "first of two runs, --resume: status" 0 $?
check "first of two runs, --resume: stderr" \
  "eq-dataset: '$tmp/twice/$held_name' was finished by another run while this one worked on it; kept it" \
  "$(cat "$tmp/held.err")"
check "first of two runs, --resume: kept the other's file" "$ino" "$(stat -c %i "$tmp/twice/$held_name")"
for f in "$held_name" "$held_name.eq.jsonl"; do
  cmp -s "$tmp/one/$f" "$tmp/twice/$f" || { echo "FAIL two runs with --resume: $f differs"; fail=1; }
done
check "two runs with --resume: temporaries" 0 "$(temporaries "$tmp/twice")"

# The same without --resume: the first refuses to replace what the second finished (one
# line, exit 2), which stays whole.
hold "$tmp/refused"
"$tool" "${rlds[@]}" --shard-index 3 --num-shards 8 -O "$tmp/refused" "${shards[@]}" ||
  { echo "FAIL the second run on shard 3 (no --resume)"; fail=1; }
release
check "first of two runs: status" 2 $?
check "first of two runs: stderr" \
  "eq-dataset: '$tmp/refused/$held_name' was written by another run while this one worked on it; not overwriting it (--resume keeps it)" \
  "$(cat "$tmp/held.err")"
for f in "$held_name" "$held_name.eq.jsonl"; do
  cmp -s "$tmp/one/$f" "$tmp/refused/$f" || { echo "FAIL two runs: $f differs"; fail=1; }
done
check "two runs: temporaries" 0 "$(temporaries "$tmp/refused")"

# The whole set as 8 tasks, shard 3's killed (SIGKILL) in the middle: nothing under its name.
# --resume of every task then redoes shard 3 alone: the other files keep their inodes (not
# rewritten), and the set is the single run's.
mkdir "$tmp/killed"
for i in 0 1 2 4 5 6 7; do
  "$tool" "${rlds[@]}" --resume --shard-index "$i" --num-shards 8 -O "$tmp/killed" "${shards[@]}" ||
    fail=1
done
hold "$tmp/killed" --resume
sleep 0.3
kill -9 "$pid"
wait "$pid" 2>/dev/null
pid=
exec 3>&-
check "killed task: its outputs" "" "$(ls "$tmp/killed" | grep -F "$held_name")"
before=$(cd "$tmp/killed" && stat -c '%n %i' libero-* | sort)
for i in 0 1 2 3 4 5 6 7; do
  "$tool" "${rlds[@]}" --resume --shard-index "$i" --num-shards 8 -O "$tmp/killed" "${shards[@]}" ||
    fail=1
done
after=$(cd "$tmp/killed" && stat -c '%n %i' libero-* | grep -v -F "$held_name" | sort)
check "resume rewrote only shard 3" "$before" "$after"
diff -r -x '.*.tmp.*' "$tmp/one" "$tmp/killed" >/dev/null ||
  { echo "FAIL resumed set differs from the single run"; fail=1; }

# --check of one shard checks that shard's files only.
"$tool" "${rlds[@]}" --check --shard-index 2 --num-shards 4 -O "$tmp/one" "${shards[@]}" >"$tmp/check.out"
check "check of a shard: status" 0 $?
check "check of a shard: files" "2" "$(grep -c 'the same as canonicalizing' "$tmp/check.out")"
grep -q -e '00002-of' "$tmp/check.out" && grep -q -e '00006-of' "$tmp/check.out" ||
  { echo "FAIL check of a shard checked $(cat "$tmp/check.out")"; fail=1; }

[ "$fail" -eq 0 ] && echo "dataset_shards: all checks passed"
exit "$fail"
