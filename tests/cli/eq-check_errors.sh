#!/bin/bash
# eq-check: every kind of trouble exits 2 with one "eq-check: ..." line on stderr that names the
# bad value (a usage error adds the "Try 'eq-check --help'" line), and nothing on stdout.
set -u
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scene=$src/examples/scenes/scene-a.png
schema=$src/examples/pick.schema.json
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0

# trouble NAME EXPECTED-TEXT COMMAND...: COMMAND must exit 2, print nothing on stdout, and print
# one diagnostic line that starts "eq-check: " and contains EXPECTED-TEXT.
trouble() {
  local name=$1 text=$2 status
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
  status=$?
  local first lines
  first=$(head -n 1 "$tmp/err")
  lines=$(grep -cv "^Try 'eq-check --help' for more information.$" "$tmp/err")
  if [ "$status" -ne 2 ] || [ -s "$tmp/out" ] || [ "$lines" -ne 1 ] ||
     [ "${first#eq-check: }" = "$first" ] || [ "${first#*"$text"}" = "$first" ]; then
    echo "FAIL $name: status $status, stdout $(wc -c <"$tmp/out") bytes, stderr:" >&2
    sed 's/^/  | /' "$tmp/err" >&2
    failures=$((failures + 1))
  else
    echo "ok   $name: $first"
  fi
}

printf 'not an image\n' >"$tmp/text.png"
printf '#!/bin/sh\ncat >/dev/null; echo "model weights missing" >&2; kill -SEGV $$\n' >"$tmp/crash"
printf '#!/bin/sh\ncat >/dev/null; echo "no GPU" >&2; exit 3\n' >"$tmp/fail"
printf '#!/bin/sh\ncat >/dev/null; echo "pick: 3 4"\n' >"$tmp/text"
printf '#!/bin/sh\ncat >/dev/null; echo "loading weights" >&2\n' >"$tmp/silent"
printf '#!/bin/sh\ncat >/dev/null; sleep 20\n' >"$tmp/slow"
printf '#!/bin/sh\ncat >/dev/null; echo "{\\"place\\": [1, 2]}"\n' >"$tmp/wrong"
printf '#!/bin/sh\ncat >/dev/null; head -c 3000000 /dev/zero\n' >"$tmp/flood"
chmod +x "$tmp"/silent "$tmp"/crash "$tmp"/fail "$tmp"/text "$tmp"/slow "$tmp"/wrong "$tmp"/flood

trouble no-check "name a check: canon, policy, scorer or runs" eq-check
trouble unknown-check "unknown check 'polcy' (did you mean 'policy'?)" eq-check polcy "$scene"
trouble unknown-option "--frobnicate" eq-check canon --frobnicate "$scene"
trouble unknown-group "'X4'" eq-check canon -g X4 "$scene"
trouble unknown-scorer "'momentz'" eq-check canon -m momentz "$scene"
trouble unknown-canvas "'sqare'" eq-check canon --canvas sqare "$scene"
trouble unknown-interp "'cubic'" eq-check canon --interp cubic "$scene"
trouble negative-tolerance "'-1'" eq-check canon --tolerance -1 "$scene"
trouble missing-file "'$tmp/missing.png'" eq-check canon "$tmp/missing.png"
trouble not-an-image "text.png" eq-check canon "$tmp/text.png"
trouble stdin-twice "'-'" eq-check canon - -
trouble no-policy "needs a policy command after the images: -- COMMAND" eq-check policy -s "$schema" "$scene"
trouble empty-policy "COMMAND" eq-check policy -s "$schema" "$scene" --
trouble no-schema "needs an action schema" eq-check policy "$scene" -- cat
trouble bad-field-type "pixel_pint" eq-check policy -f /pick=pixel_pint "$scene" -- cat
trouble missing-schema-file "no.schema.json" eq-check policy -s "$tmp/no.schema.json" "$scene" -- cat
trouble bad-policy-format "'jpeg'" eq-check policy -s "$schema" --policy-format jpeg "$scene" -- cat
trouble unknown-policy-format "'gif'" eq-check policy -s "$schema" --policy-format gif "$scene" -- cat
trouble zero-timeout "'0'" eq-check policy -s "$schema" --timeout 0 "$scene" -- cat
trouble bad-angle-tolerance "'-0.5'" eq-check policy -s "$schema" --angle-tolerance -0.5 "$scene" -- cat
trouble bad-world-tolerance "--world-tolerance must be a number >= 0, not '-0.5'" \
  eq-check policy --preset pusht --world-tolerance -0.5 "$scene" -- cat
trouble bad-map-tolerance "--map-tolerance must be a number >= 0, not 'nan'" \
  eq-check runs -f /m=map --map-tolerance nan "$scene"
trouble bad-invariant-tolerance "--invariant-tolerance must be a number >= 0, not '-1'" \
  eq-check policy -s "$schema" --invariant-tolerance -1 "$scene" -- cat
trouble unknown-preset "unknown preset 'clipor' (did you mean 'cliport'?)" \
  eq-check policy --preset clipor "$scene" -- cat
trouble preset-needs-bounds "needs bounds: give --bounds FILE" \
  eq-check policy --preset openvla-libero "$scene" -- cat
trouble rlbench-needs-calibration "the rlbench preset needs the pixel-to-world calibration" \
  eq-check runs --preset rlbench "$scene"
rt1_action='{"world_vector": [0.1, 0, 0], "rotation_delta": [0, 0, 0], "gripper_closedness_action": [1]}'
trouble approximate-world "the calibration is approximate (RT-1's camera is a perspective view" \
  eq-check policy -g C8 --raw --preset rt1 "$scene" -- sh -c "cat >/dev/null; echo '$rt1_action'"
trouble map-file "/m ('m.png'): cannot open" \
  eq-check policy --raw -f /m=map "$scene" -- sh -c 'cat >/dev/null; echo "{\"m\": \"m.png\"}"'
trouble no-such-policy "'$tmp/nonexistent'" eq-check policy -s "$schema" "$scene" -- "$tmp/nonexistent"
trouble policy-crash "scene-a.png' as given; its stderr says: model weights missing" \
  eq-check policy --raw -s "$schema" "$scene" -- "$tmp/crash"
trouble policy-crash-signal "killed by signal 11" eq-check policy --raw -s "$schema" "$scene" -- "$tmp/crash"
trouble policy-exit "exited with status 3 on the canonical image of '$scene' as given; its stderr says: no GPU" \
  eq-check policy -s "$schema" "$scene" -- "$tmp/fail"
trouble policy-not-json "printed \"pick: 3 4\" on '$scene' as given, which is not one JSON document" \
  eq-check policy --raw -s "$schema" "$scene" -- "$tmp/text"
trouble policy-silent "printed no action on '$scene' as given; its stderr says: loading weights" \
  eq-check policy --raw -s "$schema" "$scene" -- "$tmp/silent"
trouble policy-timeout-wrapped "timed out after 0.5 s on the canonical image of '$scene' as given" \
  eq-check policy --timeout 0.5 -s "$schema" "$scene" -- "$tmp/slow"
trouble runs-unknown-check "(did you mean 'runs'?)" eq-check rns "$scene"
trouble sheet-stdout "--sheet needs a file name" eq-check canon --sheet - "$scene"
trouble policy-timeout "timed out after 0.5 s on '$scene' as given" \
  eq-check policy --raw --timeout 0.5 -s "$schema" "$scene" -- "$tmp/slow"
trouble policy-flood "printed more than 1048576 bytes" eq-check policy --raw -s "$schema" "$scene" -- "$tmp/flood"
trouble policy-wrong-action "/pick" eq-check policy --raw -s "$schema" "$scene" -- "$tmp/wrong"

if [ "$failures" -ne 0 ]; then
  echo "$failures case(s) failed" >&2
  exit 1
fi
