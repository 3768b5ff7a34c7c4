#!/usr/bin/env bash
# eq-dataset hdf5: LIBERO-layout HDF5 files, contiguous and chunked + gzip, canonicalized file
# by file. Every check of the outputs is h5py's and numpy's (hdf5_fixture.py); the mapping back
# is eq-uncanon's, compared with the original actions.
set -u
here=$(cd "$(dirname "$0")" && pwd)
tool="$EQ_BIN/eq-dataset"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$tool" --list-formats 2>/dev/null | grep -qx hdf5 || {
  echo "eq-dataset was built without hdf5 (libhdf5-dev)" >&2; exit 77; }
"$py" -c 'import h5py, numpy' 2>/dev/null || {
  echo "python3-h5py or python3-numpy is not installed" >&2; exit 77; }

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}
schema='{"calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]]}, "fields": [
  {"path": "/actions", "type": "world_vector", "slice": [0, 3]},
  {"path": "/actions", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
  {"path": "/actions", "type": "invariant", "slice": [6, 7]}]}'
args=(hdf5 -g C4 -i obs/agentview_rgb -i obs/eye_in_hand_rgb -s "$schema")
"$py" "$here/hdf5_fixture.py" make "$tmp/in" || exit 1

# Both layouts: untouched datasets and attributes equal, chunking and compression kept, images
# turned by each step's element, records in the file; mapped back within 1e-9.
mkdir "$tmp/out"
"$tool" "${args[@]}" -O "$tmp/out" "$tmp/in/plain.hdf5" "$tmp/in/packed.hdf5" 2>"$tmp/err"
check "status" 0 $?
check "stderr" "" "$(cat "$tmp/err")"
for f in plain packed; do
  "$py" "$here/hdf5_fixture.py" check "$tmp/in/$f.hdf5" "$tmp/out/$f.hdf5" || fail=1
  check "$f: records beside" 7 "$(wc -l <"$tmp/out/$f.hdf5.eq.jsonl")"
  "$EQ_BIN/eq-uncanon" -t "$tmp/out/$f.hdf5.eq.jsonl" -s "$schema" \
    "$tmp/out/$f.hdf5.actions.jsonl" >"$tmp/back.jsonl" || fail=1
  "$py" "$here/hdf5_fixture.py" roundtrip "$tmp/in/$f.hdf5" "$tmp/back.jsonl" || fail=1
done

# Invariance: the quarter-turned copy has the same canonical images and actions, exactly.
mkdir "$tmp/turned"
"$tool" "${args[@]}" -j 2 -O "$tmp/turned" "$tmp/in/turned/plain.hdf5" "$tmp/in/turned/packed.hdf5" ||
  fail=1
for f in plain packed; do
  "$py" "$here/hdf5_fixture.py" same "$tmp/out/$f.hdf5" "$tmp/turned/$f.hdf5" || fail=1
done

# --resume keeps a finished file; without it an existing output is refused.
touch -d 2000-01-01 "$tmp/out/plain.hdf5"
"$tool" "${args[@]}" --resume -O "$tmp/out" "$tmp/in/plain.hdf5" || fail=1
check "resume: kept" 2000 "$(date -r "$tmp/out/plain.hdf5" +%Y)"
"$tool" "${args[@]}" -O "$tmp/out" "$tmp/in/plain.hdf5" 2>/dev/null
check "existing output: status" 2 $?

# --check: canonicalizing again gives the files under -O (exit 0, one line each, nothing left
# behind); a changed pixel or action value is found and named (exit 1); a file that was never
# canonicalized is trouble (exit 2).
"$tool" "${args[@]}" --check -O "$tmp/out" "$tmp/in/plain.hdf5" "$tmp/in/packed.hdf5" \
  >"$tmp/stdout" 2>"$tmp/err"
check "check: status" 0 $?
check "check: stderr" "" "$(cat "$tmp/err")"
check "check: same" "'$tmp/out/plain.hdf5': the same as canonicalizing '$tmp/in/plain.hdf5' again" \
  "$(head -n 1 "$tmp/stdout")"
check "check: lines" 2 "$(grep -c "the same as canonicalizing" "$tmp/stdout")"
check "check: nothing left" "" "$(ls -A "$tmp/out" | grep '^\.eq-check' || true)"
"$py" -c '
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    d = f["data/demo_1/obs/agentview_rgb"]
    d[2, 0, 0, 0] = d[2, 0, 0, 0] ^ 1
with h5py.File(sys.argv[2], "r+") as f:
    f["data/demo_0/actions"][1, 0] += 0.5' "$tmp/out/plain.hdf5" "$tmp/out/packed.hdf5"
"$tool" "${args[@]}" --check -O "$tmp/out" "$tmp/in/plain.hdf5" "$tmp/in/packed.hdf5" \
  >"$tmp/stdout" 2>"$tmp/err"
check "check pixel: status" 1 $?
check "check pixel" "'$tmp/out/plain.hdf5': differs from canonicalizing '$tmp/in/plain.hdf5' again: 'data/demo_1/obs/agentview_rgb' row 2 differs" \
  "$(sed -n 1p "$tmp/stdout")"
check "check action" "'$tmp/out/packed.hdf5': differs from canonicalizing '$tmp/in/packed.hdf5' again: 'data/demo_0/actions' row 1 differs" \
  "$(sed -n 2p "$tmp/stdout")"
mkdir "$tmp/never"
"$tool" "${args[@]}" --check -O "$tmp/never" "$tmp/in/plain.hdf5" >"$tmp/stdout" 2>"$tmp/err"
check "check never: status" 2 $?
check "check never: stdout" "" "$(cat "$tmp/stdout")"
check "check never: message" \
  "eq-dataset: '$tmp/never/plain.hdf5' is missing: '$tmp/in/plain.hdf5' was not canonicalized into '$tmp/never'" \
  "$(cat "$tmp/err")"
"$tool" "${args[@]}" --check --overwrite -O "$tmp/out" "$tmp/in/plain.hdf5" >/dev/null 2>&1
check "check with --overwrite: status" 2 $?

# Bad files: exit 2, one line naming the file and the place, no output file.
bad() {  # NAME FILE TEXT [ARGS...]
  local name=$1 file=$2 text=$3
  shift 3
  rm -rf "$tmp/o" && mkdir "$tmp/o"
  "$tool" "${args[@]}" "$@" -O "$tmp/o" "$file" >"$tmp/stdout" 2>"$tmp/err"
  check "$name: status" 2 $?
  check "$name: stderr lines" 1 "$(wc -l <"$tmp/err")"
  case "$(cat "$tmp/err")" in
    "eq-dataset: "*"$text"*) ;;
    *) echo "FAIL $name: stderr: $(cat "$tmp/err")"; fail=1 ;;
  esac
  check "$name: no output" "" "$(ls "$tmp/o")"
}
bad "cut file" "$tmp/in/bad/cut.hdf5" "cannot open '$tmp/in/bad/cut.hdf5' as an HDF5 file"
bad "wrong shape" "$tmp/in/bad/shape.hdf5" \
  "data/demo_1/obs/eye_in_hand_rgb is 3 x 24 x 24 of other than 8-bit samples"
bad "short list" "$tmp/in/bad/short.hdf5" \
  "data/demo_1/obs/eye_in_hand_rgb has 2 images, not one per step (3)"
bad "missing key" "$tmp/in/plain.hdf5" "data/demo_0 has no dataset 'obs/depth'" -i obs/depth
bad "canonical input" "$tmp/out/packed.hdf5" "data/demo_0 already has eq_transforms"
bad "non-square on a square canvas" "$tmp/in/wide.hdf5" \
  "data/demo_0/obs/agentview_rgb holds 28x24 images, which the 'square' canvas makes 28x28"

# Non-square images (24 rows x 28 columns) keep their shape on the keep canvas: with C2 every
# element maps the image onto itself, so each step is np.rot90 by 2 x its element.
mkdir "$tmp/wide"
"$tool" hdf5 -g C2 --canvas keep -i obs/agentview_rgb -i obs/eye_in_hand_rgb -s "$schema" \
  -O "$tmp/wide" "$tmp/in/wide.hdf5" || { echo "FAIL wide: eq-dataset failed"; fail=1; }
"$py" "$here/hdf5_fixture.py" checkwide "$tmp/in/wide.hdf5" "$tmp/wide/wide.hdf5" || fail=1
grep -q '"element":1' "$tmp/wide/wide.hdf5.eq.jsonl" ||
  { echo "FAIL wide: no step was turned (the check proves nothing)"; fail=1; }

[ "$fail" -eq 0 ] && echo "dataset_hdf5: all checks passed"
exit "$fail"
