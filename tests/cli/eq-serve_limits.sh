#!/bin/bash
# --max-request-bytes at every size and framing (issue 26, items 5 and 6):
#   openpi: messages of 2 MB and 27 MB against a 1 MB limit, and of 69 MB against the default
#   (64 MiB), each sent as the real client's sync send does (client_openpi.py oversize: one
#   blocking write of the whole frame, the close frame read after it), each answered with a
#   clean close 1009 (message too big), refused from the frame header;
#   HTTP: a 200 MB body with Transfer-Encoding: chunked, as requests sends a generator, and one
#   chunk of 200 MB from a raw socket, against a 1 MB limit: each answered 413 at once, the
#   proxy's peak RSS (VmHWM) staying within 16 MB of what it was; a body with a Content-Length
#   over the limit 413 too; a good request served after them all, on both protocols.
# Costs about 300 MB of loopback traffic (2 to 3 s).
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_standin standin_openpi.py
server=ws://127.0.0.1:$server_port
start_proxy -p openpi -u "$server" --max-request-bytes 1000000 -f '/actions/*=invariant'
small=$proxy
small_err=$proxy_err
start_proxy -p openpi -u "$server" -f '/actions/*=invariant'
default=$proxy
py "$here/client_openpi.py" oversize "$small" 2000000 27000000 >"$tmp/sizes" || fail "the oversize client failed"
py "$here/client_openpi.py" oversize "$default" 69000000 >>"$tmp/sizes" || fail "the oversize client failed"
[ "$(cat "$tmp/sizes")" = "$(printf '2000000 1009\n27000000 1009\n69000000 1009')" ] ||
  fail "openpi: the close codes for messages over the limit: $(cat "$tmp/sizes")"
grep -q "a message of 27000078 bytes, over the limit of 1000000 bytes" "$small_err" || fail "no stderr line for 27 MB"
py "$here/client_openpi.py" infer "$small" >/dev/null || fail "openpi: a good request after the big ones"

start_standin standin_http.py openvla
start_proxy -p openvla -u "http://127.0.0.1:$server_port" --max-request-bytes 1000000 -f '/action=invariant'
rss() { sed -n "s/^VmHWM:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$proxy_pid/status"; }
before=$(rss)
py - "$proxy" <<'PY' || fail "HTTP: a body over the limit"
import socket, sys, time, urllib.parse
import requests
import client_http, policy
proxy = sys.argv[1]
def chunks():
    yield b'{"image": "'
    for _ in range(200):
        yield b"A" * (1 << 20)
start = time.monotonic()
r = requests.post(proxy + "/act", data=chunks(), headers={"Content-Type": "application/json"})
assert r.status_code == 413 and "--max-request-bytes" in r.json()["detail"], (r.status_code, r.text)
u = urllib.parse.urlparse(proxy)
with socket.create_connection((u.hostname, u.port), timeout=10) as s:
    s.sendall(b"POST /act HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
              b"Transfer-Encoding: chunked\r\n\r\n%x\r\n" % (200 << 20))
    try:
        for _ in range(200):
            s.sendall(b"A" * (1 << 20))
    except OSError:
        pass  # closed after the answer and a short linger: the answer is read below
    answer = s.recv(4096)
    assert answer.startswith(b"HTTP/1.1 413"), answer[:100]
r = requests.post(proxy + "/act", data=b" " * 2000000, headers={"Content-Type": "application/json"})
assert r.status_code == 413, r.status_code
took = time.monotonic() - start
assert took < 10, took
action = client_http.openvla_act(proxy, policy.scene(), "pick up the cup")
assert getattr(action, "shape", None) == (7,), action
print(f"413 for 200 MB chunked, one 200 MB chunk and a 2 MB Content-Length in {took:.1f} s")
PY
after=$(rss)
[ $((after - before)) -lt 16384 ] || fail "HTTP: the proxy's peak RSS grew from $before kB to $after kB"
echo "ok: eq-serve refuses big messages cleanly (1009 at 2, 27 and 69 MB; 413 for chunked bodies, RSS $before -> $after kB)"
