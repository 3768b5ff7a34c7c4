#!/usr/bin/env bash
# eq-uncanon --preset: worked examples computed by hand from each system's own formulas (in the
# comments), and the refusals (status 2, one message line, empty stdout).
set -u
tool="$EQ_BIN/eq-uncanon"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# near NAME EXPECTED_JSON GOT_JSON: every number within 1e-9 (1e-6 for float32 heights), the
# rest equal.
near() {
  if ! "$py" - "$2" "$3" <<'PY'; then
import json, sys
def same(a, b):
    if isinstance(a, (int, float)) and not isinstance(a, bool):
        return isinstance(b, (int, float)) and abs(a - b) <= 1e-6 * max(1.0, abs(a))
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return a == b
sys.exit(0 if same(json.loads(sys.argv[1]), json.loads(sys.argv[2] or "null")) else 1)
PY
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

# refused NAME WANT ARGS...: status 2, empty stdout, the first stderr line names WANT.
refused() {
  local name=$1 want=$2
  shift 2
  "$tool" "$@" >"$tmp/out" 2>"$tmp/err" <"$tmp/in"
  local status=$?
  [ "$status" -eq 2 ] || { echo "FAIL $name: status $status, not 2"; fail=1; }
  [ ! -s "$tmp/out" ] || { echo "FAIL $name: stdout: $(cat "$tmp/out")"; fail=1; }
  case "$(head -n 1 "$tmp/err")" in
    "eq-uncanon: "*"$want"*) ;;
    *) printf 'FAIL %s\n  want: eq-uncanon: ...%s...\n  got:  %s\n' "$name" "$want" "$(head -n 1 "$tmp/err")"; fail=1 ;;
  esac
}

# --- cliport -----------------------------------------------------------------------------------
# The 160 x 320 Ravens heightmap padded to 320 x 320 at (80, 0); C4 r^1 (CCW as displayed about
# (159.5, 159.5)): observation (x, y) -> canonical (y, 239 - x); from_canonical (u, v) ->
# (239 - v, u). Ravens: x = x_min + col s, y = y_min + row s, s = 0.003125; on the canvas
# x_min = 0.25 - 80 s = 0.
cat >"$tmp/ravens.json" <<'JSON'
{"group":"C4","element":1,"g_est":3,"canvas":"square","fill":0,"input_size":[160,320],
 "canonical_size":[320,320],"exact":true,
 "to_canonical":[[0,1,0],[-1,0,239]],"from_canonical":[[0,-1,239],[1,0,0]]}
JSON
# pose0 at canvas world (0.3125, 0.121875) = canvas pixel (100, 199) -> observation pixel
# (40, 100) -> world (0.25 + 40 s, -0.5 + 100 s) = (0.375, -0.1875); z kept.
# pose1 at canvas world (0.5, 0) = canvas pixel (160, 160) -> observation (79, 160) ->
# (0.496875, 0). Quaternions: invariant. pick [row 199, col 100, 0.3] -> [row 100, col 40, 0.3].
action='{"pose0":[[0.3125,0.121875,0.05],[0,0,0,1]],"pose1":[[0.5,0.0,0.1],[0,0,0.25881904510252074,0.9659258262890683]],"pick":[199,100,0.3],"lang":"pack the block"}'
got=$(printf '%s\n' "$action" | "$tool" --preset cliport -t "$tmp/ravens.json")
near "cliport" '{"pose0":[[0.375,-0.1875,0.05],[0,0,0,1]],"pose1":[[0.496875,0.0,0.1],[0,0,0.25881904510252074,0.9659258262890683]],"pick":[100,40,0.3],"lang":"pack the block"}' "$got"

# And back with --inverse: the input again.
near "cliport round trip" "$action" "$(printf '%s\n' "$got" | "$tool" --preset cliport --inverse -t "$tmp/ravens.json")"

# z re-read from a heightmap of the observation (a PFM, float heights above z_min = 0): 0.07
# everywhere except observation pixel (40, 100), which holds 0.125.
"$py" - "$tmp/height.pfm" <<'PY'
import struct, sys
w, h = 160, 320
rows = [[0.07] * w for _ in range(h)]
rows[100][40] = 0.125
with open(sys.argv[1], "wb") as f:
    f.write(b"Pf\n%d %d\n-1.0\n" % (w, h))
    for row in reversed(rows):  # PFM stores the bottom row first
        f.write(struct.pack("<%df" % w, *row))
PY
got=$(printf '%s\n' "$action" | "$tool" --preset cliport --heightmap "$tmp/height.pfm" -t "$tmp/ravens.json")
near "cliport heightmap" '{"pose0":[[0.375,-0.1875,0.125],[0,0,0,1]],"pose1":[[0.496875,0.0,0.07],[0,0,0.25881904510252074,0.9659258262890683]],"pick":[100,40,0.3],"lang":"pack the block"}' "$got"

# A mirror (D4 element 4) is refused for the quaternions: a handed gripper has no mirror image.
printf '%s\n' '{"group":"D4","element":4,"canvas":"square","fill":0,"input_size":[160,320],"canonical_size":[320,320],"exact":true,"to_canonical":[[-1,0,239],[0,1,0]],"from_canonical":[[-1,0,239],[0,1,0]]}' >"$tmp/mirror.json"
printf '%s\n' "$action" >"$tmp/in"
refused "cliport mirror" "/pose0/1: the transform mirrors the world" --preset cliport -t "$tmp/mirror.json"

# --- pusht -------------------------------------------------------------------------------------
# 96 x 96, C4 r^1: from_canonical (u, v) -> (95 - v, u), a turn about (47.5, 47.5). Env units:
# env = (pixel + 1/2) 512/96, so the centre is env 256 and the env map is the same turn about
# (256, 256): (100, 50) -> offset (-156, -206) -> (206, -156) -> (462, 100); (256, 0) -> offset (0, -256)
# -> (256, 0) -> (512, 256).
printf '%s\n' '{"group":"C4","element":1,"canvas":"square","fill":0,"input_size":[96,96],"canonical_size":[96,96],"exact":true,"to_canonical":[[0,1,0],[-1,0,95]],"from_canonical":[[0,-1,95],[1,0,0]]}' >"$tmp/pusht.json"
got=$(echo '{"action":[[100,50],[256,0]],"obs_step":3}' | "$tool" --preset pusht -t "$tmp/pusht.json")
near "pusht" '{"action":[[462,100],[512,256]],"obs_step":3}' "$got"

# --- rt1 ---------------------------------------------------------------------------------------
# Approximate north-up view: from_canonical of C4 r^1 turns CW as displayed = world -90 about z:
# (x, y) -> (y, -x). rotation_delta: a pure roll r conjugated by Rz(-90) is a roll about
# Rz(-90) x = -y, i.e. pitch -r: (0.2, 0, 0) -> (0, -0.2, 0).
got=$(echo '{"world_vector":[0.1,0.2,0.3],"rotation_delta":[0.2,0,0],"gripper_closedness_action":[1]}' |
  "$tool" --preset rt1 -t "$tmp/pusht.json" 2>"$tmp/err")
near "rt1" '{"world_vector":[0.2,-0.1,0.3],"rotation_delta":[0,-0.2,0],"gripper_closedness_action":[1],"eq_approximate":true}' "$got"
grep -q "^eq-uncanon: the world map is an approximation: RT-1's camera is a perspective view" "$tmp/err" ||
  { echo "FAIL rt1: no approximation warning: $(cat "$tmp/err")"; fail=1; }

# --- openvla-libero ----------------------------------------------------------------------------
# Bounds q01 = -0.5, q99 = 0.5 on the six normalised components (OFT's epsilon 1e-8 ignored in
# these figures, below 1e-7): a = n / 2; world -90: (x, y) -> (y, -x) on positions and on the
# axis-angle delta; re-normalised n = 2 a. Step 2 moves x = 0.9 (n) onto y with the bounds of y
# [-0.1, 0.1]: a = 0.45... n_y = 2 (-0.45 + 0.1) / 0.2 - 1 = -4.5, reported, not clipped.
cat >"$tmp/stats.json" <<'JSON'
{"libero_spatial_no_noops": {"action": {"q01": [-0.5, -0.1, -0.5, -0.5, -0.5, -0.5, 0],
  "q99": [0.5, 0.1, 0.5, 0.5, 0.5, 0.5, 1], "mask": [true, true, true, true, true, true, false]},
  "proprio": {"q01": [0], "q99": [1]}}}
JSON
printf '%s\n' '{"actions":[[0,0,0.2,0.1,0.2,0.3,-1],[0.9,0,0,0,0,0,1]]}' >"$tmp/in"
got=$("$tool" --preset openvla-libero --bounds "$tmp/stats.json" -t "$tmp/pusht.json" <"$tmp/in" 2>"$tmp/err")
# Step 1: x = 0 (a = 0), y = 0 (a = 0), z 0.2; w = (0.05, 0.1, 0.15) -> (0.1, -0.05, 0.15)
# -> n = (0.2, -0.1, 0.3). Step 2: x = 0.45 -> y = -0.45 -> n = -4.5; x = y = 0 -> n = 0 (for x:
# 2 (0 + 0.5) / 1 - 1 = 0).
near "openvla-libero" '{"actions":[[0,0,0.2,0.2,-0.1,0.3,-1],[0,-4.5,0,0,0,0,1]],"eq_out_of_bounds":[{"path":"/actions/1/1","value":-4.5}],"eq_approximate":true}' "$got"
grep -q "^eq-uncanon: standard input line 1: out of bounds after mapping, not clipped: /actions/1/1 = -4\.[45]" "$tmp/err" ||
  { echo "FAIL openvla-libero: no out-of-bounds line: $(cat "$tmp/err")"; fail=1; }
refused "openvla-libero without bounds" "needs bounds: give --bounds FILE" --preset openvla-libero -t "$tmp/pusht.json"

# --- rlbench -----------------------------------------------------------------------------------
# An absolute pose needs the observation's calibration; with one (a top-down view in the Ravens
# layout on 96 x 96 pixels of 1 cm from (0, 0)), from_canonical of r^1 is world +90 about the
# world point at the centre (0.475, 0.475): (0.575, 0.475, 0.8) -> (0.475, 0.575, 0.8), and
# q' = qz q with qz = (0, 0, sin 45, cos 45): identity -> (0, 0, 0.7071..., 0.7071...).
printf '%s\n' '{"action":[0.575,0.475,0.8,0,0,0,1,1.0]}' >"$tmp/in"
refused "rlbench without calibration" "the rlbench preset needs the pixel-to-world calibration" --preset rlbench -t "$tmp/pusht.json"
got=$("$tool" --preset rlbench -s '{"calibration":{"bounds":[[0,0.96],[0,0.96]],"pixel_size":0.01},"fields":[]}' -t "$tmp/pusht.json" <"$tmp/in")
# r^1's from_canonical is CW as displayed; in the Ravens layout (a mirror image of the top
# view) that is world CCW, +90.
near "rlbench" '{"action":[0.475,0.575,0.8,0,0,0.7071067811865476,0.7071067811865476,1.0]}' "$got"

# --- usage -------------------------------------------------------------------------------------
printf '%s\n' '{}' >"$tmp/in"
refused "unknown preset" "unknown preset 'clipport' (did you mean 'cliport'?)" --preset clipport -t "$tmp/pusht.json"
refused "bounds nobody asked for" "--bounds is for a normalisation" --preset cliport --bounds "$tmp/stats.json" -t "$tmp/pusht.json"

exit $fail
