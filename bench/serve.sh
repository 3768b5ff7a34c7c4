#!/usr/bin/env bash
# eq-serve's overhead per request (man eq-serve(1)): the round trip of one 224x224 RGB request
# through the proxy minus the round trip to the server directly, the server answering at once
# (the stand-ins of tests/cli/serve/ with the instruction or prompt "null"), C4 and the built-in
# moments scorer (openvla-oft's and openpi's second 224x224 image, the wrist camera, passes
# unchanged), medians and 99th percentiles over N requests (default 1000), for openvla and
# openvla-oft over HTTP and openpi over a websocket, with the step log on; then requests per
# second with 1 and 4 concurrent clients (EQ_SERVE_RATE_REQUESTS in all per measure, default
# 500). The clients are Python (requests; websockets with asyncio), whose own time is in both
# round trips and cancels out of the overhead, but bounds the requests per second.
# Usage: bench/serve.sh [BUILD_DIR] [PROTOCOL...]
#        (EQ_SERVE_REQUESTS: N; EQ_SERVE_RATE_REQUESTS; default protocols: all three)
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
shift || true
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
py=/usr/bin/python3
n=${EQ_SERVE_REQUESTS:-1000}
rate_n=${EQ_SERVE_RATE_REQUESTS:-500}
protocols=("$@")
[ ${#protocols[@]} -gt 0 ] || protocols=(openvla openvla-oft openpi)
[ -x "$build/eq-serve" ] || { echo "serve.sh: $build/eq-serve was not built" >&2; exit 2; }
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null; rm -rf "$work"' EXIT
wait_file() {  # FILE PATTERN: at most 20 s
  local i
  for ((i = 0; i < 200; ++i)); do
    grep -q "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "serve.sh: no '$2' in $1: $(cat "$1")" >&2
  exit 1
}
for protocol in "${protocols[@]}"; do
  case $protocol in
    openvla) key=/action; scheme=http; standin=(standin_http.py openvla) ;;
    openvla-oft) key=/actions/*; scheme=http; standin=(standin_http.py openvla-oft) ;;
    openpi) key=/actions/*; scheme=ws; standin=(standin_openpi.py) ;;
    *) echo "serve.sh: unknown protocol '$protocol'" >&2; exit 2 ;;
  esac
  rm -f "$work/port"
  "$py" "$src/tests/cli/serve/${standin[0]}" "${standin[@]:1}" "$work/port" 2>"$work/server.err" &
  pids+=($!)
  wait_file "$work/port" .
  server=$scheme://127.0.0.1:$(cat "$work/port")
  err=$work/proxy-$protocol.err
  "$build/eq-serve" -p "$protocol" -u "$server" --port 0 -g C4 --log "$work/log-$protocol" \
    -f "$key=pixel_vector,slice=[0,2]" 2>"$err" &
  pids+=($!)
  wait_file "$err" listening
  proxy=$(sed -n 's/.*listening on \([a-z]*:[^ ]*\).*/\1/p' "$err")
  echo "== $protocol (C4, moments, $n requests)"
  "$py" "$here/serve.py" "$protocol" "$server" "$proxy" "$n" 4 "$rate_n"
  # The proxy's CPU time (user + system, all its threads: the step log's PNG encoding too), from
  # /proc/PID/stat in clock ticks, before it stops; the machine's load hardly changes it.
  read -r -a stat <"/proc/${pids[1]}/stat"
  cpu_ticks=$((stat[13] + stat[14]))
  kill "${pids[@]}"; wait 2>/dev/null || true
  # The proxy's own time per step, from its log (written on SIGTERM to the last step).
  "$py" - "$work/log-$protocol/steps.jsonl" "$cpu_ticks" "$(getconf CLK_TCK)" <<'PY'
import json, sys
import numpy as np
own = np.array([json.loads(line)["proxy_ms"] for line in open(sys.argv[1])])
print(f"proxy's own time per step over {len(own)} steps: median {np.median(own):.3f} ms  "
      f"p99 {np.percentile(own, 99):.3f} ms")
print(f"proxy's CPU time per step (all threads, log included): "
      f"{int(sys.argv[2]) / int(sys.argv[3]) * 1000 / len(own):.3f} ms")
PY
  pids=()
done
