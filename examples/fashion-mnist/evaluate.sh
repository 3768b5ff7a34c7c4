#!/bin/bash
# The identity rates of eq-tools' scorers on Fashion-MNIST (Debian's dataset-fashion-mnist).
#
#   examples/fashion-mnist/evaluate.sh [--quick] [--train N] [--test M] [--keep DIR]
#                                      [--min-fitted RATE] [--networks] [--epochs E]
#
# Fits the fitted scorer with eq-fit on the first N upright training images (default 10000;
# 10% held out), then scores the first M test images (default 10000, all of them), each turned
# by every element of C4 with numpy's rot90, with eq-score -g C4 and each scorer: the built-in
# moments scorer, the fitted one, and the ONNX CNN examples/fashion-mnist/cnn.onnx when that
# file is there (trained by train_cnn.py with the same prior). The identity rate is the
# fraction of turned images whose estimated pose g_est is the turn they were given, i.e. that
# the scorer turns back upright. Prints a markdown table on stdout.
#
# --networks also trains eq-fit's networks on the same N training images (eq-fit --network
# gcnn, E epochs, default 30; it needs the TorchScript plug-in) and scores the same test images
# with them: the G-CNN for C4 on test-c4.pgm, and the G-CNN for C8 (with --disk-mask, as it was
# trained) on eq-orbit's C8 orbit of the test images (each turned by every element of C8,
# bilinear, cut to the inscribed disk), rated as above with g_est == k mod 8; the fitted scorer
# for C8 is rated on that stream too.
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
networks=0
epochs=30
while [ $# -gt 0 ]; do
  case $1 in
    --quick) train=2000; test=250 ;;
    --train) train=$2; shift ;;
    --test) test=$2; shift ;;
    --keep) keep=$2; shift ;;
    --min-fitted) min_fitted=$2; shift ;;
    --networks) networks=1 ;;
    --epochs) epochs=$2; shift ;;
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

rate() {  # rate NAME SCORER [STREAM [ORBIT OPTIONS...]]: one table row
  local name=$1 scorer=$2 stream=${3:-$dir/test-c4.pgm} start seconds hits frames value
  shift 2
  [ $# -gt 0 ] && shift
  [ $# -gt 0 ] || set -- -g C4
  start=$(date +%s)
  "$bin/eq-score" "$@" -m "$scorer" "$stream" >"$dir/$name.jsonl"
  seconds=$(($(date +%s) - start))
  read -r hits frames value < <($py "$here/fashion_mnist.py" rate "$dir/$name.jsonl")
  printf '| %s | %s | %d / %d | %s s |\n' "$name" \
    "$($py -c "print(f'{100*$value:.2f} %')")" "$hits" "$frames" "$seconds"
  if [ "$name" = fitted ]; then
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

if [ "$networks" = 1 ]; then
  # eq-fit's G-CNNs, trained on the same upright training images (10 % held out).
  train_network() {  # NAME ORBIT OPTIONS...: trains $dir/NAME.pt, prints its report's figures
    local name=$1
    shift
    "$bin/eq-fit" --network gcnn "$@" --epochs "$epochs" --held-out 0.1 \
      --model "$dir/$name.pt" "$dir/train.pgm" >"$dir/$name.fit.json"
    $py -c 'import json,sys; r=json.load(open(sys.argv[1])); print("%s: %d parameters, %d epochs in %.0f s, held-out identity %.2f %%" % (sys.argv[2], r["parameters"], r["epochs"], r["seconds"], 100*r["held_out_identity_rate"]))' \
      "$dir/$name.fit.json" "$name"
  }
  notes=$(train_network gcnn-c4 -g C4; train_network gcnn-c8 -g C8 --disk-mask)
  rate gcnn-c4 "torchscript:$dir/gcnn-c4.pt"
  # The C8 test stream: every test image turned by every element of C8 (eq-orbit's bilinear
  # turns, cut to the disk), image-major.
  "$bin/eq-orbit" -g C8 --disk-mask -o pnm "$dir/test.pgm" >"$dir/test-c8.pgm"
  "$bin/eq-fit" -g C8 --disk-mask --held-out 0.1 --model "$dir/fitted-c8.json" \
    "$dir/train.pgm" >/dev/null
  rate fitted-c8 "fitted:$dir/fitted-c8.json" "$dir/test-c8.pgm" -g C8 --disk-mask
  rate gcnn-c8 "torchscript:$dir/gcnn-c8.pt" "$dir/test-c8.pgm" -g C8 --disk-mask
  echo
  echo "$notes"
fi

if [ -n "$min_fitted" ]; then
  if ! $py -c "import sys; sys.exit(0 if $fitted_rate >= $min_fitted else 1)"; then
    echo "evaluate.sh: the fitted scorer's identity rate $fitted_rate is below $min_fitted" >&2
    exit 1
  fi
fi
