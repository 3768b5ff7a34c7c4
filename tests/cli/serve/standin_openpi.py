#!/usr/bin/python3
"""A stand-in for openpi's websocket policy server with only the model replaced, written from (not
copied) Physical-Intelligence/openpi 15a9616: src/openpi/serving/websocket_policy_server.py
(WebsocketPolicyServer: no compression, no size limit, GET /healthz answers 200 "OK\\n"; on
connection one binary message, the metadata packed with msgpack_numpy.Packer; then for each
message: unpackb, policy.infer, "server_timing" {"infer_ms"} and, from the second request on,
"prev_total_ms"; any exception sends traceback.format_exc() as a text message and closes with
1011 INTERNAL_ERROR, reason "Internal server error. Traceback included in previous frame.") and
src/openpi/policies/policy.py (Policy.infer adds "policy_timing" {"infer_ms"} to the output
transforms' result), with the websockets 10.4 API Debian has (the real server needs >= 13: its
asyncio API; the protocol on the wire is the same).

Policies, as openpi's configs shape them (the model is policy.py's, not equivariant):
  libero  request "observation/image", "observation/wrist_image" (H x W x 3 uint8),
          "observation/state", "prompt"; answer {"actions": H x 7} in the environment's units
          (the output transforms un-normalise quantiles: transforms.py Unnormalize), float32;
  aloha   request {"images": {"cam_high": 3 x H x W uint8, "cam_low", "cam_left_wrist",
          "cam_right_wrist"}, "state": 14, "prompt"}; answer {"actions": H x 14}; components 0
          and 1 carry the centroid of cam_high and cam_low together (both top-down views), the
          wrists feed the others.

Usage: standin_openpi.py PORTFILE [--policy libero|aloha] [--horizon H] [--metadata JSON]
         [--api-key KEY] [--port PORT] [--record FILE]
Listens on 127.0.0.1 (PORT, or one the system chooses) and writes the port to PORTFILE.
--api-key makes the handshake check "Authorization: Api-Key KEY" (what WebsocketClientPolicy(
api_key=KEY) sends) and answer HTTP 401 otherwise, as a server behind an authenticating gateway
does (openpi's own server checks nothing). --record appends one JSON line per request: its keys
(nested maps as "a/b"), and for arrays dtype, shape and a SHA-256 of the bytes.

Test hooks (not in openpi), by the prompt: "sleep:S" waits S seconds, "fail" raises, "garbage"
answers bytes that are not msgpack, "null" answers a fixed chunk at once (bench/serve.sh).
"""
import argparse
import asyncio
import hashlib
import http
import json
import os
import sys
import time
import traceback

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import numpy as np  # noqa: E402
import websockets  # noqa: E402

import listen  # noqa: E402
import msgpacknp  # noqa: E402
import policy  # noqa: E402

INTERNAL_ERROR = 1011
LIBERO_Q01 = np.array(policy.LIBERO_STATS["libero_spatial_no_noops"]["action"]["q01"])
LIBERO_Q99 = np.array(policy.LIBERO_STATS["libero_spatial_no_noops"]["action"]["q99"])


class Policy:
    def __init__(self, args):
        self.args = args

    def infer(self, obs):
        prompt = obs.get("prompt", "")
        h = self.args.horizon
        if prompt == "null":
            dim = 14 if self.args.policy == "aloha" else 7
            return {"actions": np.tile(np.float32([0.1, 0.2, 0, 0, 0, 0.3, 1] + [0] * (dim - 7)), (h, 1)),
                    "policy_timing": {"infer_ms": 0.0}}
        if prompt == "fail":
            raise RuntimeError("the stand-in was told to fail")
        start = time.monotonic()
        if self.args.policy == "aloha":
            images = obs["images"]
            high = images["cam_high"]
            assert high.dtype == np.uint8 and high.shape[0] == 3, high.shape
            low = [images["cam_low"]] if "cam_low" in images else []
            wrists = [images[k] for k in ("cam_left_wrist", "cam_right_wrist") if k in images]
            np.asarray(obs["state"], dtype=np.float64)
            normalized = policy.normalized_chunk(high, wrists, h, 14, turn_with=low)
            actions = policy.unnormalize_openpi(normalized, -1.5, 1.2).astype(np.float32)
        else:
            image, wrist = obs["observation/image"], obs["observation/wrist_image"]
            assert isinstance(image, np.ndarray) and image.dtype == np.uint8, type(image)
            normalized = policy.normalized_chunk(image, [wrist], h, 7)
            actions = policy.unnormalize_openpi(normalized, LIBERO_Q01, LIBERO_Q99).astype(np.float32)
        return {"actions": actions,
                "policy_timing": {"infer_ms": (time.monotonic() - start) * 1000}}


def flat(obs, prefix=""):
    for key, value in obs.items():
        name = prefix + (key.decode() if isinstance(key, bytes) else str(key))
        if isinstance(value, dict):
            yield from flat(value, name + "/")
        else:
            yield name, value


def record(path, obs):
    if not path:
        return
    entry = {}
    for key, value in flat(obs):
        if isinstance(value, np.ndarray):
            entry[key] = {"dtype": value.dtype.str, "shape": list(value.shape),
                          "sha256": hashlib.sha256(value.tobytes()).hexdigest()}
        else:
            entry[key] = {"type": type(value).__name__}
    with open(path, "a") as f:
        f.write(json.dumps(entry) + "\n")


def make_handler(args, the_policy, metadata):
    async def handler(websocket, path=None):
        packer = msgpacknp.Packer()
        await websocket.send(packer.pack(metadata))
        prev_total_time = None
        while True:
            try:
                start_time = time.monotonic()
                obs = msgpacknp.unpackb(await websocket.recv())
                record(args.record, obs)
                prompt = obs.get("prompt", "") if isinstance(obs, dict) else ""
                if isinstance(prompt, str) and prompt.startswith("sleep:"):
                    await asyncio.sleep(float(prompt[6:]))
                if prompt == "garbage":
                    await websocket.send(b"\xc1 not msgpack")
                    continue
                infer_time = time.monotonic()
                action = the_policy.infer(obs)
                infer_time = time.monotonic() - infer_time
                action["server_timing"] = {"infer_ms": infer_time * 1000}
                if prev_total_time is not None:
                    action["server_timing"]["prev_total_ms"] = prev_total_time * 1000
                await websocket.send(packer.pack(action))
                prev_total_time = time.monotonic() - start_time
            except websockets.ConnectionClosed:
                break
            except Exception:
                await websocket.send(traceback.format_exc())
                await websocket.close(code=INTERNAL_ERROR,
                                      reason="Internal server error. Traceback included in previous frame.")
                raise
    return handler


def make_health_check(args):
    async def health_check(path, request_headers):
        if path == "/healthz":
            return http.HTTPStatus.OK, [], b"OK\n"
        if args.api_key and request_headers.get("Authorization") != f"Api-Key {args.api_key}":
            return http.HTTPStatus.UNAUTHORIZED, [("Content-Type", "text/plain")], b"Unauthorized\n"
        return None
    return health_check


async def main(args):
    sock = listen.listening_socket(args.port_file, args.port)
    metadata = json.loads(args.metadata)
    async with websockets.serve(make_handler(args, Policy(args), metadata), sock=sock,
                                compression=None, max_size=None,
                                process_request=make_health_check(args)):
        await asyncio.Future()


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("port_file")
    parser.add_argument("--policy", choices=["libero", "aloha"], default="libero")
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--metadata", default="{}")
    parser.add_argument("--api-key")
    parser.add_argument("--port", type=int, default=0)
    parser.add_argument("--record")
    args = parser.parse_args()
    try:
        asyncio.run(main(args))
    except KeyboardInterrupt:
        pass
