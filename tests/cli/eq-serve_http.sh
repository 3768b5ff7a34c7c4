#!/bin/bash
# eq-serve -p openvla between OpenVLA's client and a stand-in of its server (tests/cli/serve/,
# written from vla-scripts/deploy.py: one un-normalised 7-D float64 action), for a LIBERO-trained
# OpenVLA with the schema eq-serve(1) gives for it (the libero preset's fields on /action): the
# scene's quarter turns turn the executed action as oracle.py's world turn says, plain and
# double-encoded ({"encoded": ...}, answered as a JSON string), the bare policy does not; the
# step log passes eq-check runs and fails, naming the line, once an executed action is changed;
# a client's connection is kept alive past cpp-httplib's default of 5 requests, and answers are
# not compressed (as uvicorn's are not) whatever the client accepts; SIGTERM stops it with every
# step logged.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

cat >"$tmp/openvla-libero.json" <<'JSON'
{"calibration": {"pixel_to_world": [[1, 0, 0], [0, -1, 0]],
                 "approximate": "LIBERO's agent view is a perspective camera"},
 "fields": [{"path": "/action", "type": "world_vector", "slice": [0, 3]},
            {"path": "/action", "type": "axis_angle", "motion": "base_delta", "slice": [3, 6]},
            {"path": "/action", "type": "invariant", "slice": [6, 7]}]}
JSON
start_standin standin_http.py openvla
server=http://127.0.0.1:$server_port
start_proxy -p openvla -u "$server" -g C4 -s "$tmp/openvla-libero.json" --log "$tmp/log"
py - "$proxy" "$server" <<'PY' || fail "openvla: not equivariant through the proxy"
import math, sys
import requests
import client_http, jsonnp, oracle, policy
proxy, server = sys.argv[1:3]

def act(url, k, double):
    image = policy.rot90(policy.scene(), k)
    if not double:
        action = client_http.openvla_act(url, image, "pick up the cup")
    else:  # the form for clients without json-numpy's patch: the request as a JSON string
        text = jsonnp.dumps({"image": image, "instruction": "pick up the cup"})
        answer = requests.post(url + "/act", json={"encoded": text}).json()
        assert isinstance(answer, str), answer
        action = jsonnp.loads(answer)
    assert action.dtype.str == "<f8" and action.shape == (7,), action
    return action.tolist()

for double in (False, True):
    base = act(proxy, 0, double)
    for k in (1, 2, 3):
        got, want = act(proxy, k, double), oracle.libero_turn(base, k * math.pi / 2)
        if oracle.gap(got, want) > 1e-9:
            sys.exit(f"turn {k} (double-encoded {double}): executed {got}, R a = {want}")
bare = oracle.gap(act(server, 1, False), oracle.libero_turn(act(server, 0, False), math.pi / 2))
if bare < 1e-3:
    sys.exit("the bare policy looks equivariant: the test would prove nothing")
print(f"equivariant through the proxy, plain and double-encoded; bare policy off by {bare:.3f}")
PY
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
grep -q "stopped; 8 steps logged" "$proxy_err" || fail "no 'stopped; 8 steps logged' line"
[ "$(find "$tmp/log/obs" -name '*.png' | wc -l)" -eq 8 ] || fail "not 8 logged images"
eq-check runs -g C4 -s "$tmp/log/schema.json" "$tmp/log/steps.jsonl" >"$tmp/audit" 2>&1 \
  || fail "the audit of the proxy's log failed: $(cat "$tmp/audit")"
"$python" - "$tmp/log/steps.jsonl" "$tmp/bad.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
step = json.loads(lines[2])
step["executed_action"]["action"][0] += 0.25
lines[2] = json.dumps(step)
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
set +e
eq-check runs -g C4 -s "$tmp/log/schema.json" --root "$tmp/log" "$tmp/bad.jsonl" >"$tmp/audit" 2>&1
status=$?
set -e
[ "$status" -eq 1 ] || fail "the tampered log's audit exited $status, not 1"
grep -q "1 of 8 records wrong (line 3)" "$tmp/audit" || fail "verdict: $(cat "$tmp/audit")"

start_proxy -p openvla -u "$server" -g C4 -s "$tmp/openvla-libero.json"
py - "$proxy" <<'PY' || fail "a kept-alive connection, or an uncompressed answer"
import socket, sys, urllib.parse
import numpy as np
import jsonnp, policy
url = urllib.parse.urlparse(sys.argv[1])
body = jsonnp.dumps({"image": policy.scene(), "instruction": "pick"}).encode()
head = (f"POST /act HTTP/1.1\r\nHost: {url.netloc}\r\nContent-Type: application/json\r\n"
        f"Accept-Encoding: gzip, deflate, br\r\nContent-Length: {len(body)}\r\n\r\n").encode()
with socket.create_connection((url.hostname, url.port), timeout=10) as sock:
    buffer = b""
    for i in range(7):
        sock.sendall(head + body)
        while b"\r\n\r\n" not in buffer:
            data = sock.recv(65536)
            assert data, f"the proxy closed the connection before answer {i + 1}"
            buffer += data
        header, buffer = buffer.split(b"\r\n\r\n", 1)
        lines = header.decode("latin-1").split("\r\n")
        fields = {k.strip().lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:])}
        n = int(fields["content-length"])
        while len(buffer) < n:
            buffer += sock.recv(65536)
        answer, buffer = buffer[:n], buffer[n:]
        assert lines[0].startswith("HTTP/1.1 200") and "content-encoding" not in fields, (lines[0], fields)
        assert np.asarray(jsonnp.loads(answer.decode())).shape == (7,)
        assert i == 6 or fields.get("connection", "").lower() != "close", fields
print("7 answers on one connection, uncompressed")
PY
stop_proxy TERM
echo "ok: eq-serve openvla: equivariant plain and double-encoded, logged, audited, kept alive"
