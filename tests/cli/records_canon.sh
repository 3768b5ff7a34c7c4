#!/usr/bin/env bash
# eq-canon --records: images by path, several per record turned by one transform, actions into
# the canonical frame, unknown fields in place, order kept with threads, safe and atomic
# outputs, --resume. The oracles are numpy's (records_fixture.py), not eq-tools'.
set -u
here=$(cd "$(dirname "$0")" && pwd)
canon="$EQ_BIN/eq-canon"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
[ -f /usr/lib/python3/dist-packages/skimage/data/chelsea.png ] || {
  echo "SKIP: python3-skimage is not installed" >&2; exit 77; }

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

"$py" "$here/records_fixture.py" make "$tmp/in" || exit 1
args=(--records --image-field /image --image-field /height,interp=nearest
      -f /action/pick=pixel_point)

# One thread: every output checked against np.rot90 and the hand-derived point map.
mkdir "$tmp/o1"
"$canon" "${args[@]}" -O "$tmp/o1" "$tmp/in/records.jsonl" >"$tmp/o1.jsonl" 2>"$tmp/err"
check "status, 1 thread" "0" "$?"
check "stderr, 1 thread" "" "$(cat "$tmp/err")"
"$py" "$here/records_fixture.py" check "$tmp/in" "$tmp/o1" "$tmp/o1.jsonl" || fail=1

# Two threads: the same bytes, records in input order.
mkdir "$tmp/o2"
"$canon" "${args[@]}" -j 2 -O "$tmp/o2" "$tmp/in/records.jsonl" >"$tmp/o2.jsonl"
cmp -s "$tmp/o1.jsonl" "$tmp/o2.jsonl" || { echo "FAIL -j 2 records differ from -j 1"; fail=1; }
diff -r "$tmp/o1" "$tmp/o2" >/dev/null || { echo "FAIL -j 2 images differ from -j 1"; fail=1; }

# Standard input with --root gives the same records.
mkdir "$tmp/o3"
"$canon" "${args[@]}" --root "$tmp/in" -O "$tmp/o3" <"$tmp/in/records.jsonl" >"$tmp/o3.jsonl"
cmp -s "$tmp/o1.jsonl" "$tmp/o3.jsonl" || { echo "FAIL --root with stdin differs"; fail=1; }

# Existing outputs are not overwritten without --overwrite: status 2, nothing on stdout.
"$canon" "${args[@]}" -O "$tmp/o1" "$tmp/in/records.jsonl" >"$tmp/out" 2>"$tmp/err"
check "no overwrite: status" "2" "$?"
check "no overwrite: stdout" "" "$(cat "$tmp/out")"
check "no overwrite: message" \
  "eq-canon: '$tmp/in/records.jsonl' line 1: '$tmp/o1/rgb/0000.png' exists already; not overwriting it (--overwrite replaces it)" \
  "$(cat "$tmp/err")"
"$canon" "${args[@]}" --overwrite -O "$tmp/o1" "$tmp/in/records.jsonl" >"$tmp/out"
cmp -s "$tmp/o1.jsonl" "$tmp/out" || { echo "FAIL --overwrite output differs"; fail=1; }

# --resume: a second run reuses finished records (files untouched) and redoes missing ones.
mkdir "$tmp/r"
"$canon" "${args[@]}" --resume -O "$tmp/r" "$tmp/in/records.jsonl" >"$tmp/r1.jsonl"
cmp -s "$tmp/o1.jsonl" "$tmp/r1.jsonl" || { echo "FAIL --resume first run differs"; fail=1; }
check "sidecars" "4" "$(find "$tmp/r" -name '*.eq.json' | wc -l)"
rm "$tmp/r/rgb/0002.png"                # an interrupted record: its image is gone
before=$(stat -c %i "$tmp/r/rgb/0001.png")
"$canon" "${args[@]}" --resume -O "$tmp/r" "$tmp/in/records.jsonl" >"$tmp/r2.jsonl"
check "resume: status" "0" "$?"
cmp -s "$tmp/o1.jsonl" "$tmp/r2.jsonl" || { echo "FAIL --resume second run differs"; fail=1; }
check "resume: finished file untouched" "$before" "$(stat -c %i "$tmp/r/rgb/0001.png")"
cmp -s "$tmp/o1/rgb/0002.png" "$tmp/r/rgb/0002.png" || { echo "FAIL resume: 0002 not redone"; fail=1; }

# A non-square photo (320x160): all turned copies give one canonical image.
mkdir "$tmp/w"
"$canon" --records -O "$tmp/w" "$tmp/in/wide.jsonl" >"$tmp/w.jsonl"
check "wide: status" "0" "$?"
check "wide: canonical images" "1" \
  "$(md5sum "$tmp"/w/wide/*.png | cut -d' ' -f1 | sort -u | wc -l)"
check "wide: canonical size" "[320,320]" \
  "$(head -n 1 "$tmp/w.jsonl" | "$py" -c 'import json,sys; print(json.dumps(json.load(sys.stdin)["eq"]["canonical_size"]).replace(" ",""))')"

# Output format: -o pam renames the outputs.
mkdir "$tmp/p"
"$canon" --records -o pam -O "$tmp/p" "$tmp/in/wide.jsonl" >"$tmp/p.jsonl"
check "-o pam: names" "wide/0000.pam" \
  "$(head -n 1 "$tmp/p.jsonl" | "$py" -c 'import json,sys; print(json.load(sys.stdin)["image"])')"
[ -f "$tmp/p/wide/0000.pam" ] || { echo "FAIL -o pam: no file"; fail=1; }

exit $fail
