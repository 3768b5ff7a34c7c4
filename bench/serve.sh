#!/usr/bin/env bash
# eq-serve's overhead per request (man eq-serve(1), NOTES): the round trip of one request through
# the proxy minus the round trip to the server directly, and the proxy's own time per step (the
# step log's proxy_ms), medians and 99th percentiles over N requests (default 1000), with the
# clients and stand-in servers of tests/cli/serve/ (written from the real code; the server
# answers at once: the instruction or prompt "null"), C4, the built-in moments scorer, the step
# log on. Cases (bench/serve.py): openvla, oft-libero (224 x 224 x 3 full and wrist images),
# oft-aloha (three 224 x 224 x 3 cameras), openpi-libero (two 224 x 224 x 3 images), openpi-aloha
# (four 3 x 224 x 224 cameras, channels first: cam_high canonicalized, cam_low turned with it).
# The clients are Python, whose own time is in both round trips and cancels out of the overhead.
# Usage: bench/serve.sh [BUILD_DIR] [CASE...]   (EQ_SERVE_REQUESTS: N; default cases: all five)
# Prints the load average before and after (uptime): the figures grow with the load.
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
shift || true
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
py=/usr/bin/python3
n=${EQ_SERVE_REQUESTS:-1000}
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(openvla oft-libero oft-aloha openpi-libero openpi-aloha)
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
openvla_libero='{"calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]], "approximate": "a perspective camera"},
 "fields": [{"path": "/action", "type": "world_vector", "slice": [0, 3]},
            {"path": "/action", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
            {"path": "/action", "type": "invariant", "slice": [6, 7]}]}'
echo "load before: $(uptime)"
for case in "${cases[@]}"; do
  case $case in
    openvla) protocol=openvla; scheme=http; standin=(standin_http.py openvla)
      schema=(-s "$openvla_libero") ;;
    oft-libero) protocol=openvla-oft; scheme=http; standin=(standin_http.py openvla-oft)
      schema=(--preset libero) ;;
    oft-aloha) protocol=openvla-oft; scheme=http; standin=(standin_http.py openvla-oft --platform aloha)
      schema=(-f '/actions/*=invariant') ;;
    openpi-libero) protocol=openpi; scheme=ws; standin=(standin_openpi.py)
      schema=(--preset libero) ;;
    openpi-aloha) protocol=openpi; scheme=ws; standin=(standin_openpi.py --policy aloha)
      schema=(--image /images/cam_high --turn /images/cam_low -f '/actions/*=invariant') ;;
    *) echo "serve.sh: unknown case '$case'" >&2; exit 2 ;;
  esac
  rm -f "$work/port"
  if [ "${standin[0]}" = standin_http.py ]; then
    "$py" "$src/tests/cli/serve/standin_http.py" "${standin[1]}" "$work/port" "${standin[@]:2}" 2>"$work/server.err" &
  else
    "$py" "$src/tests/cli/serve/${standin[0]}" "$work/port" "${standin[@]:1}" 2>"$work/server.err" &
  fi
  pids+=($!)
  wait_file "$work/port" .
  server=$scheme://127.0.0.1:$(cat "$work/port")
  err=$work/proxy-$case.err
  "$build/eq-serve" -p "$protocol" -u "$server" --port 0 -g C4 --log "$work/log-$case" \
    "${schema[@]}" 2>"$err" &
  pids+=($!)
  wait_file "$err" listening
  proxy=$(sed -n 's/.*listening on \([a-z]*:[^ ]*\).*/\1/p' "$err")
  echo "== $case (C4, moments, $n requests)"
  "$py" "$here/serve.py" "$case" "$server" "$proxy" "$n"
  # The proxy's CPU time (user + system, all its threads: the step log's PNG encoding too), from
  # /proc/PID/stat in clock ticks, before it stops.
  read -r -a stat <"/proc/${pids[1]}/stat"
  cpu_ticks=$((stat[13] + stat[14]))
  kill "${pids[@]}"; wait 2>/dev/null || true
  # The proxy's own time per step, from its log (written on SIGTERM to the last step).
  "$py" - "$work/log-$case/steps.jsonl" "$cpu_ticks" "$(getconf CLK_TCK)" <<'PY'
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
echo "load after: $(uptime)"
