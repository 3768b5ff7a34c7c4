#!/bin/bash
# demo.sh: the main example of eq-tools. A pick policy that is not equivariant is checked as it
# is and wrapped by canonicalization, on every shipped scene.
#
#   examples/demo.sh          (finds the tools on PATH or in $EQ_BIN; works from any folder)
#
# examples/policy/pick_policy.py picks the topmost-leftmost pixel of the brightest object and
# folds its grasp angle into [0, pi/2): turning the scene does not turn its action. For each
# scene, `eq-check policy --raw` must find that (exit 1), and `eq-check policy` of the same
# policy wrapped by eq-canon/eq-uncanon must find it equivariant (exit 0). The canonicalizer
# itself is audited first (`eq-check canon`, exit 0). The demo exits 0 only when every verdict
# is the expected one, 1 when one is not, 2 on trouble.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[ -n "${EQ_BIN:-}" ] && PATH="$(cd "$EQ_BIN" && pwd):$PATH"
command -v eq-check >/dev/null || PATH="$here/../build:$PATH"
command -v eq-check >/dev/null || { echo "demo.sh: eq-check is not on PATH (set EQ_BIN)" >&2; exit 2; }

# From the top of the source tree, so that the reports name files as the README does.
cd "$here/.."
policy=examples/policy/pick_policy.py
schema=examples/pick.schema.json
scenes=(examples/scenes/*.png)
unexpected=0

# expect STATUS WHAT COMMAND...: runs COMMAND, shows its report, and says whether it ended as
# expected.
expect() {
  local want=$1 what=$2 got
  shift 2
  echo "\$ $*"
  "$@"
  got=$?
  if [ "$got" -eq "$want" ]; then
    echo "=> as expected (exit $got): $what"
  elif [ "$got" -ge 2 ]; then
    echo "demo.sh: trouble (exit $got) while checking that $what" >&2
    exit 2
  else
    echo "=> UNEXPECTED (exit $got, wanted $want): it is not true that $what"
    unexpected=1
  fi
  echo
}

echo "== The canonicalizer: canon(g.I) == canon(I) for every scene and quarter turn"
expect 0 "canonicalization is invariant and consistent" eq-check canon -g C4 "${scenes[@]}"

for scene in "${scenes[@]}"; do
  name=$(basename "$scene")
  echo "== $name: the policy as it is"
  expect 1 "the raw policy is NOT equivariant on $name" \
    eq-check policy -g C4 -s "$schema" --raw "$scene" -- "$policy"
  echo "== $name: the same policy wrapped, eq-uncanon(policy(eq-canon(scene)))"
  expect 0 "the wrapped policy IS equivariant on $name" \
    eq-check policy -g C4 -s "$schema" "$scene" -- "$policy"
done

echo "== With mirrors too (D4), all scenes at once"
expect 0 "the wrapped policy is equivariant under D4" \
  eq-check policy -g D4 -s "$schema" "${scenes[@]}" -- "$policy"

if [ "$unexpected" -eq 0 ]; then
  echo "demo.sh: every verdict as expected: wrapping made the policy equivariant."
  exit 0
fi
echo "demo.sh: some verdicts were not as expected" >&2
exit 1
