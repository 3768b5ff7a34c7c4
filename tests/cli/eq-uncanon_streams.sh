#!/usr/bin/env bash
# eq-uncanon on JSON Lines: one record per action, matched by position; errors in a stream keep
# the whole lines before them.
set -u
tool="$EQ_BIN/eq-uncanon"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

record() {  # ELEMENT TO FROM: a C4 record of a 4x4 image
  printf '{"group":"C4","element":%s,"canvas":"square","fill":0,"input_size":[4,4],"canonical_size":[4,4],"exact":true,"to_canonical":%s,"from_canonical":%s}\n' "$@"
}
# Element 1: from (u, v) -> (3 - v, u). Element 0: the identity. Element 2, the half turn:
# (u, v) -> (3 - u, 3 - v) both ways; it subtracts 180 degrees from an angle in [0, 180)
# (30 -> -150) and adds 180 to one in [-180, 0) (-150 -> 30 on the way back).
{
  record 1 '[[0,1,0],[-1,0,3]]' '[[0,-1,3],[1,0,0]]'
  record 0 '[[1,0,0],[0,1,0]]' '[[1,0,0],[0,1,0]]'
  echo
  record 2 '[[-1,0,3],[0,-1,3]]' '[[-1,0,3],[0,-1,3]]'
} >"$tmp/records.jsonl"
printf '%s\n' '{"pick":[1,0],"a":30}' '{"pick":[1,0],"a":30}' '' '{"pick":[1,0],"a":30}' >"$tmp/actions.jsonl"

fields=(-f /pick=pixel_point -f /a=planar_angle,units=deg)
expected=$'{"pick":[3.0,1.0],"a":-60.0}\n{"pick":[1.0,0.0],"a":30.0}\n{"pick":[2.0,3.0],"a":-150.0}'
got=$("$tool" -t "$tmp/records.jsonl" "${fields[@]}" "$tmp/actions.jsonl")
check "records per action" "$expected" "$got"

printf '%s\n' "$got" | "$tool" --inverse -t "$tmp/records.jsonl" "${fields[@]}" >"$tmp/back"
check "round trip" $'{"pick":[1.0,0.0],"a":30.0}\n{"pick":[1.0,0.0],"a":30.0}\n{"pick":[1.0,0.0],"a":30.0}' \
  "$(cat "$tmp/back")"

# More actions than records: the error names the line; the lines before it are written whole.
printf '%s\n' '{"pick":[1,0]}' '{"pick":[1,0]}' '{"pick":[1,0]}' '{"pick":[1,0]}' >"$tmp/four.jsonl"
"$tool" -t "$tmp/records.jsonl" -f /pick=pixel_point <"$tmp/four.jsonl" >"$tmp/out" 2>"$tmp/err"
check "too many actions: status" 2 $?
check "too many actions: stdout" 3 "$(wc -l <"$tmp/out")"
check "too many actions: stderr" \
  "eq-uncanon: standard input line 4 has no transform record: the transform '$tmp/records.jsonl' holds 3 records, one per action" \
  "$(cat "$tmp/err")"

# A truncated last line: the first action is written, whole; then status 2.
printf '{"pick":[1,0]}\n{"pick":[1,' | "$tool" -t "$tmp/records.jsonl" -f /pick=pixel_point >"$tmp/out" 2>"$tmp/err"
check "truncated line: status" 2 $?
check "truncated line: stdout" '{"pick":[3.0,1.0]}' "$(cat "$tmp/out")"
case "$(cat "$tmp/err")" in
  "eq-uncanon: standard input line 2 is not valid JSON: "*) ;;
  *) echo "FAIL truncated line: stderr: $(cat "$tmp/err")"; fail=1 ;;
esac

# A missing field on line 2 names the line and the pointer.
printf '%s\n' '{"pick":[1,0]}' '{"pik":[1,0]}' | "$tool" -t "$tmp/records.jsonl" -f /pick=pixel_point >"$tmp/out" 2>"$tmp/err"
check "missing field: status" 2 $?
check "missing field: stdout" 1 "$(wc -l <"$tmp/out")"
check "missing field: stderr" "eq-uncanon: standard input line 2: the action has no /pick" "$(cat "$tmp/err")"

exit $fail
