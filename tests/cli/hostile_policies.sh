#!/bin/bash
# eq-check policy against policies that misbehave: each run ends in one clear message and exit
# status 2 (the policy failed, not the property), within the timeout, with no process left
# behind, and nothing but the argument vector the user gave is ever run.
set -u
. "$(dirname "$0")/hostile_common.inc"
scene=$src/examples/scenes/scene-a.png
schema=$src/examples/pick.schema.json
check=(eq-check policy --raw -g C2 -s "$schema" --timeout 2 "$scene")

policy() {  # policy NAME BODY: an executable sh script $tmp/NAME
  printf '#!/bin/sh\n%s\n' "$2" >"$tmp/$1"
  chmod +x "$tmp/$1"
}
policy sleeper 'cat >/dev/null; sleep 1000'
policy orphan 'cat >/dev/null; sleep 1000 & echo $! >"$0.pid"; echo "{\"pick\":[1,2],\"angle\":0}"'
policy flood 'cat >/dev/null; head -c 100000000 /dev/zero'
policy flood_stderr 'cat >/dev/null; head -c 100000000 /dev/zero >&2; echo "{\"pick\":[1,2],\"angle\":0}"'
policy exit139 'cat >/dev/null; echo "Segmentation fault (core dumped)" >&2; exit 139'
policy segv 'cat >/dev/null; kill -SEGV $$'
policy closes_stdout 'cat >/dev/null; exec >&-; sleep 0.2; exit 0'
policy no_read 'exec <&-; echo "{\"pick\":[1,2],\"angle\":0}"'
policy binary 'cat >/dev/null; printf "\377\376\000{\"pick\":[1,2]}\033[2J\n"'
policy bad_utf8 'cat >/dev/null; printf "{\"pick\":[1,2],\"angle\":0,\"note\":\"\377\376\"}\n"'
policy stderr_escapes 'cat >/dev/null; printf "\033]0;pwned\007\000oops\033[31m red\n" >&2; exit 4'
policy deep 'cat >/dev/null; head -c 100000 /dev/zero | tr "\0" "["; head -c 100000 /dev/zero | tr "\0" "]"'
policy two_docs 'cat >/dev/null; echo "{\"pick\":[1,2],\"angle\":0}"; echo "{\"pick\":[3,4],\"angle\":0}"'
policy empty 'cat >/dev/null'
policy huge_number 'cat >/dev/null; echo "{\"pick\":[1e999,2],\"angle\":0}"'

expect 2 hangs "timed out after 2 s" "${check[@]}" -- "$tmp/sleeper"
expect 2 orphan-holds-stdout "timed out after 2 s" "${check[@]}" -- "$tmp/orphan"
# A killed child whose parent is gone may linger as a zombie until init reaps it: that is gone.
alive() { [ -n "$(ps -o stat= -p "$1" 2>/dev/null | grep -v '^ *Z')" ]; }
if [ -f "$tmp/orphan.pid" ] && alive "$(cat "$tmp/orphan.pid")"; then
  echo "FAIL orphan-killed: the policy's background child $(cat "$tmp/orphan.pid") outlived eq-check" >&2
  kill "$(cat "$tmp/orphan.pid")"
  failures=$((failures + 1))
else
  echo "ok   orphan-killed: the policy's background child is gone"
fi
expect 2 prints-100MB "printed more than 1048576 bytes" "${check[@]}" -- "$tmp/flood"
# 100 MB on stderr is read and dropped: the run itself succeeds, and the verdict comes (1: the
# constant action is not equivariant).
"${check[@]}" -- "$tmp/flood_stderr" >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -eq 1 ] && grep -q "^verdict: FAIL" "$tmp/out"; then
  echo "ok   stderr-flood: read and dropped, verdict given (exit 1)"
else
  echo "FAIL stderr-flood: status $status" >&2
  failures=$((failures + 1))
fi
stdout_ok=
expect 2 exit-139 "exited with status 139" "${check[@]}" -- "$tmp/exit139"
expect 2 exit-139-stderr "its stderr says: Segmentation fault (core dumped)" "${check[@]}" -- "$tmp/exit139"
expect 2 killed-by-signal "was killed by signal 11 (Segmentation fault)" "${check[@]}" -- "$tmp/segv"
expect 2 closes-stdout "printed no action" "${check[@]}" -- "$tmp/closes_stdout"
expect 2 nul-bytes "which is not one JSON document" "${check[@]}" -- "$tmp/binary"
expect 2 invalid-utf8 "which is not one JSON document" "${check[@]}" -- "$tmp/bad_utf8"
expect 2 stderr-escapes "its stderr says: ?]0;pwned??oops?[31m red" \
  "${check[@]}" -- "$tmp/stderr_escapes"
expect 2 deep-json "nests arrays and objects deeper than 64 levels" "${check[@]}" -- "$tmp/deep"
expect 2 two-documents "which is not one JSON document" "${check[@]}" -- "$tmp/two_docs"
expect 2 no-output "printed no action" "${check[@]}" -- "$tmp/empty"
expect 2 number-overflow "which is not one JSON document" "${check[@]}" -- "$tmp/huge_number"

# A policy that exits without reading the image: eq-check must not die of SIGPIPE. The action
# is constant, so the verdict is a violation (exit 1), not trouble.
"${check[@]}" -- "$tmp/no_read" >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -eq 1 ] && grep -q "^verdict: FAIL" "$tmp/out"; then
  echo "ok   unread-stdin: no SIGPIPE, verdict given (exit 1)"
else
  echo "FAIL unread-stdin: status $status" >&2
  sed 's/^/  | /' "$tmp/err" >&2
  failures=$((failures + 1))
fi

# The command is an argument vector: words with shell syntax reach the policy as they are, and
# an image whose name is shell syntax is never interpreted.
cat >"$tmp/argv.py" <<PY
#!/usr/bin/python3
import json, sys
sys.stdin.buffer.read()
open("$tmp/argv.json", "w").write(json.dumps(sys.argv[1:]))
print(json.dumps({"pick": [1, 2], "angle": 0}))
PY
chmod +x "$tmp/argv.py"
hostile_name="$tmp/"'$(touch pwned1);`touch pwned2`.png'
cp "$scene" "$hostile_name"
words=('$(touch pwned3)' '; touch pwned4' '`touch pwned5`' 'a b' '*' '')
(cd "$tmp" && eq-check policy --raw -g C2 -s "$schema" "$hostile_name" -- "$tmp/argv.py" "${words[@]}" \
  >"$tmp/out" 2>"$tmp/err")
got=$(cat "$tmp/argv.json" 2>/dev/null)
want=$("$python" -c 'import json, sys; print(json.dumps(sys.argv[1:]))' "${words[@]}")
if [ "$got" = "$want" ] && ! ls "$tmp"/pwned* >/dev/null 2>&1; then
  echo "ok   argv-only: the policy got its words verbatim and nothing else ran"
else
  echo "FAIL argv-only: got $got, want $want; $(ls "$tmp" | grep pwned)" >&2
  failures=$((failures + 1))
fi
finish
