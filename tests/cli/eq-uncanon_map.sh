#!/usr/bin/env bash
# eq-uncanon maps actions with a hand-written transform record; every expected value below is
# computed by hand in the comments.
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

# C4 element 1 on a 4x4 image, centre (1.5, 1.5): to_canonical (x, y) -> (y, 3 - x), so
# from_canonical (u, v) -> (3 - v, u); its linear part turns vectors (a, b) -> (-b, a) and
# angles by -90 degrees.
cat >"$tmp/r1.json" <<'JSON'
{"group":"C4","element":1,"g_est":3,"canvas":"square","fill":0,"input_size":[4,4],
 "canonical_size":[4,4],"exact":true,
 "to_canonical":[[0,1,0],[-1,0,3]],"from_canonical":[[0,-1,3],[1,0,0]]}
JSON
# D4 element 4, the mirror f of x about the centre: (x, y) -> (3 - x, y), its own inverse.
printf '%s\n' '{"group":"D4","element":4,"canvas":"square","fill":0,"input_size":[4,4],"canonical_size":[4,4],"exact":true,"to_canonical":[[-1,0,3],[0,1,0]],"from_canonical":[[-1,0,3],[0,1,0]]}' >"$tmp/f.json"

fields=(-f /pick=pixel_point -f /place=pixel_point,order=yx -f /push=pixel_vector
        -f /angle=planar_angle,units=deg -f /theta=planar_angle -f /gripper=invariant)
action='{"z":"first","pick":[1,0],"place":[0,2],"push":[1,0],"angle":90,"theta":0,"gripper":1,"extra":{"b":[1,0]}}'

# pick (1, 0) -> (3, 1); place [row 0, col 2] = (2, 0) -> (3, 2) = [row 2, col 3];
# push (1, 0) -> (0, 1); 90 deg - 90 = 0; 0 rad - pi/2; the rest passes through in order.
got=$(printf '%s\n' "$action" | "$tool" -t "$tmp/r1.json" "${fields[@]}")
check "quarter turn" \
  '{"z":"first","pick":[3.0,1.0],"place":[2.0,3.0],"push":[0.0,1.0],"angle":0.0,"theta":-1.5707963267948966,"gripper":1,"extra":{"b":[1,0]}}' \
  "$got"

# --inverse maps back into the canonical frame: the round trip returns the input (as floats).
back=$(printf '%s\n' "$got" | "$tool" --inverse -t "$tmp/r1.json" "${fields[@]}")
check "round trip" \
  '{"z":"first","pick":[1.0,0.0],"place":[0.0,2.0],"push":[1.0,0.0],"angle":90.0,"theta":0.0,"gripper":1,"extra":{"b":[1,0]}}' \
  "$back"

# --inverse alone: to_canonical (x, y) -> (y, 3 - x): (3, 1) -> (1, 0).
check "inverse" '{"pick":[1.0,0.0]}' \
  "$(echo '{"pick":[3,1]}' | "$tool" --inverse -t "$tmp/r1.json" -f /pick=pixel_point)"

# The mirror: (1, 0) -> (2, 0); an angle of 30 degrees becomes 180 - 30 = 150.
check "mirror" '{"pick":[2.0,0.0],"angle":150.0}' \
  "$(echo '{"pick":[1,0],"angle":30}' | "$tool" -t "$tmp/f.json" -f /pick=pixel_point -f /angle=planar_angle,units=deg)"

# A flat [x, y, angle, gripper] with slices, and a wrap: 10 - 90 = -80 -> 280 in [0, 360).
check "slices" '{"a":[3.0,1.0,280.0,1]}' \
  "$(echo '{"a":[1,0,10,1]}' | "$tool" -t "$tmp/r1.json" -f '/a=pixel_point,slice=[0,2]' -f '/a=planar_angle,units=deg,slice=[2,3],wrap=[0,360]')"

# Wildcards over a chunk of steps: (1, 0) -> (3, 1), (0, 0) -> (3, 0).
check "wildcard" '{"steps":[{"xy":[3.0,1.0],"t":0},{"xy":[3.0,0.0],"t":1}]}' \
  "$(echo '{"steps":[{"xy":[1,0],"t":0},{"xy":[0,0],"t":1}]}' | "$tool" -t "$tmp/r1.json" -f '/steps/*/xy=pixel_point')"

# A schema file, inline JSON, and -s with -f combined.
printf '%s\n' '{"fields":[{"path":"/pick","type":"pixel_point"}]}' >"$tmp/schema.json"
check "schema file" '{"pick":[3.0,1.0],"angle":0.0}' \
  "$(echo '{"pick":[1,0],"angle":90}' | "$tool" -t "$tmp/r1.json" -s "$tmp/schema.json" -f /angle=planar_angle,units=deg)"
check "inline schema" '{"pick":[3.0,1.0]}' \
  "$(echo '{"pick":[1,0]}' | "$tool" -t "$tmp/r1.json" -s '{"fields":[{"path":"/pick","type":"pixel_point"}]}')"

# One pretty-printed action from a file argument is one action, one output line.
printf '{\n  "pick": [\n    1,\n    0\n  ]\n}\n' >"$tmp/pretty.json"
check "pretty file" '{"pick":[3.0,1.0]}' "$("$tool" -t "$tmp/r1.json" -f /pick=pixel_point "$tmp/pretty.json")"
check "dash" '{"pick":[3.0,1.0]}' "$("$tool" -t "$tmp/r1.json" -f /pick=pixel_point - <"$tmp/pretty.json")"

# The transform may come from stdin when the actions come from a file.
check "transform on stdin" '{"pick":[3.0,1.0]}' \
  "$("$tool" -t - -f /pick=pixel_point "$tmp/pretty.json" <"$tmp/r1.json")"

# A multi-line transform file of one record serves every action.
printf '{"pick":[1,0]}\n{"pick":[0,0]}\n' >"$tmp/two.jsonl"
check "one record, many actions" $'{"pick":[3.0,1.0]}\n{"pick":[3.0,0.0]}' \
  "$("$tool" -t "$tmp/r1.json" -f /pick=pixel_point "$tmp/two.jsonl")"

# --help and --version: stdout, status 0, nothing on stderr.
"$tool" --help >"$tmp/out" 2>"$tmp/err"
check "help status" 0 $?
grep -q '^Usage: eq-uncanon' "$tmp/out" || { echo "FAIL help text"; fail=1; }
grep -q 'planar_angle' "$tmp/out" || { echo "FAIL help lists the field types"; fail=1; }
check "help stderr" "" "$(cat "$tmp/err")"
"$tool" --version >"$tmp/out" 2>"$tmp/err"
check "version status" 0 $?
check "version" "eq-uncanon (eq-tools)" "$(cut -d' ' -f1,2 "$tmp/out")"
check "version stderr" "" "$(cat "$tmp/err")"

exit $fail
