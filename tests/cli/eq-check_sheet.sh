#!/bin/bash
# eq-check --sheet: the contact sheet is a whole PNG of the expected size, written for a pass and
# for a failure, never for trouble (no partial file), and never to standard output.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
schema=$src/examples/pick.schema.json
pick=$src/examples/policy/pick_policy.py
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }
# png_size FILE: "WIDTH HEIGHT" from the IHDR chunk; fails unless FILE is a PNG ending in IEND.
png_size() {
  "$python" - "$1" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", "not a PNG"
assert data[-12:-8] == b"\0\0\0\0" and data[-8:-4] == b"IEND", "no IEND at the end"
print(*struct.unpack(">II", data[16:24]))
PY
}

# canon: one row per image, 8 tiles under D4: 10 + 8 * 154 = 1242 px wide; 3 rows of 190 px
# below a 32 px head: 10 + 22 + 3 * 190 + 10 = 612 px high.
status_of eq-check canon -g D4 --sheet "$tmp/canon.png" "$scenes"/scene-*.png
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "canon --sheet: exit $status"; }
grep -q "^verdict: pass" "$tmp/out" || fail "canon --sheet: the report is missing"
[ "$(png_size "$tmp/canon.png")" = "1242 612" ] || fail "canon sheet size $(png_size "$tmp/canon.png")"

# policy --raw, failing: two rows (raw and wrapped) per image, written although the verdict is
# FAIL.
status_of eq-check policy -g C4 -s "$schema" --raw --sheet "$tmp/policy.png" "$scenes/scene-a.png" \
  "$scenes/scene-c.png" -- "$pick"
[ "$status" -eq 1 ] || { cat "$tmp/err"; fail "policy --sheet: exit $status"; }
read -r width height < <(png_size "$tmp/policy.png")
[ "$height" -eq 802 ] && [ "$width" -ge 640 ] || fail "policy sheet size $width x $height"

# Trouble: no sheet at all, and no temporary file left behind.
printf '#!/bin/sh\ncat >/dev/null; exit 3\n' >"$tmp/broken"
chmod +x "$tmp/broken"
status_of eq-check policy -s "$schema" --sheet "$tmp/broken.png" "$scenes/scene-a.png" -- "$tmp/broken"
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "broken policy: exit $status"
[ ! -e "$tmp/broken.png" ] || fail "a sheet was written for trouble"
status_of eq-check canon --sheet "$tmp/no/such/folder/s.png" "$scenes/scene-a.png"
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "unwritable sheet: exit $status"
grep -q "no/such/folder" "$tmp/err" || fail "unwritable sheet: not named"
status_of eq-check canon --sheet - "$scenes/scene-a.png"
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "--sheet -: exit $status"
[ -z "$(find "$tmp" -name '.*.tmp.*')" ] || fail "temporary files left behind"
echo "eq-check --sheet: all good"
