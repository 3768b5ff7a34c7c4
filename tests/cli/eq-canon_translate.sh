#!/bin/bash
# eq-canon --translate: a photograph cut out and put on a black table, moved to many places and
# turned by every element of D4, canonicalizes to one image byte for byte; the record's shift is
# the one an independent Python oracle computes with exact fractions; the canonical centre maps
# back (eq-uncanon) onto the object's centre of mass; a height map of a record is moved with
# the colour image's shift; eq-check canon --translate audits the shifts; bad values exit 2.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
python=/usr/bin/python3
data=/usr/lib/python3/dist-packages/skimage/data
[ -r "$data/astronaut.png" ] || { echo "python3-skimage's images are missing" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The scenes: a 31x22 cut of the astronaut on a 72x56 black table at five places, each turned
# by one element of D4 (np.rot90 is CCW as displayed; the mirror flips x first).
"$python" - "$data/astronaut.png" "$tmp" <<'PY'
import sys
import numpy as np
from PIL import Image
photo = np.asarray(Image.open(sys.argv[1]).convert("RGB"))
cut = photo[100:122, 200:231]  # 22 rows, 31 columns
places = [(3, 2), (30, 20), (38, 1), (0, 33), (17, 9)]
n = 0
for k, (x, y) in enumerate(places):
    for element in range(8):
        table = np.zeros((56, 72, 3), np.uint8)
        table[y:y + 22, x:x + 31] = cut
        if element >= 4:
            table = table[:, ::-1]
        table = np.rot90(table, element % 4)
        Image.fromarray(np.ascontiguousarray(table)).save(f"{sys.argv[2]}/scene-{k}-{element}.png")
        n += 1
print(n, "scenes")
PY

for mode in mass foreground peak; do
  eq-canon -g D4 --translate "$mode" -t "$tmp/base-$mode.json" "$tmp/scene-0-0.png" \
    >"$tmp/base-$mode.png"
  for f in "$tmp"/scene-*.png; do
    eq-canon -g D4 --translate "$mode" "$f" | cmp -s - "$tmp/base-$mode.png" ||
      fail "$mode: $(basename "$f") does not canonicalize to the same image"
  done
done
# Without --translate the places differ (so the test above is not vacuous).
eq-canon -g D4 "$tmp/scene-0-0.png" >"$tmp/plain-0.png"
eq-canon -g D4 "$tmp/scene-1-0.png" | cmp -s - "$tmp/plain-0.png" &&
  fail "without --translate two places gave the same canonical image"

# The record: translation, shift and to_canonical against an oracle with exact fractions.
for mode in mass foreground peak; do
  for f in scene-1-0 scene-3-5 scene-4-2; do
    eq-canon -g D4 --translate "$mode" -t "$tmp/$f-$mode.json" "$tmp/$f.png" >/dev/null
    "$python" - "$tmp/$f.png" "$tmp/$f-$mode.json" "$mode" <<'PY'
import json, sys
from fractions import Fraction
import numpy as np
from PIL import Image
image = np.asarray(Image.open(sys.argv[1]).convert("RGB")).astype(np.int64)
record = json.load(open(sys.argv[2]))
mode = sys.argv[3]
weight = image.sum(axis=2)  # |v - 0| summed over channels
ys, xs = np.nonzero(weight)
def point(m):
    if m == "mass":
        w = weight[ys, xs]
    elif m == "foreground":
        w = np.ones_like(xs)
    else:
        w = (weight[ys, xs] == weight.max()).astype(np.int64)
    total = int(w.sum())
    return Fraction(int((w * xs).sum()), total), Fraction(int((w * ys).sum()), total)
h, w = weight.shape
side = max(w, h)
offset = ((side - w) // 2, (side - h) // 2)
t = point(mode)
others = [point(m) for m in ("mass", "foreground", "peak") if m != mode]
shift = []
for axis in range(2):
    v = Fraction(side - 1, 2) - (t[axis] + offset[axis])
    f = v.numerator // v.denominator
    if v - f != Fraction(1, 2):
        shift.append(f if v - f < Fraction(1, 2) else f + 1)
        continue
    s = None
    for o in others:
        if o[axis] != t[axis]:
            s = f if o[axis] > t[axis] else f + 1
            break
    shift.append(s if s is not None else (f if v < 0 else f + 1))
assert record["translation"] == mode, record
assert record["shift"] == shift, (record["shift"], shift)
# to_canonical sends the point to within half a pixel of the canvas centre on each axis.
a = record["to_canonical"]
px = a[0][0] * float(t[0]) + a[0][1] * float(t[1]) + a[0][2]
py = a[1][0] * float(t[0]) + a[1][1] * float(t[1]) + a[1][2]
c = (side - 1) / 2
assert abs(px - c) <= 0.5 + 1e-9 and abs(py - c) <= 0.5 + 1e-9, (px, py, c)
PY
  done
done

# eq-uncanon maps the canonical centre back onto the object, in every scene: within half a
# pixel of its centre of mass on each axis.
for f in scene-2-0 scene-2-3 scene-2-6 scene-4-7; do
  eq-canon -g D4 --translate mass -t "$tmp/$f.json" "$tmp/$f.png" >/dev/null
  side=$("$python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["canonical_size"][0])' \
    "$tmp/$f.json")
  c=$("$python" -c "print(($side - 1) / 2)")
  echo "{\"pick\": [$c, $c]}" | eq-uncanon -t "$tmp/$f.json" -f /pick=pixel_point >"$tmp/$f.action"
  "$python" - "$tmp/$f.png" "$tmp/$f.action" <<'PY'
import json, sys
import numpy as np
from PIL import Image
weight = np.asarray(Image.open(sys.argv[1]).convert("RGB")).astype(np.float64).sum(axis=2)
ys, xs = np.mgrid[0:weight.shape[0], 0:weight.shape[1]]
cx, cy = (weight * xs).sum() / weight.sum(), (weight * ys).sum() / weight.sum()
x, y = json.load(open(sys.argv[2]))["pick"]
assert abs(x - cx) <= 0.5 + 1e-9 and abs(y - cy) <= 0.5 + 1e-9, ((x, y), (cx, cy))
PY
done

# A record with a colour image and a height map: the height map moves with the colour image's
# shift (not its own centre of mass) and turns with it.
mkdir "$tmp/in" "$tmp/out"
"$python" - "$data/astronaut.png" "$tmp/in" <<'PY'
import sys
import numpy as np
from PIL import Image
photo = np.asarray(Image.open(sys.argv[1]).convert("RGB"))
table = np.zeros((40, 60, 3), np.uint8)
table[4:20, 6:30] = photo[100:116, 200:224]
Image.fromarray(table).save(f"{sys.argv[2]}/rgb.png")
height = np.zeros((40, 60), np.uint16)
height[30:38, 50:58] = 4000  # elsewhere: its own centre would move it another way
Image.fromarray(height).save(f"{sys.argv[2]}/height.png")
PY
echo '{"rgb": "rgb.png", "height": "height.png", "pick": [10, 8]}' >"$tmp/in/demo.jsonl"
eq-canon --records --translate mass -g C4 --image-field /rgb --image-field /height \
  -f /pick=pixel_point -O "$tmp/out" "$tmp/in/demo.jsonl" >"$tmp/out/demo.jsonl"
"$python" - "$tmp/in" "$tmp/out" <<'PY'
import json, sys
import numpy as np
from PIL import Image
src, out = sys.argv[1], sys.argv[2]
record = json.loads(open(f"{out}/demo.jsonl").read())
eq = record["eq"]
a = np.array(eq["to_canonical"], dtype=float)
height = np.asarray(Image.open(f"{src}/height.png"))
canonical = np.asarray(Image.open(f"{out}/{record['height']}"))
rgb = np.asarray(Image.open(f"{src}/rgb.png"))
canonical_rgb = np.asarray(Image.open(f"{out}/{record['rgb']}"))
assert canonical.shape == canonical_rgb.shape[:2] == tuple(eq["canonical_size"][::-1])
# Every input pixel lands where to_canonical says, in both images (or off the canvas).
for image, turned in ((height, canonical), (rgb, canonical_rgb)):
    for y in range(image.shape[0]):
        for x in range(image.shape[1]):
            u = a[0, 0] * x + a[0, 1] * y + a[0, 2]
            v = a[1, 0] * x + a[1, 1] * y + a[1, 2]
            iu, iv = int(round(u)), int(round(v))
            if 0 <= iu < turned.shape[1] and 0 <= iv < turned.shape[0]:
                assert (turned[iv, iu] == image[y, x]).all(), (x, y, iu, iv)
# The pick point went through the same map.
px = a[0, 0] * 10 + a[0, 1] * 8 + a[0, 2]
py = a[1, 0] * 10 + a[1, 1] * 8 + a[1, 2]
assert abs(record["pick"][0] - px) < 1e-9 and abs(record["pick"][1] - py) < 1e-9, record
assert eq["translation"] == "mass" and eq["shift"] != [0, 0], eq
PY

# --apply replays the recorded shift on another image instead of finding one.
eq-canon -g C4 --translate mass -t "$tmp/applied.json" "$tmp/scene-1-0.png" >/dev/null
eq-canon --apply "$tmp/applied.json" "$tmp/scene-1-0.png" >"$tmp/applied-a.png"
eq-canon -g C4 --translate mass "$tmp/scene-1-0.png" | cmp -s - "$tmp/applied-a.png" ||
  fail "--apply of a translated record did not reproduce the canonical image"

# eq-check canon audits the shifts, on the scenes and on a photograph that fills its frame.
eq-check canon -g D4 --translate mass "$tmp/scene-2-0.png" "$data/coffee.png" >"$tmp/audit" ||
  { cat "$tmp/audit"; fail "eq-check canon --translate mass: exit $?"; }
grep -q "^verdict: pass: 2 images, 16 elements, 14 shifts" "$tmp/audit" ||
  { cat "$tmp/audit"; fail "no pass verdict with the shifts counted"; }
eq-check canon -g C4 --translate peak --json "$tmp/scene-0-0.png" >"$tmp/audit.json"
"$python" - "$tmp/audit.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["translation"] == "peak" and r["pass"] is True, r
assert r["images"][0]["shifts"] == 7, r
PY

# Bad values: one clear line on stderr, exit 2, nothing on stdout.
expect_refusal() {
  local what=$1 pattern=$2
  shift 2
  set +e
  "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$what: exit $status, not 2"
  [ ! -s "$tmp/stdout" ] || fail "$what: wrote to stdout"
  # One line; a usage error adds the "Try 'eq-TOOL --help'" line of every tool.
  local lines
  lines=$(wc -l <"$tmp/stderr")
  [ "$lines" -eq 1 ] || { [ "$lines" -eq 2 ] && tail -n 1 "$tmp/stderr" | grep -q "^Try '"; } ||
    { cat "$tmp/stderr"; fail "$what: not one line"; }
  head -n 1 "$tmp/stderr" | grep -q -- "^eq-[a-z]*: .*$pattern" ||
    { cat "$tmp/stderr"; fail "$what: no '$pattern'"; }
}
expect_refusal "--translate middle" "'middle'" eq-canon --translate middle "$tmp/scene-0-0.png"
expect_refusal "eq-orbit --translate Mass" "'Mass'" eq-orbit --translate Mass "$tmp/scene-0-0.png"
sed 's/"shift":\[[-0-9]*,[-0-9]*\]/"shift":[0.5,1]/' "$tmp/applied.json" >"$tmp/bad-shift.json"
grep -q '"shift":\[0.5,1\]' "$tmp/bad-shift.json" || fail "could not make the bad record"
echo '{"pick": [1, 2]}' >"$tmp/action.json"
expect_refusal "a fractional shift" '"shift"' \
  eq-uncanon -t "$tmp/bad-shift.json" -f /pick=pixel_point "$tmp/action.json"
echo "eq-canon --translate: all checks passed"
