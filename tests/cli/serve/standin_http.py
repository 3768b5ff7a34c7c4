#!/usr/bin/python3
"""Stand-ins for the OpenVLA and OpenVLA-OFT policy servers with only the model replaced, written
from (not copied):
  openvla      openvla/openvla c8f03f4, vla-scripts/deploy.py (OpenVLAServer.predict_action) and
               prismatic/extern/hf/modeling_prismatic.py (predict_action: the action
               un-normalised with the q01/q99 of unnorm_key, no epsilon): one 7-D float64 action;
  openvla-oft  moojink/openvla-oft 213c5ff, vla-scripts/deploy.py (OpenVLAServer.
               get_server_action), experiments/robot/openvla_utils.py (get_vla_action,
               check_image_format, normalize_proprio), prismatic/extern/hf/modeling_prismatic.py
               (predict_action, _unnormalize_actions) and prismatic/vla/constants.py (LIBERO 8 x 7
               and Bridge 5 x 7 with BOUNDS_Q99, ALOHA 25 x 14 with BOUNDS): a list of float64
               actions, already un-normalised (the environment's units).
As there: json_numpy.patch() before FastAPI is imported; FastAPI's POST /act on a method whose
one parameter is `payload: Dict[str, Any]`, so that FastAPI itself parses the body (422 for bad
JSON or a body that is not an object, 400 "There was an error parsing the body" for an array
json-numpy cannot decode); a double-encoded {"encoded": "<JSON text>"} request answered as a JSON
string; any exception in the handler answered "error" with status 200; uvicorn, port 8000
(openvla) or 8777 (openvla-oft) unless told.

The model (policy.py) is a non-equivariant function of the image moments that outputs a
normalised chunk, as the action head does; the server un-normalises it as the real one does.
Images: OpenVLA reads "image"; OFT reads "full_image" and, with num_images_in_input > 1, every
member whose key contains "wrist", in the request's order (get_vla_action), each checked as
check_image_format does (H x W x 3 uint8).

Usage: standin_http.py openvla|openvla-oft PORTFILE [--platform libero|aloha|bridge]
         [--stats FILE] [--unnorm-key KEY] [--images N] [--record FILE] [--api-key KEY]
         [--certfile CERT --keyfile KEY]
Listens on 127.0.0.1, a port chosen by the system, written to PORTFILE. --stats is a
dataset_statistics.json (default: policy.LIBERO_STATS, and for ALOHA min/max bounds of its own);
--record appends one JSON line per request: each member's key, and for arrays dtype, shape and a
SHA-256 of the bytes (what the server received, for the pass-through tests). --api-key answers
401 {"detail": "Unauthorized"} to a request without "Authorization: Bearer KEY", as a server
behind an authenticating gateway does (the real servers check nothing); --certfile and
--keyfile serve HTTPS (uvicorn's TLS).

Test hooks (no real server has them), by the instruction: "sleep:S" waits S seconds first,
"garbage" answers a body that is not JSON, "status500" answers HTTP 500, "fail" makes the handler
raise (the servers' "error"), "null" answers a fixed action at once (bench/serve.sh: the server's
own time out of the measure).
"""
import argparse
import hashlib
import json
import os
import sys
import time
from typing import Any, Dict

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import jsonnp  # noqa: E402
import listen  # noqa: E402

jsonnp.patch()

import numpy as np  # noqa: E402
import uvicorn  # noqa: E402
from fastapi import FastAPI  # noqa: E402
from fastapi.responses import JSONResponse, Response  # noqa: E402

import policy  # noqa: E402

PLATFORMS = {  # prismatic/vla/constants.py: chunk, action dim, normalisation type
    "libero": (8, 7, "q99"),
    "bridge": (5, 7, "q99"),
    "aloha": (25, 14, "bounds"),
}
ALOHA_STATS = {"aloha": {"action": {"min": [-1.5] * 14, "max": [1.2] * 14},
                         "proprio": {"min": [-1.5] * 14, "max": [1.2] * 14}}}


def check_image_format(image):
    assert isinstance(image, np.ndarray) and len(image.shape) == 3 and image.shape[-1] == 3 \
        and image.dtype == np.uint8, ("Incorrect image format detected! Make sure that the input "
                                      "image is a numpy array with shape (H, W, 3) and dtype np.uint8!")


def steer(instruction):
    if instruction.startswith("sleep:"):
        time.sleep(float(instruction[6:]))
    if instruction == "garbage":
        return Response(content=b"<html>not json</html>", media_type="application/json")
    if instruction == "status500":
        return Response(content=b"Internal Server Error", status_code=500, media_type="text/plain")
    if instruction == "fail":
        raise RuntimeError("the stand-in was told to fail")
    return None


def record(path, payload):
    if not path:
        return
    entry = {}
    for key, value in payload.items():
        if isinstance(value, np.ndarray):
            entry[key] = {"dtype": value.dtype.str, "shape": list(value.shape),
                          "sha256": hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()}
        else:
            entry[key] = {"type": type(value).__name__}
    with open(path, "a") as f:
        f.write(json.dumps(entry) + "\n")


class OpenVLAServer:
    """openvla/openvla's server: {"image", "instruction", "unnorm_key"} -> one action."""

    def __init__(self, args):
        self.args, self.norm_stats = args, load_stats(args)

    def predict_action(self, payload: Dict[str, Any]) -> str:
        try:
            if double_encode := "encoded" in payload:
                assert len(payload.keys()) == 1, "Only uses encoded payload!"
                payload = json.loads(payload["encoded"])
            record(self.args.record, payload)
            image, instruction = payload["image"], payload["instruction"]
            unnorm_key = payload.get("unnorm_key", None)
            if instruction == "null":
                return JSONResponse(np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.3, 1.0]))
            special = steer(instruction)
            if special is not None:
                return special
            if not (isinstance(image, np.ndarray) and image.dtype == np.uint8 and image.ndim in (2, 3)):
                raise TypeError("Cannot handle this data type")  # PIL's Image.fromarray
            if unnorm_key is None:
                assert len(self.norm_stats) == 1, "several datasets: give an unnorm_key"
                unnorm_key = next(iter(self.norm_stats))
            assert unnorm_key in self.norm_stats, f"unknown unnorm_key {unnorm_key}"
            # The discretised action's bin centres are float64 (np.linspace).
            normalized = policy.normalized_chunk(image, steps=1, dim=7)[0].astype(np.float64)
            action = policy.unnormalize_openvla(normalized, self.norm_stats[unnorm_key]["action"])
            if double_encode:
                return JSONResponse(jsonnp.dumps(action))
            return JSONResponse(action)
        except:  # noqa: E722 -- as deploy.py: any failure answers "error"
            return "error"


class OpenVLAOFTServer:
    """moojink/openvla-oft's server: the observation itself -> a list of actions."""

    def __init__(self, args):
        self.args, self.norm_stats = args, load_stats(args)
        self.chunk, self.dim, self.bounds = PLATFORMS[args.platform]
        self.unnorm_key = args.unnorm_key or next(iter(self.norm_stats))
        assert self.unnorm_key in self.norm_stats, f"Action un-norm key {self.unnorm_key} not found"

    def get_vla_action(self, obs, task_label):
        all_images = [obs["full_image"]]
        if self.args.images > 1:
            all_images.extend([obs[k] for k in obs.keys() if "wrist" in k])
        for image in all_images:
            check_image_format(image)
        stats = self.norm_stats[self.unnorm_key]
        if "state" in obs:
            np.asarray(obs["state"], dtype=np.float64)  # normalize_proprio reads it
        normalized = policy.normalized_chunk(all_images[0], all_images[1:], self.chunk, self.dim)
        actions = policy.unnormalize_oft(normalized, stats["action"], self.bounds)
        return [actions[i] for i in range(len(actions))]

    def get_server_action(self, payload: Dict[str, Any]) -> str:
        try:
            if double_encode := "encoded" in payload:
                assert len(payload.keys()) == 1, "Only uses encoded payload!"
                payload = json.loads(payload["encoded"])
            record(self.args.record, payload)
            observation = payload
            instruction = observation["instruction"]
            if instruction == "null":
                fixed = np.tile(np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.3, 1.0] + [0.0] * (self.dim - 7)),
                                (self.chunk, 1))
                return JSONResponse([fixed[i] for i in range(self.chunk)])
            special = steer(instruction)
            if special is not None:
                return special
            action = self.get_vla_action(observation, instruction)
            if double_encode:
                return JSONResponse(jsonnp.dumps(action))
            return JSONResponse(action)
        except:  # noqa: E722 -- as deploy.py: any failure answers "error"
            return "error"


def load_stats(args):
    if args.stats:
        with open(args.stats) as f:
            return json.load(f)
    return ALOHA_STATS if args.platform == "aloha" else policy.LIBERO_STATS


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("protocol", choices=["openvla", "openvla-oft"])
    parser.add_argument("port_file")
    parser.add_argument("--platform", choices=sorted(PLATFORMS), default="libero")
    parser.add_argument("--stats")
    parser.add_argument("--unnorm-key")
    parser.add_argument("--images", type=int, default=3)  # DeployConfig.num_images_in_input
    parser.add_argument("--record")
    parser.add_argument("--api-key")
    parser.add_argument("--certfile")
    parser.add_argument("--keyfile")
    args = parser.parse_args()
    app = FastAPI()
    if args.api_key:
        @app.middleware("http")
        async def gateway(request, call_next):
            if request.headers.get("authorization") != f"Bearer {args.api_key}":
                return JSONResponse({"detail": "Unauthorized"}, status_code=401)
            return await call_next(request)
    if args.protocol == "openvla":
        app.post("/act")(OpenVLAServer(args).predict_action)
    else:
        app.post("/act")(OpenVLAOFTServer(args).get_server_action)
    sock = listen.listening_socket(args.port_file)
    server = uvicorn.Server(uvicorn.Config(app, log_level="critical", workers=1,
                                           ssl_certfile=args.certfile, ssl_keyfile=args.keyfile))
    server.run(sockets=[sock])


if __name__ == "__main__":
    main()
