#!/bin/bash
# Images where the real clients put them, and everything else untouched (issue 26, items 8 and
# 9). openpi's ALOHA client sends {"images": {"cam_high": 3 x 224 x 224, "cam_low", two wrist
# cameras}, "state", "prompt"}: with --image /images/cam_high --turn /images/cam_low the proxy
# reads the channel-first arrays (detected, and said once on stderr and in every logged step),
# turns both top-down cameras by the one element and no other: a quarter turn of the scene turns
# components 0 and 1 of every action of the 50 x 14 chunk as a pixel vector (the stand-in's
# policy reads them off cam_high and cam_low together) and leaves the rest exactly as they were;
# the server receives the wrist cameras and the float64 state byte for byte as the client sent
# them (its record of SHA-256s), and the same canonical cam_high and cam_low for every turn.
# --layout hwc on those arrays is refused, naming the option. OpenVLA-OFT's ALOHA (25 x 14, three
# cameras) and Bridge (5 x 7) chunks come back as the server sent them: float64 ("<f8") lists
# of their shapes, the wrist images and the state reaching the server untouched.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_standin standin_openpi.py --policy aloha --horizon 50 --record "$tmp/openpi.record"
server=ws://127.0.0.1:$server_port
start_proxy -p openpi -u "$server" -g C4 --image /images/cam_high --turn /images/cam_low \
  -f '/actions/*=pixel_vector,slice=[0,2]' --log "$tmp/log"
py - "$proxy" "$server" "$tmp/openpi.record" <<'PY' || fail "openpi ALOHA"
import hashlib, json, sys
import client_openpi, oracle
proxy, server, record = sys.argv[1:4]
through = client_openpi.WebsocketClientPolicy(proxy)
chunks = []
for k in range(4):
    obs = client_openpi.aloha_observation(k)
    answer = through.infer(obs)
    assert answer["actions"].dtype.str == "<f4" and answer["actions"].shape == (50, 14), answer["actions"].shape
    chunks.append(answer["actions"].astype(float).tolist())
sent = client_openpi.aloha_observation(0)
for k in (1, 2, 3):
    for row, base in zip(chunks[k], chunks[0]):
        want = list(oracle.quarter_turn_pixel(base[0:2], k)) + base[2:]
        assert row == want, f"turn {k}: {row[:4]} != {want[:4]}"
direct = client_openpi.WebsocketClientPolicy(server)
bare = [direct.infer(client_openpi.aloha_observation(k))["actions"].astype(float).tolist() for k in (0, 1)]
assert max(abs(a - b) for r, s in zip(bare[1], bare[0]) for a, b in zip(r[:2], oracle.quarter_turn_pixel(s[0:2], 1))) > 1e-3
through.close()
direct.close()
seen = [json.loads(line) for line in open(record)][:4]
digest = lambda a: hashlib.sha256(a.tobytes()).hexdigest()
for entry in seen:
    for key in ("cam_left_wrist", "cam_right_wrist"):
        assert entry["images/" + key]["sha256"] == digest(sent["images"][key]), key
    assert entry["state"] == {"dtype": "<f8", "shape": [14], "sha256": digest(sent["state"])}, entry["state"]
    for key in ("cam_high", "cam_low"):
        assert entry["images/" + key]["shape"] == [3, 224, 224]
        assert entry["images/" + key]["sha256"] == seen[0]["images/" + key]["sha256"], f"{key} not canonical"
print("ALOHA: cam_high and cam_low turned by one element, the wrists and the state untouched")
PY
stop_proxy TERM
grep -q "/images/cam_high: 3 x 224 x 224 read as C x H x W (channels first), detected" "$proxy_err" ||
  fail "no stderr line for cam_high's layout"
grep -q "/images/cam_low: 3 x 224 x 224 read as C x H x W" "$proxy_err" || fail "no stderr line for cam_low's layout"
[ "$(grep -c '"image":"/images/cam_high","layout":"chw"' "$tmp/log/steps.jsonl")" -eq 4 ] ||
  fail "the log does not say the layout: $(head -c 300 "$tmp/log/steps.jsonl")"
eq-check runs -g C4 -s "$tmp/log/schema.json" "$tmp/log/steps.jsonl" >"$tmp/audit" 2>&1 ||
  fail "the audit of the ALOHA log failed: $(cat "$tmp/audit")"

start_proxy -p openpi -u "$server" --image /images/cam_high --layout hwc -f '/actions/*=invariant'
py - "$proxy" <<'PY' || fail "--layout hwc on channel-first arrays was not refused"
import asyncio, sys
import websockets
import client_openpi, msgpacknp
async def main(url):
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        await ws.recv()
        await ws.send(msgpacknp.packb(client_openpi.aloha_observation(0)))
        text = await ws.recv()
        assert isinstance(text, str) and "is not H x W x C with C 1 to 4 (--layout hwc)" in text, text
asyncio.run(main(sys.argv[1]))
PY

for platform in aloha bridge; do
  start_standin standin_http.py openvla-oft --platform "$platform" --record "$tmp/$platform.record"
  start_proxy -p openvla-oft -u "http://127.0.0.1:$server_port" -g C4 -f '/actions/*=invariant'
  py - "$proxy" "$platform" "$tmp/$platform.record" <<'PY' || fail "OpenVLA-OFT $platform"
import hashlib, json, sys
import requests
import client_http
proxy, platform, record = sys.argv[1:4]
obs = (client_http.aloha_observation if platform == "aloha" else client_http.bridge_observation)(1)
shape = (14,) if platform == "aloha" else (7,)
steps = 25 if platform == "aloha" else 5
raw = requests.post(proxy + "/act", json=obs)
answer = client_http.jsonnp.loads(raw.text)
assert isinstance(answer, list) and len(answer) == steps, answer
assert all(a.dtype.str == "<f8" and a.shape == shape for a in answer), answer[0]
assert raw.text.count('"<f8"') == steps, raw.text[:200]
entry = json.loads(open(record).read().splitlines()[-1])
for key, value in obs.items():
    if key in ("full_image", "instruction"):
        continue
    assert entry[key]["sha256"] == hashlib.sha256(value.tobytes()).hexdigest(), key
print(f"OFT {platform}: {steps} x {shape[0]} float64, the other members untouched")
PY
done
echo "ok: eq-serve: nested channel-first cameras, one element for the top-down ones, everything else untouched"
