#!/usr/bin/python3
"""Stand-ins for the OpenVLA and OpenVLA-OFT policy servers, written from their deploy.py: a
FastAPI app with POST /act, json-numpy in and out (json module patched, as the servers do), the
JSON string "error" with status 200 when the handler fails, the double-encoded form
{"encoded": "..."} answered as a JSON string. The policy is policy.py's.

Usage: standin_http.py openvla|openvla-oft PORTFILE
Writes the port it listens on (127.0.0.1, chosen by the system) into PORTFILE.

For the failure tests the instruction steers the stand-in: "sleep:S" waits S seconds first,
"garbage" answers a body that is not JSON, "fail" makes the handler raise, "status500" answers
HTTP 500, "null" answers a fixed action at once (for bench/serve.sh: the server's own time out of
the measure).
"""
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import jsonnp  # noqa: E402

jsonnp.patch()

import uvicorn  # noqa: E402
from fastapi import FastAPI  # noqa: E402
from fastapi.responses import JSONResponse, Response  # noqa: E402

import numpy as np  # noqa: E402

import policy  # noqa: E402

protocol, port_file = sys.argv[1], sys.argv[2]
app = FastAPI()


def steer(instruction):
    if instruction.startswith("sleep:"):
        time.sleep(float(instruction[6:]))
    if instruction == "garbage":
        return Response(content=b"<html>not json</html>", media_type="application/json")
    if instruction == "status500":
        return Response(content=b"{}", status_code=500, media_type="application/json")
    if instruction == "fail":
        raise RuntimeError("the stand-in was told to fail")
    return None


@app.post("/act")
def act(payload: dict):
    try:
        double = "encoded" in payload
        if double:
            assert len(payload) == 1
            payload = json.loads(payload["encoded"])
        instruction = payload["instruction"]
        if instruction == "null":
            fixed = np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.3, 1.0], dtype=np.float32)
            return JSONResponse(fixed if protocol == "openvla" else [fixed] * 8)
        special = steer(instruction)
        if special is not None:
            return special
        if protocol == "openvla":
            image = payload["image"]
            assert isinstance(image, np.ndarray) and image.dtype.name == "uint8"
            answer = policy.action(image)
        else:
            answer = [policy.action(payload["full_image"], t, payload["wrist_image"])
                      for t in range(8)]
        return JSONResponse(json.dumps(answer) if double else answer)
    except Exception:  # noqa: BLE001 -- the servers answer "error" for any failure
        return "error"


sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
# Accepted sockets inherit TCP_NODELAY. Without it uvicorn's answer (a header write, then a
# body write) waited about 40 ms for the client's delayed ACK on this socket handed to uvicorn
# (measured: 45 ms a request of bench/serve.sh, 2.5 ms with it).
sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
sock.bind(("127.0.0.1", 0))
with open(port_file + ".tmp", "w") as f:
    f.write(str(sock.getsockname()[1]))
os.rename(port_file + ".tmp", port_file)
server = uvicorn.Server(uvicorn.Config(app, log_level="warning", workers=1))
server.run(sockets=[sock])
