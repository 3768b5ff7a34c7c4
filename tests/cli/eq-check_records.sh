#!/bin/bash
# eq-check canon and scorer on a record stream: images named by records, relative to the record
# file's folder or to --root, the field chosen by --image-field; bad records are trouble naming
# the line.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
python=/usr/bin/python3
data=/usr/lib/python3/dist-packages/skimage/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }

mkdir -p "$tmp/set/rgb"
cp "$scenes/scene-a.png" "$tmp/set/rgb/0001.png"
cp "$data/coins.png" "$tmp/set/rgb/0002.png"
cat >"$tmp/set/records.jsonl" <<JSON
{"image": "rgb/0001.png", "action": {"pick": [1, 2]}, "obs": {"rgb": "$tmp/set/rgb/0002.png"}}

{"image": "rgb/0002.png", "obs": {"rgb": "rgb/0001.png"}}
JSON
status_of eq-check canon -g D4 --json --records "$tmp/set/records.jsonl" "$scenes/scene-c.png"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "records: exit $status"; }
"$python" - "$tmp/out" "$scenes/scene-c.png" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert [i["image"] for i in r["images"]] == [sys.argv[2], "rgb/0001.png", "rgb/0002.png"], r["images"]
assert r["images"][2]["size"] == [384, 303], r["images"][2]
assert r["margins"]["count"] == 27, r["margins"]  # 3 images x (1 + 8) records
assert sum(b["count"] for b in r["margins"]["histogram"]) == 27
PY
# The records from stdin, paths against --root; another image field.
status_of eq-check canon --records - --root "$tmp/set" --image-field /obs/rgb <"$tmp/set/records.jsonl"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "records on stdin: exit $status"; }
grep -q "^$tmp/set/rgb/0002.png " "$tmp/out" || fail "absolute path in a record"
grep -q "^rgb/0001.png " "$tmp/out" || fail "relative path against --root"
status_of eq-check scorer -g C4 --records "$tmp/set/records.jsonl"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "scorer on records: exit $status"; }
grep -q "2 images" "$tmp/out" || fail "scorer on records: not 2 images"

# Trouble: a record without the field, an image that is not there, stdin twice, a bad pointer.
echo '{"image": "rgb/none.png"}' >"$tmp/set/missing.jsonl"
echo '{"picture": "rgb/0001.png"}' >"$tmp/set/nofield.jsonl"
for args in "--records $tmp/set/missing.jsonl|line 1: cannot open" \
            "--records $tmp/set/nofield.jsonl|line 1 has no image path at '/image'" \
            "--records - -|can be read only once" \
            "--records $tmp/set/records.jsonl --image-field image|--image-field must be a JSON Pointer"; do
  text=${args#*|}
  status_of eq-check canon ${args%%|*} </dev/null
  [ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "${args%%|*}: exit $status"
  grep -q -- "$text" "$tmp/err" || { cat "$tmp/err"; fail "${args%%|*}: stderr lacks '$text'"; }
  echo "ok: $(head -n 1 "$tmp/err")"
done
echo "eq-check records: all good"
