#!/usr/bin/python3
"""openpi's client, written from (not copied) Physical-Intelligence/openpi 15a9616,
packages/openpi-client/src/openpi_client/websocket_client_policy.py (WebsocketClientPolicy): the
URI is HOST when it starts with "ws" (ws:// or wss://, a path allowed), else ws://HOST, then
":PORT" when a port is given; with an api_key the handshake carries "Authorization: Api-Key KEY";
it connects with no compression and no size limit, retrying every 5 s while the connection is
refused (a server loading its checkpoint), and reads the first message as the metadata with
msgpack_numpy.unpackb, so a text frame there fails with TypeError ("a bytes-like object is
required, not 'str'"), as the real client does; infer() sends one msgpack-numpy map and reads
one answer, a text answer being the server's error (RuntimeError "Error in inference server").
The real client uses websockets' sync API (>= 13); this one runs the websockets 10.4 asyncio
client Debian has on an event loop of its own, with the same defaults (open timeout 10 s,
keepalive pings every 20 s answered within 20 s, which run while it waits for a message).

Commands (the tests' and bench/serve.sh's):
  client_openpi.py infer URI [--api-key KEY] [--aloha] [--prompt P]
      WebsocketClientPolicy(URI, api_key=KEY), one LIBERO (or ALOHA) observation of policy.py's
      scene; prints the metadata and the answer's keys, dtype and shape as one JSON line.
  client_openpi.py oversize URI BYTES...
      For each size: connect, read the metadata, send one message of about BYTES bytes (an
      array in a map) as the real client's sync send does (oversize_one), and print "BYTES
      CODE" with the close code the server sent, or "BYTES none: REASON" when the connection
      ended without a close frame.
"""
import asyncio
import json
import logging
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import numpy as np  # noqa: E402
import websockets  # noqa: E402

import msgpacknp  # noqa: E402
import policy  # noqa: E402


class WebsocketClientPolicy:
    def __init__(self, host="0.0.0.0", port=None, api_key=None, retry_seconds=5.0):
        if host.startswith("ws"):
            self._uri = host
        else:
            self._uri = f"ws://{host}"
        if port is not None:
            self._uri += f":{port}"
        self._packer = msgpacknp.Packer()
        self._api_key = api_key
        self._retry = retry_seconds
        self._loop = asyncio.new_event_loop()
        asyncio.set_event_loop(self._loop)  # websockets 10.4 binds to the current loop
        self._ws, self._server_metadata = self._wait_for_server()

    def get_server_metadata(self):
        return self._server_metadata

    def _wait_for_server(self):
        logging.info(f"Waiting for server at {self._uri}...")
        while True:
            try:
                headers = {"Authorization": f"Api-Key {self._api_key}"} if self._api_key else None
                conn = self._loop.run_until_complete(websockets.connect(
                    self._uri, compression=None, max_size=None, extra_headers=headers))
                metadata = msgpacknp.unpackb(self._loop.run_until_complete(conn.recv()))
                return conn, metadata
            except ConnectionRefusedError:
                logging.info("Still waiting for server...")
                time.sleep(self._retry)

    def infer(self, obs):
        data = self._packer.pack(obs)
        self._loop.run_until_complete(self._ws.send(data))
        response = self._loop.run_until_complete(self._ws.recv())
        if isinstance(response, str):
            # we're expecting bytes; if the server sends a string, it's an error.
            raise RuntimeError(f"Error in inference server:\n{response}")
        return msgpacknp.unpackb(response)

    def close(self):
        self._loop.run_until_complete(self._ws.close())
        self._loop.close()


def libero_observation(k=0, prompt="pick up the bowl"):
    image, wrist = policy.scene(224, 7), policy.scene(224, 3)
    return {"observation/image": policy.rot90(image, k),
            "observation/wrist_image": wrist,
            "observation/state": np.arange(8, dtype=np.float64) / 10,
            "prompt": prompt}


def aloha_observation(k=0, prompt="fold the towel"):
    high, low = policy.scene(224, 7, True), policy.scene(224, 11, True)
    return {"images": {"cam_high": policy.rot90(high, k, True), "cam_low": policy.rot90(low, k, True),
                       "cam_left_wrist": policy.scene(224, 3, True),
                       "cam_right_wrist": policy.scene(224, 5, True)},
            "state": np.linspace(-0.5, 0.5, 14), "prompt": prompt}


def describe(value):
    if isinstance(value, np.ndarray):
        return {"dtype": value.dtype.str, "shape": list(value.shape)}
    if isinstance(value, dict):
        return {str(k): describe(v) for k, v in value.items()}
    return value


def infer_command(argv):
    uri, api_key, aloha, prompt = argv[0], None, False, "pick up the bowl"
    i = 1
    while i < len(argv):
        if argv[i] == "--api-key":
            api_key, i = argv[i + 1], i + 2
        elif argv[i] == "--aloha":
            aloha, i = True, i + 1
        elif argv[i] == "--prompt":
            prompt, i = argv[i + 1], i + 2
        else:
            raise SystemExit("client_openpi.py: unknown option " + argv[i])
    client = WebsocketClientPolicy(uri, api_key=api_key)
    obs = aloha_observation(0, prompt) if aloha else libero_observation(0, prompt)
    answer = client.infer(obs)
    print(json.dumps({"metadata": describe(client.get_server_metadata()), "answer": describe(answer)}))
    client.close()
    return 0


def oversize_one(uri, size):
    """One message of about `size` bytes the way the real client's send() goes out (websockets'
    sync connection, >= 13): the whole frame in one blocking sendall, the connection's lock held,
    so that a close frame the server sends meanwhile is read only once the send is done. With the
    websockets 10.4 asyncio client Debian has, a reader task would read it at once; so this
    command speaks the protocol itself on a plain socket (handshake, one masked binary frame,
    then frames until the close)."""
    import base64
    import os as _os
    import socket
    import struct
    import urllib.parse
    u = urllib.parse.urlparse(uri)
    sock = socket.create_connection((u.hostname, u.port), timeout=20)
    key = base64.b64encode(_os.urandom(16)).decode()
    sock.sendall((f"GET {u.path or '/'} HTTP/1.1\r\nHost: {u.netloc}\r\nUpgrade: websocket\r\n"
                  f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                  "Sec-WebSocket-Version: 13\r\n\r\n").encode())
    buffer = b""
    while b"\r\n\r\n" not in buffer:
        buffer += sock.recv(4096)
    head, buffer = buffer.split(b"\r\n\r\n", 1)
    assert head.startswith(b"HTTP/1.1 101"), head

    def frame():
        nonlocal buffer
        while True:
            if len(buffer) >= 2:
                n, at = buffer[1] & 0x7F, 2
                if n == 126 and len(buffer) >= 4:
                    n, at = struct.unpack("!H", buffer[2:4])[0], 4
                elif n == 127 and len(buffer) >= 10:
                    n, at = struct.unpack("!Q", buffer[2:10])[0], 10
                if n < 126 or at > 2:
                    if len(buffer) >= at + n:
                        op, payload, buffer = buffer[0] & 0x0F, buffer[at:at + n], buffer[at + n:]
                        return op, payload
            data = sock.recv(1 << 16)
            if not data:
                raise ConnectionResetError("the connection ended")
            buffer += data

    frame()  # the metadata
    payload = msgpacknp.packb({"observation/image": np.zeros(size, dtype=np.uint8), "prompt": "x"})
    mask = _os.urandom(4)
    pad = -len(payload) % 4
    words = np.frombuffer(payload + b"\0" * pad, np.uint32) ^ np.frombuffer(mask, np.uint32)[0]
    masked = words.tobytes()[:len(payload)]
    header = bytes([0x82, 0xFF]) + struct.pack("!Q", len(payload)) + mask
    try:
        sock.sendall(header + masked)
        while True:
            op, body = frame()
            if op == 0x8:
                code = struct.unpack("!H", body[:2])[0] if len(body) >= 2 else 1005
                sock.sendall(bytes([0x88, 0x80 | len(body[:2])]) + b"\0\0\0\0" + body[:2])
                return f"{size} {code}"
            if op == 0x2:
                return f"{size} answered"
    except OSError as e:
        return f"{size} none: no close frame received ({e})"
    finally:
        sock.close()


def oversize_command(argv):
    uri = argv[0]
    for size in argv[1:]:
        print(oversize_one(uri, int(size)), flush=True)
    return 0


if __name__ == "__main__":
    commands = {"infer": infer_command, "oversize": oversize_command}
    if len(sys.argv) < 2 or sys.argv[1] not in commands:
        raise SystemExit("usage: client_openpi.py infer|oversize ...")
    sys.exit(commands[sys.argv[1]](sys.argv[2:]))
