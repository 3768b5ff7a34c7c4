#!/bin/bash
# The rules by which a man page's printed output is compared with what its example prints
# (tests/man/match_output.pl): white space does not count, "..." stands for any text, and every
# other character must be there in order; with the messages that say where the two part.
set -euo pipefail
src=${EQ_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# check WANT GOT STATUS: the matcher exits STATUS on the page text WANT and the output GOT.
check() {
  printf '%b' "$1" >"$tmp/want"
  printf '%b' "$2" >"$tmp/got"
  local status=0
  perl "$src/tests/man/match_output.pl" "$tmp/want" "$tmp/got" 2>"$tmp/err" || status=$?
  [ "$status" -eq "$3" ] || fail "page '$1', output '$2': exit $status, expected $3 ($(cat "$tmp/err"))"
}

check 'a b\n' 'a b\n' 0
check 'moments    direction\n' 'moments\tdirection\n' 0         # columns: tabs against spaces
check '{"a":1,\n"b":2}\n' '{"a":1,"b":2}\n' 0                   # a record wrapped by the page
check '{"a":1,...,"z":3}\n' '{"a":1,"m":[1,2],"z":3}\n' 0        # shortened
check 'median ... ms, p99 ... ms\n' 'median 14.7 ms, p99 235.2 ms\n' 0
check 'x...\n' 'x\n' 0                                            # "..." may stand for nothing
check '...\n' 'anything at all\n' 0
check 'a...b...b\n' 'ab b\n' 0                                    # the last piece at the end
check 'a b\n' 'a c\n' 1                                           # a wrong character
check 'a b\n' 'a b c\n' 1                                         # more than the page
check 'a b c\n' 'a b\n' 1                                         # less than the page
check 'a...c\n' 'abc d\n' 1                                       # the end must match
check '...b...a\n' 'ab\n' 1                                       # in order
check 'pass\n' 'fail\n' 1

# Where they part is shown, white space removed.
check 'verdict: pass: 2 images\n' 'verdict: fail: 2 images\n' 1
grep -q 'the page prints:     \.\.\.verdict:pass:2images' "$tmp/err" || fail "message: $(cat "$tmp/err")"
grep -q 'the command printed: \.\.\.verdict:fail:2images' "$tmp/err" || fail "message: $(cat "$tmp/err")"
check 'a\n' 'a b\n' 1
grep -q 'printed more than the page: \.\.\.b' "$tmp/err" || fail "message: $(cat "$tmp/err")"

# And the runner uses it: a page whose example prints other than it says fails, naming the line.
cat >"$tmp/page.1" <<'PAGE'
.TH T 1
.SH EXAMPLES
.EX
$ echo one two
one two
$ echo three
four
.EE
PAGE
status=0
EQ_BIN= bash "$src/tests/man/run_examples.sh" "$tmp/page.1" >"$tmp/out" 2>"$tmp/err" || status=$?
[ "$status" -eq 1 ] || fail "runner on a rotten page: exit $status: $(cat "$tmp/err")"
grep -q 'page.1:6: example 2 printed other than the page says' "$tmp/err" \
  || fail "runner message: $(cat "$tmp/err")"
sed -i 's/^four$/three/' "$tmp/page.1"
EQ_BIN= bash "$src/tests/man/run_examples.sh" "$tmp/page.1" >"$tmp/out" 2>"$tmp/err" \
  || fail "runner on a right page: $(cat "$tmp/err")"
echo "ok: man_output_matcher"
