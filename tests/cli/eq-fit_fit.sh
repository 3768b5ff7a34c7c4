#!/usr/bin/env bash
# eq-fit's fits: the same images from a folder, a frame stream and a record stream give the
# same model byte for byte, twice; the report is one JSON line on stdout with the figures of
# the model's "training"; eq-score, eq-canon and eq-check load the model; a fit on upright
# photographs turns their turned copies back upright.
set -u
fit="$EQ_BIN/eq-fit"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME COMMAND...: the command must succeed
  local name=$1
  shift
  if ! "$@" >"$tmp/check.out" 2>"$tmp/check.err"; then
    echo "FAIL $name"; sed 's/^/  /' "$tmp/check.err" | head -n 5; fail=1
  fi
}
data=/usr/lib/python3/dist-packages/skimage/data
mkdir "$tmp/up" "$tmp/sub"
for f in astronaut camera coffee chelsea coins moon page text; do
  cp "$data/$f.png" "$tmp/up/$f.png"
done
ls "$tmp/up" >"$tmp/names"

# The same images three ways, in the same order (folder order is byte order of the names).
"$fit" --model "$tmp/folder.json" --held-out 0.25 "$tmp/up" >"$tmp/folder.out" 2>"$tmp/err" ||
  { echo "FAIL folder fit: $(cat "$tmp/err")"; fail=1; }
while read -r f; do cat "$tmp/up/$f"; done <"$tmp/names" | \
  "$fit" --model "$tmp/stream.json" --held-out 0.25 >"$tmp/stream.out" 2>"$tmp/err" ||
  { echo "FAIL stream fit: $(cat "$tmp/err")"; fail=1; }
while read -r f; do printf '{"image": "../up/%s", "label": 1}\n' "$f"; done <"$tmp/names" >"$tmp/sub/r.jsonl"
"$fit" --model "$tmp/records.json" --held-out 0.25 --records "$tmp/sub/r.jsonl" >/dev/null 2>"$tmp/err" ||
  { echo "FAIL records fit: $(cat "$tmp/err")"; fail=1; }
sed 's#\.\./up/##' "$tmp/sub/r.jsonl" | \
  "$fit" --model "$tmp/root.json" --held-out 0.25 --records - --root "$tmp/up" >/dev/null 2>"$tmp/err" ||
  { echo "FAIL records fit with --root: $(cat "$tmp/err")"; fail=1; }
"$fit" --model "$tmp/again.json" --held-out 0.25 "$tmp/up" >/dev/null 2>&1
for m in stream records root again; do
  cmp -s "$tmp/folder.json" "$tmp/$m.json" || { echo "FAIL the $m model differs from the folder's"; fail=1; }
done
[ ! -s "$tmp/err" ] || { echo "FAIL stderr: $(cat "$tmp/err")"; fail=1; }

# The report: one line, the model's training figures plus model and group.
[ "$(wc -l <"$tmp/folder.out")" -eq 1 ] || { echo "FAIL the report is not one line"; fail=1; }
/usr/bin/python3 - "$tmp/folder.out" "$tmp/folder.json" <<'EOF2' || fail=1
import json, sys
report = json.loads(open(sys.argv[1]).read())
model = json.loads(open(sys.argv[2]).read())
problems = []
if sorted(model) != ["features", "format", "group", "training", "version", "weights"]:
    problems.append(f"model keys {sorted(model)}")
if model["format"] != "eq-fitted-scorer" or model["version"] != 1 or model["group"] != "C4":
    problems.append("format, version or group")
if model["features"] != {"thumbnail": 12, "cells": 4, "orientations": 8}:
    problems.append(f"features {model['features']}")
if len(model["weights"]) != 12 * 12 + 4 * 4 * 8:
    problems.append(f"{len(model['weights'])} weights")
for key, value in model["training"].items():
    if report.get(key) != value:
        problems.append(f"report {key} = {report.get(key)}, model {value}")
if report["images"] != 8 or report["train_images"] + report["held_out_images"] != 8:
    problems.append(f"sizes {report['images']} {report['train_images']} {report['held_out_images']}")
if report["train_images"] < 1 or report["train_identity_rate"] != 1.0:
    problems.append(f"train identity rate {report['train_identity_rate']}")
if report["model"].split("/")[-1] != "folder.json" or report["group"] != "C4":
    problems.append("model or group in the report")
if not report["converged"] or report["seed"] != 1 or report["held_out_fraction"] != 0.25:
    problems.append("converged, seed or fraction")
for p in problems:
    print("FAIL", p)
sys.exit(1 if problems else 0)
EOF2

# Another seed is another split, so another model.
"$fit" --model "$tmp/seed.json" --held-out 0.25 --seed 7 "$tmp/up" >"$tmp/seed.out" 2>&1
cmp -s "$tmp/folder.json" "$tmp/seed.json" && { echo "FAIL --seed 7 gave the same model"; fail=1; }

# The tools load it. Trained on all eight upright photos, it turns every turned copy back:
# eq-score's g_est of frame k of the C4 orbit is k.
"$fit" --model "$tmp/all.json" --held-out 0 "$tmp/up" >/dev/null
for f in astronaut camera chelsea coins; do
  "$EQ_BIN/eq-orbit" -g C4 "$tmp/up/$f.png" | "$EQ_BIN/eq-score" -m "fitted:$tmp/all.json" >"$tmp/scores.jsonl" ||
    { echo "FAIL eq-score -m fitted on $f"; fail=1; }
  got=$(/usr/bin/python3 -c 'import json,sys; print(" ".join(str(json.loads(l)["g_est"]) for l in open(sys.argv[1])))' "$tmp/scores.jsonl")
  [ "$got" = "0 1 2 3" ] || { echo "FAIL g_est of the turned $f: $got, not 0 1 2 3"; fail=1; }
  grep -q "\"scorer\":\"fitted:$tmp/all.json\"" "$tmp/scores.jsonl" || { echo "FAIL the records do not name the scorer"; fail=1; }
done
check "eq-canon -m fitted" "$EQ_BIN/eq-canon" -m "fitted:$tmp/all.json" -t "$tmp/t.json" -o png "$tmp/up/chelsea.png"
check "eq-check canon -m fitted" "$EQ_BIN/eq-check" canon -m "fitted:$tmp/all.json" "$tmp/up/chelsea.png" "$tmp/up/coins.png"
"$EQ_BIN/eq-canon" -m "fitted:$tmp/none.json" "$tmp/up/chelsea.png" >"$tmp/out" 2>"$tmp/err"
[ $? -eq 2 ] && [ ! -s "$tmp/out" ] && grep -q "^eq-canon: cannot open the model '$tmp/none.json'" "$tmp/err" ||
  { echo "FAIL eq-canon with a missing model: $(cat "$tmp/err")"; fail=1; }
"$EQ_BIN/eq-score" --list-scorers | grep -q '^fitted:MODEL	' || { echo "FAIL --list-scorers"; fail=1; }

# D4 with finer bins, and an inexact group (C8): fits and scores.
check "eq-fit -g D4" "$fit" -g D4 --orientations 16 --held-out 0 --model "$tmp/d4.json" "$tmp/up"
check "eq-fit -g C8" "$fit" -g C8 --canvas diagonal --disk-mask --held-out 0 --model "$tmp/c8.json" "$tmp/up"
check "eq-score -g C8 -m fitted" "$EQ_BIN/eq-score" -g C8 --canvas diagonal --disk-mask -m "fitted:$tmp/c8.json" "$tmp/up/coins.png"
grep -q '"group":"D4"' "$tmp/d4.json" || { echo "FAIL the D4 model's group"; fail=1; }

exit $fail
