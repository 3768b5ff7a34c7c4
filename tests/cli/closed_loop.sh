#!/usr/bin/env bash
# Closed loops (eq(7), CLOSED LOOP): every filter answers frame n before it waits for frame
# n + 1, in every frame format and with -j 2; the driver of examples/closedloop plays 300
# steps through eq-canon | policy | eq-uncanon with the records in a FIFO (png and pam, C4 and
# C8, -j 1 and -j 2) and every executed action equals the one-shot pipeline's for the same
# frame; policies that print two lines, none or garbage are reported with the frame, exit 2.
set -u
PATH="$EQ_BIN:$PATH"
src=${EQ_SOURCE_DIR:?}
python=/usr/bin/python3
"$python" -c 'import numpy' 2>/dev/null || { echo "closed_loop: python3-numpy is missing" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
loop="$src/examples/closedloop"
schema="$src/examples/pick.schema.json"
ok() { echo "ok $1"; }
bad() {
  echo "FAIL $1"
  [ $# -gt 1 ] && sed 's/^/  /' "$2" | head -n 20
  fail=1
}

# 1. Each tool, one input at a time, the pipe kept open: a tool that reads ahead times out.
"$python" - "$tmp" "$loop" <<'PY'
import os, sys
sys.path.insert(0, sys.argv[2])
import eqstream
import numpy as np
tmp = sys.argv[1]
rng = np.random.default_rng(7)
for n in range(1, 4):
    rgb = rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)
    rgb[8:14, 5:20] = 250  # something to choose by
    for fmt in ("png", "pnm", "pam"):
        open("%s/f%d.%s" % (tmp, n, fmt), "wb").write(eqstream.encode(rgb, fmt))
    open("%s/f%d.pfm" % (tmp, n), "wb").write(eqstream.encode(rgb.astype(np.float32) / 255, "pfm"))
    gray = rgb[:, :, :1]
    open("%s/g%d.pnm" % (tmp, n), "wb").write(eqstream.encode(gray, "pnm"))
    open("%s/tiny%d.pnm" % (tmp, n), "wb").write(eqstream.encode(gray[:1, :1], "pnm"))
PY
for n in 1 2 3; do  # JPEG frames come from eq-canon itself (numpy has no JPEG encoder)
  eq-canon -g C1 -o jpeg "$tmp/f$n.png" >"$tmp/f$n.jpg" || bad "make f$n.jpg"
done
for set in png pnm pam pfm jpg; do
  pieces=("$tmp/f1.$set" "$tmp/f2.$set" "$tmp/f3.$set")
  for jobs in 1 2; do
    for cmd in "eq-canon -g C4 -o pam -j $jobs" "eq-canon -g C8 -o png -j $jobs -t /dev/null" \
      "eq-score -g D4 -j $jobs" "eq-orbit -g D4 -o pam"; do
      case $cmd in eq-score*) expect=lines:1 ;; eq-orbit*) expect=frames:8 ;; *) expect=frames:1 ;; esac
      [ "$set" = pfm ] && cmd=${cmd/-o png/-o pfm} && cmd=${cmd/-o pam/-o pfm}
      if timeout -k 5 60 "$python" "$src/tests/cli/lockstep.py" --expect "$expect" --timeout 10 \
        "${pieces[@]}" -- $cmd 2>"$tmp/err"; then
        ok "lockstep $set: $cmd"
      else
        bad "lockstep $set: $cmd" "$tmp/err"
      fi
    done
  done
done
# A bad frame with -j 2 ends the run at once, although the reading thread waits for a frame
# that never comes (pfm frames cannot be written as pam).
timeout -k 5 60 "$python" "$src/tests/cli/lockstep.py" --expect frames:1 --timeout 20 \
  "$tmp/f1.pfm" "$tmp/f2.pfm" -- eq-canon -g C4 -o pam -j 2 >/dev/null 2>"$tmp/err"
if grep -q "the output ended" "$tmp/err" && grep -q "eq-canon: cannot write a 32-bit float" "$tmp/err"; then
  ok "a failure with -j 2 ends a closed loop at once"
else
  bad "a failure with -j 2 ends a closed loop at once" "$tmp/err"
fi
for set in g tiny; do
  if timeout -k 5 60 "$python" "$src/tests/cli/lockstep.py" --expect frames:1 \
    "$tmp/${set}1.pnm" "$tmp/${set}2.pnm" "$tmp/${set}3.pnm" -- eq-canon -g C4 2>"$tmp/err"; then
    ok "lockstep $set pnm"
  else
    bad "lockstep $set pnm" "$tmp/err"
  fi
done
# eq-uncanon, a record stream in, one action line at a time.
cat "$tmp/f1.png" "$tmp/f2.png" "$tmp/f3.png" | eq-canon -g C4 -t "$tmp/recs.jsonl" >/dev/null
for n in 1 2 3; do
  record=$(sed -n "${n}p" "$tmp/recs.jsonl")
  printf '{"eq":%s,"pick":[%d,3],"angle":0.5}\n' "$record" "$n" >"$tmp/r$n.jsonl"
  printf '{"pick":[%d,3],"angle":0.5}\n' "$n" >"$tmp/a$n.jsonl"
done
if timeout -k 5 60 "$python" "$src/tests/cli/lockstep.py" --expect lines:1 \
  "$tmp/r1.jsonl" "$tmp/r2.jsonl" "$tmp/r3.jsonl" -- eq-uncanon --records -s "$schema" 2>"$tmp/err"; then
  ok "lockstep eq-uncanon --records"
else
  bad "lockstep eq-uncanon --records" "$tmp/err"
fi
# (eq-uncanon -t FIFO in lock step is the loop of part 2, with eq-canon writing the FIFO.)
if timeout -k 5 60 "$python" "$src/tests/cli/lockstep.py" --expect lines:1 \
  "$tmp/a1.jsonl" "$tmp/a2.jsonl" "$tmp/a3.jsonl" -- eq-uncanon -t "$tmp/recs.jsonl" -s "$schema" 2>"$tmp/err"; then
  ok "lockstep eq-uncanon -t FILE"
else
  bad "lockstep eq-uncanon -t FILE" "$tmp/err"
fi

# 2. The driver: 300 steps in a closed loop, checked against the one-shot pipeline.
policy="$python $loop/policy.py"
for fmt in png pam; do
  for group in C4 C8; do
    for jobs in 1 2; do
      name="loop $fmt $group -j $jobs"
      dir="$tmp/$fmt-$group-$jobs"
      mkdir "$dir"
      rm -f "$tmp/rec" && mkfifo "$tmp/rec"
      if ! timeout -k 5 300 "$python" "$loop/driver.py" --steps 300 --format "$fmt" --seed 11 \
        --timeout 20 --save "$dir" -- bash -c "eq-canon -g $group -j $jobs -o $fmt -t '$tmp/rec' |
          $policy | eq-uncanon -t '$tmp/rec' -s '$schema'" 2>"$tmp/err"; then
        bad "$name: the loop" "$tmp/err"
        continue
      fi
      # The one-shot pipeline over the same frames: canonical images, then the policy, then
      # the mapping, each to the end of its input.
      eq-canon -g "$group" -o "$fmt" -t "$dir/t.jsonl" "$dir/frames.$fmt" >"$dir/canon.$fmt" &&
        $policy <"$dir/canon.$fmt" >"$dir/canon-actions.jsonl" &&
        eq-uncanon -t "$dir/t.jsonl" -s "$schema" "$dir/canon-actions.jsonl" >"$dir/expected.jsonl" ||
        { bad "$name: the one-shot pipeline"; continue; }
      lines=$(wc -l <"$dir/actions.jsonl")
      if [ "$lines" -eq 300 ] && cmp -s "$dir/expected.jsonl" "$dir/actions.jsonl"; then
        ok "$name: 300 actions equal the one-shot pipeline's"
      else
        diff "$dir/expected.jsonl" "$dir/actions.jsonl" | head -n 4 >"$tmp/err"
        bad "$name: $lines actions, not those of the one-shot pipeline" "$tmp/err"
      fi
    done
  done
done

# 3. Policies out of step: the frame is named, the run ends with status 2, nothing hangs.
# out_of_step NAME TEXT loop|batch POLICY-ARGS...: the driver's loop (20 steps), or a batch of
# six frames, through eq-canon | policy | eq-uncanon with FIFO records, must exit 2 with TEXT
# on stderr.
for n in 1 2 3 4 5 6; do cat "$tmp/f$((n % 3 + 1)).pam"; done >"$tmp/six.pam"
out_of_step() {
  local name=$1 text=$2 how=$3
  shift 3
  local pipeline="eq-canon -g C4 -o pam -t '$tmp/rec' | $policy $* | eq-uncanon -t '$tmp/rec' -s '$schema'"
  rm -f "$tmp/rec" && mkfifo "$tmp/rec"
  if [ "$how" = loop ]; then
    timeout -k 5 120 "$python" "$loop/driver.py" --steps 20 --format pam --timeout 5 -- \
      bash -c "$pipeline" >"$tmp/out" 2>"$tmp/err"
  else
    timeout -k 5 60 bash -c "$pipeline" <"$tmp/six.pam" >"$tmp/out" 2>"$tmp/err"
  fi
  local status=$?
  if [ "$status" -eq 2 ] && grep -qF -- "$text" "$tmp/err"; then
    ok "$name"
  else
    echo "  status $status" >>"$tmp/err"
    bad "$name: expected status 2 and '$text'" "$tmp/err"
  fi
}
# The policy echoes its frames (eq(7), The stream protocol): the extra line is named exactly.
# Without the echo, the two lines of one write are caught before the first leaves eq-uncanon.
# (tests/cli/closed_loop_out_of_step.sh runs these cases 50 times each, under load.)
out_of_step "two lines for frame 5" \
  'eq-uncanon: standard input line 6: a second answer for frame 5 ("eq_frame": 5, when frame 6 was due)' \
  loop --extra-line-at 5
out_of_step "two lines for frame 5, no echo" \
  "eq-uncanon: standard input line 6: an action came before frame 6 left eq-canon" \
  loop --extra-line-at 5 --no-echo
out_of_step "garbage for frame 7" "eq-uncanon: frame 7: standard input line 7" loop --garbage-at 7
out_of_step "no line for frame 4 (the driver's timeout)" "step 4" loop --no-line-at 4
# In a batch, a missing line is named where it is missing with the echo; without it, at the end.
out_of_step "batch: no line for frame 3" \
  "eq-uncanon: standard input line 3: frame 3 got no answer: this line answers frame 4" \
  batch --no-line-at 3
out_of_step "batch: no line for frame 3, no echo" "eq-uncanon: frame 6 got no action" \
  batch --no-line-at 3 --no-echo
out_of_step "batch: crash at frame 4" "eq-uncanon: frame 4 got no action" batch --crash-at 4
rm -f "$tmp/rec" && mkfifo "$tmp/rec"
printf '%s\n' '{"pick":[1,2],"angle":0}' | timeout -k 5 20 eq-uncanon -t "$tmp/rec" -s "$schema" \
  >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -eq 2 ] && grep -q "frame 1" "$tmp/err" && [ ! -s "$tmp/out" ]; then
  ok "records that never come: an error, not a hang"
else
  bad "records that never come (status $status)" "$tmp/err"
fi
# Several cameras (eq(7)): the first camera's records, through tee, turn the second camera's
# frames with --apply while eq-uncanon maps the actions; the same as a batch with a file.
rm -f "$tmp/rec" "$tmp/rec2" && mkfifo "$tmp/rec" "$tmp/rec2"
timeout -k 5 60 bash -c "eq-canon --apply '$tmp/rec2' -o pam '$tmp/six.pam' > '$tmp/cam2-canon.pam' &
  eq-canon -g C4 -o pam -t >(tee '$tmp/rec2' > '$tmp/rec') '$tmp/six.pam' | $policy |
  eq-uncanon -t '$tmp/rec' -s '$schema' > '$tmp/cam-actions.jsonl'; wait" 2>"$tmp/err" &&
  eq-canon -g C4 -o pam -t "$tmp/six.jsonl" "$tmp/six.pam" >/dev/null &&
  eq-canon --apply "$tmp/six.jsonl" -o pam "$tmp/six.pam" | cmp -s - "$tmp/cam2-canon.pam" &&
  [ "$(wc -l <"$tmp/cam-actions.jsonl")" = 6 ]
if [ $? -eq 0 ]; then
  ok "two cameras, one record stream"
else
  bad "two cameras, one record stream" "$tmp/err"
fi
# A record FIFO whose reader comes late: eq-canon waits for it and no record is lost, although
# the run would be over long before.
rm -f "$tmp/rec" && mkfifo "$tmp/rec"
timeout -k 5 20 eq-canon -g C4 -t "$tmp/rec" "$tmp/f1.png" >/dev/null 2>"$tmp/err" &
sleep 1
got=$(timeout 20 cat "$tmp/rec" | grep -c '"element"')
wait
if [ "$got" = 1 ]; then
  ok "a record FIFO read late"
else
  bad "a record FIFO read late ($got records)" "$tmp/err"
fi
exit $fail
