#!/bin/bash
# eq-serve --protocol openpi in front of a stand-in of openpi's websocket policy server
# (tests/cli/serve/standin_openpi.py, written from websocket_policy_server.py and
# Policy.infer: LIBERO keys, a 10 x 7 float32 chunk in the environment's units, "policy_timing"
# and "server_timing"), with openpi's own client (client_openpi.py, written from
# WebsocketClientPolicy): through the proxy (--preset libero) a quarter-turned scene turns every
# action of the chunk as oracle.py's world turn says, the bare server's does not; the answers
# keep their dtype and carry the server's policy_timing and server_timing (item 9); the log
# passes eq-check runs and fails, naming the line, once an executed action is changed; its
# lines name the float32 values (executed_float32), which eq-check runs compares in float32.
# A client started before its server (item 3): it connects to the proxy while the server does
# not listen yet, and gets the server's metadata, then its answers, once the server is up,
# never a text frame before; when the server stays away past --upstream-wait the client's
# connection is closed with 1013 (try again later), again with no text frame.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_standin standin_openpi.py --metadata '{"env": "libero"}'
server=ws://127.0.0.1:$server_port
start_proxy -p openpi -u "$server" -g C4 --preset libero --log "$tmp/log"
py - "$proxy" "$server" <<'PY' || fail "not equivariant through the proxy"
import math, sys
import client_openpi, oracle
proxy, server = sys.argv[1:3]
through = client_openpi.WebsocketClientPolicy(proxy)
direct = client_openpi.WebsocketClientPolicy(server)
assert through.get_server_metadata() == {"env": "libero"}, through.get_server_metadata()
answers = [through.infer(client_openpi.libero_observation(k)) for k in range(4)]
for a in answers:
    assert a["actions"].dtype.str == "<f4" and a["actions"].shape == (10, 7), a["actions"]
    assert set(a) == {"actions", "policy_timing", "server_timing"}, sorted(a)
    assert "infer_ms" in a["policy_timing"] and "infer_ms" in a["server_timing"], a
assert "prev_total_ms" in answers[1]["server_timing"], answers[1]["server_timing"]
base = answers[0]["actions"].astype(float).tolist()
worst = 0.0
for k in (1, 2, 3):
    for row, b in zip(answers[k]["actions"].astype(float).tolist(), base):
        # float32 as sent: the mapped values are rounded once.
        worst = max(worst, oracle.gap(row, oracle.libero_turn(b, k * math.pi / 2)))
if worst > 1e-6:
    sys.exit(f"client_openpi: a quarter turn is not the chunk's world turn: off by {worst}")
bare = [direct.infer(client_openpi.libero_observation(k))["actions"].astype(float).tolist() for k in (0, 1)]
gap = max(oracle.gap(r, oracle.libero_turn(b, math.pi / 2)) for r, b in zip(bare[1], bare[0]))
if gap < 1e-3:
    sys.exit("client_openpi: the bare policy looks equivariant")
through.close()
direct.close()
print(f"equivariant through the proxy (within {worst:.1e}), bare policy off by {gap:.3f}")
PY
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
[ "$(grep -c '"executed_float32":\["/actions"\]' "$tmp/log/steps.jsonl")" -eq 4 ] ||
  fail "the log does not say the actions were sent as float32: $(head -c 400 "$tmp/log/steps.jsonl")"

# Float32 answers read as pixel points: a turn's offsets (W - 1 - y) are rounded to float32
# when sent (up to 7.6e-6 px at 224 px, over the exact orbit's 1e-6 px), and the log says so,
# so that eq-check runs passes at its default tolerance; without "executed_float32" it would
# not.
cat >"$tmp/pixel.json" <<'JSON'
{"fields": [{"path": "/actions/*", "type": "pixel_point", "slice": [0, 2]}]}
JSON
start_proxy -p openpi -u "$server" -g C4 -s "$tmp/pixel.json" --log "$tmp/pixel"
py - "$proxy" <<'PY' || fail "the pixel-schema client"
import sys
import client_openpi
through = client_openpi.WebsocketClientPolicy(sys.argv[1])
for k in range(4):
    through.infer(client_openpi.libero_observation(k))
through.close()
PY
stop_proxy TERM
eq-check runs -g C4 -s "$tmp/pixel/schema.json" "$tmp/pixel/steps.jsonl" >"$tmp/audit" 2>&1 ||
  fail "the float32 pixel log's audit failed: $(cat "$tmp/audit")"
sed 's/,"executed_float32":\["\/actions"\]//' "$tmp/pixel/steps.jsonl" >"$tmp/pixel/unmarked.jsonl"
! grep -q executed_float32 "$tmp/pixel/unmarked.jsonl" || fail "the mark was not removed"
set +e
eq-check runs -g C4 -s "$tmp/pixel/schema.json" "$tmp/pixel/unmarked.jsonl" >"$tmp/audit" 2>&1
status=$?
set -e
[ "$status" -eq 1 ] || fail "without executed_float32 the audit exited $status, not 1: $(cat "$tmp/audit")"

# A client started before its server: the proxy listens, the server's port does not yet.
port=$(free_port)
start_proxy -p openpi -u "ws://127.0.0.1:$port" --preset libero
PYTHONPATH=$here timeout 60 "$python" "$here/client_openpi.py" infer "$proxy" >"$tmp/early.out" 2>"$tmp/early.err" &
early=$!
pids+=($early)
sleep 1.5
start_standin standin_openpi.py --port "$port"
set +e
wait "$early"
status=$?
set -e
[ "$status" -eq 0 ] || fail "a client started before its server failed: $(tail -n 3 "$tmp/early.err")"
grep -q '"actions": {"dtype": "<f4", "shape": \[10, 7\]}' "$tmp/early.out" ||
  fail "the early client's answer: $(cat "$tmp/early.out")"
grep -q "is not accepting connections yet" "$proxy_err" || fail "no stderr line for the wait"

# A server that never comes: the wait ends with 1013 and the reason, no text frame before it.
start_proxy -p openpi -u "ws://127.0.0.1:$(free_port)" --preset libero --upstream-wait 1
py - "$proxy" <<'PY' || fail "a server that never came"
import asyncio, sys, time
import websockets
async def main(url):
    start = time.monotonic()
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        try:
            first = await ws.recv()
            sys.exit(f"a message before the server answered: {first!r}")
        except websockets.ConnectionClosed as e:
            assert e.rcvd is not None and e.rcvd.code == 1013, e
            assert "did not accept a connection within 1 s" in e.rcvd.reason, e.rcvd.reason
    took = time.monotonic() - start
    assert 0.9 < took < 5, took
asyncio.run(main(sys.argv[1]))
PY
grep -q "did not accept a connection within 1 s (--upstream-wait)" "$proxy_err" || fail "no stderr line for the end of the wait"
echo "ok: eq-serve openpi: equivariant, passes policy_timing, logged, audited; waits for a server that is starting"
