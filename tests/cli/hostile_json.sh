#!/bin/bash
# Hostile JSON (deeply nested, huge, out-of-range numbers, invalid UTF-8, NUL bytes) in every
# place a tool reads JSON: transform records (-t), score streams (--scores), action schemas
# (-s, -f) and actions. Each is refused with one clear message and exit status 2 before it is
# parsed or kept (json_limits.hpp: depth 64, 64 MiB per document).
set -u
. "$(dirname "$0")/hostile_common.inc"
scene=$src/examples/scenes/scene-a.png
eq-canon -g C4 -t "$tmp/t.json" "$scene" >/dev/null || { echo "FAIL: no record to start from" >&2; exit 1; }

"$python" - "$tmp" <<'PY'
import json, sys
out = sys.argv[1]
def save(name, data):
    open(f"{out}/{name}", "wb").write(data if isinstance(data, bytes) else data.encode())
record = json.load(open(f"{out}/t.json"))
deep = "[" * 100000 + "]" * 100000
save("deep.json", json.dumps(dict(record, note="NOTE")).replace('"NOTE"', deep))
save("deep65.json", json.dumps(dict(record, note="NOTE")).replace('"NOTE"', "[" * 65 + "]" * 65))
save("deep64.json", json.dumps(dict(record, note="NOTE")).replace('"NOTE"', "[" * 63 + "]" * 63))
save("brackets_in_string.json", json.dumps(dict(record, note="[" * 1000)))
save("huge.json", json.dumps(dict(record, note="x" * (65 << 20))))
save("utf8.json", json.dumps(record)[:-1].encode() + b', "note": "\xff\xfe"}')
save("nul.json", json.dumps(record)[:-1].encode() + b', "note": "a\x00b"}')
save("overflow.json", json.dumps(record).replace('"element": %d' % record["element"], '"element": 1e999'))
save("bigint.json", json.dumps(record).replace('"element": %d' % record["element"], '"element": 18446744073709551616'))
save("deep_scores.jsonl", "[" * 70 + "]" * 70 + "\n")
save("huge_scores.jsonl", "[" + "1," * (33 << 20) + "1]\n")
save("overflow_scores.jsonl", "[1e999, 1, 2, 3]\n")
save("nan_scores.jsonl", "[NaN, 1, 2, 3]\n")
save("deep.schema.json", '{"fields": ' + "[" * 200 + "]" * 200 + "}")
save("deep_action.json", '{"pick": ' + "[" * 100000 + "]" * 100000 + "}\n")
PY

# eq-uncanon reads its transform when the first action arrives: give it one.
stdin=$tmp/action.json
echo '{"pick": [1, 2]}' >"$stdin"
expect 2 record-deep "'$tmp/deep.json' line 1 nests arrays and objects deeper than 64 levels (at byte" \
  eq-uncanon -t "$tmp/deep.json" -f /pick=pixel_point
expect 2 record-depth-65 "deeper than 64 levels" eq-uncanon -t "$tmp/deep65.json" -f /pick=pixel_point
stdout_ok=1
# 64 levels in all (the record's object and 63 arrays) is within the limit: the action maps.
if eq-uncanon -t "$tmp/deep64.json" -f /pick=pixel_point <"$stdin" >"$tmp/out" 2>"$tmp/err" &&
   eq-uncanon -t "$tmp/brackets_in_string.json" -f /pick=pixel_point <"$stdin" >/dev/null 2>&1; then
  echo "ok   record-depth-64: accepted, as are brackets inside strings"
else
  echo "FAIL record-depth-64: refused: $(cat "$tmp/err")" >&2
  failures=$((failures + 1))
fi
stdout_ok=
expect 2 record-huge "'$tmp/huge.json' line 1 is longer than the limit of 67108864 bytes of JSON" \
  eq-uncanon -t "$tmp/huge.json" -f /pick=pixel_point
expect 2 record-invalid-utf8 "is not valid JSON" eq-uncanon -t "$tmp/utf8.json" -f /pick=pixel_point
expect 2 record-nul-byte "is not valid JSON" eq-uncanon -t "$tmp/nul.json" -f /pick=pixel_point
expect 2 record-number-overflow "is not valid JSON: number overflow" eq-uncanon -t "$tmp/overflow.json" -f /pick=pixel_point
expect 2 record-bigint "element" eq-uncanon -t "$tmp/bigint.json" -f /pick=pixel_point
stdin=/dev/null

expect 2 scores-deep "'$tmp/deep_scores.jsonl' line 1 nests arrays and objects deeper than 64 levels" \
  eq-canon -g C4 --scores "$tmp/deep_scores.jsonl" "$scene"
expect 2 scores-huge-line "'$tmp/huge_scores.jsonl' line 1 is longer than the limit of 67108864 bytes of JSON" \
  eq-canon -g C4 --scores "$tmp/huge_scores.jsonl" "$scene"
expect 2 scores-overflow "'$tmp/overflow_scores.jsonl' line 1 is not valid JSON: number overflow" \
  eq-canon -g C4 --scores "$tmp/overflow_scores.jsonl" "$scene"
expect 2 scores-nan "'$tmp/nan_scores.jsonl' line 1 is not valid JSON" \
  eq-canon -g C4 --scores "$tmp/nan_scores.jsonl" "$scene"

expect 2 schema-deep "deeper than 64 levels" eq-uncanon -t "$tmp/t.json" -s "$tmp/deep.schema.json"
expect 2 inline-schema-deep "deeper than 64 levels" eq-uncanon -t "$tmp/t.json" \
  -s "{\"fields\": $(printf '[%.0s' $(seq 100))$(printf ']%.0s' $(seq 100))}"
expect 2 shorthand-deep "deeper than 64 levels" eq-uncanon -t "$tmp/t.json" \
  -f "/pick=pixel_point,x=$(printf '[%.0s' $(seq 100))$(printf ']%.0s' $(seq 100))"
stdin=$tmp/deep_action.json
expect 2 action-deep "line 1 nests arrays and objects deeper than 64 levels" \
  eq-uncanon -t "$tmp/t.json" -f /pick=pixel_point
stdin=/dev/null
finish
