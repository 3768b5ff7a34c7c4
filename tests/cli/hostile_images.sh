#!/bin/bash
# Hostile images and frame streams (truncated, mis-framed, oversized, corrupt): every tool that
# reads frames ends with one clear message naming the frame and exit status 2; a frame larger
# than the pixel limit is refused from its header, before its pixels are allocated; a stream
# cut inside a frame is an error naming that frame, never a silently shorter output.
set -u
. "$(dirname "$0")/hostile_common.inc"

# The inputs, crafted from a crop of a real photo (skimage's chelsea.png).
"$python" - "$tmp" <<'PY'
import io, struct, sys, zlib
import numpy as np
from PIL import Image
out = sys.argv[1]
rgb = np.asarray(Image.open("/usr/lib/python3/dist-packages/skimage/data/chelsea.png"))[100:105, 200:203]
def save(name, data):
    open(f"{out}/{name}", "wb").write(data)
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
def png(w, h, idat=None, depth=8, color=2):
    raw = idat if idat is not None else zlib.compress(b"".join(b"\0" + bytes(3 * w) for _ in range(h)))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color, 0, 0, 0))
            + chunk(b"IDAT", raw) + chunk(b"IEND", b""))
buf = io.BytesIO(); Image.fromarray(rgb).save(buf, "PNG"); good_png = buf.getvalue()
buf = io.BytesIO(); Image.fromarray(rgb).save(buf, "JPEG"); good_jpeg = buf.getvalue()
pam = b"P7\nWIDTH 3\nHEIGHT 5\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n" + rgb.tobytes()
ppm = b"P6\n3 5\n255\n" + rgb.tobytes()
save("good.png", good_png)
save("cut_idat.png", good_png[:45])
save("cut_before_iend.png", good_png[:-12])
save("stream_cut_png", good_png + good_png[:-20])
save("bad_crc.png", good_png[:29] + bytes([good_png[29] ^ 1]) + good_png[30:])
save("corrupt_zlib.png", png(3, 5, idat=b"\x78\x9c" + b"\xff" * 40))
save("huge.png", png(100000, 100000, idat=zlib.compress(b"")))
save("huge_chunk.png", good_png[:33] + struct.pack(">I", 0x7ffffff0) + b"IDAT" + b"x" * 100)
save("big_chunk.png", good_png[:33] + struct.pack(">I", 1000000000) + b"IDAT" + b"x" * 100)
save("zero_width.png", png(0, 5))
save("bad_depth.png", png(3, 5, depth=7))
save("cut.pam", pam[:-10])
save("stream_cut_pam", pam + pam + pam[:40])
save("stream_cut_header", pam + b"P7\nWIDTH 3\nHEI")
save("huge.pam", b"P7\nWIDTH 100000\nHEIGHT 100000\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n" + b"x" * 100)
save("overflow.pam", b"P7\nWIDTH 4294967296\nHEIGHT 4294967296\nDEPTH 3\nMAXVAL 255\nENDHDR\n")
save("no_endhdr.pam", b"P7\nWIDTH 3\nHEIGHT 5\nDEPTH 3\nMAXVAL 255\n" + rgb.tobytes())
save("depth5.pam", b"P7\nWIDTH 3\nHEIGHT 5\nDEPTH 5\nMAXVAL 255\nENDHDR\n" + bytes(75))
save("maxval0.pam", b"P7\nWIDTH 3\nHEIGHT 5\nDEPTH 3\nMAXVAL 0\nENDHDR\n" + bytes(45))
save("maxval70000.pam", b"P7\nWIDTH 3\nHEIGHT 5\nDEPTH 3\nMAXVAL 70000\nENDHDR\n" + bytes(90))
save("negative.ppm", b"P6\n-3 5\n255\n" + rgb.tobytes())
save("cut.ppm", ppm[:-1])
save("cut_header.ppm", b"P6\n3 5\n25")
save("huge.ppm", b"P6\n100000 100000\n255\n" + b"x" * 100)
save("trailing_garbage.ppm", ppm + b"GARBAGE")
save("plain_bad_sample.pgm", b"P2\n2 2\n255\n1 2 3 300\n")
save("plain_cut.pgm", b"P2\n2 2\n255\n1 2 3")
save("cut.jpg", good_jpeg[: len(good_jpeg) // 2])
# A baseline JPEG whose SOF0 announces 60000x60000 (3.6e9 pixels).
sof = good_jpeg.find(b"\xff\xc0")
save("huge.jpg", good_jpeg[:sof + 5] + struct.pack(">HH", 60000, 60000) + good_jpeg[sof + 9:])
save("not_jpeg_after_soi.jpg", b"\xff\xd8\xff" + b"\0" * 50)
save("cut.pfm", b"Pf\n3 5\n-1.0\n" + b"\0" * 20)
save("nan.pfm", b"Pf\n3 5\n-1.0\n" + struct.pack("<f", float("nan")) * 15)
save("text.png", b"<html>not an image</html>\n")
save("empty", b"")
PY

# Single images and streams, through the tools that read frames.
for tool in "eq-canon -g C4" "eq-score -g D4" "eq-orbit -g C4"; do
  t=${tool%% *}
  expect 2 "$t truncated-png" "frame 1 of '$tmp/cut_idat.png' is truncated" $tool "$tmp/cut_idat.png"
  expect 2 "$t truncated-pam" "frame 1 of '$tmp/cut.pam' is truncated: expected 45 bytes of pixels, got 35" \
    $tool "$tmp/cut.pam"
  expect 2 "$t truncated-ppm" "frame 1 of '$tmp/cut.ppm' is truncated" $tool "$tmp/cut.ppm"
  expect 2 "$t oversized-png" "announces 100000x100000 pixels (10000000000), more than the limit of 268435456 pixels" \
    $tool "$tmp/huge.png"
done
expect 2 "truncated-png-before-iend" "is truncated" eq-canon "$tmp/cut_before_iend.png"
expect 2 "png-bad-crc" "is not a valid PNG" eq-canon "$tmp/bad_crc.png"
expect 2 "png-corrupt-zlib" "is not a valid PNG" eq-canon "$tmp/corrupt_zlib.png"
expect 2 "png-chunk-claims-2GB" "is longer than the limit of 1073741824 bytes" eq-canon "$tmp/huge_chunk.png"
expect 2 "png-chunk-claims-1GB" "is truncated: expected 1000000004 bytes of PNG chunk 'IDAT', got 100" \
  eq-canon "$tmp/big_chunk.png"
expect 2 "png-zero-width" "is not a valid PNG" eq-canon "$tmp/zero_width.png"
expect 2 "png-bad-bit-depth" "is not a valid PNG" eq-canon "$tmp/bad_depth.png"
expect 2 "oversized-pam" "announces 100000x100000 pixels" eq-canon "$tmp/huge.pam"
expect 2 "overflowing-pam" "4294967296" eq-canon "$tmp/overflow.pam"
expect 2 "oversized-ppm" "announces 100000x100000 pixels" eq-canon "$tmp/huge.ppm"
expect 2 "oversized-jpeg" "announces 60000x60000 pixels (3600000000)" eq-canon "$tmp/huge.jpg"
expect 2 "max-pixels-option" "announces 3x5 pixels (15), more than the limit of 14 pixels" \
  eq-canon --max-pixels 14 "$tmp/good.png"
expect 2 "pam-without-endhdr" "frame 1 of '$tmp/no_endhdr.pam'" eq-canon "$tmp/no_endhdr.pam"
expect 2 "pam-depth-5" "frame 1 of '$tmp/depth5.pam'" eq-canon "$tmp/depth5.pam"
expect 2 "pam-maxval-0" "frame 1 of '$tmp/maxval0.pam'" eq-canon "$tmp/maxval0.pam"
expect 2 "pam-maxval-70000" "frame 1 of '$tmp/maxval70000.pam'" eq-canon "$tmp/maxval70000.pam"
expect 2 "ppm-negative-width" "frame 1 of '$tmp/negative.ppm'" eq-canon "$tmp/negative.ppm"
expect 2 "ppm-cut-in-header" "frame 1 of '$tmp/cut_header.ppm'" eq-canon "$tmp/cut_header.ppm"
expect 2 "plain-pgm-sample-over-maxval" "frame 1 of '$tmp/plain_bad_sample.pgm'" eq-canon "$tmp/plain_bad_sample.pgm"
expect 2 "plain-pgm-cut" "frame 1 of '$tmp/plain_cut.pgm'" eq-canon "$tmp/plain_cut.pgm"
expect 2 "truncated-jpeg" "'$tmp/cut.jpg'" eq-canon "$tmp/cut.jpg"
expect 2 "jpeg-garbage" "'$tmp/not_jpeg_after_soi.jpg'" eq-canon "$tmp/not_jpeg_after_soi.jpg"
expect 2 "truncated-pfm" "frame 1 of '$tmp/cut.pfm' is truncated" eq-canon "$tmp/cut.pfm"
expect 2 "not-an-image" "'$tmp/text.png'" eq-canon "$tmp/text.png"
expect 2 "empty-file-as-image" "'$tmp/empty'" eq-check canon "$tmp/empty"
# NaN samples count as 0 for the built-in scorer: a frame of NaNs scores 0 everywhere, which is
# a tie, reported as ambiguous (exit 0), not a crash or a random choice.
if eq-canon -g C4 -t "$tmp/nan.json" "$tmp/nan.pfm" >"$tmp/out" 2>"$tmp/err" &&
   grep -q '"ambiguous":true' "$tmp/nan.json" && grep -q '"scores":\[0.0,0.0,0.0,0.0\]' "$tmp/nan.json"; then
  echo "ok   nan-pixels: scores 0, ambiguous, exit 0"
else
  echo "FAIL nan-pixels: $(cat "$tmp/err" "$tmp/nan.json" 2>/dev/null)" >&2
  failures=$((failures + 1))
fi

# Refused before allocating: with 512 MB of address space (a 100000x100000 RGB frame needs
# 30 GB, the lying chunk 1 GB), each is still the one clear message, not an out-of-memory.
# (Not under AddressSanitizer, which reserves terabytes of address space up front.)
if ! ldd "$(command -v eq-canon)" | grep -q libasan; then
  for f in huge.png huge.pam huge.ppm huge.jpg big_chunk.png; do
    tool_name=eq-canon expect 2 "capped-memory-$f" "'$tmp/$f'" bash -c 'ulimit -v 524288 && exec eq-canon "$1"' eq-canon "$tmp/$f"
  done
fi

# A stream cut inside frame N: the error names frame N; what reached stdout before it is whole
# frames only (at most N-1: eq-canon holds a frame back until it knows whether it is the last).
whole_frames() {  # whole_frames NAME MAX: $tmp/out must be at most MAX whole frames
  local frames
  if ! frames=$(eq-score -g C1 <"$tmp/out" | wc -l) || [ "$frames" -gt "$2" ]; then
    echo "FAIL $1: stdout is not at most $2 whole frames" >&2
    failures=$((failures + 1))
  fi
}
stdout_ok=1
expect 2 "stream-cut-in-png-frame-2" "frame 2 of '$tmp/stream_cut_png' is truncated" eq-canon -g C4 "$tmp/stream_cut_png"
whole_frames stream-cut-png 1
expect 2 "stream-cut-in-pam-frame-3" "frame 3 of '$tmp/stream_cut_pam' is truncated" eq-canon -g C4 "$tmp/stream_cut_pam"
whole_frames stream-cut-pam 2
expect 2 "orbit-stream-cut-in-pam-frame-3" "frame 3 of '$tmp/stream_cut_pam' is truncated" eq-orbit -g C4 "$tmp/stream_cut_pam"
whole_frames orbit-stream-cut-pam 8
expect 2 "stream-cut-in-header-frame-2" "frame 2 of '$tmp/stream_cut_header'" eq-orbit -g C2 "$tmp/stream_cut_header"
expect 2 "garbage-after-frame" "frame 2" eq-score -g C2 "$tmp/trailing_garbage.ppm"
stdout_ok=
stdin=$tmp/stream_cut_pam
stdout_ok=1 expect 2 "stdin-stream-cut" "frame 3 of standard input is truncated" eq-canon -g C4 -
stdin=/dev/null

# Nothing at all on stdin is a stream of no frames: no output, exit 0.
if eq-canon -g C4 </dev/null >"$tmp/out" 2>"$tmp/err" && [ ! -s "$tmp/out" ] && [ ! -s "$tmp/err" ]; then
  echo "ok   empty-stream: no frames, no output, exit 0"
else
  echo "FAIL empty-stream" >&2
  failures=$((failures + 1))
fi
finish
