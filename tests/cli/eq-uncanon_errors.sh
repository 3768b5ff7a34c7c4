#!/usr/bin/env bash
# eq-uncanon's failures: status 2, one "eq-uncanon: " line naming the bad value (plus the
# "Try" line for usage errors), and nothing on stdout.
set -u
tool="$EQ_BIN/eq-uncanon"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# expect LINES WANT INPUT ARGS...: run with INPUT on stdin; LINES is 1, or 2 for a usage error.
expect() {
  local lines=$1 want=$2 input=$3
  shift 3
  printf '%s' "$input" | "$tool" "$@" >"$tmp/out" 2>"$tmp/err"
  local status=$? first
  first=$(head -n 1 "$tmp/err")
  local name="eq-uncanon $*"
  [ "$status" -eq 2 ] || { echo "FAIL $name: status $status, not 2"; fail=1; }
  [ ! -s "$tmp/out" ] || { echo "FAIL $name: stdout: $(cat "$tmp/out")"; fail=1; }
  case "$first" in
    "eq-uncanon: "*"$want"*) ;;
    *) printf 'FAIL %s\n  want: eq-uncanon: ...%s...\n  got:  %s\n' "$name" "$want" "$first"; fail=1 ;;
  esac
  [ "$(wc -l <"$tmp/err")" -eq "$lines" ] || { echo "FAIL $name: stderr has $(wc -l <"$tmp/err") lines"; cat "$tmp/err"; fail=1; }
  if [ "$lines" -eq 2 ] && [ "$(tail -n 1 "$tmp/err")" != "Try 'eq-uncanon --help' for more information." ]; then
    echo "FAIL $name: no Try line"; fail=1
  fi
}

good='{"group":"C4","element":1,"canvas":"square","fill":0,"input_size":[4,4],"canonical_size":[4,4],"exact":true,"to_canonical":[[0,1,0],[-1,0,3]],"from_canonical":[[0,-1,3],[1,0,0]]}'
printf '%s\n' "$good" >"$tmp/t.json"
t=(-t "$tmp/t.json")
ok='{"pick":[1,0]}
'

# Bad actions.
expect 1 "standard input is not valid JSON: parse error at line 1" 'nope' "${t[@]}" -f /pick=pixel_point
expect 1 "standard input is not valid JSON: parse error at line 2" '{"pick": [1,
' "${t[@]}" -f /pick=pixel_point
expect 1 "standard input line 1: the action has no /pick" '{"pik":[1,0]}' "${t[@]}" -f /pick=pixel_point
expect 1 '/pick must be [x, y] numbers, not "abc"' '{"pick":"abc"}' "${t[@]}" -f /pick=pixel_point
expect 1 '/pick must be [x, y] numbers, not [1,2,3]' '{"pick":[1,2,3]}' "${t[@]}" -f /pick=pixel_point
expect 1 '/a must be a number, not [1]' '{"a":[1]}' "${t[@]}" -f /a=planar_angle
expect 1 "the action has no /s/1/xy" '{"s":[{"xy":[1,0]},{}]}' "${t[@]}" -f '/s/*/xy=pixel_point'
expect 1 "cannot open '$tmp/none.json': No such file or directory" "" "${t[@]}" -f /pick=pixel_point "$tmp/none.json"

# Bad fields and schemas.
expect 1 "unknown field type 'pixel_piont' (did you mean 'pixel_point'?)" "$ok" "${t[@]}" -f /pick=pixel_piont
expect 1 "the pointer 'pick' must start with '/'" "$ok" "${t[@]}" -f pick=pixel_point
expect 1 "the pointer '/a~2' has a '~' not followed by '0' or '1'" "$ok" "${t[@]}" -f '/a~2=pixel_point'
expect 1 "\"units\" must be \"rad\" or \"deg\", not \"grad\"" "$ok" "${t[@]}" -f /a=planar_angle,units=grad
expect 1 "planar_angle has no attribute \"unit\" (did you mean 'units'?)" "$ok" "${t[@]}" -f /a=planar_angle,unit=deg
expect 1 "the field '/pick' must be POINTER=TYPE" "$ok" "${t[@]}" -f /pick
expect 1 "cannot open the schema '$tmp/s.json'" "$ok" "${t[@]}" -s "$tmp/s.json"
expect 1 "the inline schema is not valid JSON" "$ok" "${t[@]}" -s '{"fields": ['
expect 1 "the inline schema has an unknown key \"felds\" (did you mean 'fields'?)" "$ok" "${t[@]}" -s '{"felds": []}'
expect 1 "the inline schema has no \"fields\"" "$ok" "${t[@]}" -s '{"name": "empty"}'
expect 1 "two fields of the schema name the same value, /pick and /pick" "$ok" "${t[@]}" -f /pick=pixel_point -s '{"fields":[{"path":"/pick","type":"pixel_point"}]}'

# Bad transforms: nothing is read or written.
expect 1 "cannot open the transform '$tmp/missing.json': No such file or directory" "$ok" -t "$tmp/missing.json" -f /pick=pixel_point
printf 'not json\n' >"$tmp/bad.json"
expect 1 "the transform '$tmp/bad.json' is not valid JSON" "$ok" -t "$tmp/bad.json" -f /pick=pixel_point
from=',"from_canonical":[[0,-1,3],[1,0,0]]'
printf '%s\n' "${good/"$from"/}" >"$tmp/nofrom.json"
expect 1 "the transform '$tmp/nofrom.json' line 1: the transform record has no \"from_canonical\"" "$ok" -t "$tmp/nofrom.json" -f /pick=pixel_point
printf '%s\n' "${good/"$from"/,\"from_canonical\":[[0,-1,3],[1,0,1]]}" >"$tmp/mismatch.json"
expect 1 "\"from_canonical\" is not the inverse of \"to_canonical\"" "$ok" -t "$tmp/mismatch.json" -f /pick=pixel_point
printf '%s\n' "${good/C4/Q4}" >"$tmp/group.json"
expect 1 "unknown group 'Q4'" "$ok" -t "$tmp/group.json" -f /pick=pixel_point
printf '%s\n%s\n' "$good" '{"group":"C4"}' >"$tmp/line2.jsonl"
expect 1 "the transform '$tmp/line2.jsonl' line 2: the transform record has no \"element\"" "$ok" -t "$tmp/line2.jsonl" -f /pick=pixel_point
printf '\n' >"$tmp/empty.json"
expect 1 "the transform '$tmp/empty.json' holds no transform record" "$ok" -t "$tmp/empty.json" -f /pick=pixel_point

# Usage errors.
expect 2 "--transform is required" "$ok" -f /pick=pixel_point
expect 2 "no fields to map: give --preset NAME, -s SCHEMA or -f POINTER=TYPE" "$ok" "${t[@]}"
expect 2 "the transform and the actions cannot both come from standard input" "$ok" -t - -f /pick=pixel_point
expect 2 "--bogus" "$ok" "${t[@]}" -f /pick=pixel_point --bogus

exit $fail
