#!/bin/bash
# eq-serve's openpi upstreams as the real deployments have them (issue 26, items 4 and 9):
#   a server that checks the key (standin_openpi.py --api-key: "Authorization: Api-Key KEY",
#   what WebsocketClientPolicy(api_key=KEY) sends): through the proxy the client's key reaches
#   it and the client is served; without the key the client sees the server's own refusal (HTTP
#   401), as it would directly;
#   vLLM-Omni's endpoint (standin_vllm_omni.py, written from its entrypoints/openpi/) over
#   wss:// with a path in the upstream URL (a certificate made here, trusted through
#   SSL_CERT_FILE): its bare float32 chunk is mapped as {"actions": ...} by --preset libero
#   (checked with oracle.py), {"endpoint": "reset"} passes both ways untouched ({"status":
#   "reset successful"}), its error answer {"type": "error"} reaches the client as it is, and a
#   certificate the proxy does not trust refuses the client's handshake (502);
#   over HTTP, an https:// OpenVLA-OFT stand-in behind a key: the client's "Authorization:
#   Bearer KEY" passes through the proxy, and without it the server's 401 comes back as it is.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve
command -v openssl >/dev/null || { echo "openssl (the command) missing: skipped" >&2; exit 77; }

start_standin standin_openpi.py --api-key s3cret
server=ws://127.0.0.1:$server_port
start_proxy -p openpi -u "$server" -f '/actions/*=invariant'
py "$here/client_openpi.py" infer "$proxy" --api-key s3cret >"$tmp/key.out" 2>"$tmp/key.err" ||
  fail "the client's key did not reach the server: $(tail -n 2 "$tmp/key.err")"
grep -q '"shape": \[10, 7\]' "$tmp/key.out" || fail "with the key: $(cat "$tmp/key.out")"
for url in "$proxy" "$server"; do
  set +e
  py "$here/client_openpi.py" infer "$url" >"$tmp/nokey.out" 2>"$tmp/nokey.err"
  status=$?
  set -e
  [ "$status" -ne 0 ] && grep -q "InvalidStatusCode: server rejected WebSocket connection: HTTP 401" "$tmp/nokey.err" ||
    fail "without the key ($url): $(tail -n 1 "$tmp/nokey.err")"
done
grep -q "refused the connection: HTTP/1.1 401" "$proxy_err" || fail "no stderr line for the 401"

openssl req -x509 -newkey rsa:2048 -nodes -keyout "$tmp/key.pem" -out "$tmp/cert.pem" -days 2 \
  -subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 2>/dev/null || fail "openssl could not make a certificate"
start_standin standin_vllm_omni.py --certfile "$tmp/cert.pem" --keyfile "$tmp/key.pem"
vllm=wss://127.0.0.1:$server_port/v1/realtime/robot/openpi
SSL_CERT_FILE=$tmp/cert.pem start_proxy -p openpi -u "$vllm" -g C4 --preset libero --log "$tmp/log"
SSL_CERT_FILE=$tmp/cert.pem py - "$proxy" "$vllm" <<'PY' || fail "vLLM-Omni through the proxy"
import math, sys
import msgpacknp
import client_openpi, oracle
proxy, vllm = sys.argv[1:3]
through = client_openpi.WebsocketClientPolicy(proxy)
direct = client_openpi.WebsocketClientPolicy(vllm)
assert through.get_server_metadata() == {"action_horizon": 10, "action_dim": 7}, through.get_server_metadata()
chunks = [through.infer(client_openpi.libero_observation(k)) for k in range(2)]
for c in chunks:
    assert c.dtype.str == "<f4" and c.shape == (10, 7), (c.dtype, c.shape)
for row, b in zip(chunks[1].astype(float).tolist(), chunks[0].astype(float).tolist()):
    assert oracle.gap(row, oracle.libero_turn(b, math.pi / 2)) < 1e-6, (row, b)
for client in (through, direct):
    assert client.infer({"endpoint": "reset"}) == {"status": "reset successful"}
    error = client.infer(client_openpi.libero_observation(0, "fail"))
    assert error == {"type": "error", "message": "Internal inference error"}, error
    assert client.infer(client_openpi.libero_observation(0)).shape == (10, 7)
    client.close()
print("vLLM-Omni over wss:// with a path: mapped, reset and error answers passed on")
PY
stop_proxy TERM
[ "$(wc -l <"$tmp/log/steps.jsonl")" -eq 3 ] || fail "$(wc -l <"$tmp/log/steps.jsonl") steps logged, not 3 (the reset and the error are not steps)"
grep -q "the server answered an error: Internal inference error" "$proxy_err" || fail "no stderr line for the error answer"

start_proxy -p openpi -u "$vllm" --preset libero
set +e
py "$here/client_openpi.py" infer "$proxy" >"$tmp/tls.out" 2>"$tmp/tls.err"
status=$?
set -e
[ "$status" -ne 0 ] && grep -q "HTTP 502" "$tmp/tls.err" || fail "an untrusted certificate: $(tail -n 1 "$tmp/tls.err")"
grep -q "certificate verify failed" "$proxy_err" || fail "no stderr line for the certificate"
start_standin standin_http.py openvla-oft --api-key s3cret --certfile "$tmp/cert.pem" --keyfile "$tmp/key.pem"
SSL_CERT_FILE=$tmp/cert.pem start_proxy -p openvla-oft -u "https://127.0.0.1:$server_port" --preset libero
py - "$proxy" <<'PY' || fail "HTTPS and the client's key"
import sys
import requests
import client_http
url = sys.argv[1] + "/act"
obs = client_http.libero_observation(0)
with_key = requests.post(url, json=obs, headers={"Authorization": "Bearer s3cret"})
assert with_key.status_code == 200 and len(client_http.jsonnp.loads(with_key.text)) == 8, with_key.text[:200]
without = requests.post(url, json=obs)
assert (without.status_code, without.json()) == (401, {"detail": "Unauthorized"}), without.text
print("https:// upstream: the key passes, the server's 401 comes back")
PY
echo "ok: eq-serve: the key passes, wss:// with a path, vLLM-Omni's answers, https://"
