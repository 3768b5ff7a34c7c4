#!/bin/bash
# eq-check runs: a run log made by the real pipeline (eq-canon -t, the example policy on the
# canonical image, eq-uncanon), then corrupted at known lines. The audit must single out exactly
# those lines, with the right check, carry on past unreadable records, and exit 0, 1 or 2.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
schema=$src/examples/pick.schema.json
pick=$src/examples/policy/pick_policy.py
python=/usr/bin/python3
data=/usr/lib/python3/dist-packages/skimage/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }

# The generator: one step per observation, run through the real tools.
mkdir -p "$tmp/run/obs" "$tmp/run/t"
n=0
for image in "$scenes"/scene-*.png "$data/coins.png" "$data/chelsea.png"; do
  n=$((n + 1))
  cp "$image" "$tmp/run/obs/$n.png"
  eq-canon -g D4 -t "$tmp/run/t/$n.json" "$tmp/run/obs/$n.png" >"$tmp/canon.png"
  "$pick" <"$tmp/canon.png" >"$tmp/run/canonical-$n.json"
  eq-uncanon -t "$tmp/run/t/$n.json" -s "$schema" <"$tmp/run/canonical-$n.json" >"$tmp/run/executed-$n.json"
done
"$python" - "$tmp/run" "$n" <<'PY'
import json, sys
run, n = sys.argv[1], int(sys.argv[2])
def step(i, inline=True):
    return {"observation": f"obs/{i}.png",
            "transform": json.load(open(f"{run}/t/{i}.json")) if inline else f"t/{i}.json",
            "canonical_action": json.load(open(f"{run}/canonical-{i}.json")),
            "executed_action": json.load(open(f"{run}/executed-{i}.json")),
            "instruction": "pick the brightest block"}
good = [json.dumps(step(i, inline=i % 2 == 1)) for i in range(1, n + 1)]
open(f"{run}/clean.jsonl", "w").write("\n".join(good) + "\n")

lines = []
lines.append(good[0])                                        # 1 ok
r = step(2); r["executed_action"]["pick"][1] += 2.0          # 2 wrong: the pick moved 2 px
lines.append(json.dumps(r))
r = step(3); t = r["transform"]                             # 3 wrong: element (matrices kept)
t["element"] = (t["element"] + 2) % 8
del t["g_est"], t["mirror"]
lines.append(json.dumps(r))
lines.append('{"observation": "obs/1.png", "transform": ')   # 4 unreadable: not JSON
r = step(4); r["observation"] = "obs/none.png"               # 5 unreadable: no such image
lines.append(json.dumps(r))
r = step(5); r["executed_action"]["angle"] += 3.14159        # 6 wrong: angle turned by ~pi
                                                             #   (its period is a full turn)
lines.append(json.dumps(r))
r = step(1); del r["transform"]["to_canonical"]              # 7 unreadable: bad record
lines.append(json.dumps(r))
lines.append(good[3])                                        # 8 ok
r = step(2); r["transform"] = "t/missing.json"               # 9 unreadable: no transform file
lines.append(json.dumps(r))
r = step(5); r["executed_action"]["angle"] += 2 * 3.141592653589793   # 10 ok: a full turn
lines.append(json.dumps(r))
open(f"{run}/corrupt.jsonl", "w").write("\n".join(lines) + "\n")
# Wrong records only, no unreadable one: lines 2 and 4 of this file.
open(f"{run}/wrong.jsonl", "w").write("\n".join([good[0], lines[1], good[2], lines[5]]) + "\n")
PY

# A clean log passes (exit 0), read as a file or from stdin with --root.
status_of eq-check runs -g D4 -s "$schema" "$tmp/run/clean.jsonl"
cat "$tmp/out"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "clean log: exit $status"; }
grep -q "^verdict: pass: all $n records" "$tmp/out" || fail "clean log: no pass verdict"
status_of eq-check runs -g D4 -s "$schema" --root "$tmp/run" <"$tmp/run/clean.jsonl"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "clean log on stdin with --root: exit $status"; }
# Without --root, stdin's paths are relative to the current folder: unreadable.
status_of eq-check runs -g D4 -s "$schema" - <"$tmp/run/clean.jsonl"
[ "$status" -eq 2 ] || fail "stdin without --root: exit $status"
# Audited with another group than the run used, every transform is wrong.
status_of eq-check runs -g C4 -s "$schema" "$tmp/run/clean.jsonl"
[ "$status" -eq 1 ] || fail "another group: exit $status"

# Wrong records: exit 1, exactly lines 2 and 4, stderr empty.
status_of eq-check runs -g D4 -s "$schema" "$tmp/run/wrong.jsonl"
cat "$tmp/out"
[ "$status" -eq 1 ] || fail "wrong log: exit $status, wanted 1"
[ ! -s "$tmp/err" ] || fail "wrong log: stderr not empty"
grep -q "^verdict: FAIL: 2 of 4 records wrong (lines 2, 4)$" "$tmp/out" || fail "wrong log: verdict"
grep -q "^line 2 (obs/2.png): action /pick: executed " "$tmp/out" || fail "line 2 not explained"

# Corrupted log: exit 2 (unreadable records win), every bad line singled out, the rest audited.
status_of eq-check runs -g D4 -s "$schema" --json "$tmp/run/corrupt.jsonl"
[ "$status" -eq 2 ] || fail "corrupt log: exit $status, wanted 2"
[ "$(grep -c "^eq-check: '$tmp/run/corrupt.jsonl' line [0-9]*: " "$tmp/err")" -eq 4 ] ||
  { cat "$tmp/err"; fail "corrupt log: not one stderr line per unreadable record"; }
"$python" - "$tmp/out" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["check"] == "runs" and r["status"] == 2 and r["pass"] is False, r
assert r["records"] == 10 and r["ok"] == 3 and r["wrong"] == 3 and r["unreadable"] == 4, r
got = {f["line"]: (f["status"], sorted({p["check"] + ":" + p.get("what", "") for p in f["problems"]}))
       for f in r["flagged"]}
want = {2: ("wrong", ["action:/pick"]),
        3: ("wrong", ["transform:element"]),
        4: ("unreadable", ["unreadable:"]),
        5: ("unreadable", ["unreadable:"]),
        6: ("wrong", ["action:/angle"]),
        7: ("unreadable", ["unreadable:"]),
        9: ("unreadable", ["unreadable:"])}
assert got == want, got
messages = {f["line"]: f["problems"][0]["message"] for f in r["flagged"]}
assert "not valid JSON" in messages[4], messages[4]
assert "none.png" in messages[5], messages[5]
assert "to_canonical" in messages[7], messages[7]
assert "missing.json" in messages[9], messages[9]
pick = [f for f in r["flagged"] if f["line"] == 2][0]["problems"][0]
assert abs(pick["distance"] - 2.0) < 1e-9, pick
PY
status_of eq-check runs -g D4 -s "$schema" "$tmp/run/corrupt.jsonl"
grep -q "^verdict: TROUBLE: 4 of 10 records unreadable (lines 4, 5, 7, 9), 3 wrong (lines 2, 3, 6)$" \
  "$tmp/out" || { cat "$tmp/out"; fail "corrupt log: verdict line"; }

# Trouble before any record: no log, no schema.
status_of eq-check runs -g D4 -s "$schema" "$tmp/run/none.jsonl"
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "missing log: exit $status"
grep -q "none.jsonl" "$tmp/err" || fail "missing log: not named"
status_of eq-check runs -g D4 "$tmp/run/clean.jsonl"
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "no schema: exit $status"
grep -q "needs an action schema" "$tmp/err" || fail "no schema: message"
echo "eq-check runs: all good"
