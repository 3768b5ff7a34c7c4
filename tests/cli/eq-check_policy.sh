#!/bin/bash
# eq-check policy: an equivariant toy policy passes raw and wrapped (exit 0); the example
# pick policy, which is not equivariant, fails with --raw (exit 1) and passes wrapped; the
# protocol's options ({} file argument, --policy-format, --instruction, --no-cache, --json).
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
schema=$src/examples/pick.schema.json
pick=$src/examples/policy/pick_policy.py
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }

# The toy: the centroid of the brightest object, an invariant gripper command, and the
# instruction echoed back. Equivariant under every grid permutation of a square image. It reads
# the image from stdin, or from the file named by its first argument.
cat >"$tmp/centroid.py" <<PY
#!/usr/bin/python3
import json, os, sys
sys.path.insert(0, "$src/examples/policy")
import pick_policy
data = open(sys.argv[1], "rb").read() if len(sys.argv) > 1 else sys.stdin.buffer.read()
rows, cols = pick_policy.brightest_object(pick_policy.decode_image(data))
print(json.dumps({"pick": [cols.mean(), rows.mean()], "gripper": "close",
                  "said": os.environ.get("EQ_INSTRUCTION", "")}))
PY
chmod +x "$tmp/centroid.py"
fields=(-f /pick=pixel_point -f /gripper=invariant -f /said=invariant)

for group in C4 D4; do
  for mode in --raw ""; do
    status_of eq-check policy -g "$group" "${fields[@]}" $mode "$scenes/scene-a.png" "$scenes/scene-b.png" \
      -- "$tmp/centroid.py"
    [ "$status" -eq 0 ] || { cat "$tmp/out" "$tmp/err"; fail "toy policy $group $mode: exit $status"; }
    grep -q "^verdict: pass" "$tmp/out" || fail "toy policy $group $mode: no pass verdict"
  done
done
cat "$tmp/out"

# The example policy: not equivariant as it is, equivariant wrapped.
status_of eq-check policy -g C4 -s "$schema" --raw "$scenes/scene-a.png" -- "$pick"
cat "$tmp/out"
[ "$status" -eq 1 ] || fail "raw pick policy: exit $status, wanted 1"
[ ! -s "$tmp/err" ] || fail "raw pick policy: stderr not empty"
grep -q "^verdict: FAIL: not equivariant" "$tmp/out" || fail "raw pick policy: no FAIL verdict"
grep -q "^worst /angle: " "$tmp/out" || fail "raw pick policy: no worst case for /angle"
for scene in "$scenes"/scene-*.png; do
  status_of eq-check policy -g C4 -s "$schema" "$scene" -- "$pick"
  [ "$status" -eq 0 ] || { cat "$tmp/out" "$tmp/err"; fail "wrapped pick policy on $scene: exit $status"; }
done
cat "$tmp/out"

# JSON report of the raw check.
status_of eq-check policy -g C4 -s "$schema" --raw --json "$scenes/scene-c.png" -- "$pick"
[ "$status" -eq 1 ] || fail "--json raw: exit $status"
"$python" - "$tmp/out" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["check"] == "policy" and r["mode"] == "raw" and r["pass"] is False, r
assert r["images"] == 1 and r["cases"] == 4 and r["policy_runs"] == 5, r
pick, angle = r["fields"]
assert pick["path"] == "/pick" and pick["unit"] == "px" and pick["tolerance"] == 1e-6, pick
assert angle["path"] == "/angle" and angle["unit"] == "rad" and angle["beyond"] > 0, angle
assert angle["worst"]["image"].endswith("scene-c.png") and 0 <= angle["worst"]["element"] < 4
assert 0 <= angle["within"] < 1 and angle["max"] >= angle["p95"] >= 0, angle
PY

# The {} argument: the image comes as a file, stdin is /dev/null.
status_of eq-check policy -g C4 "${fields[@]}" --raw "$scenes/scene-b.png" -- "$tmp/centroid.py" "{}"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "{} argument: exit $status"; }

# The policy format and the instruction.
status_of eq-check policy -g C4 "${fields[@]}" --policy-format pnm --instruction "pick the block" \
  --json "$scenes/scene-a.png" -- "$tmp/centroid.py"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "pnm + instruction: exit $status"; }
"$python" - "$tmp/out" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
said = [f for f in r["fields"] if f["path"] == "/said"][0]
assert said["worst"]["found"] == "pick the block", said
assert r["policy_runs"] == 1 and r["cache_hits"] == 4, r  # every canonical image is the same
PY
status_of eq-check policy -g C4 "${fields[@]}" --no-cache --json "$scenes/scene-a.png" -- "$tmp/centroid.py"
"$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["policy_runs"]==5 and r["cache_hits"]==0, r' "$tmp/out"

# An inexact group: the default pixel tolerance is 1 px.
status_of eq-check policy -g C8 --canvas diagonal -f /pick=pixel_point --json "$scenes/scene-a.png" \
  -- "$tmp/centroid.py"
"$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["fields"][0]["tolerance"]==1.0, r' "$tmp/out"
echo "eq-check policy: all good"
