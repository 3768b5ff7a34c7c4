#!/bin/bash
# eq-serve --protocol openpi: a stand-in of openpi's websocket policy server (tests/cli/serve/,
# written from websocket_policy_server.py and openpi_client) with a policy that is not
# equivariant; through the proxy the quarter-turned scene turns every action of the 50 x 7
# chunk exactly (C4; the oracle is the client's); the log passes eq-check runs and fails, naming
# the line, once an executed action is changed. Then openpi's error form (a text message, close
# 1011; 1009 for a message over the limit) for a server that fails, answers garbage, is too
# slow or is down, and for requests that are not msgpack, text, lack the image or carry floats.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve
"$python" -c 'import websockets, msgpack' 2>/dev/null \
  || { echo "python3-websockets or python3-msgpack missing: skipped" >&2; exit 77; }

"$python" "$here/standin_openpi.py" "$tmp/standin.port" 2>"$tmp/standin.err" &
pids+=($!)
wait_for "$tmp/standin.port" . 20 || fail "the stand-in did not start: $(cat "$tmp/standin.err")"
server=ws://127.0.0.1:$(cat "$tmp/standin.port")
schema='{"fields": [{"path": "/actions/*", "type": "pixel_vector", "slice": [0, 2]},
                    {"path": "/actions/*", "type": "planar_angle", "slice": [5, 6]}]}'
start_proxy -p openpi -u "$server" -g C4 -s "$schema" --turn observation/wrist_image --log "$tmp/log"
"$python" "$here/client_openpi.py" equivariance "$proxy" "$server" || fail "not equivariant through the proxy"
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
[ "$(wc -l <"$tmp/log/steps.jsonl")" -eq 4 ] || fail "not 4 log lines"
eq-check runs -g C4 -s "$tmp/log/schema.json" "$tmp/log/steps.jsonl" >"$tmp/audit" 2>&1 \
  || fail "the audit failed: $(cat "$tmp/audit")"
"$python" - "$tmp/log/steps.jsonl" "$tmp/bad.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
step = json.loads(lines[1])
step["executed_action"]["actions"][7][1] -= 0.5
lines[1] = json.dumps(step)
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
set +e
eq-check runs -g C4 -s "$tmp/log/schema.json" --root "$tmp/log" "$tmp/bad.jsonl" >"$tmp/audit" 2>&1
status=$?
set -e
[ "$status" -eq 1 ] || fail "the tampered log's audit exited $status, not 1"
grep -q "^line 2 .*/actions/7" "$tmp/audit" || fail "the audit does not name line 2: $(cat "$tmp/audit")"

dead_port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
start_proxy -p openpi -u "ws://127.0.0.1:$dead_port" -f '/actions/*=pixel_vector,slice=[0,2]'
dead=$proxy
dead_err=$proxy_err
dead_pid=$proxy_pid
start_proxy -p openpi -u "$server" --upstream-timeout 0.5 --max-request-bytes 400000 \
  -f '/actions/*=pixel_vector,slice=[0,2]'
"$python" "$here/client_openpi.py" errors "$proxy" "$dead" || fail "a failure case"
stop_proxy INT
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGINT"
for text in 'the server answered an error' 'not a msgpack message' 'did not answer within 0.5' \
  'a text message' "has no 'observation/image'" 'must be uint8' 'larger than the limit of 400000'; do
  grep -qF -- "$text" "$proxy_err" || fail "no stderr line with '$text'"
done
proxy_pid=$dead_pid
stop_proxy TERM
grep -q "cannot connect to the server" "$dead_err" || fail "no 'cannot connect' line for the dead server"
echo "ok: eq-serve openpi: C4-equivariant, logged, audited, failure cases"
