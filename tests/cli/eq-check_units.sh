#!/bin/bash
# eq-check policy compares every field type eq-uncanon maps, each in its unit (eq-check(1),
# TOLERANCES), for every preset, a schema of the remaining types, and a heatmap on the
# non-square Ravens map (compared where it shows the map, not the canvas's fill): on C4 and C8, a policy
# that follows the scene passes --raw and one blind to the turn fails it; wrapped, the blind one
# passes (canonicalization makes it equivariant, world fields included, on the non-square
# Ravens map too); a policy that counts its frames fails wrapped with --no-cache. Then eq-check
# runs judges a world action 2 mm and 0.2 m off on an interpolated record against a Ravens
# pixel (3.125 mm), not against 1.0.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
python=/usr/bin/python3
"$python" -c 'import numpy' 2>/dev/null || { echo "SKIP: needs python3-numpy" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
policy=$src/tests/cli/units/unit_policy.py

# Scenes: a red and a green Gaussian blob on black, well inside the disk the turns keep.
"$python" - "$tmp" <<'PY'
import sys, numpy as np
def scene(w, h, red, green):
    rows, cols = np.indices((h, w))
    img = np.zeros((h, w, 3))
    for (x, y), ch in ((red, 0), (green, 1)):
        img[:, :, ch] += 255 * np.exp(-((cols - x) ** 2 + (rows - y) ** 2) / (2 * 3.0 ** 2))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
def ppm(path, img):
    h, w = img.shape[:2]
    open(path, "wb").write(b"P6\n%d %d\n255\n" % (w, h) + img.tobytes())
ppm(sys.argv[1] + "/square.ppm", scene(64, 64, (22.3, 25.1), (41.2, 33.6)))
ppm(sys.argv[1] + "/ravens.ppm", scene(32, 64, (11.4, 21.7), (20.6, 41.3)))  # 32 cols x 64 rows
ppm(sys.argv[1] + "/ravens-45.ppm", scene(32, 64, (8, 14), (24, 50)))  # canonical at 135 deg
PY
cat >"$tmp/stats.json" <<'JSON'
{"libero_spatial_no_noops": {"action": {
  "q01": [-0.5, -0.4, -0.3, -0.6, -0.5, -0.2, 0], "q99": [0.5, 0.6, 0.3, 0.4, 0.5, 0.2, 1],
  "mask": [true, true, true, true, true, true, false]}}}
JSON
generic='{"calibration": {"pixel_to_world": [[0.01, 0, -0.32], [0, -0.01, 0.32]]},
  "fields": [{"path": "/p", "type": "pixel_point"}, {"path": "/v", "type": "pixel_vector"},
             {"path": "/a", "type": "planar_angle"}, {"path": "/yaw", "type": "yaw"},
             {"path": "/R", "type": "rotation_matrix"},
             {"path": "/aa", "type": "axis_angle", "motion": "base_delta"},
             {"path": "/m", "type": "map"}]}'
rlbench_calibration='{"calibration": {"pixel_to_world": [[0.01, 0, -0.32], [0, -0.01, 0.32]]}, "fields": []}'

# The schema options, the scene, and its size, per schema.
schema_of() {
  case $1 in
    cliport) echo "--preset cliport" ;;
    openvla-libero) echo "--preset openvla-libero --bounds $tmp/stats.json" ;;
    rt1) echo "--preset rt1" ;;
    pusht) echo "--preset pusht" ;;
    rlbench) echo "--preset rlbench" ;;
  esac
}
run() {  # EXPECTED NAME GROUP MODE VARIANT [extra eq-check options...]
  local expected=$1 name=$2 group=$3 mode=$4 variant=$5
  shift 5
  local scene=$tmp/square.ppm size="64 64"
  case $name in cliport | ravens-map) scene=$tmp/ravens.ppm; size="32 64" ;; esac
  local schema_args=()
  case $name in
    generic) schema_args=(-s "$generic") ;;
    ravens-map) schema_args=(-f /m=map) ;;
    rlbench) schema_args=(--preset rlbench -s "$rlbench_calibration") ;;
    *) read -r -a schema_args <<<"$(schema_of "$name")" ;;
  esac
  # Interpolated orbits: blob centroids move by hundredths of a pixel, so directions turn by
  # milliradians; direction-only calibrations (libero, rt1) need a world tolerance of their own.
  local tolerances=()
  [ "$group" = C8 ] && tolerances=(--angle-tolerance 0.02 --map-tolerance 0.05)
  case $group/$name in C8/openvla-libero | C8/rt1) tolerances+=(--world-tolerance 0.005) ;; esac
  set +e
  eq-check policy -g "$group" --stream --timeout 60 --policy-format pnm "${schema_args[@]}" \
    "${tolerances[@]}" $mode "$@" --json "$scene" -- "$python" "$policy" "$name" "$variant" $size \
    >"$tmp/out" 2>"$tmp/err"
  local status=$?
  set -e
  cp "$tmp/out" "$tmp/report-$name-$group-${mode:-wrapped}-$variant.json"
  if [ "$status" -ne "$expected" ]; then
    head -c 3000 "$tmp/out" >&2
    cat "$tmp/err" >&2
    fail "$name $group ${mode:-wrapped} $variant: exit $status, expected $expected"
  fi
  "$python" - "$tmp/out" "$expected" "$name" "${mode:-wrapped}" "$variant" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
expected, name, mode, variant = sys.argv[2:]
fields = report["fields"]
assert fields and all(f["count"] > 0 for f in fields), (sys.argv[2:], fields)
beyond = {f["path"] + (" (" + f["part"] + ")" if "part" in f else "") for f in fields
          if f["beyond"] > 0}
assert (not beyond) == (expected == "0"), (sys.argv[2:], beyond)
# The blind policy fails every field that turns, and only those: each field type is shown
# to fail (the invariant slices and fixed orientations of "motion": "invariant" pass).
chunk = lambda s: {"/actions/%d%s" % (t, s) for t in range(8)}
blind = {
    "cliport": {"/pose0/0", "/pose1/0", "/pick[0:2]"},
    "openvla-libero": chunk("[0:3]") | chunk("[3:6]"),
    "rt1": {"/world_vector", "/rotation_delta"},
    "pusht": {"/action/%d" % t for t in range(4)},
    "rlbench": {"/action[0:7] (position)", "/action[0:7] (orientation)"},
    "generic": {"/p", "/v", "/a", "/yaw", "/R", "/aa", "/m"},
    "ravens-map": {"/m"},
}
if mode == "--raw" and variant == "broken":
    assert beyond == blind[name], (name, sorted(beyond), sorted(blind[name]))
if variant == "counter":
    assert beyond == {"/frames"}, (name, beyond)
PY
}

for group in C4 C8; do
  for name in cliport openvla-libero rt1 pusht rlbench generic ravens-map; do
    run 0 "$name" "$group" --raw good
    run 1 "$name" "$group" --raw broken
    run 0 "$name" "$group" "" broken
  done
  run 1 generic "$group" "" counter --no-cache -f /frames=invariant
  run 1 pusht "$group" "" counter --no-cache -f /frames=invariant
done
# A translation canonicalizer: the blind policy, wrapped, still passes in world units (the
# canonical calibration does not move with the shift that centres each canonical image).
for name in cliport pusht rlbench; do
  run 0 "$name" C4 "" broken --translate mass
done

# Every unit was measured: the generic schema's report names them.
"$python" - "$tmp/report-generic-C4---raw-good.json" <<'PY'
import json, sys
fields = {f["path"]: f for f in json.load(open(sys.argv[1]))["fields"]}
want = {"/p": "px", "/v": "px", "/a": "rad", "/yaw": "rad", "/R": "rad", "/aa": "rad", "/m": "map"}
for path, unit in want.items():
    assert fields[path]["unit"] == unit, (path, fields[path])
PY
"$python" - "$tmp/report-rlbench-C4---raw-good.json" <<'PY'
import json, sys
parts = {(f["path"], f.get("part")): f for f in json.load(open(sys.argv[1]))["fields"]}
assert parts[("/action[0:7]", "position")]["unit"] == "world", parts
assert parts[("/action[0:7]", "orientation")]["unit"] == "rad", parts
PY

# eq-check runs: a Ravens world action off by 2 mm passes and one off by 0.2 m fails on an
# interpolated (C8) record; before units were types both passed against a tolerance of 1.0.
eq-canon -g C8 -t "$tmp/t.json" "$tmp/ravens-45.ppm" >"$tmp/canon.png"
"$python" - "$tmp" <<'PY'
import json, math, sys
t = json.load(open(sys.argv[1] + "/t.json"))
assert not t["exact"], t
(a, b, c), (d, e, f) = t["from_canonical"]
s, x0, y0 = 0.003125, 0.25, -0.5
canon_world = [0.40, -0.35, 0.05]
# Canonical world -> canonical pixel (canvas calibration: the input's, moved by the offset).
ox = (t["canonical_size"][0] - t["input_size"][0]) / 2
oy = (t["canonical_size"][1] - t["input_size"][1]) / 2
u, v = (canon_world[0] - x0) / s + ox, (canon_world[1] - y0) / s + oy
col, row = a * u + b * v + c, d * u + e * v + f
executed = [x0 + col * s, y0 + row * s, 0.05]
with open(sys.argv[1] + "/runs.jsonl", "w") as out:
    for dx in (0.0, 0.002, 0.2):
        step = {"observation": "ravens-45.ppm", "transform": "t.json",
                "canonical_action": {"pose0": [canon_world, [0, 0, 0, 1]],
                                     "pose1": [canon_world, [0, 0, 0, 1]]},
                "executed_action": {"pose0": [[executed[0] + dx, executed[1], 0.05], [0, 0, 0, 1]],
                                    "pose1": [executed, [0, 0, 0, 1]]}}
        out.write(json.dumps(step) + "\n")
PY
set +e
eq-check runs -g C8 --preset cliport --json "$tmp/runs.jsonl" >"$tmp/out" 2>"$tmp/err"
status=$?
set -e
[ "$status" -eq 1 ] || { cat "$tmp/out" "$tmp/err" >&2; fail "runs: exit $status, expected 1"; }
"$python" - "$tmp/out" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
flagged = [(r["line"], [p["what"] for p in r["problems"]]) for r in report["flagged"]]
assert flagged == [(3, ["/pose0/0"])], flagged
pose0 = [f for f in report["fields"] if f["path"] == "/pose0/0"][0]
assert pose0["unit"] == "world" and abs(pose0["tolerance"] - 0.003125) < 1e-12, pose0
PY
echo "PASS"
