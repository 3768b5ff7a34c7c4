#!/usr/bin/python3
"""policy.py: a few-demonstration pick-and-place policy that is NOT equivariant.

    policy.py train MODEL.npz DEMOS.jsonl    learn from demonstrations: lines of
                                             {"image": "x.png", "action": {"pick", "place", "yaw"}}
                                             (image paths relative to the file's folder)
    policy.py act MODEL.npz < image.png      one RGBA PNG in, one JSON action out
    policy.py act MODEL.npz < stream         a stream of concatenated PNGs in, one line each

The policy (numpy only, a Transporter-like nearest neighbour):
  - pick: among the foreground pixels (those whose colour differs from the table's median), the
    one whose 17 x 17 patch (subsampled by 2, RGB and height) is nearest to the patch at a
    demonstrated pick point; likewise place against demonstrated place points. Patches are taken
    in the image's axes, so a block turned by 90 degrees looks like nothing it was shown: this is
    what makes the policy non-equivariant, as CLIPort is;
  - place yaw: the turn (36 steps) of the tall pixels around the pick that best overlaps the flat
    foreground around the place point, a fixed rotation search as Transporter's place module does;
    it is relative, so it does not change when the scene turns.
Actions: {"pick": [x, y], "place": [x, y], "yaw": radians}, pixels [column, row], the yaw
counter-clockwise as displayed (eq(7)).
"""

import io
import json
import math
import os
import sys

import numpy as np
from PIL import Image

PATCH_RADIUS = 16  # a 33 x 33 patch
PATCH_STEP = 4
CROP_RADIUS = 22  # the rotation search's crops
YAW_STEPS = 36
TALL = 20  # height units (0.5 mm) above which a pixel is part of an object to pick
FOREGROUND = 45  # colour distance from the table's median that makes a pixel foreground

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def read_png_stream(data):
    """Splits concatenated PNGs into frames (H x W x 4 uint8 arrays)."""
    frames, pos = [], 0
    while pos < len(data):
        if data[pos:pos + 8] != PNG_MAGIC:
            raise ValueError("input is not a PNG stream (at byte %d)" % pos)
        end = pos + 8
        while True:
            if end + 8 > len(data):
                raise ValueError("a PNG ends early (at byte %d)" % end)
            length = int.from_bytes(data[end:end + 4], "big")
            kind = data[end + 4:end + 8]
            end += 12 + length
            if kind == b"IEND":
                break
        frames.append(to_rgba(np.asarray(Image.open(io.BytesIO(data[pos:end])))))
        pos = end
    return frames


def to_rgba(a):
    if a.ndim == 2:
        a = np.stack([a, a, a, np.zeros_like(a)], axis=2)
    if a.shape[2] == 3:
        a = np.concatenate([a, np.zeros(a.shape[:2] + (1,), a.dtype)], axis=2)
    return a.astype(np.float32)


def foreground(image):
    """Pixels whose colour differs from the table's median. Canvas fill (every channel 0, what
    eq-canon writes outside the disk with --disk-mask) is never foreground: the sensor never
    reads exact zeros on the table, and a black ring is not an object to pick or a mat."""
    table = np.median(image[..., :3].reshape(-1, 3), axis=0)
    fill = ~image.any(axis=2)
    return (np.abs(image[..., :3] - table).sum(axis=2) > FOREGROUND) & ~fill


def patches(image, points):
    """Patch features (N x D) at integer pixel points (N x 2, [x, y]); zero outside the image."""
    h, w = image.shape[:2]
    scaled = image / np.array([255.0, 255.0, 255.0, 80.0], np.float32)
    pad = PATCH_RADIUS
    padded = np.zeros((h + 2 * pad, w + 2 * pad, 4), np.float32)
    padded[pad:pad + h, pad:pad + w] = scaled
    offsets = np.arange(-PATCH_RADIUS, PATCH_RADIUS + 1, PATCH_STEP)
    oy, ox = np.meshgrid(offsets, offsets, indexing="ij")
    ys = points[:, 1, None, None] + oy[None] + pad
    xs = points[:, 0, None, None] + ox[None] + pad
    return padded[ys, xs].reshape(len(points), -1)


def nearest(candidates, features, examples):
    """The candidate whose feature is nearest to any example feature."""
    d = (features**2).sum(1)[:, None] + (examples**2).sum(1)[None] - 2 * features @ examples.T
    return candidates[np.unravel_index(np.argmin(d), d.shape)[0]]


def _sample(mask, centre, angle, radius):
    """mask sampled on a (2r+1)^2 grid about centre, the grid turned CCW (as displayed) by angle."""
    h, w = mask.shape
    r = np.arange(-radius, radius + 1)
    dy, dx = np.meshgrid(r, r, indexing="ij")
    c, s = math.cos(angle), math.sin(angle)
    # The grid point (dx, dy) of the turned crop sits at centre + R(angle) (dx, dy).
    x = np.rint(centre[0] + c * dx + s * dy).astype(int)
    y = np.rint(centre[1] - s * dx + c * dy).astype(int)
    ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    out = np.zeros(dx.shape, bool)
    out[ok] = mask[y[ok], x[ok]]
    return out


def place_yaw(image, pick, place):
    """The turn of the object around `pick` that best covers the mat around `place`."""
    tall = image[..., 3] > TALL
    flat = foreground(image) & ~tall
    target = _sample(flat, place, 0.0, CROP_RADIUS)
    best, best_score = 0.0, -1
    for k in range(YAW_STEPS):
        yaw = 2 * math.pi * k / YAW_STEPS
        # The object turned by yaw: the crop around the pick read through the inverse turn.
        moved = _sample(tall, pick, -yaw, CROP_RADIUS)
        score = np.count_nonzero(moved & target) - np.count_nonzero(moved & ~target)
        if score > best_score:
            best, best_score = yaw, score
    return math.atan2(math.sin(best), math.cos(best))


class Policy:
    def __init__(self, pick_features, place_features):
        self.pick_features = pick_features
        self.place_features = place_features

    @staticmethod
    def train(images, actions):
        pick = np.array([np.rint(a["pick"]) for a in actions], int)
        place = np.array([np.rint(a["place"]) for a in actions], int)
        pf = np.concatenate([patches(im, pick[i:i + 1]) for i, im in enumerate(images)])
        qf = np.concatenate([patches(im, place[i:i + 1]) for i, im in enumerate(images)])
        return Policy(pf, qf)

    def act(self, image):
        ys, xs = np.nonzero(foreground(image))
        if len(xs) == 0:
            ys, xs = np.mgrid[0:image.shape[0], 0:image.shape[1]].reshape(2, -1)
        candidates = np.stack([xs, ys], axis=1)
        features = patches(image, candidates)
        pick = nearest(candidates, features, self.pick_features)
        place = nearest(candidates, features, self.place_features)
        yaw = place_yaw(image, pick, place)
        return {"pick": [float(pick[0]), float(pick[1])],
                "place": [float(place[0]), float(place[1])], "yaw": yaw}

    def save(self, path):
        tmp = path + ".tmp.npz"
        np.savez(tmp, pick=self.pick_features, place=self.place_features)
        os.replace(tmp, path)

    @staticmethod
    def load(path):
        with np.load(path) as z:
            return Policy(z["pick"], z["place"])


def load_demos(path):
    folder = os.path.dirname(os.path.abspath(path))
    images, actions = [], []
    with open(path) as f:
        for line in f:
            if line.strip():
                d = json.loads(line)
                with open(os.path.join(folder, d["image"]), "rb") as g:
                    images.extend(read_png_stream(g.read()))
                actions.append(d["action"])
    return images, actions


def main(argv):
    if len(argv) == 4 and argv[1] == "train":
        Policy.train(*load_demos(argv[3])).save(argv[2])
        return 0
    if len(argv) == 3 and argv[1] == "act":
        policy = Policy.load(argv[2])
        for frame in read_png_stream(sys.stdin.buffer.read()):
            sys.stdout.write(json.dumps(policy.act(frame)) + "\n")
            sys.stdout.flush()
        return 0
    sys.stderr.write("usage: policy.py train MODEL.npz DEMOS.jsonl | policy.py act MODEL.npz\n")
    return 2


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except (OSError, ValueError, KeyError) as e:
        sys.stderr.write("policy.py: %s\n" % e)
        sys.exit(2)
