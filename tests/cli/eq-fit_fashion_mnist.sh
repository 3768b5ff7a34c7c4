#!/usr/bin/env bash
# The quick Fashion-MNIST evaluation (examples/fashion-mnist/evaluate.sh --quick): eq-fit on
# 2000 upright training images, eq-score on 250 test images turned by every element of C4.
# The fitted scorer must turn at least 90% of them back upright (the full run reaches more; see
# the README). A skip (exit 77, CTest's skip code here) when dataset-fashion-mnist is missing.
set -u
if [ ! -r /usr/share/datasets/fashion-mnist/t10k-images-idx3-ubyte.gz ]; then
  echo "SKIP: dataset-fashion-mnist is not installed" >&2
  exit 77
fi
out=$(bash "$EQ_SOURCE_DIR/examples/fashion-mnist/evaluate.sh" --quick --min-fitted 0.90) || {
  echo "FAIL evaluate.sh --quick:"; echo "$out"; exit 1; }
echo "$out"
echo "$out" | grep -q '^| moments | ' || { echo "FAIL no moments row"; exit 1; }
echo "$out" | grep -q '^| fitted | ' || { echo "FAIL no fitted row"; exit 1; }
exit 0
