#!/usr/bin/python3
"""policy.py: a small CNN pick-and-place policy for the tabletop, trained by behaviour cloning.

    policy.py train --records FILE [--records FILE ...] --model OUT.pt [--steps N]
                    [--augment] [--seed S] [--threads T]
    policy.py act MODEL.pt                          the stream protocol (eq(7))
    policy.py serve-openpi MODEL.pt --port-file F   openpi's websocket protocol

The model is the kind of network CLIPort is, made small: a fully convolutional encoder-decoder
over the observation (RGB and height, 96 x 96 taken down to 48 x 48) whose output maps are the
pick heatmap and, given the pick, the place heatmap (a softmax over the pixels each); the
relative yaw is a classification into 36 bins of 10 degrees by a small transport: the pick's
neighbourhood turned by each bin's angle and encoded, against the place's neighbourhood encoded
(CLIPort correlates 36 turned crops of the pick with the scene). Like CLIPort it is
translation-equivariant and not rotation-equivariant: a turned scene is a new scene to it.

Training reads record streams {"image": PNG path, "action": {"pick": [x, y], "place": [x, y],
"yaw": radians}} (the expert's demos.jsonl, or eq-canon --records' canonical copy of it; relative
image paths against the file's folder), and runs --steps Adam steps of 8 samples (the yaw head
learns from 4 of them) on one thread.
--augment turns every sample by its own random angle in [0, 360) degrees before each step (the
picture bilinearly about its centre; pick and place turned with it, the yaw kept: it is
relative): rotated copies of the same demonstrations, the same number of steps. The network
sees only the disk inscribed in the frame (the part of the table in view at every turn, where
every object lies), so the corners a turn brings in, or eq-canon --disk-mask blanks, are
nothing to it. Nothing is downloaded: the model starts from a seeded random initialisation.

act reads frames (PNG, PAM; RGBA: RGB and the height channel) on standard input and prints one
JSON line per frame, {"pick": [x, y], "place": [x, y], "yaw": radians}, in the frame's pixels
(eqstream.py serves it). serve-openpi answers openpi observations {"observation/image": H x W x 4
uint8, ...} with {"actions": 1 x 5 float32 [pick x, pick y, place x, place y, yaw]}, as openpi's
websocket_policy_server.py does (metadata first, msgpack-numpy, a traceback and close 1011 on an
exception, GET /healthz), written for Debian's websockets 10.
"""

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "closedloop"))
import numpy as np  # noqa: E402

import eqstream  # noqa: E402

BINS = 36
YAW_BATCH = 4  # samples of each training step the yaw head learns from
HALF = 48  # the network's input side: the 96 x 96 frame averaged over 2 x 2 pixels
HEIGHT_SCALE = 60.0  # height units of a block's top (3 cm in 0.5 mm units)


def torch_modules():
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
    return torch, nn, F


CROP = 12  # network pixels: the side of the pick and place neighbourhoods the yaw head compares


def build_network():
    torch, nn, F = torch_modules()

    def conv(i, o, dilation=1):
        return nn.Sequential(nn.Conv2d(i, o, 3, padding=dilation, dilation=dilation), nn.ReLU())

    def crop_encoder(c):
        return nn.Sequential(conv(4, c), conv(c, c), nn.MaxPool2d(2), conv(c, 2 * c),
                             nn.Flatten(), nn.Linear(2 * c * (CROP // 2) ** 2, 64))

    class Net(nn.Module):
        """Pick: a heatmap from the encoder-decoder's features. Place: a heatmap from the
        features of each pixel beside those of the pick pixel (which block is held decides
        which pad). Yaw: CLIPort's transport made small: the pick neighbourhood turned by each
        of the BINS angles, encoded (the query), against the place neighbourhood, encoded (the
        key); the logit of bin k is their scaled dot product."""

        def __init__(self, c=16, crop_c=16):
            super().__init__()
            self.e1 = nn.Sequential(conv(4, c), conv(c, c))
            self.e2 = nn.Sequential(nn.MaxPool2d(2), conv(c, 2 * c), conv(2 * c, 2 * c))
            self.e3 = nn.Sequential(nn.MaxPool2d(2), conv(2 * c, 2 * c, 2), conv(2 * c, 2 * c, 2),
                                    conv(2 * c, 2 * c, 4))
            self.u2 = conv(4 * c, 2 * c)
            self.u1 = conv(3 * c, c)
            self.pick = nn.Conv2d(c, 1, 1)
            self.place = nn.Sequential(nn.Conv2d(2 * c, c, 1), nn.ReLU(), nn.Conv2d(c, 1, 1))
            self.query = crop_encoder(crop_c)
            self.key = crop_encoder(crop_c)
            self.scale = nn.Parameter(torch.tensor(1.0))

        def features(self, x):
            a = self.e1(x)
            b = self.e2(a)
            d = self.e3(b)
            u = self.u2(torch.cat([F.interpolate(d, scale_factor=2), b], 1))
            return self.u1(torch.cat([F.interpolate(u, scale_factor=2), a], 1))

        def pick_logits(self, f):
            return self.pick(f).flatten(1)

        def place_logits(self, f, pick):
            held = sample(f, pick)[:, :, None, None].expand(-1, -1, f.shape[2], f.shape[3])
            return self.place(torch.cat([f, held], 1)).flatten(1)

        def yaw_logits(self, x, pick, place):
            n = x.shape[0]
            angles = torch.arange(BINS).float() * (2 * math.pi / BINS)
            queries = crops(x, pick.repeat_interleave(BINS, 0), angles.repeat(n),
                            x.repeat_interleave(BINS, 0))
            q = self.query(queries).view(n, BINS, -1)
            k = self.key(crops(x, place, torch.zeros(n), x))
            return self.scale * (q * k[:, None, :]).sum(2) / 8.0

    def sample(f, points):
        n, _, h, w = f.shape
        grid = torch.empty(n, 1, 1, 2)
        grid[:, 0, 0, 0] = (points[:, 0] + 0.5) / w * 2 - 1
        grid[:, 0, 0, 1] = (points[:, 1] + 0.5) / h * 2 - 1
        return F.grid_sample(f, grid, align_corners=False).flatten(1)

    def crops(x, centres, angles, images):
        """CROP x CROP neighbourhoods of `centres` (N x 2 network pixels) in `images`, each
        turned counter-clockwise as displayed by its angle: crop(o) = image(c + M^-1 o), M the
        turn of eq(7). Bilinear; zero outside."""
        n, _, h, w = images.shape
        r = torch.arange(CROP).float() - (CROP - 1) / 2.0
        oy, ox = torch.meshgrid(r, r, indexing="ij")
        c, s = torch.cos(angles)[:, None, None], torch.sin(angles)[:, None, None]
        # M^-1 = [[cos, -sin], [sin, cos]] in (x, y) with y down.
        px = centres[:, 0, None, None] + c * ox - s * oy
        py = centres[:, 1, None, None] + s * ox + c * oy
        grid = torch.stack([(px + 0.5) / w * 2 - 1, (py + 0.5) / h * 2 - 1], 3)
        return F.grid_sample(images, grid, align_corners=False)

    return Net()


def to_input(images):
    """N x 96 x 96 x 4 uint8 -> N x 4 x 48 x 48 float tensor (2 x 2 means; RGB centred, height
    scaled so that a block's top is 1)."""
    torch, _, F = torch_modules()
    x = torch.from_numpy(np.ascontiguousarray(images)).float().permute(0, 3, 1, 2)
    size = x.shape[-1]
    if size != 2 * HALF:
        raise ValueError("frames are %d x %d; the policy takes 96 x 96" % (size, x.shape[-2]))
    x = F.avg_pool2d(x, 2)
    x[:, :3] = x[:, :3] / 255.0 - 0.5
    x[:, 3] = x[:, 3] / HEIGHT_SCALE
    return x * disk_mask()


def disk_mask():
    """1 inside the disk inscribed in the network's input, 0 outside: the policy looks only
    at the part of the table that stays in view under any turn (where every object lies), so
    that what eq-canon --disk-mask blanks, and the corners a turn brings in, look the same to
    it as the untouched table."""
    torch, _, _ = torch_modules()
    r = torch.arange(HALF).float() - (HALF - 1) / 2.0
    # Radius 23, not 24: every frame pixel of a kept 2 x 2 mean lies inside the frame's own
    # inscribed disk (radius 48 frame pixels), so a frame eq-canon --disk-mask blanked and the
    # same frame untouched give the network the same input.
    return ((r[None, :] ** 2 + r[:, None] ** 2) <= 23.0 ** 2).float()


def to_network_pixels(p):
    """[x, y] in frame pixels (96) -> network pixels (48): pixel centres of the 2 x 2 means."""
    return [(p[0] - 0.5) / 2.0, (p[1] - 0.5) / 2.0]


def to_frame_pixels(p):
    return [2.0 * p[0] + 0.5, 2.0 * p[1] + 0.5]


def soft_target(points, side):
    """N x side^2 target distributions: each point's mass split bilinearly over the four pixel
    centres around it (so that the expected pixel is the point)."""
    torch, _, _ = torch_modules()
    n = points.shape[0]
    t = torch.zeros(n, side, side)
    for k in range(n):
        x = float(min(max(points[k, 0], 0.0), side - 1.0))
        y = float(min(max(points[k, 1], 0.0), side - 1.0))
        x0, y0 = min(int(math.floor(x)), side - 2), min(int(math.floor(y)), side - 2)
        fx, fy = x - x0, y - y0
        t[k, y0, x0] += (1 - fx) * (1 - fy)
        t[k, y0, x0 + 1] += fx * (1 - fy)
        t[k, y0 + 1, x0] += (1 - fx) * fy
        t[k, y0 + 1, x0 + 1] += fx * fy
    return t.flatten(1)


def yaw_target(yaws):
    """N x BINS: a Gaussian over the bins (sigma 0.75 bins, wrapped) about each yaw."""
    torch, _, _ = torch_modules()
    centres = torch.arange(BINS).float() * (2 * math.pi / BINS)
    d = torch.remainder(yaws[:, None] - centres[None, :] + math.pi, 2 * math.pi) - math.pi
    w = torch.exp(-0.5 * (d / (0.75 * 2 * math.pi / BINS)) ** 2)
    return w / w.sum(1, keepdim=True)


def turn_points(points, angles, centre):
    """N x 2 points turned counter-clockwise as displayed by `angles` about `centre` (eq(7):
    p' = c + [[cos, sin], [-sin, cos]] (p - c), y down)."""
    torch, _, _ = torch_modules()
    c, s = torch.cos(angles), torch.sin(angles)
    dx, dy = points[:, 0] - centre, points[:, 1] - centre
    return torch.stack([centre + c * dx + s * dy, centre - s * dx + c * dy], 1)


def turn_images(x, angles):
    """N x C x H x W turned counter-clockwise as displayed by `angles` about the centre
    ((W-1)/2, (H-1)/2), bilinear; what comes into view is 0 (outside the disk the policy
    looks at)."""
    torch, _, F = torch_modules()
    c, s = torch.cos(angles), torch.sin(angles)
    # affine_grid maps output to input coordinates: the inverse turn.
    theta = torch.zeros(x.shape[0], 2, 3)
    theta[:, 0, 0], theta[:, 0, 1] = c, -s
    theta[:, 1, 0], theta[:, 1, 1] = s, c
    grid = F.affine_grid(theta, list(x.shape), align_corners=False)
    return F.grid_sample(x, grid, align_corners=False, padding_mode="zeros")


def read_records(paths):
    images, actions = [], []
    for path in paths:
        folder = os.path.dirname(os.path.abspath(path))
        with open(path) as f:
            for number, line in enumerate(f, 1):
                if not line.strip():
                    continue
                record = json.loads(line)
                image_path = record["image"]
                if not os.path.isabs(image_path):
                    image_path = os.path.join(folder, image_path)
                with open(image_path, "rb") as g:
                    image = eqstream.decode(g.read(), repr(image_path))
                if image.shape[2] != 4:
                    raise SystemExit("policy.py: %s is not RGBA (RGB + height)" % image_path)
                images.append(image)
                actions.append(record["action"])
    return np.stack(images), actions


def train(args):
    torch, _, F = torch_modules()
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    images, actions = read_records(args.records)
    x_all = to_input(images)
    key = None
    if args.cache:
        key = training_key(x_all, actions, args)
        cached = os.path.join(args.cache, key + ".pt")
        if os.path.exists(cached):
            saved = torch.load(cached)
            copy_file(cached, args.model)
            print(json.dumps(dict(saved["meta"], cached=True)), flush=True)
            return 0
    pick = torch.tensor([to_network_pixels(a["pick"]) for a in actions], dtype=torch.float32)
    place = torch.tensor([to_network_pixels(a["place"]) for a in actions], dtype=torch.float32)
    yaw = torch.tensor([float(a["yaw"]) for a in actions], dtype=torch.float32)
    net = build_network()
    optimiser = torch.optim.Adam(net.parameters(), lr=args.lr)
    n = x_all.shape[0]
    centre = (HALF - 1) / 2.0
    started = time.monotonic()
    losses = []
    for step in range(args.steps):
        idx = torch.from_numpy(rng.integers(0, n, size=args.batch))
        x, p, q, y = x_all[idx], pick[idx], place[idx], yaw[idx]
        if args.augment:
            angles = torch.from_numpy(rng.uniform(0, 2 * math.pi, size=args.batch)).float()
            x = turn_images(x, angles) * disk_mask()
            p, q = turn_points(p, angles, centre), turn_points(q, angles, centre)
        f = net.features(x)
        loss_pick = -(soft_target(p, HALF) * F.log_softmax(net.pick_logits(f), 1)).sum(1).mean()
        loss_place = -(soft_target(q, HALF) *
                       F.log_softmax(net.place_logits(f, p), 1)).sum(1).mean()
        # The yaw head on the first YAW_BATCH samples only: its 36 turned crops per sample
        # cost as much as the rest of the step.
        k = min(YAW_BATCH, args.batch)
        yaw_logits = net.yaw_logits(x[:k], p[:k], q[:k])
        loss_yaw = -(yaw_target(y[:k]) * F.log_softmax(yaw_logits, 1)).sum(1).mean()
        loss = loss_pick + loss_place + loss_yaw
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(float(loss))
    seconds = time.monotonic() - started
    meta = {"samples": n, "steps": args.steps, "batch": args.batch, "augment": args.augment,
            "seconds": seconds, "final_loss": float(np.mean(losses[-20:])), "seed": args.seed}
    temporary = args.model + ".tmp%d" % os.getpid()
    torch.save({"state": net.state_dict(), "meta": meta}, temporary)
    os.replace(temporary, args.model)
    if key:
        os.makedirs(args.cache, exist_ok=True)
        copy_file(args.model, os.path.join(args.cache, key + ".pt"))
    print(json.dumps(meta), flush=True)
    return 0


def training_key(x_all, actions, args):
    """What the trained model depends on: the network's inputs, the actions (to 1e-6 pixels),
    the options and this file. Training is deterministic (seeded, one thread), so the same key
    gives the same model: a wrapped row whose canonicalizer leaves every demonstration as it
    was (a fitted scorer on upright scenes) trains exactly the raw row's model."""
    import hashlib
    h = hashlib.sha256()
    h.update(x_all.numpy().tobytes())
    h.update(json.dumps([[round(float(v), 6) for v in (a["pick"] + a["place"] + [a["yaw"]])]
                         for a in actions]).encode())
    h.update(json.dumps([args.steps, args.batch, args.lr, args.augment, args.seed]).encode())
    with open(os.path.realpath(__file__), "rb") as f:
        h.update(f.read())
    return h.hexdigest()[:32]


def copy_file(source, target):
    temporary = target + ".tmp%d" % os.getpid()
    with open(source, "rb") as f, open(temporary, "wb") as g:
        g.write(f.read())
    os.replace(temporary, target)


class Policy:
    def __init__(self, model_path, threads=1):
        torch, _, _ = torch_modules()
        torch.set_num_threads(threads)
        saved = torch.load(model_path)
        self.net = build_network()
        self.net.load_state_dict(saved["state"])
        self.net.eval()
        self.torch = torch

    def act(self, image):
        torch = self.torch
        if image.ndim != 3 or image.shape[2] != 4 or image.dtype != np.uint8:
            raise ValueError("the policy takes 96 x 96 RGBA uint8 frames (RGB + height), not %s %s"
                             % (image.shape, image.dtype))
        with torch.no_grad():
            x = to_input(image[None])
            f = self.net.features(x)
            pick = refine(self.net.pick_logits(f)[0].view(HALF, HALF))
            pick_t = torch.tensor([pick], dtype=torch.float32)
            place = refine(self.net.place_logits(f, pick_t)[0].view(HALF, HALF))
            place_t = torch.tensor([place], dtype=torch.float32)
            logits = self.net.yaw_logits(x, pick_t, place_t)[0]
        yaw = wrap(refine_bin(logits.numpy()) * 2 * math.pi / BINS)
        return {"pick": to_frame_pixels(pick), "place": to_frame_pixels(place), "yaw": yaw}


def refine(logits):
    """The argmax pixel of a heatmap, refined by the softmax-weighted mean of its 3 x 3
    neighbourhood: [x, y] in network pixels."""
    h, w = logits.shape
    k = int(logits.argmax())
    y0, x0 = divmod(k, w)
    ys, xs = slice(max(0, y0 - 1), min(h, y0 + 2)), slice(max(0, x0 - 1), min(w, x0 + 2))
    patch = logits[ys, xs].double()
    weights = (patch - patch.max()).exp()
    weights = weights / weights.sum()
    gy, gx = np.mgrid[ys, xs]
    return [float((weights.numpy() * gx).sum()), float((weights.numpy() * gy).sum())]


def refine_bin(logits):
    """The argmax bin with a parabola through it and its neighbours (wrapped), in bins."""
    k = int(np.argmax(logits))
    a, b, c = logits[(k - 1) % BINS], logits[k], logits[(k + 1) % BINS]
    denom = a - 2 * b + c
    offset = 0.5 * (a - c) / denom if denom < 0 else 0.0
    return k + max(-0.5, min(0.5, offset))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def act(args):
    policy = Policy(args.model)
    return eqstream.serve(policy.act, prog="policy.py")


def serve_openpi(args):
    """openpi's websocket policy server (src/openpi/serving/websocket_policy_server.py) for
    this policy, with the websockets 10 asyncio API."""
    import asyncio
    import http
    import socket
    import traceback

    import websockets

    import msgpack_numpy

    policy = Policy(args.model)
    metadata = {"policy": "tabletop-cnn", "action_horizon": 1, "action_dim": 5}

    async def handler(ws, path=None):
        await ws.send(msgpack_numpy.packb(metadata))
        previous_total = None
        while True:
            try:
                start = time.monotonic()
                obs = msgpack_numpy.unpackb(await ws.recv())
                infer = time.monotonic()
                a = policy.act(obs["observation/image"])
                infer = time.monotonic() - infer
                answer = {"actions": np.array([[a["pick"][0], a["pick"][1], a["place"][0],
                                                a["place"][1], a["yaw"]]], dtype=np.float32),
                          "server_timing": {"infer_ms": infer * 1000}}
                if previous_total is not None:
                    answer["server_timing"]["prev_total_ms"] = previous_total * 1000
                await ws.send(msgpack_numpy.packb(answer))
                previous_total = time.monotonic() - start
            except websockets.ConnectionClosed:
                break
            except Exception:  # noqa: BLE001 -- as openpi's server: the traceback, then a close
                await ws.send(traceback.format_exc())
                await ws.close(code=1011, reason="Internal server error. Traceback included in "
                                                 "previous frame.")
                break

    async def health(path, headers):
        if path == "/healthz":
            return http.HTTPStatus.OK, [], b"OK\n"
        return None

    async def main():
        sock = socket.socket()
        sock.bind(("127.0.0.1", args.port))
        async with websockets.serve(handler, sock=sock, compression=None, max_size=None,
                                    process_request=health):
            if args.port_file:
                with open(args.port_file + ".tmp", "w") as f:
                    f.write(str(sock.getsockname()[1]))
                os.replace(args.port_file + ".tmp", args.port_file)
            await asyncio.Future()

    asyncio.run(main())
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="policy.py", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="behaviour cloning from record streams")
    t.add_argument("--records", action="append", required=True, metavar="FILE")
    t.add_argument("--model", required=True, metavar="OUT.pt")
    t.add_argument("--steps", type=int, default=300)
    t.add_argument("--batch", type=int, default=8)
    t.add_argument("--lr", type=float, default=2e-3)
    t.add_argument("--augment", action="store_true",
                   help="turn each sample by a random angle (rotated copies, same steps)")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--cache", metavar="DIR",
                   help="reuse the model trained before on the same inputs and options")
    a = sub.add_parser("act", help="the stream protocol: one JSON line per frame")
    a.add_argument("model")
    s = sub.add_parser("serve-openpi", help="openpi's websocket protocol")
    s.add_argument("model")
    s.add_argument("--port", type=int, default=0)
    s.add_argument("--port-file", help="write the port listened on (127.0.0.1) here")
    args = parser.parse_args(argv)
    if args.command == "train":
        return train(args)
    if args.command == "act":
        return act(args)
    return serve_openpi(args)


if __name__ == "__main__":
    sys.exit(main())
