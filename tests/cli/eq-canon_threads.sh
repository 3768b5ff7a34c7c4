#!/usr/bin/env bash
# eq-canon -j N and eq-score -j N on frame streams: the same bytes as one thread, frames and
# records in input order, whatever order the workers finish in.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
py=/usr/bin/python3
[ -f /usr/lib/python3/dist-packages/skimage/data/astronaut.png ] || {
  echo "SKIP: python3-skimage is not installed" >&2; exit 77; }

# 60 frames of different sizes (1x1 .. 59x37) and contents, as one PAM stream: workers finish
# out of order, since the frames cost different amounts.
"$py" - "$tmp/s.pam" <<'PY'
import sys
import numpy as np
from PIL import Image
photo = np.asarray(Image.open("/usr/lib/python3/dist-packages/skimage/data/astronaut.png").convert("RGB"))
with open(sys.argv[1], "wb") as f:
    for i in range(60):
        w, h = 1 + (i * 7) % 59, 1 + (i * 5) % 37
        if i % 10 == 0:
            w, h = 225, 224
        a = photo[i:i + h, 2 * i:2 * i + w]
        f.write(b"P7\nWIDTH %d\nHEIGHT %d\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n" % (w, h))
        f.write(np.ascontiguousarray(a).tobytes())
PY
"$EQ_BIN/eq-canon" -t "$tmp/t1.jsonl" "$tmp/s.pam" >"$tmp/c1.pam" || fail=1
for j in 2 3 0; do
  "$EQ_BIN/eq-canon" -j $j -t "$tmp/t$j.jsonl" "$tmp/s.pam" >"$tmp/c$j.pam" || fail=1
  cmp -s "$tmp/c1.pam" "$tmp/c$j.pam" || { echo "FAIL eq-canon -j $j frames differ"; fail=1; }
  cmp -s "$tmp/t1.jsonl" "$tmp/t$j.jsonl" || { echo "FAIL eq-canon -j $j records differ"; fail=1; }
done
[ "$(wc -l <"$tmp/t1.jsonl")" = 60 ] || { echo "FAIL eq-canon: not 60 records"; fail=1; }

"$EQ_BIN/eq-score" -g D4 "$tmp/s.pam" >"$tmp/s1.jsonl" || fail=1
"$EQ_BIN/eq-score" -g D4 -j 2 "$tmp/s.pam" >"$tmp/s2.jsonl" || fail=1
cmp -s "$tmp/s1.jsonl" "$tmp/s2.jsonl" || { echo "FAIL eq-score -j 2 differs"; fail=1; }
[ "$(tail -n 1 "$tmp/s2.jsonl" | grep -o '"frame":60')" = '"frame":60' ] ||
  { echo "FAIL eq-score: last record is not frame 60"; fail=1; }

# A truncated stream: the frames before the bad one are written whole, then status 2.
head -c 20000 "$tmp/s.pam" >"$tmp/cut.pam"
"$EQ_BIN/eq-canon" -j 2 -o pam "$tmp/cut.pam" >"$tmp/cut.out" 2>"$tmp/err"
[ $? = 2 ] || { echo "FAIL truncated: status not 2"; fail=1; }
grep -q "is truncated" "$tmp/err" || { echo "FAIL truncated: $(cat "$tmp/err")"; fail=1; }
"$EQ_BIN/eq-canon" -o pam "$tmp/cut.pam" >"$tmp/cut1.out" 2>/dev/null
cmp -s "$tmp/cut.out" "$tmp/cut1.out" || { echo "FAIL truncated: -j 2 wrote other frames than -j 1"; fail=1; }

exit $fail
