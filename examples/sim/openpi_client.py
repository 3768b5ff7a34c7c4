#!/usr/bin/python3
"""openpi_client.py: the tabletop as an openpi client, behind the stream protocol.

    openpi_client.py URL [--prompt TEXT] [--wait SECONDS]

Reads frames on standard input (eqstream.py: PNG or PAM, RGBA = RGB + height) and, for each,
sends the observation {"observation/image": H x W x 4 uint8, "prompt": TEXT} to the openpi
websocket server at URL (ws://HOST:PORT: the policy's server, or eq-serve -p openpi in front of
it) and prints its answer as one JSON line {"pick": [x, y], "place": [x, y], "yaw": radians},
from the first row of "actions" ([pick x, pick y, place x, place y, yaw], policy.py
serve-openpi's encoding). So `tabletop run -- openpi_client.py URL` plays the environment as
the server's client.

As openpi's WebsocketClientPolicy (packages/openpi-client, websocket_client_policy.py; written
from it, with the websockets 10 asyncio API Debian has): one connection for the whole run, no
compression and no size limit; it retries the connection until the server answers (up to
--wait seconds, default 60: servers take a while to load), then reads the server's first
message as its metadata (msgpack); a text message in answer to an observation is the server's
error (its traceback), which ends the client with status 2 and the text's last line on stderr.
Exits 0 at the end of its input.
"""

import argparse
import asyncio
import os
import sys
import time

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "closedloop"))
import numpy as np  # noqa: E402
import websockets  # noqa: E402

import eqstream  # noqa: E402
import msgpack_numpy  # noqa: E402


class ServerError(Exception):
    pass


async def connect(url, wait):
    deadline = time.monotonic() + wait
    while True:
        try:
            ws = await websockets.connect(url, compression=None, max_size=None)
            metadata = await ws.recv()
            if isinstance(metadata, str):
                raise ServerError("the server's first message is text, not its metadata: %s"
                                  % metadata.strip().splitlines()[-1:])
            return ws, msgpack_numpy.unpackb(metadata)
        except (ConnectionRefusedError, OSError):
            if time.monotonic() > deadline:
                raise ServerError("no openpi server answers at %s (waited %g s)" % (url, wait))
            await asyncio.sleep(0.2)


async def infer(ws, obs):
    await ws.send(msgpack_numpy.packb(obs))
    answer = await ws.recv()
    if isinstance(answer, str):
        raise ServerError("error in the inference server: %s"
                          % (answer.strip().splitlines() or [""])[-1])
    return msgpack_numpy.unpackb(answer)


def action_of(answer):
    actions = np.asarray(answer["actions"], dtype=np.float64)
    if actions.ndim != 2 or actions.shape[1] < 5:
        raise ServerError("the answer's actions are %s, not N x 5" % (actions.shape,))
    a = actions[0]
    return {"pick": [a[0], a[1]], "place": [a[2], a[3]], "yaw": a[4]}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="openpi_client.py", description=__doc__.split("\n")[0])
    parser.add_argument("url")
    parser.add_argument("--prompt", default="put each block on its pad")
    parser.add_argument("--wait", type=float, default=60.0)
    args = parser.parse_args(argv)
    loop = asyncio.new_event_loop()
    try:
        ws, _ = loop.run_until_complete(connect(args.url, args.wait))
        reader = eqstream.FrameReader(sys.stdin.buffer)
        for frame in reader:
            obs = {"observation/image": np.ascontiguousarray(frame.image), "prompt": args.prompt}
            action = action_of(loop.run_until_complete(infer(ws, obs)))
            sys.stdout.write(eqstream.action_line(action) + "\n")
            sys.stdout.flush()
        loop.run_until_complete(ws.close())
    except (ServerError, eqstream.StreamError, websockets.ConnectionClosed) as e:
        print("openpi_client.py: %s" % e, file=sys.stderr)
        return 2
    finally:
        loop.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
