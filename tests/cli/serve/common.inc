# Shared by tests/cli/eq-serve_*.sh (sourced, not a test of its own): the skip rule, the
# stand-in server and eq-serve started in the background, and their clean-up.
#
#   need_serve                  exit 77 unless eq-serve was built and Debian's python3-fastapi,
#                               python3-uvicorn, python3-requests and python3-numpy are there
#   start_standin PROTOCOL      the stand-in server (standin_http.py); sets $server (its URL)
#   start_proxy ARGS...         eq-serve --port 0 ARGS... in the background, stderr to a file
#                               of its own, $proxy_err; waits for its listening line; sets
#                               $proxy (its URL) and $proxy_pid
#   stop_proxy SIGNAL           sends SIGNAL and waits (at most 10 s); sets $proxy_status
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
here=$src/tests/cli/serve
python=/usr/bin/python3
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/proxy.*.err; do [ -f "$f" ] && sed 's/^/  proxy: /' "$f" >&2; done
  exit 1
}
proxies=0

need_serve() {
  if ! command -v eq-serve >/dev/null; then
    echo "eq-serve was not built (libcpp-httplib-dev, libssl-dev, libwebsocketpp-dev, libasio-dev or libmsgpack-cxx-dev missing): skipped" >&2
    exit 77
  fi
  if ! "$python" -c 'import fastapi, uvicorn, requests, numpy' 2>/dev/null; then
    echo "python3-fastapi, python3-uvicorn, python3-requests or python3-numpy missing: skipped" >&2
    exit 77
  fi
}

# wait_for FILE PATTERN SECONDS
wait_for() {
  local i
  for ((i = 0; i < $3 * 20; ++i)); do
    if [ -s "$1" ] && grep -q "$2" "$1"; then return 0; fi
    sleep 0.05
  done
  return 1
}

start_standin() {
  rm -f "$tmp/standin.port"
  "$python" "$here/standin_http.py" "$1" "$tmp/standin.port" 2>"$tmp/standin.err" &
  pids+=($!)
  wait_for "$tmp/standin.port" . 20 || fail "the stand-in server did not start: $(cat "$tmp/standin.err")"
  server=http://127.0.0.1:$(cat "$tmp/standin.port")
}

start_proxy() {
  proxies=$((proxies + 1))
  proxy_err=$tmp/proxy.$proxies.err
  eq-serve --port 0 "$@" 2>"$proxy_err" &
  proxy_pid=$!
  pids+=($proxy_pid)
  wait_for "$proxy_err" "listening on" 20 || fail "eq-serve did not start"
  proxy=$(sed -n 's/.*listening on \([a-z]*:[^ ]*\).*/\1/p' "$proxy_err" | head -n 1)
}

stop_proxy() {
  local i
  kill -s "$1" "$proxy_pid"
  for ((i = 0; i < 200; ++i)); do
    kill -0 "$proxy_pid" 2>/dev/null || break
    sleep 0.05
  done
  kill -0 "$proxy_pid" 2>/dev/null && fail "eq-serve still runs 10 s after SIG$1"
  set +e
  wait "$proxy_pid"
  proxy_status=$?
  set -e
}
