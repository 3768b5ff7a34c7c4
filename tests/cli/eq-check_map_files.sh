#!/bin/bash
# Map fields given as files (a heatmap the policy writes as an image and names by its path) in
# the audits: eq-check reads the files and compares the maps, as it compares inline ones.
#   policy  a heatmap policy that writes its map (the image's grey levels: equivariant by
#           construction) to a file named after the image's bytes passes --raw on C4 and D4;
#           one that writes the map transposed fails (exit 1), naming /m;
#   runs    a run log whose canonical map is a file and whose executed map is that file mapped
#           back by eq-uncanon --map-dir passes; with the executed map turned once more, or a
#           missing file, the record is wrong (exit 1) or unreadable (exit 2).
# The oracle of the maps is numpy: the policy's map, and the corrupted map's extra turn.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
python=/usr/bin/python3
"$python" -c 'import numpy, cv2' 2>/dev/null || { echo "SKIP: needs python3-numpy and python3-opencv" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }
scene=$src/examples/scenes/scene-a.png

# The heatmap policy: its map is the image's grey levels (cv2 reads the PNG frame it is given),
# written to maps/<sha1>.png; TRANSPOSE=1 writes it transposed (not equivariant).
mkdir "$tmp/maps"
cat >"$tmp/heat.py" <<'PY'
import hashlib, json, os, sys
import cv2, numpy as np
data = sys.stdin.buffer.read()
image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE)
if os.environ.get("TRANSPOSE") == "1":
    image = np.ascontiguousarray(image.T)
path = os.path.join(sys.argv[1], hashlib.sha1(data).hexdigest() + ".png")
cv2.imwrite(path, image)
print(json.dumps({"m": path}))
PY
for group in C4 D4; do
  status_of eq-check policy --raw -g "$group" -f /m=map "$scene" -- "$python" "$tmp/heat.py" "$tmp/maps"
  [ "$status" -eq 0 ] || fail "policy $group: exit $status: $(cat "$tmp/err") $(cat "$tmp/out")"
  grep -q "^/m  *map  *map" "$tmp/out" || fail "policy $group: no /m row: $(cat "$tmp/out")"
done
status_of env TRANSPOSE=1 eq-check policy --raw -g C4 -f /m=map "$scene" -- "$python" "$tmp/heat.py" "$tmp/maps"
[ "$status" -eq 1 ] || fail "transposing policy: exit $status: $(cat "$tmp/err")"
grep -q "^verdict: FAIL" "$tmp/out" || fail "transposing policy: no FAIL verdict"

# A run log: the canonical map a file beside the log, the executed one eq-uncanon's turn of it.
mkdir -p "$tmp/run/back"
cp "$scene" "$tmp/run/scene.png"
eq-canon -g C4 -t "$tmp/run/t.json" "$tmp/run/scene.png" >"$tmp/run/canon.png"
"$python" - "$tmp/run" <<'PY'
import json, sys
import cv2, numpy as np
run = sys.argv[1]
w, h = json.load(open(run + "/t.json"))["canonical_size"]
y, x = np.mgrid[0:h, 0:w]
heat = (200 * np.exp(-((x - 0.3 * w) ** 2 + (y - 0.2 * h) ** 2) / (0.02 * w * h)) + x % 7).astype(np.uint8)
cv2.imwrite(run + "/heat.png", heat)
PY
(cd "$tmp/run" && echo '{"m": "heat.png"}' | eq-uncanon -t t.json -f /m=map --map-dir back >executed.json)
[ "$(cat "$tmp/run/executed.json")" = '{"m":"back/heat.png"}' ] || fail "eq-uncanon: $(cat "$tmp/run/executed.json")"
"$python" - "$tmp/run" <<'PY'
import json, sys
run = sys.argv[1]
t = json.load(open(run + "/t.json"))
step = {"observation": "scene.png", "transform": t, "canonical_action": {"m": "heat.png"}}
open(run + "/log.jsonl", "w").write(
    json.dumps(dict(step, executed_action={"m": "back/heat.png"})) + "\n")
open(run + "/bad.jsonl", "w").write(
    json.dumps(dict(step, executed_action={"m": "turned.png"})) + "\n" +
    json.dumps(dict(step, executed_action={"m": "missing.png"})) + "\n")
PY
"$python" -c '
import sys, cv2, numpy as np
m = cv2.imread(sys.argv[1], cv2.IMREAD_GRAYSCALE)
cv2.imwrite(sys.argv[2], np.ascontiguousarray(np.rot90(m, 2)))' "$tmp/run/back/heat.png" "$tmp/run/turned.png"
status_of eq-check runs -g C4 -f /m=map "$tmp/run/log.jsonl"
[ "$status" -eq 0 ] || fail "runs: exit $status: $(cat "$tmp/err") $(cat "$tmp/out")"
grep -q "^/m  *map  *map" "$tmp/out" || fail "runs: no /m row: $(cat "$tmp/out")"
# From another folder: the log's relative paths are the log's folder's.
status_of env -C / eq-check runs -g C4 -f /m=map "$tmp/run/log.jsonl"
[ "$status" -eq 0 ] || fail "runs from /: exit $status: $(cat "$tmp/err")"
status_of eq-check runs -g C4 -f /m=map "$tmp/run/bad.jsonl"
[ "$status" -eq 2 ] || fail "bad runs: exit $status, wanted 2 (one wrong, one unreadable)"
grep -q "1 wrong (line 1)" "$tmp/out" || fail "bad runs: line 1 is not wrong: $(cat "$tmp/out")"
grep -q "^line 1 (scene.png): action /m: executed \"turned.png\"" "$tmp/out" || fail "bad runs: line 1 is not named: $(cat "$tmp/out")"
grep -q "characters; --json has it whole" "$tmp/out" || fail "bad runs: the map is printed whole"
grep -q "missing.png" "$tmp/err" || fail "bad runs: the missing map is not named: $(cat "$tmp/err")"
echo PASS
