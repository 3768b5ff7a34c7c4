#!/bin/bash
# eq-serve between an unchanged client and an unchanged server, for openvla and openvla-oft:
# stand-ins written from the servers' deploy.py (tests/cli/serve/) hold a policy that is not
# equivariant; through the proxy a quarter-turned scene turns the executed action exactly (C4,
# an oracle written in the client, not eq-tools' mapping), plain and double-encoded; the step
# log passes eq-check runs, and the same log with one executed action changed fails naming
# that line; a client's connection is kept alive past cpp-httplib's default of 5 requests, and
# answers are not compressed (as uvicorn's are not) whatever the client accepts. SIGTERM
# (openvla) and SIGINT (openvla-oft) stop it cleanly with every step logged.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

for protocol in openvla openvla-oft; do
  case $protocol in
    openvla) key=/action signal=TERM extra=() ;;
    openvla-oft) key=/actions/* signal=INT extra=(--turn wrist_image) ;;
  esac
  schema="{\"fields\": [{\"path\": \"$key\", \"type\": \"pixel_vector\", \"slice\": [0, 2]},
                        {\"path\": \"$key\", \"type\": \"planar_angle\", \"slice\": [5, 6]}]}"
  log=$tmp/log-$protocol
  start_standin "$protocol"
  start_proxy -p "$protocol" -u "$server" -g C4 -s "$schema" --log "$log" "${extra[@]}"
  "$python" "$here/client_http.py" equivariance "$protocol" "$proxy" "$server" \
    || fail "$protocol: not equivariant through the proxy"
  stop_proxy "$signal"
  [ "$proxy_status" -eq 0 ] || fail "$protocol: eq-serve exited $proxy_status after SIG$signal"
  grep -q "stopped; 8 steps logged" "$proxy_err" || fail "$protocol: no 'stopped; 8 steps logged' line"
  [ "$(wc -l <"$log/steps.jsonl")" -eq 8 ] || fail "$protocol: $(wc -l <"$log/steps.jsonl") log lines, not 8"
  [ "$(find "$log/obs" -name '*.png' | wc -l)" -eq 8 ] || fail "$protocol: not 8 logged images"

  eq-check runs -g C4 -s "$log/schema.json" "$log/steps.jsonl" >"$tmp/audit" 2>&1 \
    || fail "$protocol: the audit of the proxy's log failed: $(cat "$tmp/audit")"
  "$python" - "$log/steps.jsonl" "$tmp/bad.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
step = json.loads(lines[2])
executed = step["executed_action"]
chunk = executed.get("action") or executed["actions"][0]
chunk[0] += 0.25
lines[2] = json.dumps(step)
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
  set +e
  eq-check runs -g C4 -s "$log/schema.json" --root "$log" "$tmp/bad.jsonl" >"$tmp/audit" 2>&1
  status=$?
  set -e
  [ "$status" -eq 1 ] || fail "$protocol: the tampered log's audit exited $status, not 1"
  grep -q "^line 3 " "$tmp/audit" || fail "$protocol: the audit does not name line 3: $(cat "$tmp/audit")"
  grep -q "1 of 8 records wrong (line 3)" "$tmp/audit" || fail "$protocol: verdict: $(cat "$tmp/audit")"
  if [ "$protocol" = openvla ]; then
    start_proxy -p openvla -u "$server" -g C4 -f '/action=pixel_vector,slice=[0,2]'
    "$python" "$here/client_http.py" keepalive "$proxy" \
      || fail "openvla: a kept-alive connection, or an uncompressed answer"
    stop_proxy TERM
  fi
  kill "${pids[0]}"; wait "${pids[0]}" 2>/dev/null || true
  pids=()
done
echo "ok: eq-serve openvla and openvla-oft: C4-equivariant, logged, audited"
