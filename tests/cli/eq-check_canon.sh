#!/bin/bash
# eq-check canon: the canonicalizer audit on the example scenes, as a table and as JSON, on
# files, frame streams and stdin; an interpolated group judged by its tolerance.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Exact groups: invariant and consistent, exit 0.
for group in C1 C2 C4 D1 D2 D4; do
  eq-check canon -g "$group" "$scenes"/scene-*.png >"$tmp/out" || fail "$group: exit $?"
  grep -q "^verdict: pass: 3 images" "$tmp/out" || fail "$group: no pass verdict"
done
cat "$tmp/out"
grep -q "^$scenes/scene-a.png  *96x96  *8  *0  *0  *0  " "$tmp/out" || fail "no row for scene-a.png"
# The report says what the turned copies were: turns of the canvas, or with --translate turns
# of the whole input.
sed -n 2p "$tmp/out" | grep -qxF "g . I: the canvas of I turned by g (not I turned before placement)" ||
  fail "no line saying what g . I was: $(sed -n 2p "$tmp/out")"
eq-check canon -g C4 --translate mass "$scenes/scene-a.png" >"$tmp/translated" || fail "--translate"
sed -n 2p "$tmp/translated" | grep -qxF "g . I: the whole input I turned by g (not its centred canvas)" ||
  fail "--translate: $(sed -n 2p "$tmp/translated")"

# The canvas policies and the disk mask keep exact groups exact.
eq-check canon -g C4 --canvas keep "$scenes/scene-c.png" >/dev/null || fail "keep canvas"
eq-check canon -g D4 --canvas diagonal --disk-mask --fill 7 "$scenes/scene-c.png" >/dev/null ||
  fail "diagonal canvas"

# JSON: one document.
eq-check canon -g D4 --json "$scenes/scene-b.png" >"$tmp/json"
[ "$(wc -l <"$tmp/json")" -eq 1 ] || fail "--json is not one line"
"$python" - "$tmp/json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["check"] == "canon" and r["group"] == "D4" and r["pass"] is True, r
(image,) = r["images"]
assert image["elements"] == 8 and image["exact"] is True, image
assert image["invariance_failures"] == 0 and image["consistency_failures"] == 0, image
assert image["min_margin"] > 0 and image["failures"] == [], image
assert r["summary"]["elements"] == 8, r
assert r["copies"] == "canvas", r["copies"]
PY

# A frame stream (two concatenated PNGs) on stdin: one row per frame, labelled -#1 and -#2.
cat "$scenes/scene-a.png" "$scenes/scene-c.png" | eq-check canon --json - >"$tmp/stream"
"$python" - "$tmp/stream" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert [i["image"] for i in r["images"]] == ["-#1", "-#2"], r["images"]
assert [i["size"] for i in r["images"]] == [[96, 96], [120, 80]], r["images"]
PY
# No IMAGE: standard input.
eq-check canon <"$scenes/scene-a.png" | grep -q "^verdict: pass: 1 image," || fail "stdin"

# An interpolated group: canonical images differ a little; the tolerance decides.
eq-check canon -g C8 --canvas diagonal --tolerance 255 "$scenes/scene-b.png" >"$tmp/c8" ||
  fail "C8 with a large tolerance: exit $?"
grep -q "interpolated orbit" "$tmp/c8" || fail "C8 table does not say it is interpolated"
set +e
eq-check canon -g C8 --canvas diagonal --image-tolerance 0 "$scenes/scene-b.png" >"$tmp/c8strict"
status=$?
set -e
[ "$status" -eq 1 ] || fail "C8 with tolerance 0: exit $status, wanted 1"
grep -q "^verdict: FAIL" "$tmp/c8strict" || fail "no FAIL verdict"
grep -q "canon(g.I) differs from canon(I)" "$tmp/c8strict" || fail "the failing element is not listed"

# --help and --version go to stdout with status 0.
eq-check --help | grep -q "canon" || fail "--help"
eq-check policy --help | grep -q -- "--angle-tolerance" || fail "policy --help"
eq-check --version | grep -q "^eq-check (eq-tools) " || fail "--version"
echo "eq-check canon: all good"
