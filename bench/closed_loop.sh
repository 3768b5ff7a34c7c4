#!/usr/bin/env bash
# The closed loop's overhead (eq(7), CLOSED LOOP): examples/closedloop/driver.py sends one
# 224x224 RGB frame, waits for the action, applies it, sends the next, 1,000 steps (after 50 of
# warm-up), through
#   bare       P alone, P = examples/closedloop/policy.py --null (it answers as soon as the
#              frame's last byte is read);
#   wrapped    eq-canon -t FIFO | P | eq-uncanon -t FIFO (built-in scorer, or the ONNX CNN of
#              bench/make_cnn.py when python3-torch can write it);
#   per-step   one eq-canon and one eq-uncanon process per step around the same P
#              (bench/closed_loop.py per-step; 200 steps: it is slow);
#   python     the same canonicalization in a Python loop with numpy and OpenCV's Python module
#              (bench/closed_loop.py python).
# For PAM and PNG frames, C4 and C8. Prints the median and 99th percentile of the step time of
# each, and the overhead over bare (its median and p99 minus bare's). Every row is one run of
# the driver; rows of one run are comparable, these machines are noisy.
# Usage: bench/closed_loop.sh [BUILD_DIR]   (EQ_LOOP_STEPS: steps per row, default 1000)
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
export EQ_BIN=$build PATH="$build:$PATH"
py=/usr/bin/python3
steps=${EQ_LOOP_STEPS:-1000}
warmup=50
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
loop="$src/examples/closedloop"
schema="$src/examples/pick.schema.json"
null="$py $loop/policy.py --null"
"$py" -c 'import cv2, numpy' 2>/dev/null || { echo "closed_loop.sh: python3-opencv and python3-numpy are needed" >&2; exit 2; }

cnn=""
if "$py" -c 'import torch' 2>/dev/null && "$py" "$here/make_cnn.py" "$work" >/dev/null 2>&1; then
  cnn="onnx:$work/cnn224.onnx:$work/cnn224.json"
fi

# time_row NAME STEPS COMMAND: the driver's median and p99 (ms) through COMMAND (a bash line)
time_row() {
  local name=$1 n=$2 fmt=$3
  shift 3
  rm -f "$work/rec" && mkfifo "$work/rec"
  "$py" "$loop/driver.py" --steps $((n + warmup)) --warmup "$warmup" --size 224 --format "$fmt" \
    --seed 3 --timeout 60 --stats "$work/stats.json" -- bash -c "$1" 2>"$work/err" ||
    { echo "closed_loop.sh: $name failed: $(tail -n 2 "$work/err")" >&2; exit 1; }
  "$py" -c 'import json, sys; s = json.load(open(sys.argv[1])); print("%.3f %.3f" % (s["median_ms"], s["p99_ms"]))' "$work/stats.json"
}
row() {  # LABEL MEDIAN P99 [BARE_MEDIAN BARE_P99]
  if [ $# -gt 3 ]; then
    awk -v l="$1" -v m="$2" -v p="$3" -v bm="$4" -v bp="$5" \
      'BEGIN {printf "%-34s %9.3f %9.3f %11.3f %11.3f\n", l, m, p, m - bm, p - bp}'
  else
    awk -v l="$1" -v m="$2" -v p="$3" 'BEGIN {printf "%-34s %9.3f %9.3f %11s %11s\n", l, m, p, "", ""}'
  fi
}

echo "closed loop, 224x224 RGB, $steps steps a row (per-step: $((steps / 5))), times in ms"
printf '%-34s %9s %9s %11s %11s\n' "row" "median" "p99" "+median" "+p99"
for fmt in pam png; do
  read -r bm bp < <(time_row "bare $fmt" "$steps" "$fmt" "$null")
  row "$fmt: P alone" "$bm" "$bp"
  for group in C4 C8; do
    read -r m p < <(time_row "wrapped $fmt $group" "$steps" "$fmt" \
      "eq-canon -g $group -o $fmt -t '$work/rec' | $null | eq-uncanon -t '$work/rec' -s '$schema'")
    row "$fmt $group: eq-canon | P | eq-uncanon" "$m" "$p" "$bm" "$bp"
    read -r m p < <(time_row "per-step $fmt $group" $((steps / 5)) "$fmt" \
      "$py '$here/closed_loop.py' per-step $group $fmt '$schema' -- $null")
    row "$fmt $group: processes per step" "$m" "$p" "$bm" "$bp"
    read -r m p < <(time_row "python $fmt $group" "$steps" "$fmt" \
      "$py '$here/closed_loop.py' python $group $fmt -- $null")
    row "$fmt $group: Python loop (numpy, cv2)" "$m" "$p" "$bm" "$bp"
  done
  if [ -n "$cnn" ]; then
    read -r m p < <(time_row "wrapped $fmt cnn" "$steps" "$fmt" \
      "eq-canon -g C4 -m '$cnn' -o $fmt -t '$work/rec' | $null | eq-uncanon -t '$work/rec' -s '$schema'")
    row "$fmt C4 ONNX CNN: eq-canon | P | ..." "$m" "$p" "$bm" "$bp"
    read -r m p < <(time_row "python $fmt cnn" "$steps" "$fmt" \
      "$py '$here/closed_loop.py' python C4 $fmt '$work/cnn224.onnx' '$work/cnn224.json' -- $null")
    row "$fmt C4 ONNX CNN: Python (cv2.dnn)" "$m" "$p" "$bm" "$bp"
  else
    echo "(no ONNX CNN rows: python3-torch cannot write bench/make_cnn.py's network)"
  fi
done
