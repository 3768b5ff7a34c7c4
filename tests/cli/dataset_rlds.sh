#!/usr/bin/env bash
# eq-dataset rlds: RLDS episodes in TFRecord shards canonicalized shard by shard. The shards,
# their framing and CRCs, and every check of images and untouched features are Python's
# (rlds_fixture.py: its own CRC-32C, python3-protobuf, numpy, PIL); the mapping back is
# eq-uncanon's, compared with the original actions.
set -u
here=$(cd "$(dirname "$0")" && pwd)
tool="$EQ_BIN/eq-dataset"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$tool" --list-formats 2>/dev/null | grep -qx rlds || {
  echo "eq-dataset was built without rlds (libprotobuf-dev, protobuf-compiler)" >&2; exit 77; }
command -v protoc >/dev/null || { echo "protoc is not installed" >&2; exit 77; }
"$py" -c 'import google.protobuf, numpy, PIL' 2>/dev/null || {
  echo "python3-protobuf, python3-numpy or python3-pil is not installed" >&2; exit 77; }

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}
# LIBERO's 7-D step action: a world-frame position delta, an axis-angle delta, the gripper.
schema='{"calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]]}, "fields": [
  {"path": "/action", "type": "world_vector", "slice": [0, 3]},
  {"path": "/action", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
  {"path": "/action", "type": "invariant", "slice": [6, 7]}]}'
args=(rlds -g C4 -i steps/observation/image -i steps/observation/wrist_image -s "$schema")
shards=(libero-train.tfrecord-00000-of-00002 libero-train.tfrecord-00001-of-00002)

mkdir "$tmp/py"
protoc --python_out="$tmp/py" -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$here/rlds_fixture.py" make "$tmp/py" "$tmp/in" || exit 1
in=("${shards[@]/#/$tmp/in/}")

# Both shards: images turned (np.rot90 by each step's element), untouched features equal,
# correct framing, one record per step; the metadata copied byte for byte.
mkdir "$tmp/out"
"$tool" "${args[@]}" -O "$tmp/out" "${in[@]}" 2>"$tmp/err"
check "status" 0 $?
check "stderr" "" "$(cat "$tmp/err")"
"$py" "$here/rlds_fixture.py" check "$tmp/py" "$tmp/in" "$tmp/out" || fail=1
for f in dataset_info.json features.json; do
  cmp -s "$tmp/in/$f" "$tmp/out/$f" || { echo "FAIL $f not copied unchanged"; fail=1; }
done
grep -q '"format": "rlds"' "$tmp/out/eq-dataset.json" || { echo "FAIL eq-dataset.json"; fail=1; }

# Round trip: the canonical actions mapped back with the records equal the originals (1e-9).
for s in "${shards[@]}"; do cat "$tmp/out/$s.eq.jsonl"; done >"$tmp/records.jsonl"
"$EQ_BIN/eq-uncanon" -t "$tmp/records.jsonl" -s "$schema" "$tmp/out/actions.jsonl" >"$tmp/back.jsonl"
check "eq-uncanon status" 0 $?
"$py" "$here/rlds_fixture.py" roundtrip "$tmp/py" "$tmp/in" "$tmp/back.jsonl" || fail=1

# Invariance: the quarter-turned copy (images np.rot90, actions turned +90 degrees about z)
# gives the same canonical shards, byte for byte; two threads give the same bytes too.
mkdir "$tmp/turned"
"$tool" "${args[@]}" -j 2 -O "$tmp/turned" "${shards[@]/#/$tmp/in/turned/}" || fail=1
for s in "${shards[@]}"; do
  cmp -s "$tmp/out/$s" "$tmp/turned/$s" || { echo "FAIL turned copy: $s differs"; fail=1; }
done

# --check: canonicalizing again gives the shards and records under -O (exit 0, nothing left
# behind); a changed action value or record line is found and named (exit 1).
"$tool" "${args[@]}" --check -O "$tmp/out" "${in[@]}" >"$tmp/stdout" 2>"$tmp/err"
check "check: status" 0 $?
check "check: stderr" "" "$(cat "$tmp/err")"
check "check: same" 2 "$(grep -c "the same as canonicalizing" "$tmp/stdout")"
check "check: nothing left" "" "$(ls -A "$tmp/out" | grep '^\.eq-check' || true)"
cp -r "$tmp/out" "$tmp/tampered"
"$py" "$here/rlds_fixture.py" tamper "$tmp/py" "$tmp/tampered/${shards[0]}" 1 steps/action 9
sed -i '2s/"element":[0-9]/"element":9/' "$tmp/tampered/${shards[1]}.eq.jsonl"
"$tool" "${args[@]}" --check -O "$tmp/tampered" "${in[@]}" >"$tmp/stdout" 2>"$tmp/err"
check "check tampered: status" 1 $?
case "$(sed -n 1p "$tmp/stdout")" in
  "'$tmp/tampered/${shards[0]}': differs from canonicalizing '${in[0]}' again: record 1 feature 'steps/action' value 9: recorded "*", canonicalizing again gives "*) ;;
  *) echo "FAIL check tampered action: $(sed -n 1p "$tmp/stdout")"; fail=1 ;;
esac
case "$(sed -n 2p "$tmp/stdout")" in
  "'$tmp/tampered/${shards[1]}': differs from canonicalizing '${in[1]}' again: '${shards[1]}.eq.jsonl' line 2: recorded "*) ;;
  *) echo "FAIL check tampered record: $(sed -n 2p "$tmp/stdout")"; fail=1 ;;
esac

# Outputs exist: refused without --overwrite or --resume, nothing changed.
"$tool" "${args[@]}" -O "$tmp/out" "${in[@]}" 2>"$tmp/err"
check "existing output: status" 2 $?
grep -q "exists already" "$tmp/err" || { echo "FAIL existing output: $(cat "$tmp/err")"; fail=1; }

# -O the shards' own folder: refused before anything is written.
"$tool" "${args[@]}" --overwrite -O "$tmp/in" "${in[0]}" 2>"$tmp/err"
check "output over input: status" 2 $?
grep -q "would replace it" "$tmp/err" || { echo "FAIL output over input: $(cat "$tmp/err")"; fail=1; }

# --resume: finished shards are kept as they are; a shard without its records is redone.
touch -d '2000-01-01' "$tmp/out/${shards[0]}" "$tmp/out/${shards[1]}"
rm "$tmp/out/${shards[1]}.eq.jsonl"
"$tool" "${args[@]}" --resume -O "$tmp/out" "${in[@]}" || fail=1
check "resume: finished shard kept" 2000 "$(date -r "$tmp/out/${shards[0]}" +%Y)"
[ "$(date -r "$tmp/out/${shards[1]}" +%Y)" != 2000 ] || { echo "FAIL resume: not redone"; fail=1; }
cmp -s "$tmp/out/${shards[1]}" "$tmp/turned/${shards[1]}" || { echo "FAIL resume: other bytes"; fail=1; }

# Bad shards: exit 2, one line naming the shard, the record (and step), no output files.
bad() {  # NAME SHARD TEXT [ARGS...]
  local name=$1 shard=$2 text=$3
  shift 3
  rm -rf "$tmp/o" && mkdir "$tmp/o"
  "$tool" "${args[@]}" "$@" -O "$tmp/o" "$tmp/in/bad/$shard" >"$tmp/stdout" 2>"$tmp/err"
  local status=$?
  check "$name: status" 2 "$status"
  check "$name: stderr lines" 1 "$(wc -l <"$tmp/err")"
  case "$(cat "$tmp/err")" in
    "eq-dataset: "*"$text"*) ;;
    *) echo "FAIL $name: stderr: $(cat "$tmp/err")"; fail=1 ;;
  esac
  [ ! -s "$tmp/stdout" ] || { echo "FAIL $name: stdout"; fail=1; }
  local left
  left=$(find "$tmp/o" -name "$shard*" | wc -l)
  check "$name: no output" 0 "$left"
}
b=train.tfrecord-00000-of-00001
at=$((16 + $(od -An -t u8 -N 8 "$tmp/in/${shards[0]}")))  # record 1 starts after record 0
bad "bad CRC" "crc-$b" "'$tmp/in/bad/crc-$b' record 1 at byte $at has a bad data CRC"
bad "cut shard" "cut-$b" "record 1 at byte $at is cut short: 18 of "
bad "wrong shape" "shape-$b" "record 0 feature 'steps/action' has 20 values, not a multiple of the 3 steps"
bad "short list" "short-$b" "feature 'steps/observation/wrist_image' has 2 images, not one per step"
bad "not an Example" "junk-$b" "record 0 is not a tf.train.Example"
bad "missing key" "shape-$b" "record 0 has no feature 'steps/observation/depth'" \
  -i steps/observation/depth

# --keep-going: the bad shard is reported and left out, the good one written, exit 2.
rm -rf "$tmp/o" && mkdir "$tmp/o"
"$tool" "${args[@]}" --keep-going -O "$tmp/o" "$tmp/in/bad/crc-$b" "${in[0]}" 2>"$tmp/err"
check "keep-going: status" 2 $?
check "keep-going: one message" 1 "$(grep -c 'bad data CRC' "$tmp/err")"
cmp -s "$tmp/o/${shards[0]}" "$tmp/out/${shards[0]}" || { echo "FAIL keep-going: good shard"; fail=1; }
[ ! -e "$tmp/o/crc-$b" ] || { echo "FAIL keep-going: bad shard written"; fail=1; }

# --png-level 0: stored PNGs, larger, the same pixels (the fixture's own check: np.rot90 of
# each input image) and the same records as level 1; --check with it finds them the same; a
# level outside 0..9 is one line, exit 2.
mkdir "$tmp/stored"
"$tool" "${args[@]}" --png-level 0 -O "$tmp/stored" "${in[@]}" || fail=1
"$py" "$here/rlds_fixture.py" check "$tmp/py" "$tmp/in" "$tmp/stored" || fail=1
for s in "${shards[@]}"; do
  cmp -s "$tmp/out/$s.eq.jsonl" "$tmp/stored/$s.eq.jsonl" || { echo "FAIL png level 0: records"; fail=1; }
  [ "$(stat -c %s "$tmp/stored/$s")" -gt "$(stat -c %s "$tmp/out/$s")" ] ||
    { echo "FAIL png level 0: not larger than level 1"; fail=1; }
done
"$tool" "${args[@]}" --png-level 0 --check -O "$tmp/stored" "${in[@]}" >/dev/null
check "png level 0: --check" 0 $?
grep -q '"png_level": 0' "$tmp/stored/eq-dataset.json" || { echo "FAIL png level 0: eq-dataset.json"; fail=1; }
rm -rf "$tmp/o" && mkdir "$tmp/o"
"$tool" "${args[@]}" --png-level 10 -O "$tmp/o" "${in[@]}" >"$tmp/stdout" 2>"$tmp/err"
check "png level 10: status" 2 $?
check "png level 10: stderr" "eq-dataset: --png-level 10: a PNG level is 0 (stored) to 9 (smallest), 1 the default" "$(cat "$tmp/err")"
check "png level 10: outputs" "" "$(ls -A "$tmp/o")$(cat "$tmp/stdout")"

[ "$fail" -eq 0 ] && echo "dataset_rlds: all checks passed"
exit "$fail"
