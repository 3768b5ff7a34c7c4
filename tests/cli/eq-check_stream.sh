#!/bin/bash
# eq-check policy --stream and eq-check scorer --stream: the command is started exactly once for
# a whole run, and the reports are those of the one-shot protocol on the same images (the pick
# policy passes wrapped, fails --raw); a persistent policy that prints two lines, none, garbage,
# or crashes is trouble naming the frame (exit 2, nothing on stdout).
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
schema=$src/examples/pick.schema.json
pick=$src/examples/policy/pick_policy.py
stream=$src/examples/closedloop/policy.py
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }
"$python" -c 'import numpy' 2>/dev/null || { echo "python3-numpy missing" >&2; exit 77; }

images=("$scenes/scene-a.png" "$scenes/scene-b.png" "$scenes/scene-c.png")
# Without the counts of runs, which the two protocols share anyway.
same_report() {  # NAME ONE-SHOT.json STREAM.json
  "$python" - "$2" "$3" <<'PY' || fail "$1: the stream report differs from the one-shot one"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a == b, (a, b)
PY
}

for format in png pam; do
  for mode in --raw ""; do
    want=0
    [ "$mode" = --raw ] && want=1
    status_of eq-check policy -g C4 -s "$schema" $mode --policy-format "$format" --json "${images[@]}" -- "$pick"
    [ "$status" -eq "$want" ] || { cat "$tmp/err"; fail "one-shot $format $mode: exit $status"; }
    mv "$tmp/out" "$tmp/one-shot.json"
    rm -f "$tmp/starts"
    status_of eq-check policy -g C4 -s "$schema" $mode --policy-format "$format" --json --stream \
      "${images[@]}" -- "$stream" --log-starts "$tmp/starts"
    [ "$status" -eq "$want" ] || { cat "$tmp/err"; fail "--stream $format $mode: exit $status, wanted $want"; }
    [ ! -s "$tmp/err" ] || fail "--stream $format $mode: stderr: $(cat "$tmp/err")"
    [ "$(wc -l <"$tmp/starts")" -eq 1 ] || fail "--stream $format $mode: started $(wc -l <"$tmp/starts") times"
    same_report "policy $format $mode" "$tmp/one-shot.json" "$tmp/out"
  done
done
# The table says the same; --no-cache sends every image (a run per image) to the one process.
status_of eq-check policy -g C4 -s "$schema" --raw --stream "${images[@]}" -- "$stream"
[ "$status" -eq 1 ] && grep -q "^verdict: FAIL: not equivariant" "$tmp/out" || fail "--stream --raw table"
rm -f "$tmp/starts"
status_of eq-check policy -g C4 -s "$schema" --no-cache --json --stream "${images[@]}" -- "$stream" --log-starts "$tmp/starts"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "--stream --no-cache: exit $status"; }
[ "$(wc -l <"$tmp/starts")" -eq 1 ] || fail "--stream --no-cache: started $(wc -l <"$tmp/starts") times"
# 3 images, each as given and under 4 elements: 15 canonical images, all sent.
"$python" -c "import json, sys; r = json.load(open(sys.argv[1])); assert r['policy_runs'] == 15 and r['cache_hits'] == 0, r" "$tmp/out" ||
  fail "--no-cache: not 15 frames"
# The instruction reaches the persistent policy.
cat >"$tmp/said.py" <<PY
#!/usr/bin/python3
import os, sys
sys.path.insert(0, "$src/examples/closedloop")
import eqstream
sys.exit(eqstream.serve(lambda image: {"said": os.environ.get("EQ_INSTRUCTION", "(none)")}))
PY
chmod +x "$tmp/said.py"
status_of eq-check policy -g C4 -f /said=invariant --raw --stream --instruction "pick it" --json \
  "${images[0]}" -- "$tmp/said.py"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "--stream --instruction: exit $status"; }

# --- Trouble names the frame: input image and element; exit 2, stdout empty. ----------------
trouble() {  # EXPECTED-STDERR-PATTERN POLICY-ARGS...
  local pattern=$1
  shift
  status_of timeout 60 eq-check policy -g C4 -s "$schema" --raw --stream --timeout 4 "${images[0]}" -- "$stream" "$@"
  [ "$status" -eq 2 ] || { cat "$tmp/err"; fail "policy $*: exit $status, wanted 2"; }
  [ ! -s "$tmp/out" ] || fail "policy $*: stdout not empty"
  grep -q -- "$pattern" "$tmp/err" || fail "policy $*: stderr: $(cat "$tmp/err")"
}
# Raw C4: frame 1 is the image as given, frame k + 1 the image turned by element k.
a="'$scenes/scene-a.png'"
trouble "^eq-check: the policy '$stream' printed \(two lines for frame 3 ($a turned by element 2 (180 deg)): \|\".*\" before it was given frame 4 ($a turned by element 3 (270 deg)) (a second line for frame 3 \)" \
  --extra-line-at 3
trouble "^eq-check: the policy '$stream' timed out after 4 s on frame 2 ($a turned by element 1 (90 deg)); its process group was killed" \
  --no-line-at 2
trouble "^eq-check: the policy '$stream' printed \"this is not JSON, frame 4\" on frame 4 ($a turned by element 3 (270 deg)), which is not one JSON document" \
  --garbage-at 4
trouble "^eq-check: the policy '$stream' was killed by signal 11 (Segmentation fault) on frame 2 ($a turned by element 1 (90 deg)) before it answered" \
  --crash-at 2:SEGV
trouble "^eq-check: the policy '$stream' exited with status 3 on frame 1 ($a as given) before it answered" --crash-at 1
# The wrapped policy names the canonical image it was given.
status_of timeout 60 eq-check policy -g C4 -s "$schema" --stream "${images[@]}" -- "$stream" --garbage-at 2
[ "$status" -eq 2 ] && grep -q "printed \"this is not JSON, frame 2\" on frame 2 (the canonical image of '$scenes/scene-b.png' as given)" "$tmp/err" ||
  fail "wrapped garbage: exit $status, $(cat "$tmp/err")"
# A line after the last answer, a non-zero exit at the end.
status_of eq-check policy -g C4 -s "$schema" --raw --stream "${images[0]}" -- bash -c "$stream; echo '{}'"
[ "$status" -eq 2 ] && grep -q "printed \"{}\" after its answer for frame 4 ('.*scene-a.png' turned by element 3 (270 deg)), the last input (more lines than inputs)" "$tmp/err" ||
  fail "extra line at the end: exit $status, $(cat "$tmp/err")"
status_of eq-check policy -g C4 -s "$schema" --raw --stream "${images[0]}" -- bash -c "$stream; exit 9"
[ "$status" -eq 2 ] && grep -q "exited with status 9 at the end of its input (after 4 inputs)" "$tmp/err" ||
  fail "exit 9 at the end: exit $status, $(cat "$tmp/err")"
# Usage: the {} argument, and --stream without a scorer command.
status_of eq-check policy -g C4 -s "$schema" --stream "${images[0]}" -- "$pick" {}
[ "$status" -eq 2 ] && grep -q "^eq-check: --stream gives the policy its frames on standard input" "$tmp/err" || fail "--stream {}: $(cat "$tmp/err")"
status_of eq-check scorer -g C4 --stream "${images[0]}"
[ "$status" -eq 2 ] && grep -q "are for a scorer command" "$tmp/err" || fail "scorer --stream without a command: $(cat "$tmp/err")"

# --- The scorer: one process, one line per orbit, the one-shot report. -----------------------
cat >"$tmp/scorer.py" <<PY
#!/usr/bin/python3
# Scores each element by the brightness of its top-left quarter: equivariant on exact orbits.
# One-shot (no argument): one orbit on stdin. --stream: orbits of 4 frames, one line each.
import json, sys
sys.path.insert(0, "$src/examples/closedloop")
import eqstream
if len(sys.argv) > 1:
    open(sys.argv[2], "a").write("start\n")
reader = eqstream.FrameReader(sys.stdin.buffer)
while True:
    frames = [reader.read() for _ in range(4)]
    if frames[0] is None:
        break
    scores = [float(f.image[: f.height // 2, : f.width // 2].astype("float64").mean()) for f in frames]
    print(json.dumps(scores), flush=True)
    if len(sys.argv) == 1:
        break
PY
chmod +x "$tmp/scorer.py"
status_of eq-check scorer -g C4 --json --scorer-format pnm "${images[@]}" -- "$tmp/scorer.py"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "one-shot scorer: exit $status"; }
mv "$tmp/out" "$tmp/one-shot.json"
rm -f "$tmp/starts"
status_of eq-check scorer -g C4 --json --scorer-format pnm --stream "${images[@]}" -- "$tmp/scorer.py" --count "$tmp/starts"
[ "$status" -eq 0 ] || { cat "$tmp/err"; fail "--stream scorer: exit $status"; }
[ "$(wc -l <"$tmp/starts")" -eq 1 ] || fail "--stream scorer: started $(wc -l <"$tmp/starts") times"
"$python" - "$tmp/one-shot.json" "$tmp/out" <<'PY' || fail "scorer: the stream report differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
a.pop("scorer", None); b.pop("scorer", None)
assert a == b, (a, b)
PY
# A scorer that answers an orbit with two lines (sed writes the copy a moment later): the copy
# comes with the answer, is there when the next orbit is due, or, when it comes just after
# that orbit was written, is taken for its answer until a later orbit finds two lines.
status_of eq-check scorer -g C4 --stream "${images[@]}" -- bash -c "$tmp/scorer.py --x /dev/null | sed -u p"
[ "$status" -eq 2 ] &&
  grep -q "the scorer 'bash' printed \(two lines for orbit [0-9]* (frames [0-9]* to [0-9]*)\|.* before it was given orbit [0-9]* (frames [0-9]* to [0-9]*)\)" "$tmp/err" ||
  fail "scorer two lines: exit $status, $(cat "$tmp/err")"
echo "eq-check_stream: ok"
