#!/bin/bash
# eq-serve -p openvla-oft with eq-uncanon's openvla-libero preset (OpenVLA-OFT on LIBERO: 8 x 7
# normalised chunks, bounds from a dataset_statistics.json): the scene and its three quarter
# turns go through the proxy to the stand-in server, and every chunk the client gets must equal
# what eq-uncanon maps from the canonical chunk the server answered, with the transform record
# the proxy logged for that step (float32 as sent: within 1e-6). The bounds are not symmetric,
# so the normalisation is not the identity; the turned scenes canonicalize to different
# elements, so the mapping is not the identity either (checked).
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

cat >"$tmp/stats.json" <<'JSON'
{"libero_spatial_no_noops": {"action": {"q01": [-0.9, -0.7, -0.5, -0.4, -0.3, -0.6, 0],
  "q99": [0.8, 0.9, 0.6, 0.5, 0.7, 0.4, 1], "mask": [true, true, true, true, true, true, false]}}}
JSON
start_standin openvla-oft
start_proxy -p openvla-oft -u "$server" -g C4 --preset openvla-libero --bounds "$tmp/stats.json" \
  --log "$tmp/log"
"$python" - "$proxy" >"$tmp/answers.jsonl" <<'PY' || fail "the client failed"
import json, os, sys
import numpy as np
import requests
sys.path.insert(0, os.path.join(os.environ["EQ_SOURCE_DIR"], "tests", "cli", "serve"))
import jsonnp
import policy
image, wrist = policy.scene(), policy.scene(96, 3)
for k in range(4):
    obs = {"full_image": np.ascontiguousarray(np.rot90(image, k)), "wrist_image": wrist,
           "state": np.zeros(8), "instruction": "pick"}
    r = requests.post(sys.argv[1] + "/act", data=jsonnp.dumps(obs).encode(),
                      headers={"Content-Type": "application/json"}, timeout=20)
    chunk = jsonnp.loads(r.text)
    assert isinstance(chunk, list) and len(chunk) == 8, r.text[:200]
    print(json.dumps({"actions": [np.asarray(a, dtype=np.float64).tolist() for a in chunk]}))
PY
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
[ "$(wc -l <"$tmp/log/steps.jsonl")" -eq 4 ] || fail "not 4 log lines"

for step in 1 2 3 4; do
  line=$(sed -n "${step}p" "$tmp/log/steps.jsonl")
  "$python" -c 'import json, sys; s = json.loads(sys.argv[1]); print(json.dumps(s["transform"]))' \
    "$line" >"$tmp/record.json"
  "$python" -c 'import json, sys; print(json.dumps(json.loads(sys.argv[1])["canonical_action"]))' \
    "$line" >"$tmp/canonical.jsonl"
  eq-uncanon --preset openvla-libero --bounds "$tmp/stats.json" -t "$tmp/record.json" \
    <"$tmp/canonical.jsonl" >"$tmp/mapped.jsonl" 2>"$tmp/uncanon.err" \
    || fail "step $step: eq-uncanon failed: $(cat "$tmp/uncanon.err")"
  sed -n "${step}p" "$tmp/answers.jsonl" >"$tmp/got.jsonl"
  "$python" - "$tmp/got.jsonl" "$tmp/mapped.jsonl" "$tmp/canonical.jsonl" "$step" \
    >>"$tmp/moved" <<'PY' || fail "step $step: the client's chunk is not eq-uncanon's mapping"
import json, sys
import numpy as np
got = np.array(json.load(open(sys.argv[1]))["actions"])
want = np.array(json.load(open(sys.argv[2]))["actions"])
canonical = np.array(json.load(open(sys.argv[3]))["actions"])
assert got.shape == want.shape == (8, 7), (got.shape, want.shape)
gap = np.abs(got - want).max()
if gap > 1e-6 * max(1.0, np.abs(want).max()):
    sys.exit(f"step {sys.argv[4]}: off by {gap}\n got {got[0]}\nwant {want[0]}")
print(f"step {sys.argv[4]}: {np.abs(got - canonical).max():.3f}")
PY
done
# At least one step was mapped away from the server's chunk (not the identity element).
awk '{ if ($3 + 0 > 0.01) moved = 1 } END { exit !moved }' "$tmp/moved" \
  || fail "no step moved the action: $(cat "$tmp/moved")"
echo "ok: eq-serve openvla-oft with the openvla-libero preset: every chunk is eq-uncanon's mapping"
