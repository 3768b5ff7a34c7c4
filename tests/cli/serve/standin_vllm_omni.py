#!/usr/bin/python3
"""A stand-in for vLLM-Omni's openpi endpoint with only the model replaced, written from (not
copied) vllm-project/vllm-omni, vllm_omni/entrypoints/openpi/connection.py (commit 02952af,
RobotRealtimeConnection) and serving.py (commit 0b4e3b1, ServingRealtimeRobotOpenPI): a FastAPI
websocket route at /v1/realtime/robot/openpi (on uvicorn: here with TLS when given a
certificate, as wss://); on accept one binary message, the policy-server metadata
(PolicyServerConfig: action_horizon, action_dim); then per binary message:
  a payload over 64 MiB, not msgpack or not a map   msgpack {"type": "error", "message":
                                                     "Invalid request payload"}, and go on;
  {"endpoint": "reset", ...}                         msgpack {"status": "reset successful"};
  an observation (endpoint "infer" by default)       the actions as a bare float32 msgpack-numpy
                                                     array [H, D] (not a map: serving.py's
                                                     _extract_actions), a session_id per
                                                     observation kept per connection;
  an exception while inferring                       {"type": "error", "message": "Internal
                                                     inference error"}, and go on;
and a connection idle for --idle-timeout seconds (30 there) is closed (code 1000).
Arrays arrive as openpi-client's markers (msgpacknp.py). The model is policy.py's on the
"observation/image" of a LIBERO observation, 10 x 7 in the environment's units; the prompt
"fail" makes it raise (a test hook).

Usage: standin_vllm_omni.py PORTFILE [--certfile CERT --keyfile KEY] [--idle-timeout S]
"""
import argparse
import asyncio
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import msgpack  # noqa: E402
import numpy as np  # noqa: E402
import uvicorn  # noqa: E402
from fastapi import FastAPI, WebSocket  # noqa: E402
from starlette.websockets import WebSocketDisconnect  # noqa: E402

import listen  # noqa: E402
import msgpacknp  # noqa: E402
import policy  # noqa: E402

MAX_OPENPI_PAYLOAD_BYTES = 64 * 1024 * 1024
HORIZON, DIM = 10, 7
Q01 = np.array(policy.LIBERO_STATS["libero_spatial_no_noops"]["action"]["q01"])
Q99 = np.array(policy.LIBERO_STATS["libero_spatial_no_noops"]["action"]["q99"])


def pack(obj):
    return msgpack.packb(obj, default=msgpacknp.pack_array)


def infer(obs):
    if obs.get("prompt") == "fail":  # a test hook, not vLLM-Omni's
        raise RuntimeError("the stand-in was told to fail")
    image = obs["observation/image"]
    assert isinstance(image, np.ndarray) and image.dtype == np.uint8
    normalized = policy.normalized_chunk(image, [obs.get("observation/wrist_image", image)], HORIZON, DIM)
    return np.asarray(policy.unnormalize_openpi(normalized, Q01, Q99), dtype=np.float32)


def make_app(idle_timeout):
    app = FastAPI()

    @app.websocket("/v1/realtime/robot/openpi")
    async def robot_openpi(websocket: WebSocket):
        await websocket.accept()
        session = None
        try:
            await websocket.send_bytes(pack({"action_horizon": HORIZON, "action_dim": DIM}))
            while True:
                try:
                    msg = await asyncio.wait_for(websocket.receive(), timeout=idle_timeout)
                except asyncio.TimeoutError:
                    await websocket.close()
                    return
                if msg.get("type") == "websocket.disconnect":
                    break
                if not msg.get("bytes"):
                    continue
                try:
                    data = msg["bytes"]
                    if len(data) > MAX_OPENPI_PAYLOAD_BYTES:
                        raise ValueError("OpenPI request payload too large")
                    obs = msgpacknp.unpackb(data)
                    if not isinstance(obs, dict):
                        raise ValueError("Invalid request payload")
                except Exception:  # noqa: BLE001
                    await websocket.send_bytes(pack({"type": "error", "message": "Invalid request payload"}))
                    continue
                try:
                    endpoint = obs.pop("endpoint", "infer")
                    if endpoint == "reset":
                        session = None
                        await websocket.send_bytes(pack({"status": "reset successful"}))
                    else:
                        session = str(obs.get("session_id") or session or "default")
                        await websocket.send_bytes(pack(infer(obs)))
                except Exception:  # noqa: BLE001
                    await websocket.send_bytes(pack({"type": "error", "message": "Internal inference error"}))
        except WebSocketDisconnect:
            pass

    return app


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("port_file")
    parser.add_argument("--certfile")
    parser.add_argument("--keyfile")
    parser.add_argument("--idle-timeout", type=float, default=30.0)
    args = parser.parse_args()
    sock = listen.listening_socket(args.port_file)
    config = uvicorn.Config(make_app(args.idle_timeout), log_level="critical", ws="websockets",
                            ssl_certfile=args.certfile, ssl_keyfile=args.keyfile)
    uvicorn.Server(config).run(sockets=[sock])


if __name__ == "__main__":
    main()
