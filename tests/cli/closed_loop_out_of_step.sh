#!/usr/bin/env bash
# A policy out of step in a closed loop is named by its frame, every time, under load: each case
# runs 50 times, four runs at once on the two cores (each run is five processes, so the machine
# is loaded), through `eq-canon -t FIFO | policy | eq-uncanon -t FIFO`, and must end with exit
# status 2 and the same message naming the frame.
#   echo      the policy echoes its frames ("eq_frame", eq(7) The stream protocol) and prints its
#             answer to frame 3 twice: "a second answer for frame 3", in the driver's loop;
#   no echo   the same two lines in one write, without the echo: seen before the answer to
#             frame 3 leaves eq-uncanon, so always "line 4: an action came before frame 4 left";
#   missing   the policy echoes and prints nothing for frame 3 (a batch: in a loop the driver
#             would wait for it): "frame 3 got no answer: this line answers frame 4".
# A fourth case, the missing line in the driver's loop, is the driver's timeout naming step 3
# (10 runs: each waits for the timeout).
set -u
PATH="$EQ_BIN:$PATH"
src=${EQ_SOURCE_DIR:?}
python=/usr/bin/python3
"$python" -c 'import numpy' 2>/dev/null || { echo "closed_loop_out_of_step: python3-numpy is missing" >&2; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
loop="$src/examples/closedloop"
schema="$src/examples/pick.schema.json"
runs=${EQ_OUT_OF_STEP_RUNS:-50}
fail=0

eq-orbit -g C4 -o pam "$src/examples/scenes/scene-a.png" >"$tmp/four.pam" || exit 1
# Six frames for the batch case: the four turns of scene-a and two of them again.
eq-orbit -g C4 -o pam "$src/examples/scenes/scene-b.png" >"$tmp/four-b.pam" || exit 1
cat "$tmp/four.pam" "$tmp/four-b.pam" >"$tmp/eight.pam"

# one_run CASE I: runs case CASE once in its own folder; writes its stderr to DIR/err and its
# exit status to DIR/status.
one_run() {
  local case=$1 dir="$tmp/$1-$2"
  mkdir -p "$dir" && mkfifo "$dir/rec"
  local canon="eq-canon -g C4 -o pam -t '$dir/rec'"
  local uncanon="eq-uncanon -t '$dir/rec' -s '$schema'"
  local policy="$python '$loop/policy.py'"
  case $case in
    echo | no-echo | loop-missing)
      local args="--extra-line-at 3" timeout=10
      [ "$case" = no-echo ] && args="--extra-line-at 3 --no-echo"
      [ "$case" = loop-missing ] && args="--no-line-at 3" && timeout=2
      timeout -k 5 120 "$python" "$loop/driver.py" --steps 6 --format pam --timeout "$timeout" -- \
        bash -c "$canon | $policy $args | $uncanon" >"$dir/out" 2>"$dir/err"
      ;;
    missing)
      timeout -k 5 60 bash -c "$canon | $policy --no-line-at 3 | $uncanon" \
        <"$tmp/eight.pam" >"$dir/out" 2>"$dir/err"
      ;;
  esac
  echo $? >"$dir/status"
}

# expect CASE COUNT TEXT: runs CASE COUNT times, four at once; each must exit 2 with TEXT (a
# fixed string) on stderr.
expect() {
  local case=$1 count=$2 text=$3 i good=0 first=""
  for ((i = 1; i <= count; i++)); do
    one_run "$case" "$i" &
    if ((i % 4 == 0)); then wait; fi
  done
  wait
  for ((i = 1; i <= count; i++)); do
    local dir="$tmp/$case-$i"
    if [ "$(cat "$dir/status")" = 2 ] && grep -qF -- "$text" "$dir/err"; then
      good=$((good + 1))
    elif [ -z "$first" ]; then
      first="run $i: status $(cat "$dir/status"): $(head -c 600 "$dir/err")"
    fi
  done
  if [ "$good" -eq "$count" ]; then
    echo "ok: $case: $good of $count runs named the frame"
  else
    echo "FAIL: $case: $good of $count runs said '$text'; $first"
    fail=1
  fi
}

expect echo "$runs" \
  'eq-uncanon: standard input line 4: a second answer for frame 3 ("eq_frame": 3, when frame 4 was due): the policy printed more than one line for frame 3'
expect no-echo "$runs" \
  'eq-uncanon: standard input line 4: an action came before frame 4 left eq-canon'
expect missing "$runs" \
  'eq-uncanon: standard input line 3: frame 3 got no answer: this line answers frame 4 ("eq_frame": 4): the policy printed no line for frame 3'
expect loop-missing $((runs / 5)) 'driver.py: step 3: COMMAND gave no answer to frame 3 within 2 s'
exit $fail
