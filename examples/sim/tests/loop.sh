#!/bin/bash
# The learned policy in closed loop: the expert's demonstrations train policy.py (1 demo, 40
# steps: the policy need not be good here), which plays one episode raw and one wrapped
# (eq-canon -t FIFO | policy.py act | eq-uncanon -t FIFO, C4 and C8 with --disk-mask); eq-check
# runs passes the wrapped logs and fails one whose executed pick was moved by a pixel; the
# policy served over openpi's protocol behind eq-serve, the environment as its client, executes
# the same actions as the filters (to float32's rounding) and its log passes eq-check runs too;
# policy.py's turning of training images is np.rot90 at quarter turns. About 60 s.
. "$(dirname "$0")/common.inc"
"$python" -c 'import torch, websockets, msgpack' 2>/dev/null \
  || fail "python3-torch, python3-websockets or python3-msgpack is missing (scripts/setup-deps)"
echo '{"fields":[{"path":"/pick","type":"pixel_point"},{"path":"/place","type":"pixel_point"},{"path":"/yaw","type":"invariant"}]}' > "$tmp/schema.json"
echo '{"fields":[{"path":"/actions/*","type":"pixel_point","slice":[0,2]},{"path":"/actions/*","type":"pixel_point","slice":[2,4]}]}' > "$tmp/serve-schema.json"

# policy.py's rotation augmentation turns pictures and points as eq(7) says (the oracle: rot90).
"$python" - "$sim" <<'PY'
import math, sys
sys.path.insert(0, sys.argv[1])
import numpy as np, torch
import policy
x = torch.rand(2, 4, 48, 48)
for k in (1, 2, 3):
    turned = policy.turn_images(x, torch.full((2,), k * math.pi / 2))
    assert torch.allclose(turned, torch.rot90(x, k, (2, 3)), atol=1e-5), k
    # A pixel's value moves where turn_points sends the pixel.
    p = torch.tensor([[40.0, 7.0], [3.0, 30.0]])
    q = policy.turn_points(p, torch.full((2,), k * math.pi / 2), 23.5).round().long()
    for n in range(2):
        assert turned[n, :, q[n, 1], q[n, 0]].allclose(x[n, :, int(p[n, 1]), int(p[n, 0])], atol=1e-5)
PY

"$tabletop" scenes --seed 3 --count 2 > "$tmp/demo-scenes.jsonl"
"$tabletop" expert --scenes "$tmp/demo-scenes.jsonl" -O "$tmp/demos" --demos > /dev/null 2>&1
head -n 2 "$tmp/demos/demos.jsonl" > "$tmp/demos/one.jsonl"
"$python" "$sim/policy.py" train --records "$tmp/demos/one.jsonl" --model "$tmp/model.pt" --steps 40 > "$tmp/train.json"
"$tabletop" scenes --seed 4 --count 1 --set unseen-any > "$tmp/scene.jsonl"

# Raw, then wrapped by C4 and by C8 with the disk mask.
"$tabletop" run --scenes "$tmp/scene.jsonl" -O "$tmp/raw" -- "$python" "$sim/policy.py" act "$tmp/model.pt" > /dev/null 2>&1
for g in "C4" "C8 --disk-mask"; do
  name=${g%% *}
  "$tabletop" run --scenes "$tmp/scene.jsonl" -O "$tmp/$name" --canon "-g $g -m moments" \
    --schema "$tmp/schema.json" --eq-bin "$EQ_BIN" -- "$python" "$sim/policy.py" act "$tmp/model.pt" \
    > "$tmp/out" 2> "$tmp/err" || fail "wrapped $g: $(cat "$tmp/err")"
  grep -q '"faults":0' "$tmp/out" || fail "wrapped $g had a fault: $(cat "$tmp/err")"
  # shellcheck disable=SC2086
  eq-check runs -g $g -m moments -s "$tmp/schema.json" --root "$tmp/$name/log" "$tmp/$name/log/0000.jsonl" \
    > "$tmp/check.txt" || fail "eq-check runs on the wrapped $g log: $(cat "$tmp/check.txt")"
  grep -q '^verdict: pass' "$tmp/check.txt" || fail "no pass verdict: $(cat "$tmp/check.txt")"
done
"$python" - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
steps = [json.loads(l) for l in open(tmp + "/C4/log/0000.jsonl")]
assert steps, "the wrapped episode logged no step"
for s in steps:
    for key in ("observation", "transform", "canonical_action", "executed_action"):
        assert key in s, (key, s)
    assert s["transform"]["group"] == "C4"
raw = [json.loads(l) for l in open(tmp + "/raw/log/0000.jsonl")]
assert raw and "transform" not in raw[0], raw[:1]
# A log whose executed pick was moved by one pixel is refused, naming the line.
s = steps[0]
s["executed_action"]["pick"][0] += 1
with open(tmp + "/bad.jsonl", "w") as f:
    f.write(json.dumps(s) + "\n")
PY
set +e
eq-check runs -g C4 -m moments -s "$tmp/schema.json" --root "$tmp/C4/log" "$tmp/bad.jsonl" > "$tmp/check.txt" 2>&1
status=$?
set -e
[ "$status" = 1 ] || fail "eq-check runs passed a tampered log (exit $status): $(cat "$tmp/check.txt")"
grep -q 'line 1' "$tmp/check.txt" || fail "eq-check runs did not name the tampered line"

# The same episode with the policy served over openpi's protocol behind eq-serve.
if [ -x "$EQ_BIN/eq-serve" ]; then
  "$python" "$sim/policy.py" serve-openpi "$tmp/model.pt" --port-file "$tmp/server.port" 2> "$tmp/server.err" &
  server=$!
  trap 'kill $server 2>/dev/null; rm -rf "$tmp"' EXIT
  for _ in $(seq 300); do [ -s "$tmp/server.port" ] && break; sleep 0.1; done
  [ -s "$tmp/server.port" ] || fail "policy.py serve-openpi did not start: $(cat "$tmp/server.err")"
  eq-serve -p openpi -u "ws://127.0.0.1:$(cat "$tmp/server.port")" --port 0 --log "$tmp/serve-log" \
    -g C4 -m moments -s "$tmp/serve-schema.json" 2> "$tmp/proxy.err" &
  proxy=$!
  trap 'kill $server $proxy 2>/dev/null; rm -rf "$tmp"' EXIT
  for _ in $(seq 100); do grep -q 'listening on' "$tmp/proxy.err" && break; sleep 0.1; done
  url=$(grep -o 'ws://127.0.0.1:[0-9]*' "$tmp/proxy.err" | head -n 1)
  [ -n "$url" ] || fail "eq-serve did not say where it listens: $(cat "$tmp/proxy.err")"
  "$tabletop" run --scenes "$tmp/scene.jsonl" -O "$tmp/served" -- "$python" "$sim/openpi_client.py" "$url" \
    > "$tmp/out" 2> "$tmp/err" || fail "the served run: $(cat "$tmp/err")"
  kill -TERM $proxy; wait $proxy || true
  # eq-serve logs the executed action as the client got it, float32 (openpi's dtype), and says
  # so ("executed_float32"): eq-check runs compares in float32 at its default tolerance.
  grep -q '"executed_float32":\["/actions"\]' "$tmp/serve-log/steps.jsonl" \
    || fail "eq-serve's log does not name the float32 actions"
  eq-check runs -g C4 -m moments -s "$tmp/serve-log/schema.json" \
    "$tmp/serve-log/steps.jsonl" > "$tmp/check.txt" \
    || fail "eq-check runs on eq-serve's log: $(cat "$tmp/check.txt")"
  "$python" - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
filters = [json.loads(l)["executed_action"] for l in open(tmp + "/C4/log/0000.jsonl")]
served = [json.loads(l)["executed_action"] for l in open(tmp + "/served/log/0000.jsonl")]
assert len(filters) == len(served), (len(filters), len(served))
for a, b in zip(filters, served):
    gap = max(abs(x - y) for k in ("pick", "place") for x, y in zip(a[k], b[k]))
    assert gap < 1e-3 and abs(a["yaw"] - b["yaw"]) < 1e-5, (a, b)
e1 = json.loads(open(tmp + "/C4/episodes.jsonl").read())
e2 = json.loads(open(tmp + "/served/episodes.jsonl").read())
assert e1["success"] == e2["success"] and e1["actions"] == e2["actions"], (e1, e2)
print("eq-serve (openpi) executed the filters' actions, %d steps" % len(served))
PY
else
  fail "eq-serve is not built: its row cannot be tested (scripts/setup-deps installs its libraries)"
fi
echo "loop: ok"
