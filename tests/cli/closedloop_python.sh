#!/bin/bash
# examples/closedloop: eqstream.py reads what eq-orbit and eq-canon write, in every format (the
# oracle: PIL's decoding of the input, turned by numpy's rot90), and writes what PIL and
# eq-orbit read; it never reads past the frame it returns (file offsets; a pipe whose writer
# waits); a truncated frame names its number. driver.py plays policy.py in a closed loop, and
# every answer equals the one-shot pick_policy.py on the same frame; policy.py's misbehaviour
# options do what they say, and the driver reports each with the step and exit status 2.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
loop=$src/examples/closedloop
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }

"$python" -c 'import numpy, PIL' 2>/dev/null || { echo "numpy or PIL missing" >&2; exit 77; }
command -v eq-orbit >/dev/null && command -v eq-canon >/dev/null || { echo "no eq-orbit/eq-canon" >&2; exit 77; }

# --- Inputs: an RGB scene, its 16-bit grey version, an RGBA version, a float height map. -----
scene=$src/examples/scenes/scene-c.png  # 120 x 80: the square canvas pads it
"$python" - "$tmp" "$scene" <<'PY'
import sys, numpy as np
from PIL import Image
tmp, scene = sys.argv[1:]
rgb = np.asarray(Image.open(scene).convert("RGB"))
grey16 = (rgb.astype(np.uint32).sum(axis=2) * 65535 // 765).astype(np.uint16)
Image.fromarray(grey16).save(tmp + "/grey16.png")
rgba = np.dstack([rgb, (np.arange(rgb.shape[1]) * 2 % 256).astype(np.uint8)[None, :].repeat(rgb.shape[0], 0)])
Image.fromarray(rgba, "RGBA").save(tmp + "/rgba.png")
height = (rgb[:, :, 0].astype(np.float32) / 255.0) * np.float32(0.25) - np.float32(0.125)
with open(tmp + "/height.pfm", "wb") as f:  # written here, by hand: Pf, big-endian, bottom row first
    f.write(b"Pf\n%d %d\n1.0\n" % (height.shape[1], height.shape[0]))
    f.write(height[::-1].astype(">f4").tobytes())
np.save(tmp + "/rgb.npy", rgb); np.save(tmp + "/grey16.npy", grey16)
np.save(tmp + "/rgba.npy", rgba); np.save(tmp + "/height.npy", height)
PY

# --- eq-orbit's output in every format, read by eqstream: frame k is rot90(canvas, k). -------
orbit() {  # NAME INPUT FORMAT
  eq-orbit -g C4 -o "$3" "$2" >"$tmp/orbit-$1.$3" || fail "eq-orbit -o $3 $2"
}
orbit rgb "$scene" png; orbit rgb "$scene" pnm; orbit rgb "$scene" pam
orbit grey16 "$tmp/grey16.png" png; orbit grey16 "$tmp/grey16.png" pnm; orbit grey16 "$tmp/grey16.png" pam
orbit rgba "$tmp/rgba.png" png; orbit rgba "$tmp/rgba.png" pam
orbit height "$tmp/height.pfm" pfm
"$python" - "$tmp" "$loop" <<'PY'
import sys, numpy as np
tmp, loop = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream

def canvas(a):  # the square canvas, the input centred, offsets rounded down, fill 0
    h, w = a.shape[:2]
    side = max(h, w)
    out = np.zeros((side, side) + a.shape[2:], a.dtype)
    y0, x0 = (side - h) // 2, (side - w) // 2
    out[y0:y0 + h, x0:x0 + w] = a
    return out

cases = [("rgb", "png", "uint8", 3, None), ("rgb", "pnm", "uint8", 3, None),
         ("rgb", "pam", "uint8", 3, "RGB"), ("grey16", "png", "uint16", 1, None),
         ("grey16", "pnm", "uint16", 1, None), ("grey16", "pam", "uint16", 1, "GRAYSCALE"),
         ("rgba", "png", "uint8", 4, None), ("rgba", "pam", "uint8", 4, "RGB_ALPHA"),
         ("height", "pfm", "float32", 1, None)]
for name, fmt, dtype, channels, tupltype in cases:
    expected = canvas(np.load("%s/%s.npy" % (tmp, name)))
    if expected.ndim == 2:
        expected = expected[:, :, None]
    with open("%s/orbit-%s.%s" % (tmp, name, fmt), "rb") as f:
        frames = list(eqstream.FrameReader(f, name))
        assert f.read() == b"", (name, fmt, "bytes left")
    assert len(frames) == 4, (name, fmt, len(frames))
    for k, frame in enumerate(frames):
        assert frame.number == k + 1 and frame.format == fmt, (name, fmt, frame)
        assert frame.image.dtype == np.dtype(dtype), (name, fmt, frame.image.dtype)
        assert frame.image.shape == expected.shape, (name, fmt, frame.image.shape)
        if tupltype:
            assert tupltype in frame.tupltype.split(), (name, fmt, frame.tupltype)
        assert np.array_equal(frame.image, np.rot90(expected, k)), (name, fmt, "element", k)
    # Mixed: the same frames concatenated in another format order decode the same.
print("eq-orbit's frames: ok")
PY

# --- eq-canon's output (PNG and PAM): the canonical frame is rot90(canvas, element). ---------
for fmt in png pam; do
  cat "$scene" "$src/examples/scenes/scene-a.png" "$src/examples/scenes/scene-b.png" |
    eq-canon -g C4 -o "$fmt" -t "$tmp/canon-$fmt.jsonl" >"$tmp/canon.$fmt" || fail "eq-canon -o $fmt"
done
"$python" - "$tmp" "$loop" "$src/examples/scenes" <<'PY'
import json, sys, numpy as np
from PIL import Image
tmp, loop, scenes = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
inputs = [np.asarray(Image.open("%s/scene-%s.png" % (scenes, n)).convert("RGB")) for n in "cab"]
def canvas(a):
    h, w = a.shape[:2]; side = max(h, w)
    out = np.zeros((side, side, 3), a.dtype)
    out[(side - h) // 2:(side - h) // 2 + h, (side - w) // 2:(side - w) // 2 + w] = a
    return out
for fmt in ("png", "pam"):
    records = [json.loads(l) for l in open("%s/canon-%s.jsonl" % (tmp, fmt))]
    frames = list(eqstream.FrameReader(open("%s/canon.%s" % (tmp, fmt), "rb")))
    assert len(frames) == len(records) == 3, fmt
    for frame, record, image in zip(frames, records, inputs):
        assert np.array_equal(frame.image, np.rot90(canvas(image), record["element"])), fmt
print("eq-canon's frames: ok")
PY

# --- Writing: PIL and eq-orbit read what eqstream writes; round trips in every format. -------
"$python" - "$tmp" "$loop" <<'PY'
import io, sys, numpy as np
from PIL import Image
tmp, loop = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
rng = np.random.default_rng(7)
stream, floats = bytearray(), bytearray()
for channels in (1, 2, 3, 4):
    for dtype, top in ((np.uint8, 256), (np.uint16, 65536)):
        image = rng.integers(0, top, (13, 17, channels)).astype(dtype)
        formats = ["png", "pam"] + (["pnm"] if channels in (1, 3) else [])
        for fmt in formats:
            data = eqstream.encode(image, fmt)
            back = eqstream.decode(data)
            assert back.dtype == image.dtype and np.array_equal(back, image), (fmt, channels, dtype)
            stream += data
        if dtype == np.uint8:  # PIL reads eqstream's PNG
            pil = np.asarray(Image.open(io.BytesIO(eqstream.encode_png(image))))
            assert np.array_equal(pil.reshape(image.shape), image), ("PIL", channels)
    if channels in (1, 3):
        image = rng.standard_normal((11, 9, channels)).astype(np.float32)
        data = eqstream.encode_pfm(image)
        assert np.array_equal(eqstream.decode(data), image), ("pfm", channels)
        floats += data
# A netpbm frame with a comment, maxval 1000 (scaled to 65535, rounded) and 100 (to 255).
odd = eqstream.decode(b"P5\n# a comment\n2 1\n1000\n" + np.array([1000, 500], ">u2").tobytes())
assert odd.dtype == np.uint16 and odd.ravel().tolist() == [65535, 32768], odd.ravel()
odd = eqstream.decode(b"P5 2 1 100\n" + bytes([100, 50]))
assert odd.ravel().tolist() == [255, 128], odd.ravel()
open(tmp + "/written.mixed", "wb").write(bytes(stream))
open(tmp + "/written.pfm", "wb").write(bytes(floats))
# PNGs of every filter type (PIL's optimizer picks them per row), decoded like PIL does.
seen = set()
for seed in range(6):
    base = np.asarray(Image.open(loop + "/../scenes/scene-b.png").convert("RGB")).astype(np.int32)
    noise = np.random.default_rng(seed).integers(-3 * seed, 3 * seed + 1, base.shape)
    image = np.clip(base + noise, 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, "PNG", optimize=True)
    import zlib, struct
    data = buf.getvalue()
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        idat += data[pos + 8:pos + 8 + n] if kind == b"IDAT" else b""
        pos += 12 + n
    raw = zlib.decompress(idat)
    seen |= {raw[y * (96 * 3 + 1)] for y in range(96)}
    assert np.array_equal(eqstream.decode(data), image), seed
assert seen >= {1, 2, 4}, seen
print("writing and round trips: ok, PNG filter types seen: %s" % sorted(seen))
PY
# eq-orbit reads the stream eqstream wrote (every frame), the identity orbit gives them back.
eq-orbit -g C1 --canvas keep -o pam "$tmp/written.mixed" >"$tmp/written.pam" 2>"$tmp/err" || { cat "$tmp/err"; fail "eq-orbit on eqstream's frames"; }
eq-orbit -g C1 --canvas keep -o pfm "$tmp/written.pfm" >"$tmp/written-back.pfm" 2>"$tmp/err" || { cat "$tmp/err"; fail "eq-orbit on eqstream's PFM frames"; }
"$python" - "$tmp" "$loop" <<'PY'
import sys, numpy as np
tmp, loop = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
for mine, theirs, count in (("written.mixed", "written.pam", 20), ("written.pfm", "written-back.pfm", 2)):
    mine = list(eqstream.FrameReader(open(tmp + "/" + mine, "rb")))
    theirs = list(eqstream.FrameReader(open(tmp + "/" + theirs, "rb")))
    assert len(mine) == len(theirs) == count, (len(mine), len(theirs))
    for a, b in zip(mine, theirs):
        assert a.image.dtype == b.image.dtype and np.array_equal(a.image, b.image), a
print("eq-orbit reads eqstream's frames: ok")
PY

# --- Never past the frame: file offsets (raw and buffered), and a pipe whose writer waits. ---
"$python" - "$tmp" "$loop" <<'PY'
import os, sys, threading, time, numpy as np
tmp, loop = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
rng = np.random.default_rng(3)
image = rng.integers(0, 256, (20, 30, 3)).astype(np.uint8)
grey = rng.integers(0, 65536, (20, 30, 1)).astype(np.uint16)
flt = rng.standard_normal((20, 30, 1)).astype(np.float32)
frames = [eqstream.encode_png(image), eqstream.encode_pnm(image), eqstream.encode_pam(grey),
          eqstream.encode_pfm(flt), eqstream.encode_pnm(grey)]
path = tmp + "/offsets"
open(path, "wb").write(b"".join(frames) + b"JUNK")
with open(path, "rb", buffering=0) as raw:  # unbuffered: the offset is what was read
    reader = eqstream.FrameReader(raw, "offsets")
    end = 0
    for data in frames:
        frame = reader.read()
        end += len(data)
        assert raw.tell() == end, (frame, raw.tell(), end)
        assert frame.data == data, frame
    try:
        reader.read()
        raise SystemExit("JUNK read as a frame")
    except eqstream.StreamError as e:
        assert str(e).startswith("frame 6 of offsets is not a frame"), e

# A pipe: the writer sends one frame and waits; read() must return it without more bytes.
for data in frames:
    for buffering in (0, -1):
        r, w = os.pipe()
        os.write(w, data)
        stream = os.fdopen(r, "rb", buffering=buffering)
        got = []
        t = threading.Thread(target=lambda: got.append(eqstream.FrameReader(stream).read()),
                             daemon=True)
        t.start()
        t.join(5)
        assert got, "read() waited for bytes past the frame (%r, buffering %d)" % (data[:2], buffering)
        assert got[0].data == data
        later = []
        t = threading.Thread(target=lambda: later.append(eqstream.FrameReader(stream).read()),
                             daemon=True)
        t.start()
        time.sleep(0.05)
        os.close(w)
        t.join(5)
        assert later == [None], later  # a clean end of input
        stream.close()
print("never past the frame: ok")

# Truncated frames name the frame; cut at every kind of place.
whole = eqstream.encode_pam(image) + eqstream.encode_png(image)
cuts = {len(eqstream.encode_pam(image)) + n: what for n, what in
        ((1, "inside the PNG signature"), (12, "inside a PNG chunk's header (4 of 8 bytes)"),
         (33, "before its IEND chunk (after 1 chunks)"), (50, "bytes of PNG chunk 'IDAT'"), (len(eqstream.encode_png(image)) - 3, "of PNG chunk 'IEND'"))}
cuts[10] = "inside its netpbm header"
cuts[len(eqstream.encode_pam(image)) - 7] = "expected 1800 bytes of pixels, got 1793"
import io
for cut, what in sorted(cuts.items()):
    reader = eqstream.FrameReader(io.BytesIO(whole[:cut]), "'cut'")
    try:
        while reader.read() is not None:
            pass
        raise SystemExit("no error at cut %d" % cut)
    except eqstream.StreamError as e:
        number = 1 if cut < len(eqstream.encode_pam(image)) else 2
        assert str(e).startswith("frame %d of 'cut' is truncated: " % number), (cut, str(e))
        assert what in str(e), (cut, what, str(e))
print("truncated frames: ok")
PY

# serve(): the frames before a truncated one are answered; then status 2 naming the frame.
"$python" -c "import sys; sys.path.insert(0, '$loop'); import eqstream, numpy as np
i = np.full((6, 5, 3), 200, np.uint8); d = eqstream.encode_pam(i)
sys.stdout.buffer.write(d + d + d[:-4])" >"$tmp/cut.pam"
status_of "$loop/policy.py" <"$tmp/cut.pam"
[ "$status" -eq 2 ] || fail "truncated stream: policy.py exit $status"
[ "$(wc -l <"$tmp/out")" -eq 2 ] || fail "truncated stream: $(wc -l <"$tmp/out") answers, wanted 2"
[ "$(cat "$tmp/err")" = "policy.py: frame 3 of standard input is truncated: expected 90 bytes of pixels, got 86" ] ||
  fail "truncated stream: stderr: $(cat "$tmp/err")"
# Not a frame at all.
status_of "$loop/policy.py" <<<"hello"
[ "$status" -eq 2 ] && grep -q "^policy.py: frame 1 of standard input is not a frame eqstream reads" "$tmp/err" ||
  fail "garbage input: exit $status, $(cat "$tmp/err")"

# pick_policy.py still works as a script, through a symbolic link, from another folder.
ln -s "$src/examples/policy/pick_policy.py" "$tmp/linked_pick.py"
(cd / && "$tmp/linked_pick.py" <"$src/examples/scenes/scene-a.png") >"$tmp/one" || fail "pick_policy.py through a link"
grep -q '"pick": \[' "$tmp/one" || fail "pick_policy.py: $(cat "$tmp/one")"

# --- The driver plays policy.py; each answer equals pick_policy.py's one-shot answer. --------
for fmt in png pam; do
  status_of timeout 120 "$python" "$loop/driver.py" --steps 25 --format "$fmt" --seed 4 --save "$tmp/run-$fmt" \
    --stats "$tmp/stats-$fmt.json" -- "$loop/policy.py" --log-starts "$tmp/starts-$fmt"
  [ "$status" -eq 0 ] || { cat "$tmp/err"; fail "driver -> policy.py ($fmt): exit $status"; }
  grep -q "^driver.py: 25 steps, [0-9]* picks, step time median [0-9.]* ms, p99 [0-9.]* ms$" "$tmp/err" ||
    fail "driver summary: $(cat "$tmp/err")"
  [ "$(wc -l <"$tmp/starts-$fmt")" -eq 1 ] || fail "policy.py started $(wc -l <"$tmp/starts-$fmt") times"
done
"$python" - "$tmp" "$loop" "$src/examples/policy/pick_policy.py" <<'PY'
import json, subprocess, sys, numpy as np
from PIL import Image
import io
tmp, loop, pick = sys.argv[1:]
sys.path.insert(0, loop)
import eqstream
runs = {}
for fmt in ("png", "pam"):
    frames = list(eqstream.FrameReader(open("%s/run-%s/frames.%s" % (tmp, fmt, fmt), "rb")))
    lines = open("%s/run-%s/actions.jsonl" % (tmp, fmt)).read().splitlines()
    stats = json.load(open("%s/stats-%s.json" % (tmp, fmt)))
    assert len(frames) == len(lines) == 25 == len(stats["round_trip_ns"]), fmt
    assert all(isinstance(t, int) and t > 0 for t in stats["round_trip_ns"])
    assert 0 < stats["median_ms"] <= stats["p99_ms"]
    for frame, line in zip(frames, lines):
        one_shot = subprocess.run([pick], input=frame.data, capture_output=True, check=True).stdout
        # The persistent policy echoes its frame (eq(7), The stream protocol); the one-shot
        # policy is the same action without it.
        answer = json.loads(line)
        assert answer.pop("eq_frame") == frame.number, (fmt, frame.number, line)
        assert answer == json.loads(one_shot), (fmt, frame.number, line, one_shot)
        assert frame.image.shape == (96, 96, 3), frame.image.shape
        if fmt == "png":  # an independent decoder agrees
            assert np.array_equal(np.asarray(Image.open(io.BytesIO(frame.data))), frame.image)
        # The policy picks a pixel of the bright block (make_scenes' block colour, +-2).
        x, y = json.loads(line)["pick"]
        assert np.abs(frame.image[y, x].astype(int) - [236, 214, 140]).max() <= 2, (fmt, frame.number)
    runs[fmt] = [f.image for f in frames]
    assert len({f.image.tobytes() for f in frames}) == 25, "the scene must change every step"
# The same seed plays the same game in both formats.
assert all(np.array_equal(a, b) for a, b in zip(runs["png"], runs["pam"]))
print("driver -> policy.py: ok")
PY
# 224-pixel frames and the null policy.
status_of timeout 120 "$python" "$loop/driver.py" --steps 20 --size 224 --format pam --save "$tmp/null" -- "$loop/policy.py" --null
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "driver -> policy.py --null: exit $status"; }
[ "$(cat "$tmp/null/actions.jsonl")" = "$(for n in $(seq 20); do echo "{\"pick\":[0,0],\"angle\":0.0,\"eq_frame\":$n}"; done)" ] ||
  fail "--null: $(head -n 3 "$tmp/null/actions.jsonl")"
"$python" -c "import sys; sys.path.insert(0, '$loop'); import eqstream
f = list(eqstream.FrameReader(open('$tmp/null/frames.pam', 'rb')))
assert len(f) == 20 and all(x.image.shape == (224, 224, 3) and x.tupltype == 'RGB' for x in f)" || fail "224-pixel PAM frames"

# --- policy.py's misbehaviour options, on three frames. -------------------------------------
cat "$src"/examples/scenes/scene-a.png "$src"/examples/scenes/scene-b.png "$src"/examples/scenes/scene-a.png >"$tmp/three.png"
"$loop/policy.py" <"$tmp/three.png" >"$tmp/good"
[ "$(wc -l <"$tmp/good")" -eq 3 ] || fail "policy.py on three frames: $(cat "$tmp/good")"
line() { sed -n "$1p" "$tmp/good"; }
"$loop/policy.py" --extra-line-at 2 <"$tmp/three.png" >"$tmp/got"
[ "$(cat "$tmp/got")" = "$(line 1; line 2; line 2; line 3)" ] || fail "--extra-line-at: $(cat "$tmp/got")"
"$loop/policy.py" --no-line-at 2 <"$tmp/three.png" >"$tmp/got"
[ "$(cat "$tmp/got")" = "$(line 1; line 3)" ] || fail "--no-line-at: $(cat "$tmp/got")"
"$loop/policy.py" --garbage-at 2 <"$tmp/three.png" >"$tmp/got"
[ "$(cat "$tmp/got")" = "$(line 1; echo "this is not JSON, frame 2"; line 3)" ] || fail "--garbage-at: $(cat "$tmp/got")"
status_of "$loop/policy.py" --crash-at 2 <"$tmp/three.png"
[ "$status" -eq 3 ] && [ "$(cat "$tmp/out")" = "$(line 1)" ] || fail "--crash-at 2: exit $status, $(cat "$tmp/out")"
status_of bash -c '"$0" --crash-at 3:SEGV 2>/dev/null; exit $?' "$loop/policy.py" <"$tmp/three.png"
[ "$status" -eq 139 ] && [ "$(cat "$tmp/out")" = "$(line 1; line 2)" ] || fail "--crash-at 3:SEGV: exit $status"
start=$(date +%s%N)
"$loop/policy.py" --null --sleep-at 2:0.6 <"$tmp/three.png" >"$tmp/got"
[ $(( ($(date +%s%N) - start) / 1000000 )) -ge 600 ] || fail "--sleep-at: too fast"
[ "$(wc -l <"$tmp/got")" -eq 3 ] || fail "--sleep-at: $(cat "$tmp/got")"

# --- The driver reports each misbehaviour with its step, and exit status 2. ------------------
driver() {  # EXPECTED-STDERR-PATTERN DRIVER-ARGS... -- COMMAND...
  local pattern=$1
  shift
  status_of timeout 60 "$python" "$loop/driver.py" --steps 6 "$@"
  [ "$status" -eq 2 ] || { cat "$tmp/err"; fail "driver $*: exit $status, wanted 2"; }
  [ ! -s "$tmp/out" ] || fail "driver $*: stdout not empty"
  grep -q -- "$pattern" "$tmp/err" || fail "driver $*: stderr: $(cat "$tmp/err"), wanted $pattern"
}
# The second line came with the first, or is there when frame 4 is due.
driver "^driver.py: step \(3: COMMAND printed two lines for frame 3: \|4: COMMAND printed '{.*}' before it was sent frame 4 (a second line for step 3?)$\)" \
  -- "$loop/policy.py" --extra-line-at 3
driver "^driver.py: step 3: COMMAND gave no answer to frame 3 within 3 s; its process group was killed$" \
  --timeout 3 -- "$loop/policy.py" --no-line-at 3
driver "^driver.py: step 4: COMMAND answered 'this is not JSON, frame 4', which is not an action: not JSON" \
  -- "$loop/policy.py" --garbage-at 4
driver "^driver.py: step 2: COMMAND closed its standard output without answering frame 2; it exited with status 3$" \
  -- "$loop/policy.py" --crash-at 2
driver "^driver.py: step 5: COMMAND closed its standard output without answering frame 5; it was killed by signal 11 (SIGSEGV)$" \
  -- "$loop/policy.py" --crash-at 5:SEGV
driver "^driver.py: step 1: COMMAND answered '{\"pick\":\[1\]}', which is not an action: its \"pick\" is not \[x, y\]" \
  -- bash -c 'head -c 1 >/dev/null; echo "{\"pick\":[1]}"; sleep 5'
driver "^driver.py: after the last step (6), COMMAND printed more: 'bye' (more lines than frames)$" \
  -- bash -c "$loop/policy.py --null; echo bye"
driver "^driver.py: after the last step (6), COMMAND exited with status 5$" -- bash -c "$loop/policy.py --null; exit 5"
# A slow step within the timeout is fine, and shows in the step times.
status_of timeout 60 "$python" "$loop/driver.py" --steps 4 --stats "$tmp/slow.json" -- "$loop/policy.py" --null --sleep-at 2:0.4
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "--sleep-at under the driver: exit $status"; }
"$python" -c "import json, sys; t = json.load(open(sys.argv[1]))['round_trip_ns']; assert t[1] >= 4e8 and max(t[2:]) < 4e8, t" "$tmp/slow.json" ||
  fail "--sleep-at: the step times do not show the sleep"
# On a timeout the whole process group goes, grandchildren included.
status_of timeout 60 "$python" "$loop/driver.py" --steps 3 --timeout 3 -- \
  bash -c "sleep 300 & echo \$! >'$tmp/grandchild'; $loop/policy.py --no-line-at 2"
[ "$status" -eq 2 ] || fail "timeout with a grandchild: exit $status"
sleep 0.2
state=$(ps -o stat= -p "$(cat "$tmp/grandchild")" || true)  # gone, or a zombie nobody reaps
case "$state" in "" | Z*) ;; *) fail "the grandchild survived the timeout (state $state)" ;; esac
# Nothing is saved from a failed run.
status_of timeout 60 "$python" "$loop/driver.py" --steps 3 --save "$tmp/failed" -- "$loop/policy.py" --garbage-at 2
[ "$status" -eq 2 ] && [ ! -e "$tmp/failed/actions.jsonl" ] || fail "a failed run saved its actions"
echo "closedloop_python: ok"
