#!/bin/bash
# eq-serve's upstream connections and the keep-alive race (man eq-serve(1), ERRORS): a server
# that closes a kept-alive connection in the instant the proxy reuses it (closing_server.py
# race: it reads the second request of every connection and closes without answering) costs
# the client nothing: the request is sent again on a new connection, every client request gets
# the policy's action, and stderr stays quiet. A failure on a new connection is not retried
# (drop: every connection closed unanswered): the client gets a gateway's 502 (the server gave
# no answer to pass on), the server sees exactly one connection per request, and the proxy says
# so in one line each.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_closing() {  # MODE: sets $server
  rm -f "$tmp/closing.port" "$tmp/counts"
  "$python" "$here/closing_server.py" "$1" "$tmp/closing.port" "$tmp/counts" 2>"$tmp/closing.err" &
  pids+=($!)
  wait_for "$tmp/closing.port" . 20 || fail "closing_server.py did not start: $(cat "$tmp/closing.err")"
  server=http://127.0.0.1:$(cat "$tmp/closing.port")
}

# CLIENT URL N: N requests, one after the other on one kept-alive connection; prints one line
# per answer, "action X Y" (the first two components) or "502".
client() {
  "$python" - "$1" "$2" <<'PY'
import os, sys
sys.path.insert(0, os.environ["EQ_SOURCE_DIR"] + "/tests/cli/serve")
import numpy as np, requests
import jsonnp
url, n = sys.argv[1], int(sys.argv[2])
image = (np.arange(32 * 32 * 3) % 251).astype(np.uint8).reshape(32, 32, 3)
session = requests.Session()
for _ in range(n):
    r = session.post(url + "/act", data=jsonnp.dumps({"image": image, "instruction": "pick"}),
                     headers={"Content-Type": "application/json"}, timeout=10)
    if r.status_code == 502:
        print("502")
        continue
    assert r.status_code == 200, r.status_code
    answer = jsonnp.loads(r.text)
    print("action %.3f %.3f" % (answer[0], answer[1]))
PY
}

start_closing race
start_proxy -p openvla -u "$server" -f '/action=pixel_vector,slice=[0,2]'
client "$proxy" 5 >"$tmp/race.out" || fail "the client failed: $(cat "$tmp/race.out")"
[ "$(grep -c '^action ' "$tmp/race.out")" -eq 5 ] || fail "race: $(cat "$tmp/race.out")"
# Request 1 is connection 1's first; every later one is the second on the connection the
# previous request ended on, closed unanswered, and sent again as a new connection's first:
# 5 connections, 1 + 4 x 2 = 9 requests read, 5 answered.
read -r connections requests answered <"$tmp/counts"
[ "$connections $requests $answered" = "5 9 5" ] ||
  fail "race: the server saw $connections connections, $requests requests, answered $answered"
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
if grep -v -e "listening on" -e "^eq-serve: stopped" -e " read as H x W x C" "$proxy_err" | grep -q .; then fail "race: stderr: $(cat "$proxy_err")"; fi

start_closing drop
start_proxy -p openvla -u "$server" -f '/action=pixel_vector,slice=[0,2]'
client "$proxy" 3 >"$tmp/drop.out" || fail "the client failed: $(cat "$tmp/drop.out")"
[ "$(grep -c '^502$' "$tmp/drop.out")" -eq 3 ] || fail "drop: $(cat "$tmp/drop.out")"
read -r connections requests answered <"$tmp/counts"
[ "$connections $requests $answered" = "3 3 0" ] ||
  fail "drop: the server saw $connections connections, $requests requests, answered $answered"
stop_proxy TERM
[ "$(grep -c 'closed the connection' "$proxy_err")" -eq 3 ] || fail "drop: stderr: $(cat "$proxy_err")"
echo "ok: eq-serve keep-alive race"
