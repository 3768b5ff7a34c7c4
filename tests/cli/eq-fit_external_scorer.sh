#!/usr/bin/env bash
# External scorers stay first-class next to eq-fit's fitted one: examples/scorers/top_light.py
# (Python + numpy) reads the orbit eq-orbit writes and prints scores that eq-canon --scores
# takes. The canonical image of every turned copy of a photo is the same, byte for byte, and
# the transform record's g_est is the turn; a stream that ends inside an orbit is refused.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
scorer="$EQ_SOURCE_DIR/examples/scorers/top_light.py"
data=/usr/lib/python3/dist-packages/skimage/data
for photo in chelsea astronaut coins; do
  mkdir "$tmp/$photo"
  "$EQ_BIN/eq-orbit" -g C4 -O "$tmp/$photo" "$data/$photo.png" >/dev/null
  for k in 0 1 2 3; do
    turned="$tmp/$photo/orbit-1-$k.png"
    "$EQ_BIN/eq-orbit" -g C4 -o pam "$turned" | /usr/bin/python3 "$scorer" -n 4 >"$tmp/s.jsonl" ||
      { echo "FAIL top_light.py on $photo turned $k"; fail=1; }
    [ "$(wc -l <"$tmp/s.jsonl")" -eq 1 ] || { echo "FAIL $photo $k: not one line of scores"; fail=1; }
    "$EQ_BIN/eq-canon" -g C4 --scores "$tmp/s.jsonl" -t "$tmp/t$k.json" "$turned" >"$tmp/c$k.png" ||
      { echo "FAIL eq-canon --scores on $photo turned $k"; fail=1; }
    cmp -s "$tmp/c0.png" "$tmp/c$k.png" || { echo "FAIL $photo: canonical image of turn $k differs"; fail=1; }
  done
  # g_est(g . I) = g * g_est(I): with C4, (k + g_est(I)) mod 4.
  /usr/bin/python3 - "$tmp" "$photo" <<'EOF2' || fail=1
import json, sys
tmp, photo = sys.argv[1], sys.argv[2]
g = [json.load(open(f"{tmp}/t{k}.json"))["g_est"] for k in range(4)]
r = json.load(open(f"{tmp}/t0.json"))
if r["scorer"] != "external" or r["ambiguous"]:
    print(f"FAIL {photo}: scorer {r['scorer']}, ambiguous {r['ambiguous']}"); sys.exit(1)
if g != [(k + g[0]) % 4 for k in range(4)]:
    print(f"FAIL {photo}: g_est of the turns {g}"); sys.exit(1)
EOF2
done
"$EQ_BIN/eq-orbit" -g C4 -o pam "$data/camera.png" | /usr/bin/python3 "$scorer" -n 3 >"$tmp/out" 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "^top_light.py: the stream ends inside an orbit (1 of 3 frames)" "$tmp/err" ||
  { echo "FAIL a partial orbit: $(cat "$tmp/err")"; fail=1; }
exit $fail
