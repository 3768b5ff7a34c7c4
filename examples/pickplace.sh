#!/bin/bash
# pickplace.sh: the pick-and-place benchmark as `make demo` runs it (--small: 10
# demonstrations; C4, C8 and C16 with the built-in, the fitted and the external block scorer,
# augmentation by each group), with fewer scenes to stay short in CI (30 per set instead of 50, 3 per test angle
# instead of 6; 2 min 16 s of CPU here, 3 min 40 s wall on the loaded machine), end to end: it
# must run, write its tables, results.json (every rate inside its 95 % interval) and its four
# PNG pictures, and eq-check must find the wrapped policy equivariant. The success rates
# themselves are measurements, not asserted here (README, "The benchmark"). Extra arguments go
# to benchmark.py.
# The full-size benchmark of the README: make demo-full (examples/pickplace/benchmark.py).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
py=/usr/bin/python3
if ! "$py" -c 'import numpy, PIL' 2>/dev/null; then
  echo "pickplace.sh: needs python3-numpy and python3-pil" >&2
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
PYTHONPYCACHEPREFIX="$out/pycache" "$py" "$here/pickplace/benchmark.py" --small --tests 30 \
  --angle-tests 3 --out "$out" "$@"
"$py" - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
for name in ("bars.png", "angles.png", "residuals.png", "episodes.png"):
    with open(os.path.join(out, name), "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            sys.exit("pickplace.sh: %s is not a PNG" % name)
r = json.load(open(os.path.join(out, "results.json")))
cells = [c for m in r["success_percent"].values() for d in m.values() for c in d.values()]
cells += [c for m in r["sweep"]["success"].values() for c in m]
for c in cells:
    lo, hi = c["ci95"]
    if not (0 <= lo <= c["rate"] <= hi <= 100 and c["rate"] == 100.0 * c["successes"] / c["n"]):
        sys.exit("pickplace.sh: a rate outside its interval: %s" % c)
if len(r["sweep"]["angles_deg"]) != 25 or not r["residual_turn"]:
    sys.exit("pickplace.sh: the sweep or the residual turns are missing")
if not any(m.startswith("block-") for m in r["success_percent"]):
    sys.exit("pickplace.sh: the block scorer's rows are missing")
print("pickplace.sh: %d rates, each inside its 95 %% interval; 4 pictures written" % len(cells))
PY
