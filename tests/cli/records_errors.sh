#!/usr/bin/env bash
# Bad records and unsafe output names: one "eq-canon: 'FILE' line N: ..." line each, status 2;
# --keep-going writes the good records and exits 2 at the end; without it nothing after the
# bad record is written. Names that would leave -O DIR are refused.
set -u
canon="$EQ_BIN/eq-canon"
score="$EQ_BIN/eq-score"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

# Two tiny frames made by hand: a 3x5 grey PGM and a 1x1 one.
mkdir -p "$tmp/in/img" "$tmp/out"
printf 'P5\n3 5\n255\n' >"$tmp/in/img/a.pgm"
printf '\001\002\003\004\005\006\007\010\011\012\013\014\015\016\017' >>"$tmp/in/img/a.pgm"
printf 'P5\n1 1\n255\n\177' >"$tmp/in/img/b.pgm"
recs="$tmp/in/recs.jsonl"
{
  echo '{"image":"img/a.pgm","n":1}'
  echo 'not json'
  echo '{"image":"img/missing.pgm","n":3}'
  echo ''
  echo '{"n":5}'
  echo '[1,2]'
  echo '{"image":"img/b.pgm","n":7}'
} >"$recs"

"$canon" --records -O "$tmp/out" "$recs" >"$tmp/stdout" 2>"$tmp/err"
check "stop: status" "2" "$?"
check "stop: stdout holds the good record before the bad one" "1" "$(wc -l <"$tmp/stdout")"
case "$(cat "$tmp/err")" in
  "eq-canon: '$recs' line 2: the record is not valid JSON"*) ;;
  *) echo "FAIL stop: message: $(cat "$tmp/err")"; fail=1 ;;
esac
check "stop: one line" "1" "$(wc -l <"$tmp/err")"

rm -rf "$tmp/out"; mkdir "$tmp/out"
"$canon" --records --keep-going -O "$tmp/out" "$recs" >"$tmp/stdout" 2>"$tmp/err"
check "keep going: status" "2" "$?"
check "keep going: good records" '1 7' "$(/usr/bin/python3 -c '
import json, sys
print(" ".join(str(json.loads(l)["n"]) for l in open(sys.argv[1])))' "$tmp/stdout")"
check "keep going: lines named" "2 3 5 6" \
  "$(grep -o "jsonl' line [0-9]*" "$tmp/err" | cut -d' ' -f3 | tr '\n' ' ' | sed 's/ $//')"
grep -q "line 3: the record's /image: cannot open '$tmp/in/img/missing.pgm'" "$tmp/err" ||
  { echo "FAIL keep going: missing image message"; cat "$tmp/err"; fail=1; }
grep -q "line 5: the record has no /image" "$tmp/err" ||
  { echo "FAIL keep going: no image field message"; cat "$tmp/err"; fail=1; }
grep -q "line 6: the record is not a JSON object but \[1,2\]" "$tmp/err" ||
  { echo "FAIL keep going: not an object message"; cat "$tmp/err"; fail=1; }
check "keep going: summary" "eq-canon: 4 bad records skipped (--keep-going)" "$(tail -n 1 "$tmp/err")"

# eq-score reads the same records and reports the same way.
"$score" --records --keep-going "$recs" >"$tmp/stdout" 2>"$tmp/err"
check "eq-score keep going: status" "2" "$?"
check "eq-score keep going: records" "2" "$(wc -l <"$tmp/stdout")"

# Output names that would leave the output folder.
refuse() {  # NAME RECORD WANT
  rm -rf "$tmp/out"; mkdir "$tmp/out"
  [ -n "${4:-}" ] && eval "$4"
  printf '%s\n' "$2" >"$tmp/in/one.jsonl"
  "$canon" --records -O "$tmp/out" "$tmp/in/one.jsonl" >"$tmp/stdout" 2>"$tmp/err"
  local status=$?
  check "$1: status" "2" "$status"
  check "$1: stdout" "" "$(cat "$tmp/stdout")"
  case "$(cat "$tmp/err")" in
    *"$3"*) ;;
    *) printf 'FAIL %s\n  want: ...%s...\n  got:  %s\n' "$1" "$3" "$(cat "$tmp/err")"; fail=1 ;;
  esac
}
cp "$tmp/in/img/b.pgm" "$tmp/b.pgm"
refuse "dot-dot" '{"image":"../b.pgm"}' "the image '../b.pgm' leaves the root"
refuse "absolute outside" "{\"image\":\"$tmp/b.pgm\"}" "is outside the root"
refuse "symlink folder" '{"image":"img/b.pgm"}' "'$tmp/out/img' is a symbolic link" \
  'ln -s "$tmp" "$tmp/out/img"'
[ ! -e "$tmp/img/b.pgm" ] || { echo "FAIL symlink: a file was written through the link"; fail=1; }
refuse "symlink file" '{"image":"img/b.pgm"}' "'$tmp/out/img/b.pgm' is a symbolic link" \
  'mkdir "$tmp/out/img"; ln -s "$tmp/b.pgm" "$tmp/out/img/b.pgm"'
"$canon" --records -O "$tmp/nowhere" "$tmp/in/one.jsonl" >"$tmp/stdout" 2>"$tmp/err"
check "no folder: status" "2" "$?"
check "no folder: message" "eq-canon: the output folder '$tmp/nowhere' does not exist" "$(cat "$tmp/err")"

# Usage errors: status 2, a Try line, nothing on stdout.
usage() {  # WANT ARGS...
  local want=$1; shift
  "$canon" "$@" </dev/null >"$tmp/stdout" 2>"$tmp/err"
  local status=$?
  check "usage $*: status" "2" "$status"
  check "usage $*: stdout" "" "$(cat "$tmp/stdout")"
  case "$(head -n 1 "$tmp/err")" in
    "eq-canon: $want"*) ;;
    *) printf 'FAIL usage %s\n  want: eq-canon: %s\n  got:  %s\n' "$*" "$want" "$(head -n 1 "$tmp/err")"; fail=1 ;;
  esac
  check "usage $*: Try line" "Try 'eq-canon --help' for more information." "$(tail -n 1 "$tmp/err")"
}
usage "--records needs -O DIR" --records "$recs"
usage "--out-dir needs --records" -O "$tmp/out" "$recs"
usage "--transform does not apply to --records" --records -O "$tmp/out" -t t.json "$recs"
usage "-j must be a number of threads >= 0, not -1" -j -1 "$recs"
usage "--image-field '/a,bogus=1': unknown option 'bogus=1'" --records -O "$tmp/out" --image-field /a,bogus=1 "$recs"
usage "--image-field '/*' must name one field" --records -O "$tmp/out" --image-field '/*' "$recs"

exit $fail
