#!/bin/bash
# The tabletop environment: seeded scenes (the same seed gives the same scenes; the sets share
# their layouts), the camera (a scene turned by a quarter turn renders as np.rot90 of the
# unturned picture, the oracle; the expert's pick pixel lands on the block's top, its colour and
# height), the scripted expert's success on every set, and bad input (a seed or scene file it
# cannot read: exit 2, one line, stdout empty, no output folder). About 10 s.
. "$(dirname "$0")/common.inc"

# --- Scenes: deterministic, the sets share layouts, angle:D adds D degrees. ----------------
"$tabletop" scenes --seed 7 --count 5 --set seen > "$tmp/a.jsonl"
"$tabletop" scenes --seed 7 --count 5 --set seen > "$tmp/b.jsonl"
cmp -s "$tmp/a.jsonl" "$tmp/b.jsonl" || fail "the same seed gave other scenes"
"$tabletop" scenes --seed 8 --count 5 --set seen > "$tmp/c.jsonl"
! cmp -s "$tmp/a.jsonl" "$tmp/c.jsonl" || fail "another seed gave the same scenes"
for set in unseen-90 unseen-any angle:90; do
  "$tabletop" scenes --seed 7 --count 5 --set "$set" > "$tmp/$set.jsonl"
done
"$python" - "$tmp" <<'PY'
import json, math, sys
tmp = sys.argv[1]
read = lambda name: [json.loads(l) for l in open("%s/%s.jsonl" % (tmp, name))]
seen = read("a")
for name in ("unseen-90", "unseen-any", "angle:90"):
    for s, t in zip(seen, read(name)):
        assert s["blocks"] == t["blocks"] and s["pads"] == t["pads"], (name, "layout differs")
        d = math.degrees(t["turn"] - s["turn"]) % 360
        if name == "unseen-90":
            assert min(abs(d - q) for q in (90, 180, 270)) < 1e-6, d
        elif name == "angle:90":
            assert abs(d - 90) < 1e-6, d
        else:
            assert 30 - 1e-6 <= d <= 330 + 1e-6, d
for s in seen:
    assert abs(math.degrees(s["turn"])) <= 10 + 1e-9, s["turn"]
PY

# --- The camera: a quarter turn of a layout renders as the picture turned by rot90. ---------
"$python" - "$tmp" <<'PY'
import json, math, sys
tmp = sys.argv[1]
with open("%s/quarters.jsonl" % tmp, "w") as f:
    for n, line in enumerate(open("%s/a.jsonl" % tmp)):
        s = json.loads(line)
        for k in range(4):
            f.write(json.dumps(dict(s, id="s%d-%d" % (n, k), turn=s["turn"] + k * math.pi / 2)) + "\n")
PY
"$tabletop" render --scenes "$tmp/quarters.jsonl" -O "$tmp/quarters" > "$tmp/render.jsonl"
[ "$(wc -l < "$tmp/render.jsonl")" = 20 ] || fail "render listed $(wc -l < "$tmp/render.jsonl") frames, not 20"
"$tabletop" render --scenes "$tmp/a.jsonl" > "$tmp/stream.png"
"$python" - "$tmp" "$sim/../closedloop" <<'PY'
import sys
import numpy as np
from PIL import Image
tmp, loop = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
frames = [f.image for f in eqstream.FrameReader(open(tmp + "/stream.png", "rb"))]
assert len(frames) == 5, len(frames)
worst = 0
for n in range(5):
    base = np.asarray(Image.open("%s/quarters/s%d-0.png" % (tmp, n)))
    assert base.shape == (96, 96, 4) and base.dtype == np.uint8, base.shape
    assert np.array_equal(frames[n], base), "the PNG stream differs from the files"
    heights = set(np.unique(base[..., 3]).tolist())
    # The table 0, a pad 2, a block's top 60 (59: resting 0.5 mm deep in the soft contact).
    assert {0, 2} <= heights and heights & {59, 60}, heights
    for k in (1, 2, 3):
        turned = np.asarray(Image.open("%s/quarters/s%d-%d.png" % (tmp, n, k)))
        differ = int((np.rot90(base, k) != turned).any(axis=2).sum())
        worst = max(worst, differ)
# Physics settles the blocks anew in each turned scene and the rasteriser breaks edge ties its
# own way: a few edge pixels differ (about 30 of 9216 measured), no more.
assert worst <= 100, "a quarter-turned scene differs from rot90 in %d pixels" % worst
print("quarter turns render as rot90 within %d of 9216 pixels" % worst)
PY

# --- The expert: it solves every set; its pick lands on the block's top. ---------------------
for set in seen unseen-90 unseen-any; do
  "$tabletop" scenes --seed 11 --count 8 --set "$set" > "$tmp/e-$set.jsonl"
  "$tabletop" expert --scenes "$tmp/e-$set.jsonl" -O "$tmp/expert-$set" --demos > "$tmp/expert.json" 2>/dev/null
  "$python" -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['successes'] >= 7, r" "$tmp/expert.json" \
    || fail "the expert solved fewer than 7 of 8 $set scenes: $(cat "$tmp/expert.json")"
done
"$python" - "$tmp/expert-unseen-any" <<'PY'
import json, sys
import numpy as np
from PIL import Image
folder = sys.argv[1]
red, blue = np.array([217, 41, 31]), np.array([36, 77, 219])
for line in open(folder + "/demos.jsonl"):
    r = json.loads(line)
    image = np.asarray(Image.open("%s/%s" % (folder, r["image"]))).astype(int)
    x, y = (int(round(v)) for v in r["action"]["pick"])
    colour = red if r["step"] == 1 else blue
    assert image[y, x, 3] in (59, 60), ("the pick is not on a block's top", r)
    assert np.abs(image[y, x, :3] - colour).max() <= 3, ("the pick is not on the right block",
                                                         r, image[y, x])
PY

# --- Bad input: exit 2, one line, stdout empty, nothing written. ---------------------------
expect_bad "seed not a number" "$tabletop" scenes --seed seven
expect_bad "negative seed" "$tabletop" scenes --seed -3
expect_bad "unknown set" "$tabletop" scenes --seed 1 --set sideways
expect_bad "missing scene file" "$tabletop" render --scenes "$tmp/none.jsonl" -O "$tmp/r1"
printf '{"turn": 0, "blocks": [[0, 0, 0]], "pads": []}\n' > "$tmp/short.jsonl"
expect_bad "too few poses" "$tabletop" expert --scenes "$tmp/short.jsonl" -O "$tmp/r2"
grep -q "line 1" "$tmp/err" || fail "the message does not name the line: $(cat "$tmp/err")"
[ ! -e "$tmp/r2" ] || fail "a bad scene file left an output folder"
{ head -n 2 "$tmp/a.jsonl"; echo 'not json'; } > "$tmp/garbled.jsonl"
expect_bad "a line not JSON" "$tabletop" run --scenes "$tmp/garbled.jsonl" -O "$tmp/r3" -- true
grep -q "line 3" "$tmp/err" || fail "the message does not name line 3: $(cat "$tmp/err")"
[ ! -e "$tmp/r3" ] || fail "a bad scene file left a run folder"
sed 's/"turn":[^,]*/"turn":"north"/' "$tmp/a.jsonl" > "$tmp/turn.jsonl"
expect_bad "a turn not a number" "$tabletop" run --scenes "$tmp/turn.jsonl" -O "$tmp/r4" -- true
"$python" -c 'import json; print(json.dumps({"turn": 0, "blocks": [[0, 0, 0], [0.3, 0, 0]], "pads": [[0.05, 0.08, 0], [-0.05, -0.08, 0]]}))' > "$tmp/far.jsonl"
expect_bad "a block out of view" "$tabletop" expert --scenes "$tmp/far.jsonl" -O "$tmp/r5"
"$python" -c 'import json; print(json.dumps({"turn": 0, "blocks": [[0, 0, 0], [0.01, 0, 0]], "pads": [[0.05, 0.08, 0], [-0.05, -0.08, 0]]}))' > "$tmp/overlap.jsonl"
expect_bad "overlapping blocks" "$tabletop" expert --scenes "$tmp/overlap.jsonl" -O "$tmp/r6"
: > "$tmp/empty.jsonl"
expect_bad "an empty scene file" "$tabletop" render --scenes "$tmp/empty.jsonl"
echo "env: ok"
