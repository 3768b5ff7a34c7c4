#!/bin/bash
# pickplace.sh: the pick-and-place benchmark, small (20 test scenes per set, 1 and 10
# demonstrations, C4), with its claims checked: wrapped by eq-tools, the policy succeeds on
# scenes turned by quarter turns about as often as on seen ones (within 10 points, two of the
# 20 scenes: the sensor noise is drawn afresh for the turned scenes, so a near-ambiguous scene
# may canonicalize differently), the raw policy does not (at least 20 points below), and
# eq-check finds the wrapped policy equivariant.
# The full benchmark of the README: examples/pickplace/benchmark.py (make demo runs it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
/usr/bin/python3 "$here/pickplace/benchmark.py" --out "$out" --tests 20 --demos 1,10 \
  --groups C4 --upright 100 --check --within 10 "$@"
