#!/usr/bin/python3
"""The proxy overhead of eq-serve (bench/serve.sh): N requests of one 224x224 RGB observation,
encoded as the protocol's clients send it (json-numpy over HTTP for openvla and openvla-oft,
msgpack-numpy over a websocket for openpi), to URL_A (the server) and URL_B (eq-serve in front
of it), alternating A and B so that both see the same machine load; then the requests per second
with 1 and CONCURRENCY clients, each on a connection of its own (a requests.Session for HTTP, a
websocket for openpi), RATE_N requests in all per measure.

Usage: serve.py PROTOCOL URL_A URL_B N CONCURRENCY [RATE_N]
Prints one line per URL: median and p99 of the round trip (ms), then the overhead (B - A), then
one line of requests per second per client count. (serve.sh adds the proxy's own time per step
from its log, proxy_ms, which the machine's noise does not drown as it does the difference of
two round trips.)
"""
import asyncio
import concurrent.futures
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "tests", "cli", "serve"))
import policy  # noqa: E402

protocol, url_a, url_b, n, conc = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
rate_n = int(sys.argv[6]) if len(sys.argv) > 6 else max(n // 2, 100)
image = policy.scene(224)
warmup = 50


def report(ta, tb, size):
    ta, tb = np.array(ta), np.array(tb)
    print(f"{'server':8s} median {np.median(ta):7.3f} ms  p99 {np.percentile(ta, 99):7.3f} ms")
    print(f"{'proxy':8s} median {np.median(tb):7.3f} ms  p99 {np.percentile(tb, 99):7.3f} ms")
    print(f"overhead median {np.median(tb) - np.median(ta):7.3f} ms  "
          f"p99 {np.percentile(tb, 99) - np.percentile(ta, 99):7.3f} ms  ({size / 1e3:.0f} kB request)")


def http_bench():
    import requests

    import jsonnp

    if protocol == "openvla":
        obs = {"image": image, "instruction": "null"}
    else:
        obs = {"full_image": image, "wrist_image": image, "state": np.zeros(8), "instruction": "null"}
    # Bytes, as requests' json= gives them to http.client, which then sends the headers and the
    # body in one write (a str body goes in two, and Nagle's algorithm with the server's delayed
    # ACK can hold the body's last segment for 40 ms).
    body = jsonnp.dumps(obs).encode()
    headers = {"Content-Type": "application/json"}

    def one(session, url):
        t = time.perf_counter()
        r = session.post(url + "/act", data=body, headers=headers, timeout=30)
        dt = time.perf_counter() - t
        assert r.status_code == 200 and b"__numpy__" in r.content, r.text[:200]
        return dt * 1000

    sa, sb = requests.Session(), requests.Session()
    for _ in range(warmup):
        one(sa, url_a), one(sb, url_b)
    ta, tb = [], []
    for _ in range(n):
        ta.append(one(sa, url_a))
        tb.append(one(sb, url_b))
    report(ta, tb, len(body))

    def rate(url, clients):
        sessions = [requests.Session() for _ in range(clients)]
        for s in sessions:
            one(s, url)
        per = max(rate_n // clients, 10)
        t = time.perf_counter()
        with concurrent.futures.ThreadPoolExecutor(clients) as pool:
            list(pool.map(lambda s: [one(s, url) for _ in range(per)], sessions))
        return clients * per / (time.perf_counter() - t)

    for clients in sorted({1, conc}):
        print(f"{clients} client(s): server {rate(url_a, clients):6.0f} req/s, "
              f"proxy {rate(url_b, clients):6.0f} req/s")


def openpi_bench():
    import websockets

    import msgpacknp

    obs = {"observation/image": image, "observation/wrist_image": image,
           "observation/state": np.zeros(8, dtype=np.float32), "prompt": "null"}
    message = msgpacknp.packb(obs)

    async def connect(url):
        ws = await websockets.connect(url, compression=None, max_size=None)
        msgpacknp.unpackb(await ws.recv())  # the metadata
        return ws

    async def one(ws):
        t = time.perf_counter()
        await ws.send(message)
        answer = await ws.recv()
        dt = time.perf_counter() - t
        assert not isinstance(answer, str), answer[:200]
        assert msgpacknp.unpackb(answer)["actions"].shape == (50, 7)
        return dt * 1000

    async def latency():
        wa, wb = await connect(url_a), await connect(url_b)
        for _ in range(warmup):
            await one(wa), await one(wb)
        ta, tb = [], []
        for _ in range(n):
            ta.append(await one(wa))
            tb.append(await one(wb))
        await wa.close(), await wb.close()
        report(ta, tb, len(message))

    async def rate(url, clients):
        sockets = [await connect(url) for _ in range(clients)]
        for ws in sockets:
            await one(ws)
        per = max(rate_n // clients, 10)

        async def loop(ws):
            for _ in range(per):
                await one(ws)

        t = time.perf_counter()
        await asyncio.gather(*(loop(ws) for ws in sockets))
        took = time.perf_counter() - t
        for ws in sockets:
            await ws.close()
        return clients * per / took

    async def main():
        await latency()
        for clients in sorted({1, conc}):
            a = await rate(url_a, clients)
            b = await rate(url_b, clients)
            print(f"{clients} client(s): server {a:6.0f} req/s, proxy {b:6.0f} req/s")

    asyncio.run(main())


if protocol == "openpi":
    openpi_bench()
else:
    http_bench()
