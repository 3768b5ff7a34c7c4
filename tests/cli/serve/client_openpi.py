#!/usr/bin/python3
"""A client of openpi's websocket protocol (as openpi_client's WebsocketClientPolicy does it: connect
with no compression and no size limit, read the metadata, then send msgpack-numpy observation
maps and read the answers; a text message is the server's error), with the websockets 10 API.

Usage:
  client_openpi.py equivariance PROXY_URL SERVER_URL
      The scene and its quarter turns through the proxy (both cameras turned); the executed
      chunk must turn as a pixel vector (components 0, 1) and planar angle (5) exactly, the rest
      unchanged (the oracle is written here); the bare server must not be equivariant.
  client_openpi.py errors PROXY_URL DEAD_PROXY_URL
      The failure cases: each ends with a text message and the close code 1011 (1009 for a
      message over the proxy's limit), within 2.5 s; GET /healthz answers 200 after them.
"""
import asyncio
import math
import os
import sys
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import numpy as np  # noqa: E402
import websockets  # noqa: E402

import msgpacknp  # noqa: E402
import policy  # noqa: E402


def observation(image, wrist, prompt):
    return {"observation/image": image, "observation/wrist_image": wrist,
            "observation/state": np.arange(8, dtype=np.float32), "prompt": prompt}


async def session(url, observations):
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        metadata = msgpacknp.unpackb(await ws.recv())
        assert metadata["action_horizon"] == 50, metadata
        answers = []
        for obs in observations:
            await ws.send(msgpacknp.packb(obs))
            answer = await ws.recv()
            if isinstance(answer, str):
                raise RuntimeError(f"Error in inference server:\n{answer}")
            answers.append(msgpacknp.unpackb(answer))
        return answers




def equivariance(proxy, server):
    image, wrist = policy.scene(), policy.scene(96, 3)
    obs = [observation(np.ascontiguousarray(np.rot90(image, k)), np.ascontiguousarray(np.rot90(wrist, k)), "pick")
           for k in range(4)]
    got = asyncio.run(session(proxy, obs))
    bare = asyncio.run(session(server, obs))
    for a in got:
        assert a["actions"].dtype == np.float32 and a["actions"].shape == (50, 7), a["actions"]
        assert "infer_ms" in a["server_timing"], a
    base = got[0]["actions"].astype(np.float64)
    for k in (1, 2, 3):
        g, w = got[k]["actions"].astype(np.float64), policy.turned(base, k)
        vec = np.abs(g[:, [0, 1, 2, 3, 4, 6]] - w[:, [0, 1, 2, 3, 4, 6]]).max()
        ang = np.abs((g[:, 5] - w[:, 5] + math.pi) % (2 * math.pi) - math.pi).max()
        if vec != 0.0 or ang > 1e-6:
            print(f"client_openpi.py: turn {k}: vector gap {vec}, angle gap {ang}", file=sys.stderr)
            return 1
    gap = max(np.abs(bare[k]["actions"][:, :2] - policy.turned(bare[0]["actions"], k)[:, :2]).max() for k in (1, 2, 3))
    if gap < 1e-3:
        print("client_openpi.py: the bare policy looks equivariant", file=sys.stderr)
        return 1
    print(f"equivariant through the proxy (exact), bare policy off by {gap:.3f}")
    return 0


async def failing(url, message):
    """Sends `message` after the metadata; returns (text, close code, seconds)."""
    start = time.monotonic()
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        text = None
        try:
            first = await ws.recv()
            if isinstance(first, str):
                text = first
            else:
                await ws.send(message)
                answer = await ws.recv()
                text = answer if isinstance(answer, str) else None
            await ws.recv()
        except websockets.ConnectionClosed:
            pass
        await ws.wait_closed()
        return text, ws.close_code, time.monotonic() - start


def errors(proxy, dead):
    image, wrist = policy.scene(), policy.scene(96, 3)
    good = msgpacknp.packb(observation(image, wrist, "pick"))
    no_image = msgpacknp.packb({"prompt": "pick"})
    floats = msgpacknp.packb(observation(image[:64, :64].astype(np.float32), wrist, "pick"))
    cases = [
        ("server fails", proxy, msgpacknp.packb(observation(image, wrist, "fail")), 1011, "RuntimeError"),
        ("server garbage", proxy, msgpacknp.packb(observation(image, wrist, "garbage")), 1011, "msgpack"),
        ("server slow", proxy, msgpacknp.packb(observation(image, wrist, "sleep:3")), 1011, "did not answer"),
        ("server down", dead, good, 1011, "cannot connect"),
        ("not msgpack", proxy, b"\xc1\xc1", 1011, "msgpack"),
        ("text request", proxy, "hello", 1011, "text message"),
        ("no image", proxy, no_image, 1011, "observation/image"),
        ("image not uint8", proxy, floats, 1011, "uint8"),
        ("oversized", proxy, good + b"\0" * 400000, 1009, None),
    ]
    for name, url, message, code, text in cases:
        got_text, got_code, took = asyncio.run(failing(url, message))
        if got_code != code or took > 2.5 or (text and (got_text is None or text not in got_text)):
            print(f"client_openpi.py: {name}: close {got_code} after {took:.1f} s, text {got_text!r}; "
                  f"expected {code} with {text!r}", file=sys.stderr)
            return 1
    health = proxy.replace("ws://", "http://") + "/healthz"
    if urllib.request.urlopen(health, timeout=5).status != 200:
        print("client_openpi.py: /healthz is not 200", file=sys.stderr)
        return 1
    asyncio.run(session(proxy, [observation(image, wrist, "pick")]))
    print(f"all {len(cases)} cases answered as openpi does")
    return 0


if __name__ == "__main__":
    if sys.argv[1] == "equivariance":
        sys.exit(equivariance(sys.argv[2], sys.argv[3]))
    if sys.argv[1] == "errors":
        sys.exit(errors(sys.argv[2], sys.argv[3]))
    raise SystemExit("client_openpi.py: unknown command " + sys.argv[1])
