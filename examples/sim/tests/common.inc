# Shared by examples/sim/tests/*.sh: the tabletop, the folders, and helpers.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
sim=$src/examples/sim
python=/usr/bin/python3
tabletop=${EQ_BIN:?}/tabletop
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Runs a command, keeping its status, stdout and stderr.
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }
# Bad input: exit 2, one line on stderr naming the trouble, nothing on stdout.
expect_bad() {
  local what=$1; shift
  status_of "$@"
  [ "$status" = 2 ] || fail "$what: exit $status, not 2 ($(cat "$tmp/err"))"
  [ ! -s "$tmp/out" ] || fail "$what: stdout is not empty: $(head -c 200 "$tmp/out")"
  [ "$(wc -l < "$tmp/err")" = 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/err")"
  grep -q '^tabletop: ' "$tmp/err" || fail "$what: stderr does not start with 'tabletop: '"
}
[ -x "$tabletop" ] || fail "the tabletop is not built in $EQ_BIN"
