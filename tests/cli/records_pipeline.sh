#!/usr/bin/env bash
# Record streams through the whole tool chain: eq-score --records adds the same transform as
# eq-canon --records; eq-uncanon --records maps the canonical actions back to the inputs'
# (the input records are the oracle); GNU parallel --pipe gives the serial output.
set -u
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
[ -f /usr/lib/python3/dist-packages/skimage/data/chelsea.png ] || {
  echo "SKIP: python3-skimage is not installed" >&2; exit 77; }

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

"$py" "$here/records_fixture.py" make "$tmp/in" || exit 1
mkdir "$tmp/o"
"$EQ_BIN/eq-canon" --records -f /action/pick=pixel_point -O "$tmp/o" "$tmp/in/records.jsonl" \
  >"$tmp/canon.jsonl" || { echo "FAIL eq-canon"; exit 1; }

# eq-score: the input records with the same "eq" eq-canon chose, nothing else changed.
"$EQ_BIN/eq-score" --records -j 2 "$tmp/in/records.jsonl" >"$tmp/score.jsonl"
check "eq-score: status" "0" "$?"
check "eq-score vs eq-canon" "ok" "$("$py" - "$tmp/in/records.jsonl" "$tmp/score.jsonl" "$tmp/canon.jsonl" <<'PY'
import json, sys
ins, scores, canons = ([json.loads(l) for l in open(p)] for p in sys.argv[1:4])
for i, s, c in zip(ins, scores, canons):
    eq = s.pop("eq")
    if s != i or list(s) != list(i):
        print("fields changed:", s); sys.exit()
    if eq != c["eq"]:
        print("eq differs:", eq, c["eq"]); sys.exit()
print("ok")
PY
)"

# eq-uncanon --records: the canonical picks mapped back are the input picks.
"$EQ_BIN/eq-uncanon" --records -f /action/pick=pixel_point "$tmp/canon.jsonl" >"$tmp/back.jsonl"
check "eq-uncanon: status" "0" "$?"
check "eq-uncanon round trip" "ok" "$("$py" - "$tmp/in/records.jsonl" "$tmp/back.jsonl" <<'PY'
import json, sys
ins, backs = ([json.loads(l) for l in open(p)] for p in sys.argv[1:3])
if len(ins) != len(backs) or not ins:
    print("counts", len(ins), len(backs)); sys.exit()
for i, b in zip(ins, backs):
    want, got = i["action"]["pick"], b["action"]["pick"]
    if max(abs(w - g) for w, g in zip(want, got)) > 1e-9:
        print("pick", got, "want", want); sys.exit()
    if list(b) != ["id", "image", "height", "action", "z", "eq"]:
        print("keys", list(b)); sys.exit()
print("ok")
PY
)"
# ... and --inverse maps the input records' picks into the canonical frame, as eq-canon did.
"$py" -c '
import json, sys
for i, c in zip(open(sys.argv[1]), open(sys.argv[2])):
    r = json.loads(i); r["eq"] = json.loads(c)["eq"]; print(json.dumps(r))' \
  "$tmp/in/records.jsonl" "$tmp/canon.jsonl" >"$tmp/with_eq.jsonl"
"$EQ_BIN/eq-uncanon" --records --inverse -f /action/pick=pixel_point "$tmp/with_eq.jsonl" |
  "$py" -c 'import json,sys; [print(json.loads(l)["action"]["pick"]) for l in sys.stdin]' >"$tmp/inv"
"$py" -c 'import json,sys; [print(json.loads(l)["action"]["pick"]) for l in open(sys.argv[1])]' \
  "$tmp/canon.jsonl" >"$tmp/fwd"
cmp -s "$tmp/inv" "$tmp/fwd" || { echo "FAIL eq-uncanon --inverse differs from eq-canon's action"; fail=1; }

# --records FILE, the spelling eq-check and eq-fit share, reads the same stream as the flag with
# the stream given as the positional input (the older spelling).
mkdir "$tmp/o2"
"$EQ_BIN/eq-canon" -f /action/pick=pixel_point -O "$tmp/o2" --records "$tmp/in/records.jsonl" \
  >"$tmp/canon2.jsonl" 2>/dev/null
check "eq-canon --records FILE: status" "0" "$?"
cmp -s "$tmp/canon.jsonl" "$tmp/canon2.jsonl" || { echo "FAIL eq-canon --records FILE: other records"; fail=1; }
diff -r "$tmp/o" "$tmp/o2" >/dev/null || { echo "FAIL eq-canon --records FILE: other images"; fail=1; }
"$EQ_BIN/eq-score" -j 2 --records "$tmp/in/records.jsonl" >"$tmp/score2.jsonl"
cmp -s "$tmp/score.jsonl" "$tmp/score2.jsonl" || { echo "FAIL eq-score --records FILE differs"; fail=1; }
"$EQ_BIN/eq-uncanon" -f /action/pick=pixel_point --records "$tmp/canon.jsonl" >"$tmp/back2.jsonl"
cmp -s "$tmp/back.jsonl" "$tmp/back2.jsonl" || { echo "FAIL eq-uncanon --records FILE differs"; fail=1; }
for tool in eq-canon eq-score eq-uncanon; do
  "$EQ_BIN/$tool" --records "$tmp/in/records.jsonl" "$tmp/canon.jsonl" >"$tmp/out" 2>"$tmp/err"
  check "$tool: named twice: status" "2" "$?"
  check "$tool: named twice: stdout" "" "$(cat "$tmp/out")"
  check "$tool: named twice: message" \
    "$tool: the record stream is named twice: --records '$tmp/in/records.jsonl' and '$tmp/canon.jsonl'" \
    "$(head -n 1 "$tmp/err")"
done

# -s's old spelling in eq-canon, --action-schema, is still read, and is still a record option.
"$EQ_BIN/eq-canon" --action-schema '{"fields":[]}' "$tmp/in/records.jsonl" >"$tmp/out" 2>"$tmp/err"
check "--action-schema without --records: status" "2" "$?"
check "--action-schema without --records: stdout" "" "$(cat "$tmp/out")"
check "--action-schema without --records: message" \
  "eq-canon: --action-schema needs --records (it applies to record streams)" "$(head -n 1 "$tmp/err")"

# eq-uncanon --records refuses -t and records without "eq".
echo '{"action":{"pick":[1,2]}}' | "$EQ_BIN/eq-uncanon" --records -f /action/pick=pixel_point \
  >"$tmp/out" 2>"$tmp/err"
check "no eq: status" "2" "$?"
check "no eq: stdout" "" "$(cat "$tmp/out")"
check "no eq: message" "eq-uncanon: standard input line 1: the record has no \"eq\" transform record" \
  "$(cat "$tmp/err")"

# GNU parallel: split the stream on lines, canonicalize the pieces, keep the order (-k).
if command -v parallel >/dev/null; then
  mkdir "$tmp/par"
  parallel --pipe -N 1 -k -j 2 "$EQ_BIN/eq-canon" --records --root "$tmp/in" \
    -f /action/pick=pixel_point -O "$tmp/par" <"$tmp/in/records.jsonl" >"$tmp/par.jsonl"
  check "parallel: status" "0" "$?"
  cmp -s "$tmp/canon.jsonl" "$tmp/par.jsonl" || { echo "FAIL parallel output differs from serial"; fail=1; }
  diff -r "$tmp/o" "$tmp/par" >/dev/null || { echo "FAIL parallel images differ from serial"; fail=1; }
else
  echo "SKIP: the GNU parallel part needs GNU parallel (Debian package parallel)" >&2
  [ "$fail" -eq 0 ] && exit 77  # a part that cannot run is a skip, not a pass
fi

exit $fail
