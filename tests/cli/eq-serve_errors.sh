#!/bin/bash
# eq-serve's failure cases (man eq-serve(1), ERRORS): an upstream that fails, answers garbage or
# HTTP 500, is too slow (--upstream-timeout) or is down; a request that is not JSON, not an
# object, lacks the image, carries a bad array, or is over --max-request-bytes: each gets the
# protocol's own error form within 2.5 s, each is one line on stderr, and the proxy stays up
# (/healthz, a good request after them). 4 concurrent slow requests overlap. Bad command lines
# exit 2 with one line.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_standin openvla
dead_port=$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
start_proxy -p openvla -u "http://127.0.0.1:$dead_port" -f '/action=pixel_vector,slice=[0,2]'
dead=$proxy
dead_err=$proxy_err
dead_pid=$proxy_pid
start_proxy -p openvla -u "$server" --upstream-timeout 1.5 --max-request-bytes 400000 --threads 4 \
  -f '/action=pixel_vector,slice=[0,2]'
"$python" "$here/client_http.py" errors "$proxy" "$dead" || fail "a failure case"
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
for text in 'answered "error"' 'not valid JSON' 'answered HTTP 500' 'did not answer within 1.5' \
  'is not valid JSON' 'must be a JSON object' "has no 'image'" 'must be uint8' 'bytes of data for' \
  'not valid base64' 'larger than the limit of 400000'; do
  grep -qF -- "$text" "$proxy_err" || fail "no stderr line with '$text'"
done
proxy_pid=$dead_pid
stop_proxy INT
grep -q "cannot connect to the server" "$dead_err" || fail "no 'cannot connect' line for the dead server"

usage() {  # TEXT ARGS...: exit 2, nothing on stdout, the first stderr line has TEXT
  local text=$1 status
  shift
  set +e
  timeout 10 eq-serve "$@" >"$tmp/out" 2>"$tmp/err"
  status=$?
  set -e
  [ "$status" -eq 2 ] || fail "eq-serve $*: exit $status, not 2"
  [ ! -s "$tmp/out" ] || fail "eq-serve $*: wrote on stdout"
  head -n 1 "$tmp/err" | grep -q "^eq-serve: " || fail "eq-serve $*: $(cat "$tmp/err")"
  head -n 1 "$tmp/err" | grep -qF -- "$text" || fail "eq-serve $*: $(cat "$tmp/err")"
}
f=(-f '/action=pixel_vector,slice=[0,2]')
usage "unknown protocol 'openvlaa'" -p openvlaa -u http://127.0.0.1:1 "${f[@]}"
usage "--upstream must be http://HOST:PORT" -p openvla -u ftp://x:1 "${f[@]}"
usage "--upstream must be http://HOST:PORT" -p openvla -u http://127.0.0.1:1/act "${f[@]}"
usage "--port must be 0 to 65535" -p openvla -u http://127.0.0.1:1 --port 70000 "${f[@]}"
usage "--upstream-timeout must be more than 0" -p openvla -u http://127.0.0.1:1 --upstream-timeout 0 "${f[@]}"
usage "no fields to map" -p openvla -u http://127.0.0.1:1
mkdir -p "$tmp/used" && : >"$tmp/used/steps.jsonl"
usage "already holds a steps.jsonl" -p openvla -u http://127.0.0.1:1 --log "$tmp/used" "${f[@]}"
busy_port=$(sed -n 's/.*listening on http:[^ ]*:\([0-9]*\) .*/\1/p' "$dead_err" | head -n 1)
"$python" -c 'import socket, sys, time; s = socket.socket(); s.bind(("127.0.0.1", int(sys.argv[1]))); s.listen(); time.sleep(5)' "$busy_port" &
pids+=($!)
sleep 0.3
usage "cannot listen on 127.0.0.1:$busy_port" -p openvla -u http://127.0.0.1:1 --port "$busy_port" "${f[@]}"
echo "ok: eq-serve failure cases"
