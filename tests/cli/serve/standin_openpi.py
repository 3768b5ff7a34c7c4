#!/usr/bin/python3
"""A stand-in for openpi's websocket policy server (src/openpi/serving/websocket_policy_server.py),
with the websockets 10 API Debian has: no compression, no size limit, GET /healthz answers 200;
on connection it sends a msgpack metadata map; each request is a msgpack-numpy map of LIBERO
observation keys and each answer {"actions": 50 x 7 float32, "server_timing": {"infer_ms": ...}};
an exception sends the traceback as a text message and closes with 1011 (INTERNAL_ERROR).
The policy is policy.py's, one chunk step per row.

Usage: standin_openpi.py PORTFILE   (writes the port it listens on, 127.0.0.1)
The prompt steers the failure tests: "sleep:S" waits S seconds, "fail" raises, "garbage"
answers bytes that are not msgpack; "null" answers a fixed 50 x 7 chunk at once (for
bench/serve.sh: the server's own time out of the measure).
"""
import asyncio
import http
import os
import socket
import sys
import time
import traceback

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import numpy as np  # noqa: E402
import websockets  # noqa: E402

import msgpacknp  # noqa: E402
import policy  # noqa: E402


NULL_CHUNK = np.tile(np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.3, 1.0], dtype=np.float32), (50, 1))


def infer(obs):
    prompt = obs["prompt"]
    if prompt == "null":
        return {"actions": NULL_CHUNK}
    if prompt == "fail":
        raise RuntimeError("the stand-in was told to fail")
    image = obs["observation/image"]
    assert isinstance(image, np.ndarray) and image.dtype == np.uint8, type(image)
    wrist = obs["observation/wrist_image"]
    return {"actions": np.stack([policy.action(image, t, wrist) for t in range(50)])}


async def handler(ws, path=None):
    await ws.send(msgpacknp.packb({"robot": "stand-in", "action_horizon": 50}))
    while True:
        try:
            obs = msgpacknp.unpackb(await ws.recv())
            prompt = obs.get("prompt", "")
            if prompt == "garbage":
                await ws.send(b"\xc1 not msgpack")
                continue
            if prompt.startswith("sleep:"):
                await asyncio.sleep(float(prompt[6:]))
            t = time.monotonic()
            action = infer(obs)
            action["server_timing"] = {"infer_ms": (time.monotonic() - t) * 1000}
            await ws.send(msgpacknp.packb(action))
        except websockets.ConnectionClosed:
            break
        except Exception:  # noqa: BLE001 -- as the server: the traceback, then a close
            await ws.send(traceback.format_exc())
            await ws.close(code=1011, reason="Internal server error. Traceback included in previous frame.")
            break


async def health(path, headers):
    if path == "/healthz":
        return http.HTTPStatus.OK, [], b"OK\n"
    return None


async def main(port_file):
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    async with websockets.serve(handler, sock=sock, compression=None, max_size=None,
                                process_request=health):
        with open(port_file + ".tmp", "w") as f:
            f.write(str(sock.getsockname()[1]))
        os.rename(port_file + ".tmp", port_file)
        await asyncio.Future()


asyncio.run(main(sys.argv[1]))
