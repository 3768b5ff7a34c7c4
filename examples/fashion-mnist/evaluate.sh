#!/bin/bash
# The identity rates of eq-tools' scorers on Fashion-MNIST (Debian's dataset-fashion-mnist).
#
#   examples/fashion-mnist/evaluate.sh [--quick] [--train N] [--test M] [--keep DIR]
#                                      [--min-fitted RATE]
#
# Fits the fitted scorer with eq-fit on the first N upright training images (default 10000;
# 10% held out), then scores the first M test images (default 10000, all of them), each turned
# by every element of C4 with numpy's rot90, with eq-score -g C4 and each scorer: the built-in
# moments scorer, the fitted one, and the ONNX CNN examples/fashion-mnist/cnn.onnx when that
# file is there (trained by train_cnn.py with the same prior). The identity rate is the
# fraction of turned images whose estimated pose g_est is the turn they were given, i.e. that
# the scorer turns back upright. Prints a markdown table on stdout.
#
# --quick uses 2000 training and 250 test images (under a minute). --min-fitted RATE exits 1
# when the fitted scorer's rate is below RATE (for tests). --keep DIR keeps the streams, the
# model and the records in DIR. Environment: EQ_BIN, the folder of the eq-* binaries (default:
# build/ of the source tree, else PATH).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
bin=${EQ_BIN:-$src/build}
[ -x "$bin/eq-fit" ] || bin=$(dirname "$(command -v eq-fit || echo ./eq-fit)")
train=10000
test=10000
keep=""
min_fitted=""
while [ $# -gt 0 ]; do
  case $1 in
    --quick) train=2000; test=250 ;;
    --train) train=$2; shift ;;
    --test) test=$2; shift ;;
    --keep) keep=$2; shift ;;
    --min-fitted) min_fitted=$2; shift ;;
    *) echo "evaluate.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
for tool in eq-fit eq-score; do
  [ -x "$bin/$tool" ] || { echo "evaluate.sh: no $tool in '$bin' (set EQ_BIN)" >&2; exit 2; }
done
if [ -n "$keep" ]; then
  mkdir -p "$keep"
  dir=$keep
else
  dir=$(mktemp -d "${TMPDIR:-/tmp}/eq-fashion-mnist.XXXXXX")
  trap 'rm -rf "$dir"' EXIT
fi

py=/usr/bin/python3
$py "$here/fashion_mnist.py" extract --train "$train" --test "$test" "$dir"
start=$(date +%s)
"$bin/eq-fit" -g C4 --held-out 0.1 --model "$dir/fitted.json" "$dir/train.pgm" >"$dir/fit.json"
fit_seconds=$(($(date +%s) - start))
held_out=$($py -c 'import json,sys; r=json.load(open(sys.argv[1])); print("%.2f %%" % (100*r["held_out_identity_rate"]))' "$dir/fit.json")

rate() {  # rate NAME SCORER: one table row
  local start seconds hits frames value
  start=$(date +%s)
  "$bin/eq-score" -g C4 -m "$2" "$dir/test-c4.pgm" >"$dir/$1.jsonl"
  seconds=$(($(date +%s) - start))
  read -r hits frames value < <($py "$here/fashion_mnist.py" rate "$dir/$1.jsonl")
  printf '| %s | %s | %d / %d | %s s |\n' "$1" \
    "$($py -c "print(f'{100*$value:.2f} %')")" "$hits" "$frames" "$seconds"
  if [ "$1" = fitted ]; then
    fitted_rate=$value
  fi
}

echo "Fashion-MNIST, C4: $train upright training images (eq-fit, 10% held out: $held_out" \
  "identity on them, ${fit_seconds} s), $test test images x 4 turns."
echo
echo "| scorer | identity rate | turned back upright | eq-score time |"
echo "|---|---|---|---|"
rate moments moments
rate fitted "fitted:$dir/fitted.json"
if [ -r "$here/cnn.onnx" ] && "$bin/eq-score" --list-scorers | grep -q '^onnx'; then
  rate onnx-cnn "onnx:$here/cnn.onnx"
else
  echo "| onnx-cnn | (skipped: no examples/fashion-mnist/cnn.onnx or no onnx scorer) | | |"
fi

if [ -n "$min_fitted" ]; then
  if ! $py -c "import sys; sys.exit(0 if $fitted_rate >= $min_fitted else 1)"; then
    echo "evaluate.sh: the fitted scorer's identity rate $fitted_rate is below $min_fitted" >&2
    exit 1
  fi
fi
