#!/bin/bash
# What a process loads and flushes: the tools link OpenCV core but not imgproc (eq-check's
# contact sheets draw through the plug-in too); eq_imgproc.so is loaded only when a frame is
# turned off the pixel grid (C8) or a sheet is drawn, never for right-angle turns (C4, D4), and
# gives the same pixels either way;
# eq-canon --records flushes files to disk (fsync) only with --fsync, one per file written.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
data=/usr/lib/python3/dist-packages/skimage/data
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -r "$data/chelsea.png" ] || { echo "SKIP: python3-skimage is not installed" >&2; exit 77; }

for tool in eq-orbit eq-score eq-canon eq-uncanon eq-fit eq-check eq-dataset; do
  [ "$(ldd "$EQ_BIN/$tool" | grep -c libopencv_imgproc || true)" -eq 0 ] \
    || fail "$tool links opencv_imgproc"
  [ "$(ldd "$EQ_BIN/$tool" | grep -c libopencv_core || true)" -eq 1 ] \
    || fail "$tool does not link opencv_core"
done
[ "$(ldd "$EQ_BIN/plugins/eq_imgproc.so" | grep -c libopencv_imgproc)" -eq 1 ] \
  || fail "eq_imgproc.so does not link imgproc"

# A 41x53 crop of a photo.
"$python" - "$data/chelsea.png" "$tmp/photo.png" <<'PY'
import sys, cv2
cv2.imwrite(sys.argv[2], cv2.imread(sys.argv[1])[60:113, 140:181])
PY

# The shared objects one process opens, by the dynamic loader's own account.
opened() { LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -o 'file=[^ ]*' | sort -u; }
for group in C4 D4; do
  if opened eq-canon -g "$group" "$tmp/photo.png" | grep -q imgproc; then
    fail "eq-canon -g $group loads imgproc"
  fi
done
opened eq-canon -g C8 "$tmp/photo.png" | grep -q 'eq_imgproc.so' || fail "eq-canon -g C8 does not load eq_imgproc.so"
# eq-check: an audit of right-angle turns loads no imgproc; its contact sheet draws through the
# plug-in.
if opened eq-check canon -g C4 "$tmp/photo.png" | grep -q imgproc; then
  fail "eq-check canon -g C4 loads imgproc"
fi
opened eq-check canon -g C4 --sheet "$tmp/sheet.png" "$tmp/photo.png" | grep -q 'eq_imgproc.so' ||
  fail "eq-check canon --sheet does not load eq_imgproc.so"
[ -s "$tmp/sheet.png" ] || fail "eq-check canon --sheet wrote no sheet"

# The C8 orbit through the plug-in equals OpenCV's own warpAffine about the canvas centre.
eq-orbit -g C8 --canvas keep -o pam "$tmp/photo.png" > "$tmp/orbit.pam"
"$python" - "$tmp/photo.png" "$tmp/orbit.pam" <<'PY' || fail "C8 orbit differs from cv2.warpAffine"
import sys, math, cv2, numpy as np
photo = cv2.cvtColor(cv2.imread(sys.argv[1]), cv2.COLOR_BGR2RGB)
data = open(sys.argv[2], "rb").read()
frames = []
while data:
    end = data.index(b"ENDHDR\n") + 7
    header = dict(l.split(b" ", 1) for l in data[:end].split(b"\n")[1:-2])
    w, h, d = int(header[b"WIDTH"]), int(header[b"HEIGHT"]), int(header[b"DEPTH"])
    frames.append(np.frombuffer(data[end:end + w * h * d], np.uint8).reshape(h, w, d))
    data = data[end + w * h * d:]
assert len(frames) == 8, len(frames)
h, w = photo.shape[:2]
assert frames[0].shape[:2] == (h, w), frames[0].shape
cx, cy = (w - 1) / 2, (h - 1) / 2
for k, frame in enumerate(frames):
    if k % 2 == 0:
        continue  # right angles are grid permutations, not warps
    # Conventions: image axes x right, y down; +angle is counter-clockwise as seen.
    a = 2 * math.pi * k / 8
    c, s = math.cos(a), math.sin(a)
    m = np.array([[c, s, cx - c * cx - s * cy], [-s, c, cy + s * cx - c * cy]])
    want = cv2.warpAffine(photo, m, (w, h), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    diff = int(np.abs(want.astype(int) - frame.astype(int)).max())
    assert diff <= 1, (k, diff)
PY

# fsync only with --fsync: none without, one per file (two images and a sidecar per record).
if command -v strace >/dev/null; then
  mkdir "$tmp/in" "$tmp/o1" "$tmp/o2"
  for i in 0 1 2; do cp "$tmp/photo.png" "$tmp/in/p$i.png"; done
  printf '{"image": "p%d.png"}\n' 0 1 2 > "$tmp/in/records.jsonl"
  # LeakSanitizer cannot run under ptrace: under AddressSanitizer (make sanitize) it is off
  # for these runs, the rest of the sanitizers stay on.
  count() {
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
      strace -f -e trace=fsync,fdatasync "$@" 2>&1 >/dev/null | grep -c 'fsync(' || true
  }
  n=$(count eq-canon --records --resume -O "$tmp/o1" "$tmp/in/records.jsonl")
  [ "$n" -eq 0 ] || fail "eq-canon --records flushed $n files without --fsync"
  n=$(count eq-canon --records --resume --fsync -O "$tmp/o2" "$tmp/in/records.jsonl")
  [ "$n" -eq 6 ] || fail "eq-canon --records --fsync flushed $n files, not 6"
  cmp -s <(ls "$tmp/o1") <(ls "$tmp/o2") || fail "--fsync wrote other files"
else
  echo "note: strace is not installed; the --fsync counts were not checked"
fi
echo PASS
