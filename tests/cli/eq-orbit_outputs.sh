#!/bin/bash
# eq-orbit's two other outputs: --index (one transform record per element, in a file) and -O DIR
# (the elements as files, their records on stdout). Oracles: each element frame is the input
# moved pixel by pixel through its record's to_canonical (a plain loop over integer maps, not
# the library's turns); the -O files are the stream's frames byte for byte; and bad outputs are
# one line on stderr, exit 2, and nothing on stdout.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
python=/usr/bin/python3
"$python" -c 'import numpy' 2>/dev/null || { echo "SKIP: needs python3-numpy" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two frames of odd sizes in one PNM stream: 3x5 RGB and 5x3 RGB, random pixels.
"$python" - "$tmp" <<'PY'
import sys, numpy as np
rng = np.random.default_rng(7)
with open(sys.argv[1] + "/in.pnm", "wb") as out:
    for w, h in ((3, 5), (5, 3)):
        img = rng.integers(1, 256, (h, w, 3), dtype=np.uint8)  # no 0: the fill shows
        out.write(b"P6\n%d %d\n255\n" % (w, h) + img.tobytes())
PY

cat >"$tmp/check.py" <<'PY'
import json, sys, numpy as np
def frames(path):
    data, pos, out = open(path, "rb").read(), 0, []
    while pos < len(data):
        fields = []
        while len(fields) < 4:
            while data[pos:pos + 1].isspace():
                pos += 1
            end = pos
            while not data[end:end + 1].isspace():
                end += 1
            fields.append(data[pos:end])
            pos = end
        pos += 1
        w, h = int(fields[1]), int(fields[2])
        depth = 3 if fields[0] == b"P6" else 1
        out.append(np.frombuffer(data[pos:pos + w * h * depth], np.uint8).reshape(h, w, depth))
        pos += w * h * depth
    return out
inputs = frames(sys.argv[1])
elements = [f for path in sys.argv[3:] for f in frames(path)]
records = [json.loads(line) for line in open(sys.argv[2])]
assert len(records) == len(elements) == 16, (len(records), len(elements))
for k, (record, element) in enumerate(zip(records, elements)):
    frame, g = k // 8 + 1, k % 8
    assert record["frame"] == frame and record["element"] == g and record["group"] == "D4", record
    image = inputs[frame - 1]
    h, w = image.shape[:2]
    assert record["input_size"] == [w, h] and record["canonical_size"] == [5, 5], record
    a = np.array(record["to_canonical"])
    oracle = np.zeros((5, 5, 3), np.uint8)
    for y in range(h):
        for x in range(w):
            u, v = a @ [x, y, 1]
            assert abs(u - round(u)) < 1e-9 and abs(v - round(v)) < 1e-9, (record, x, y)
            oracle[int(round(v)), int(round(u))] = image[y, x]
    assert np.array_equal(oracle, element), (frame, g, oracle[:, :, 0], element[:, :, 0])
    if len(sys.argv) > 4:
        assert record["path"] == "orbit-%d-%d.pnm" % (frame, g), record
PY

# --index: the frames on stdout, the records in the file.
eq-orbit -g D4 -o pnm --index "$tmp/index.jsonl" "$tmp/in.pnm" >"$tmp/orbit.pnm"
"$python" "$tmp/check.py" "$tmp/in.pnm" "$tmp/index.jsonl" "$tmp/orbit.pnm" || fail "--index"

# -O: the same elements as files, the records (with "path") on stdout.
mkdir "$tmp/d4"
eq-orbit -g D4 -o pnm -O "$tmp/d4" "$tmp/in.pnm" >"$tmp/d4/index.jsonl"
files=()
for f in 1 2; do for g in 0 1 2 3 4 5 6 7; do files+=("$tmp/d4/orbit-$f-$g.pnm"); done; done
[ "$(ls "$tmp/d4" | wc -l)" -eq 17 ] || fail "-O wrote $(ls "$tmp/d4" | wc -l) files, not 16 + the index"
"$python" "$tmp/check.py" "$tmp/in.pnm" "$tmp/d4/index.jsonl" "${files[@]}" || fail "-O"
cat "${files[@]}" | cmp -s - "$tmp/orbit.pnm" || fail "-O files differ from the stream's frames"

# -O into a folder that already holds the files: they are replaced (the same bytes again), with
# one line on stderr saying --overwrite is wanted; with --overwrite, silently.
eq-orbit -g D4 -o pnm -O "$tmp/d4" "$tmp/in.pnm" >"$tmp/again.jsonl" 2>"$tmp/again.err"
cmp -s "$tmp/again.jsonl" "$tmp/d4/index.jsonl" || fail "-O again: another index"
cat "${files[@]}" | cmp -s - "$tmp/orbit.pnm" || fail "-O again: other files"
[ "$(wc -l <"$tmp/again.err")" -eq 1 ] && grep -q "^eq-orbit: replacing '$tmp/d4/orbit-1-0.pnm' .*--overwrite" "$tmp/again.err" ||
  fail "-O again: stderr was: $(cat "$tmp/again.err")"
eq-orbit -g D4 -o pnm -O "$tmp/d4" --overwrite "$tmp/in.pnm" >"$tmp/again.jsonl" 2>"$tmp/again.err"
[ ! -s "$tmp/again.err" ] || fail "--overwrite: stderr was: $(cat "$tmp/again.err")"
cat "${files[@]}" | cmp -s - "$tmp/orbit.pnm" || fail "--overwrite: other files"

# Trouble: one line, exit 2, nothing on stdout, no index left behind.
trouble() {  # NAME TEXT COMMAND...
  local name=$1 text=$2 status
  shift 2
  set +e
  "$@" >"$tmp/out" 2>"$tmp/err"
  status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$name: exit $status"
  [ ! -s "$tmp/out" ] || fail "$name: $(wc -c <"$tmp/out") bytes on stdout"
  grep -q "^eq-orbit: .*$text" "$tmp/err" || fail "$name: $(cat "$tmp/err")"
  [ "$(grep -cv "^Try 'eq-orbit --help'" "$tmp/err")" -eq 1 ] || fail "$name: more than one line"
}
trouble missing-dir "the output folder '$tmp/nowhere' does not exist" \
  eq-orbit -g C4 -O "$tmp/nowhere" "$tmp/in.pnm"
trouble both "excludes" eq-orbit -g C4 -O "$tmp/d4" --index "$tmp/i.jsonl" "$tmp/in.pnm"
trouble overwrite-alone "--overwrite needs -O DIR" eq-orbit -g C4 --overwrite "$tmp/in.pnm"
trouble index-dir "$tmp/nowhere/i.jsonl" eq-orbit -g C4 --index "$tmp/nowhere/i.jsonl" "$tmp/in.pnm"
printf 'P6\n3 5\n255\nxx' >"$tmp/cut.pnm"
trouble cut-frame "" eq-orbit -g C4 --index "$tmp/cut-index.jsonl" "$tmp/cut.pnm"
[ ! -e "$tmp/cut-index.jsonl" ] || fail "an index was left for a failed run"
trouble full-disk "failed: No space left on device" \
  bash -c 'eq-orbit -g C4 "$1" >/dev/full' _ "$tmp/in.pnm"
echo PASS
