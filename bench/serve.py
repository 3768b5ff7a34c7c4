#!/usr/bin/python3
"""The proxy overhead of eq-serve (bench/serve.sh): N requests of one 224x224 RGB observation,
json-numpy encoded as the OpenVLA clients send it, to URL_A (the server) and URL_B (eq-serve in
front of it), alternating A and B so that both see the same machine load; then the same with C
concurrent clients for the throughput.

Usage: serve.py PROTOCOL URL_A URL_B N CONCURRENCY
Prints one line per URL: median and p99 of the round trip (ms), then the overhead (B - A) and
the requests per second with CONCURRENCY clients. (serve.sh adds the proxy's own time per step
from its log, proxy_ms, which the machine's noise does not drown as it does the difference of
two round trips.)
"""
import concurrent.futures
import os
import sys
import time

import numpy as np
import requests

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "tests", "cli", "serve"))
import jsonnp  # noqa: E402
import policy  # noqa: E402

protocol, url_a, url_b, n, conc = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
image = policy.scene(224)
if protocol == "openvla":
    obs = {"image": image, "instruction": "null"}
else:
    obs = {"full_image": image, "wrist_image": image, "state": np.zeros(8), "instruction": "null"}
body = jsonnp.dumps(obs)
headers = {"Content-Type": "application/json"}


def one(session, url):
    t = time.perf_counter()
    r = session.post(url + "/act", data=body, headers=headers, timeout=30)
    dt = time.perf_counter() - t
    assert r.status_code == 200 and "__numpy__" in r.text, r.text[:200]
    return dt * 1000


sa, sb = requests.Session(), requests.Session()
for _ in range(50):
    one(sa, url_a), one(sb, url_b)
ta, tb = [], []
for _ in range(n):
    ta.append(one(sa, url_a))
    tb.append(one(sb, url_b))
ta, tb = np.array(ta), np.array(tb)
print(f"{'server':8s} median {np.median(ta):7.3f} ms  p99 {np.percentile(ta, 99):7.3f} ms")
print(f"{'proxy':8s} median {np.median(tb):7.3f} ms  p99 {np.percentile(tb, 99):7.3f} ms")
print(f"overhead median {np.median(tb) - np.median(ta):7.3f} ms  p99 {np.percentile(tb, 99) - np.percentile(ta, 99):7.3f} ms"
      f"  ({len(body) / 1e3:.0f} kB request)")


def rate(url, clients):
    sessions = [requests.Session() for _ in range(clients)]
    per = max(n // 4, 50)
    t = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(clients) as pool:
        list(pool.map(lambda s: [one(s, url) for _ in range(per)], sessions))
    return clients * per / (time.perf_counter() - t)


for clients in sorted({1, conc}):
    print(f"{clients} client(s): server {rate(url_a, clients):6.0f} req/s, proxy {rate(url_b, clients):6.0f} req/s")

