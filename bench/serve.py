#!/usr/bin/python3
"""The proxy overhead of eq-serve (bench/serve.sh): N requests of one observation, sent the way
the real clients send them (tests/cli/serve/client_http.py: OpenVLA-OFT's get_action_from_server,
requests.post with json-numpy and a new connection each time; client_openpi.py: openpi's
WebsocketClientPolicy.infer on one connection), to URL_A (the stand-in server, answering a fixed
action at once: the instruction or prompt "null") and URL_B (eq-serve in front of it),
alternating A and B so that both see the same machine load.

Cases (the requests' sizes are printed):
  openvla        OpenVLA: one 224 x 224 x 3 image
  oft-libero     OpenVLA-OFT on LIBERO: full_image and wrist_image, 224 x 224 x 3, and the state
  oft-aloha      OpenVLA-OFT on ALOHA: three 224 x 224 x 3 cameras, a 14-D state (25 x 14 answer)
  openpi-libero  openpi on LIBERO: two 224 x 224 x 3 images, the state, the prompt
  openpi-aloha   openpi on ALOHA: four 3 x 224 x 224 cameras (channels first), the state

Usage: serve.py CASE URL_A URL_B N
Prints one line per URL (median and p99 of the round trip, ms), then the overhead (B - A).
serve.sh adds the proxy's own time per step from its log (proxy_ms), which the machine's noise
does not drown as it does the difference of two round trips.
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "tests", "cli", "serve"))

case, url_a, url_b, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
warmup = 30


def report(ta, tb, size):
    ta, tb = np.array(ta), np.array(tb)
    print(f"{'server':8s} median {np.median(ta):7.3f} ms  p99 {np.percentile(ta, 99):7.3f} ms")
    print(f"{'proxy':8s} median {np.median(tb):7.3f} ms  p99 {np.percentile(tb, 99):7.3f} ms")
    print(f"overhead median {np.median(tb) - np.median(ta):7.3f} ms  "
          f"p99 {np.percentile(tb, 99) - np.percentile(ta, 99):7.3f} ms  ({size / 1e3:.0f} kB request)")


def http_bench():
    import client_http  # patches json with json-numpy, as the clients do
    import jsonnp

    if case == "openvla":
        obs = {"image": client_http.policy.scene(), "instruction": "null"}
    elif case == "oft-libero":
        obs = dict(client_http.libero_observation(0), instruction="null")
    else:
        obs = dict(client_http.aloha_observation(0), instruction="null")
    size = len(jsonnp.dumps(obs))

    def one(url):
        t = time.perf_counter()
        answer = client_http.get_action_from_server(obs, url + "/act")
        dt = time.perf_counter() - t
        assert not isinstance(answer, (str, dict)), answer
        return dt * 1000

    for _ in range(warmup):
        one(url_a), one(url_b)
    ta, tb = [], []
    for _ in range(n):
        ta.append(one(url_a))
        tb.append(one(url_b))
    report(ta, tb, size)


def openpi_bench():
    import client_openpi
    import msgpacknp

    if case == "openpi-libero":
        obs = client_openpi.libero_observation(0, "null")
    else:
        obs = client_openpi.aloha_observation(0, "null")
    a = client_openpi.WebsocketClientPolicy(url_a)
    b = client_openpi.WebsocketClientPolicy(url_b)

    def one(client):
        t = time.perf_counter()
        answer = client.infer(obs)
        dt = time.perf_counter() - t
        assert answer["actions"].shape[0] == 10, answer["actions"].shape
        return dt * 1000

    for _ in range(warmup):
        one(a), one(b)
    ta, tb = [], []
    for _ in range(n):
        ta.append(one(a))
        tb.append(one(b))
    report(ta, tb, len(msgpacknp.packb(obs)))
    a.close()
    b.close()


if case.startswith("openpi"):
    openpi_bench()
else:
    http_bench()
