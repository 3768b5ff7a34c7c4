#!/bin/bash
# eq-serve's failure cases (man eq-serve(1), ERRORS; issue 26, item 7), each request sent to the
# OpenVLA-OFT stand-in directly and through the proxy: where the real server answers (FastAPI
# before the handler: 400 "There was an error parsing the body" for an array json-numpy cannot
# decode, 422 for a body that is not a JSON object; the handler's 200 "error"; its own 500; 405
# for GET) the proxy answers the same status, and the same body where FastAPI's wording does not
# depend on its version; base64 with line breaks, which json-numpy decodes, is served. Where
# there is no server answer (down, too slow, garbage, a body over the limit) the proxy answers
# as a gateway: 502, 504, 413. Each failure is one stderr line and the proxy stays up;
# 4 concurrent slow requests overlap. openpi's forms: a server error (its traceback and close
# 1011) passed on, the proxy's own errors as a text message and 1011, bytes that are not msgpack
# left to the server. Bad command lines exit 2 with one line and nothing on stdout.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

start_standin standin_http.py openvla-oft --platform libero
server=http://127.0.0.1:$server_port
start_proxy -p openvla-oft -u "$server" --upstream-timeout 1.5 --max-request-bytes 1500000 \
  --threads 4 --preset libero
http_err=$proxy_err
http_pid=$proxy_pid
live=$proxy
start_proxy -p openvla-oft -u "http://127.0.0.1:$(free_port)" --preset libero
py - "$live" "$server" "$proxy" <<'PY' || fail "an HTTP failure case"
import base64, concurrent.futures, copy, json, sys, time
import numpy as np, requests
import client_http, jsonnp, policy
proxy, server, dead = sys.argv[1:4]
good = jsonnp._loads(jsonnp.dumps(client_http.libero_observation(0)))  # plain JSON: json.loads is patched

def with_image(**change):
    body = copy.deepcopy(good)
    for key, value in change.items():
        if value is None:
            del body["full_image"][key]
        else:
            body["full_image"][key] = value
    return json.dumps(body)

def post(url, body, content_type="application/json", limit=5.0):
    start = time.monotonic()
    r = requests.post(url + "/act", data=body, headers={"Content-Type": content_type}, timeout=20)
    took = time.monotonic() - start
    assert took < limit, f"answered after {took:.1f} s"
    return r.status_code, r.text

wrapped = base64.encodebytes(base64.b64decode(good["full_image"]["__numpy__"])).decode()
bad_wrist = copy.deepcopy(good)
bad_wrist["wrist_image"]["__numpy__"] = "AAA"
floats = jsonnp._loads(jsonnp.dumps({**client_http.libero_observation(0),
                                  "full_image": policy.scene().astype(np.float32)}))
same = [  # (name, body, content type, how to compare): the server's answer is the reference
    ("bad padding", with_image(__numpy__="AAAAA"), "application/json", "body"),
    ("data short of the shape", with_image(__numpy__=base64.b64encode(b"\0" * 30).decode()), "application/json", "body"),
    ("no dtype", with_image(dtype=None), "application/json", "body"),
    ("not a dtype", with_image(dtype="<q9"), "application/json", "body"),
    ("shape of strings", with_image(shape=["a"]), "application/json", "body"),
    ("a bad wrist image", json.dumps(bad_wrist), "application/json", "body"),
    ("not JSON", "{not json", "application/json", "detail"),
    ("not an object", "[1, 2]", "application/json", "detail"),
    ("no body", "", "application/json", "detail"),
    ("not a JSON type", json.dumps(good), "text/plain", "detail"),
    ("no image", json.dumps({"instruction": "pick"}), "application/json", "body"),
    ("image not uint8", json.dumps(floats), "application/json", "body"),
    ("encoded with more", json.dumps({"encoded": "{}", "x": 1}), "application/json", "body"),
    ("encoded bad array", json.dumps({"encoded": with_image(__numpy__="AAAAA")}), "application/json", "body"),
    ("handler fails", json.dumps({**good, "instruction": "fail"}), "application/json", "body"),
    ("server answers 500", json.dumps({**good, "instruction": "status500"}), "application/json", "body"),
    ("base64 with line breaks", with_image(__numpy__=wrapped), "application/json", "action"),
]
for name, body, content_type, how in same:
    want, got = post(server, body, content_type), post(proxy, body, content_type)
    ok = want[0] == got[0]
    if how == "body":
        ok = ok and want[1] == got[1]
    elif how == "detail":
        ok = ok and want[0] == 422 and all(d["loc"][0] == "body" for d in json.loads(got[1])["detail"])
    else:
        ok = ok and want[0] == 200 and len(json.loads(got[1])) == 8
    if not ok:
        sys.exit(f"{name}: the server answers {want[0]} {want[1][:120]!r}, the proxy {got[0]} {got[1][:160]!r}")
r_server, r_proxy = requests.get(server + "/act"), requests.get(proxy + "/act")
assert (r_server.status_code, r_server.text) == (r_proxy.status_code, r_proxy.text) == (405, '{"detail":"Method Not Allowed"}'), r_proxy.text
gateway = [
    ("server down", dead, json.dumps(good), 502, "eq-serve: cannot connect to the server"),
    ("server too slow", proxy, json.dumps({**good, "instruction": "sleep:3"}), 504, "did not answer within 1.5 s"),
    ("server garbage", proxy, json.dumps({**good, "instruction": "garbage"}), 502, "not valid JSON"),
    ("over the limit", proxy, json.dumps(good) + " " * 1500000, 413, "--max-request-bytes"),
]
for name, url, body, status, text in gateway:
    got = post(url, body, limit=3.0)
    if got[0] != status or text not in json.loads(got[1])["detail"]:
        sys.exit(f"{name}: {got[0]} {got[1][:200]!r}, expected {status} with {text!r}")
assert requests.get(proxy + "/healthz", timeout=5).status_code == 200
slow = json.dumps({**good, "instruction": "sleep:1"})
start = time.monotonic()
with concurrent.futures.ThreadPoolExecutor(4) as pool:
    answers = list(pool.map(lambda _: post(proxy, slow, limit=10), range(4)))
took = time.monotonic() - start
assert all(a[0] == 200 for a in answers) and took < 3.0, (took, answers[0][:1])
print(f"{len(same)} cases answered as the server answers, {len(gateway)} as a gateway; 4 concurrent in {took:.1f} s")
PY
proxy_pid=$http_pid
stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
for text in 'full_image: invalid base64' 'bytes of data for a shape and dtype of' 'is not a numpy dtype' \
  'is not valid JSON' 'must be a JSON object' 'has no body' "is not JSON (FastAPI" "has no 'full_image'" \
  'must be uint8' 'answered HTTP 500: passed on' 'answered "error" (its handler failed)' \
  'did not answer within 1.5' 'larger than the limit of 1500000'; do
  grep -qF -- "$text" "$http_err" || fail "no stderr line with '$text'"
done

start_standin standin_openpi.py
start_proxy -p openpi -u "ws://127.0.0.1:$server_port" --upstream-timeout 0.5 --preset libero
py - "$proxy" <<'PY' || fail "an openpi failure case"
import asyncio, sys, time
import numpy as np, websockets
import client_openpi, msgpacknp
async def failing(url, message):
    start = time.monotonic()
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        msgpacknp.unpackb(await ws.recv())
        await ws.send(message)
        text = None
        try:
            while True:
                answer = await ws.recv()
                text = answer if isinstance(answer, str) else text
        except websockets.ConnectionClosed as e:
            return text, e.rcvd.code if e.rcvd else None, e.rcvd.reason if e.rcvd else "", time.monotonic() - start
obs = client_openpi.libero_observation
floats = dict(obs(0), **{"observation/image": np.zeros((8, 8, 3), np.float32)})
cases = [  # name, message, text in the text frame, close code, close reason
    ("server fails", msgpacknp.packb(obs(0, "fail")), "RuntimeError: the stand-in was told to fail", 1011, "Traceback included"),
    ("not msgpack", b"\xc1\xc1", "msgpack", 1011, "Traceback included"),
    ("text request", "hello", "TypeError", 1011, "Traceback included"),
    ("server slow", msgpacknp.packb(obs(0, "sleep:3")), "eq-serve: the server ws://", 1011, "Traceback included"),
    ("image not uint8", msgpacknp.packb(floats), "must be uint8", 1011, "Traceback included"),
    ("no image at --image", msgpacknp.packb({"images": {"cam_high": np.zeros((3, 8, 8), np.uint8)}}),
     "its images are /images/cam_high", 1011, "Traceback included"),
]
for name, message, text, code, reason in cases:
    got_text, got_code, got_reason, took = asyncio.run(failing(sys.argv[1], message))
    if got_code != code or reason not in got_reason or text not in (got_text or "") or took > 2.5:
        sys.exit(f"{name}: text {got_text!r}, close {got_code} {got_reason!r} after {took:.1f} s")
print(f"{len(cases)} openpi cases answered as openpi does")
PY
stop_proxy INT
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGINT"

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
usage "--upstream must be http://HOST:PORT or https://HOST:PORT" -p openvla -u ftp://x:1 "${f[@]}"
usage "--upstream must be http://HOST:PORT or https://HOST:PORT" -p openvla -u http://127.0.0.1:1/act "${f[@]}"
usage "--upstream must be ws://HOST:PORT[/PATH] or wss://" -p openpi -u http://127.0.0.1:1 "${f[@]}"
usage "--port must be 0 to 65535" -p openvla -u http://127.0.0.1:1 --port 70000 "${f[@]}"
usage "--upstream-timeout must be more than 0" -p openvla -u http://127.0.0.1:1 --upstream-timeout 0 "${f[@]}"
usage "--upstream-wait must be 0 to 86400" -p openpi -u ws://127.0.0.1:1 --upstream-wait -1 "${f[@]}"
usage "--layout must be auto, hwc or chw" -p openvla -u http://127.0.0.1:1 --layout whc "${f[@]}"
usage "--turn '/image' is the camera image itself" -p openvla -u http://127.0.0.1:1 --turn /image "${f[@]}"
usage "has an empty key" -p openvla -u http://127.0.0.1:1 --image /images//cam "${f[@]}"
usage "no fields to map" -p openvla -u http://127.0.0.1:1
mkdir -p "$tmp/used" && : >"$tmp/used/steps.jsonl"
usage "already holds a steps.jsonl" -p openvla -u http://127.0.0.1:1 --log "$tmp/used" "${f[@]}"
busy_port=$(free_port)
"$python" -c 'import socket, sys, time; s = socket.socket(); s.bind(("127.0.0.1", int(sys.argv[1]))); s.listen(); time.sleep(5)' "$busy_port" &
pids+=($!)
sleep 0.3
usage "cannot listen on 127.0.0.1:$busy_port" -p openvla -u http://127.0.0.1:1 --port "$busy_port" "${f[@]}"
echo "ok: eq-serve failure cases"
