#!/bin/bash
# Record streams name files; outputs go only under the output folder given with -O. A record
# whose output name would leave it (through "..", an absolute path, a symbolic link inside the
# folder, a NUL byte) is refused with one clear message and exit status 2; an existing output
# is not overwritten unless --overwrite says so; and nothing outside the folder changes, ever.
set -u
. "$(dirname "$0")/hostile_common.inc"
if ! eq-canon --help 2>/dev/null | grep -q -- "--records"; then
  echo "SKIP: this eq-canon has no --records mode (record streams with -O DIR) to test"
  exit 77
fi
scene=$src/examples/scenes/scene-a.png
mkdir -p "$tmp/data/sub" "$tmp/elsewhere" "$tmp/canon"
cp "$scene" "$tmp/data/a.png"
cp "$scene" "$tmp/data/sub/b.png"
cp "$scene" "$tmp/outside.png"
cp "$scene" "$tmp/elsewhere/victim.png"

# state: a listing (path, type, size, checksum) of everything under $tmp but the output folder.
state() {
  (cd "$tmp" && find . -path ./canon -prune -o -path ./out -prune -o -path ./err -prune -o -path ./out.stdout -prune -o \
    -printf '%p %y %s\n' | sort && find elsewhere data outside.png -type f -exec md5sum {} + | sort)
}
records() {  # records LINE...: $tmp/data/r.jsonl
  printf '%s\n' "$@" >"$tmp/data/r.jsonl"
}
canon=(eq-canon -g C4 --records -O "$tmp/canon" "$tmp/data/r.jsonl")
extra=()

# refuse NAME TEXT RECORD-LINE...: eq-canon --records refuses, and nothing outside -O changes.
refuse() {
  local name=$1 text=$2 before
  shift 2
  records "$@"
  before=$(state)
  expect 2 "$name" "$text" "${canon[@]}" "${extra[@]}"
  if [ "$(state)" != "$before" ]; then
    echo "FAIL $name: something outside the output folder changed:" >&2
    diff <(echo "$before") <(state) >&2
    failures=$((failures + 1))
  fi
}

refuse dot-dot "'../outside.png'" '{"image": "../outside.png"}'
refuse dot-dot-inside "'sub/../../outside.png'" '{"image": "sub/../../outside.png"}'
refuse absolute-outside "'$tmp/outside.png' is outside the root" "{\"image\": \"$tmp/outside.png\"}"
refuse nul-byte "holds a NUL byte" '{"image": "a.png\u0000../../x"}'
# A folder inside -O that is a symbolic link to elsewhere: writing through it would land outside.
ln -s "$tmp/elsewhere" "$tmp/canon/sub"
refuse link-folder "sub" '{"image": "sub/b.png"}'
rm "$tmp/canon/sub"
# The output file itself a symbolic link to a file outside.
ln -s "$tmp/elsewhere/victim.png" "$tmp/canon/a.png"
refuse link-file "a.png" '{"image": "a.png"}'
extra=(--overwrite)  # not even when asked to overwrite
refuse link-file-overwrite "a.png" '{"image": "a.png"}'
extra=()
rm "$tmp/canon/a.png"

# A good record writes its output; a second run does not overwrite it; --overwrite does.
records '{"image": "a.png"}'
if "${canon[@]}" >"$tmp/out.stdout" 2>"$tmp/err" && [ -s "$tmp/canon/a.png" ]; then
  echo "ok   first-write: $tmp/canon/a.png written"
else
  echo "FAIL first-write: $(cat "$tmp/err")" >&2
  failures=$((failures + 1))
fi
printf 'precious' >"$tmp/canon/a.png"
expect 2 no-overwrite "exists already" "${canon[@]}"
if [ "$(cat "$tmp/canon/a.png")" = precious ]; then
  echo "ok   no-overwrite-kept: the existing file is unchanged"
else
  echo "FAIL no-overwrite-kept: the existing file was changed" >&2
  failures=$((failures + 1))
fi
if eq-canon -g C4 --records --overwrite -O "$tmp/canon" "$tmp/data/r.jsonl" >/dev/null 2>"$tmp/err" &&
   [ "$(head -c 4 "$tmp/canon/a.png" | od -An -c | tr -d ' ')" = '211PNG' ]; then
  echo "ok   overwrite: --overwrite replaced it with the image"
else
  echo "FAIL overwrite: $(cat "$tmp/err")" >&2
  failures=$((failures + 1))
fi
# No temporary files are left behind in the output folder.
leftovers=$(find "$tmp/canon" -type f ! -name 'a.png' | wc -l)
if [ "$leftovers" -eq 0 ]; then
  echo "ok   no-leftovers: nothing but the outputs in the output folder"
else
  echo "FAIL no-leftovers: $(find "$tmp/canon" -type f)" >&2
  failures=$((failures + 1))
fi
finish
