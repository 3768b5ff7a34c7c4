#!/usr/bin/env bash
# The dependency check fails when a package the tests need leaves setup-deps' lists: without
# python3-opencv (cv2) and ffmpeg (ffprobe) it names both, with the file and line that use them,
# and exits 1. Whatever this machine has installed.
set -u
src=${EQ_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed '/^python3-opencv$/d; /^ffmpeg$/d' "$src/scripts/setup-deps" > "$tmp/setup-deps"
/usr/bin/python3 "$src/tests/deps/check_test_deps.py" --setup-deps "$tmp/setup-deps" "$src" \
  > "$tmp/out" 2> "$tmp/err"
status=$?
fail=0
[ "$status" -eq 1 ] || { echo "expected exit 1, got $status" >&2; fail=1; }
grep -q "the Python module cv2 comes from python3-opencv, which scripts/setup-deps --test does not install" "$tmp/out" ||
  { echo "cv2 not named" >&2; fail=1; }
grep -q "the program ffprobe comes from ffmpeg, which scripts/setup-deps --test does not install" "$tmp/out" ||
  { echo "ffprobe not named" >&2; fail=1; }
grep -q "^tests/cli/video_ffmpeg.sh:[0-9]*: " "$tmp/out" || { echo "no file:line" >&2; fail=1; }
[ "$fail" -eq 0 ] || { cat "$tmp/out" "$tmp/err" >&2; exit 1; }
echo "check_test_deps_catches: ok"
