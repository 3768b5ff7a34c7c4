#!/usr/bin/env bash
# eq-serve's overhead per request (man eq-serve(1)): the round trip of one 224x224 RGB request
# through the proxy minus the round trip to the server directly, the server answering at once
# (the stand-in of tests/cli/serve/ with the instruction "null"), C4 and the built-in moments
# scorer, medians and 99th percentiles over N requests (default 1000), for openvla and
# openvla-oft, with the step log on; then requests per second with 1 and 4 concurrent clients.
# The client is Python (requests), whose own time is in both round trips and cancels out.
# Usage: bench/serve.sh [BUILD_DIR]   (EQ_SERVE_REQUESTS: N)
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
py=/usr/bin/python3
n=${EQ_SERVE_REQUESTS:-1000}
[ -x "$build/eq-serve" ] || { echo "serve.sh: $build/eq-serve was not built" >&2; exit 2; }
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null; rm -rf "$work"' EXIT
for protocol in openvla openvla-oft; do
  case $protocol in openvla) key=/action ;; *) key=/actions/* ;; esac
  "$py" "$src/tests/cli/serve/standin_http.py" "$protocol" "$work/port" 2>"$work/server.err" &
  pids+=($!)
  while [ ! -s "$work/port" ]; do sleep 0.1; done
  server=http://127.0.0.1:$(cat "$work/port")
  "$build/eq-serve" -p "$protocol" -u "$server" --port 0 -g C4 --log "$work/log-$protocol" \
    -f "$key=pixel_vector,slice=[0,2]" 2>"$work/proxy.err" &
  pids+=($!)
  while ! grep -q listening "$work/proxy.err" 2>/dev/null; do sleep 0.1; done
  proxy=$(sed -n 's/.*listening on \(http:[^ ]*\).*/\1/p' "$work/proxy.err")
  echo "== $protocol (C4, moments, $n requests)"
  "$py" "$here/serve.py" "$protocol" "$server" "$proxy" "$n" 4
  kill "${pids[@]}"; wait 2>/dev/null || true
  # The proxy's own time per step, from its log (written on SIGTERM to the last step).
  "$py" - "$work/log-$protocol/steps.jsonl" <<'PY'
import json, sys
import numpy as np
own = np.array([json.loads(line)["proxy_ms"] for line in open(sys.argv[1])])
print(f"proxy's own time per step over {len(own)} steps: median {np.median(own):.3f} ms  "
      f"p99 {np.percentile(own, 99):.3f} ms")
PY
  pids=()
  rm -f "$work/port"
done
