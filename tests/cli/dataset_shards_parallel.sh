#!/usr/bin/env bash
# eq-dataset over a list of shards (eq-dataset(1), "Many hosts"), on one machine: GNU parallel
# with one shard per job writes the bytes of a single run; a run killed in the middle of a shard
# leaves nothing under an output name, and --resume finishes it with the same bytes. (Across
# hosts over ssh is the same command; that is not tested here.)
set -u
here=$(cd "$(dirname "$0")" && pwd)
tool="$EQ_BIN/eq-dataset"
py=/usr/bin/python3
tmp=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
"$tool" --list-formats 2>/dev/null | grep -qx rlds || {
  echo "eq-dataset was built without rlds (libprotobuf-dev, protobuf-compiler)" >&2; exit 77; }
command -v protoc >/dev/null && command -v parallel >/dev/null || {
  echo "protoc or GNU parallel is not installed" >&2; exit 77; }
"$py" -c 'import google.protobuf, numpy, PIL' 2>/dev/null || {
  echo "python3-protobuf, python3-numpy or python3-pil is not installed" >&2; exit 77; }

args=(rlds -i steps/observation/image -i steps/observation/wrist_image
      -s "$EQ_SOURCE_DIR/examples/libero_step.schema.json")
mkdir "$tmp/py" "$tmp/one" "$tmp/many" "$tmp/killed"
protoc --python_out="$tmp/py" -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$here/rlds_fixture.py" make "$tmp/py" "$tmp/in" || exit 1
shards=("$tmp"/in/libero-train.tfrecord-*)

# One process for all shards, and one job per shard on two job slots: the same bytes.
"$tool" "${args[@]}" -O "$tmp/one" "${shards[@]}" || fail=1
parallel -j 2 --halt now,fail=1 "$tool" "${args[@]}" -O "$tmp/many" {} ::: "${shards[@]}" || fail=1
diff -r "$tmp/one" "$tmp/many" >/dev/null || { echo "FAIL parallel run differs"; fail=1; }

# Killed in the middle of a shard: the shard comes through a FIFO that stops after its first
# record, so the process is surely mid-shard when it is killed.
first=${shards[0]}
length=$(od -An -t u8 -N 8 "$first")
mkfifo "$tmp/fifo"
mkdir "$tmp/stage" && ln -s "$tmp/fifo" "$tmp/stage/$(basename "$first")"
"$tool" "${args[@]}" -O "$tmp/killed" "$tmp/stage/$(basename "$first")" 2>/dev/null &
pid=$!
exec 3>"$tmp/fifo"
head -c "$((16 + length))" "$first" >&3
sleep 0.5
kill -9 "$pid"
wait "$pid" 2>/dev/null
pid=
exec 3>&-
left=$(find "$tmp/killed" -name 'libero-*' | wc -l)
[ "$left" -eq 0 ] || { echo "FAIL killed run left $left files under output names"; fail=1; }
# --resume over the whole list (the killed shard now from its file) gives the single run's bytes.
"$tool" "${args[@]}" --resume -O "$tmp/killed" "${shards[@]}" || fail=1
for s in "${shards[@]}"; do
  n=$(basename "$s")
  cmp -s "$tmp/one/$n" "$tmp/killed/$n" && cmp -s "$tmp/one/$n.eq.jsonl" "$tmp/killed/$n.eq.jsonl" ||
    { echo "FAIL resumed $n differs"; fail=1; }
done

[ "$fail" -eq 0 ] && echo "dataset_shards_parallel: all checks passed"
exit "$fail"
