#!/bin/bash
# Output that cannot be written is trouble, said once: every tool's --help and --version, and
# each tool's real output, sent to /dev/full exit 2 with exactly one line on stderr naming the
# tool and the system's reason (a tool that already failed on a write does not say it twice).
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scene=$src/examples/scenes/scene-a.png
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -c /dev/full ] && [ -w /dev/full ] || { echo "SKIP: no writable /dev/full" >&2; exit 77; }

full() {  # TOOL ARG...: run with stdout on /dev/full
  local tool=$1 status
  set +e
  "$@" >/dev/full 2>"$tmp/err" </dev/null
  status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$*: exit $status"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$*: not one line: $(cat "$tmp/err")"
  grep -q "^$tool: .*failed: No space left on device$" "$tmp/err" || fail "$*: $(cat "$tmp/err")"
}

tools=(eq-orbit eq-score eq-canon eq-uncanon eq-check eq-fit)
for optional in eq-serve eq-dataset; do  # built only when their packages are there
  if [ -n "${EQ_BIN:-}" ]; then
    if [ -x "$EQ_BIN/$optional" ]; then tools+=("$optional"); fi
  elif command -v "$optional" >/dev/null; then
    tools+=("$optional")
  fi
done
for tool in "${tools[@]}"; do
  full "$tool" --help
  full "$tool" --version
done
eq-canon -t "$tmp/t.json" "$scene" >"$tmp/canon.png"
echo '{"pick": [10, 20]}' >"$tmp/action.json"
full eq-orbit -g C4 "$scene"
full eq-score -g C4 "$scene"
full eq-canon -g C4 "$scene"
full eq-uncanon -t "$tmp/t.json" -f /pick=pixel_point "$tmp/action.json"
full eq-check canon -g C4 "$scene"
echo PASS
