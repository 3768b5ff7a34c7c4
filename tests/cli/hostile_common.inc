# Shared by tests/cli/hostile_*.sh (sourced, not a test of its own): the "one clear message"
# check for hostile inputs.
#
# expect STATUS NAME TEXT COMMAND...: COMMAND, run with stdin from /dev/null (or from the file
# in $stdin when set) must exit STATUS within $limit seconds (default 60), write nothing on
# stdout (unless $stdout_ok is set), and write exactly one line on stderr that starts with the
# tool's "eq-TOOL: " prefix ($tool_name, or COMMAND's name), contains TEXT and holds no
# control bytes. Failures are counted in $failures; each case prints "ok" or "FAIL" with the
# message; finish() exits 1 when any case failed.
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
stdin=/dev/null
stdout_ok=
limit=60

expect() {
  local want=$1 name=$2 text=$3 status tool first lines start elapsed
  shift 3
  tool=${tool_name:-$(basename "$1")}
  start=$(date +%s.%N)
  timeout -k 5 "$limit" "$@" >"$tmp/out" 2>"$tmp/err" <"$stdin"
  status=$?
  elapsed=$("$python" -c "import sys; print(round($(date +%s.%N) - $start, 1))")
  first=$(head -n 1 "$tmp/err")
  lines=$(wc -l <"$tmp/err")
  local bad=
  [ "$status" -eq "$want" ] || bad="status $status, not $want"
  [ -n "$stdout_ok" ] || [ ! -s "$tmp/out" ] || bad="$bad; $(wc -c <"$tmp/out") bytes on stdout"
  [ "$lines" -eq 1 ] || bad="$bad; $lines lines on stderr"
  [ "${first#"$tool: "}" != "$first" ] || bad="$bad; no '$tool: ' prefix"
  [ "${first#*"$text"}" != "$first" ] || bad="$bad; no '$text' in the message"
  ! LC_ALL=C grep -q '[[:cntrl:]]' <(tr -d '\n' <"$tmp/err") || bad="$bad; control bytes on stderr"
  if [ -n "$bad" ]; then
    echo "FAIL $name ($elapsed s): $bad; stderr:" >&2
    head -c 2000 "$tmp/err" | sed 's/^/  | /' >&2
    failures=$((failures + 1))
  else
    echo "ok   $name ($elapsed s): $first"
  fi
}

finish() {
  if [ "$failures" -ne 0 ]; then
    echo "$failures case(s) failed" >&2
    exit 1
  fi
  echo "all cases passed"
}
