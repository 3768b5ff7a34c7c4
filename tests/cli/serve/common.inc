# Shared by tests/cli/eq-serve_*.sh (sourced, not a test of its own): the skip rule, the
# stand-in servers and eq-serve started in the background, and their clean-up. The stand-ins
# and clients are written from the real servers' and clients' code (each file names its
# sources); the tests' oracles are oracle.py's.
#
#   need_serve                  exit 77 unless eq-serve was built and Debian's python3-fastapi,
#                               python3-uvicorn, python3-requests, python3-numpy,
#                               python3-websockets and python3-msgpack are there
#   start_standin SCRIPT ARGS   a stand-in (standin_http.py, standin_openpi.py,
#                               standin_vllm_omni.py) with ARGS, its port file last; sets
#                               $server_port and $standin_pid
#   start_proxy ARGS...         eq-serve --port 0 ARGS... in the background, stderr to a file
#                               of its own, $proxy_err; waits for its listening line; sets
#                               $proxy (its URL) and $proxy_pid
#   stop_proxy SIGNAL           sends SIGNAL and waits (at most 10 s); sets $proxy_status
#   free_port                   prints a port nothing listens on
#   py                          /usr/bin/python3 with tests/cli/serve on its module path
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
  for f in "$tmp"/standin.*.err; do [ -s "$f" ] && tail -n 5 "$f" | sed 's/^/  stand-in: /' >&2; done
  exit 1
}
proxies=0
standins=0

py() {
  PYTHONPATH=$here "$python" "$@"
}

need_serve() {
  if ! command -v eq-serve >/dev/null; then
    echo "eq-serve was not built (libcpp-httplib-dev, libssl-dev, libasio-dev or libmsgpack-cxx-dev missing): skipped" >&2
    exit 77
  fi
  # find_spec, not import: importing FastAPI takes a second.
  if ! "$python" -c 'import importlib.util as u, sys; sys.exit(any(u.find_spec(m) is None for m in
      ("fastapi", "uvicorn", "requests", "numpy", "websockets", "msgpack")))' 2>/dev/null; then
    echo "python3-fastapi, python3-uvicorn, python3-requests, python3-numpy, python3-websockets or python3-msgpack missing: skipped" >&2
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

free_port() {
  "$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# start_standin SCRIPT ARGS...: the port file is added as the script's first argument after a
# protocol name for standin_http.py, first otherwise.
start_standin() {
  local script=$1
  shift
  standins=$((standins + 1))
  local port_file=$tmp/standin.$standins.port
  if [ "$script" = standin_http.py ]; then
    local protocol=$1
    shift
    "$python" "$here/$script" "$protocol" "$port_file" "$@" 2>"$tmp/standin.$standins.err" &
  else
    "$python" "$here/$script" "$port_file" "$@" 2>"$tmp/standin.$standins.err" &
  fi
  standin_pid=$!
  pids+=($standin_pid)
  wait_for "$port_file" . 20 || fail "$script did not start: $(cat "$tmp/standin.$standins.err")"
  server_port=$(cat "$port_file")
}

start_proxy() {
  proxies=$((proxies + 1))
  proxy_err=$tmp/proxy.$proxies.err
  eq-serve --port 0 "$@" 2>"$proxy_err" &
  proxy_pid=$!
  pids+=($proxy_pid)
  wait_for "$proxy_err" "listening on" 20 || fail "eq-serve did not start: $(cat "$proxy_err")"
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
