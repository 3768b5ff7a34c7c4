#!/usr/bin/python3
"""make_scenes.py: draws the small top-down scenes the examples use (deterministic, seeded).

Each scene is a textured wooden table seen from above with a bright, asymmetric L-shaped block
(the object to pick) and a dimmer distractor. The L shape has no rotational or mirror symmetry,
so every element of C4 or D4 gives a different image, and the scenes are canonicalized without
ambiguity.

    examples/scenes/make_scenes.py [--out DIR]    (default: the folder of this script)

writes scene-a.png, scene-b.png (96 x 96) and scene-c.png (120 x 80, not square) as 8-bit RGB
PNG files, encoded with zlib from the standard library. The pixels depend only on the seeds
below; the compressed bytes may differ between zlib versions.
"""

import argparse
import os
import struct
import zlib

import numpy as np

# name, (width, height), L block (centre x, centre y, angle in degrees CCW), distractor (x, y),
# seed of the table's texture
SCENES = [
    ("scene-a.png", (96, 96), (30.0, 58.0, 0.0), (70.0, 26.0), 1),
    ("scene-b.png", (96, 96), (60.0, 42.0, 25.0), (26.0, 70.0), 2),
    ("scene-c.png", (120, 80), (82.0, 34.0, -40.0), (30.0, 54.0), 3),
]

BLOCK = np.array([236, 214, 140])       # the bright object
DISTRACTOR = np.array([150, 150, 160])  # dimmer than the block


def table(width, height, rng):
    """A brown table with wood grain along x and a little noise."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    grain = 7.0 * np.sin(0.45 * y + 1.5 * np.sin(0.05 * x)) + 3.0 * np.sin(0.11 * x + 0.3 * y)
    shade = np.round(grain + rng.integers(-1, 2, size=(height, width)))
    base = np.array([118.0, 84.0, 56.0])
    image = base[None, None, :] + shade[:, :, None] * np.array([1.0, 0.8, 0.6])
    return np.clip(image, 0, 255)


def l_block_mask(width, height, cx, cy, degrees):
    """Pixels whose centres lie in an L of two bars (22 x 7 and 7 x 14) turned CCW by `degrees`."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    t = np.radians(degrees)
    # Into the block's frame: undo the CCW-as-displayed turn (y points down).
    dx, dy = x - cx, y - cy
    u = np.cos(t) * dx - np.sin(t) * dy
    v = np.sin(t) * dx + np.cos(t) * dy
    long_bar = (u >= -11) & (u < 11) & (v >= 4) & (v < 11)
    short_bar = (u >= -11) & (u < -4) & (v >= -10) & (v < 11)
    return long_bar | short_bar


def scene(width, height, block, distractor, seed):
    rng = np.random.default_rng(seed)
    image = table(width, height, rng)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    disc = (x - distractor[0]) ** 2 + (y - distractor[1]) ** 2 <= 6.0 ** 2
    image[disc] = DISTRACTOR
    mask = l_block_mask(width, height, *block)
    image[mask] = BLOCK + rng.integers(-2, 3, size=(int(mask.sum()), 1))
    return np.clip(np.round(image), 0, 255).astype(np.uint8)


def png_bytes(image):
    """An 8-bit RGB PNG, every row with the Sub filter."""
    height, width, _ = image.shape
    rows = image.astype(np.int16).reshape(height, width * 3)
    sub = rows.copy()
    sub[:, 3:] = (rows[:, 3:] - rows[:, :-3]) & 0xFF
    raw = b"".join(b"\x01" + sub[r].astype(np.uint8).tobytes() for r in range(height))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)),
                        help="folder to write the scenes to")
    args = parser.parse_args()
    for name, (width, height), block, distractor, seed in SCENES:
        path = os.path.join(args.out, name)
        data = png_bytes(scene(width, height, block, distractor, seed))
        with open(path + ".tmp", "wb") as out:
            out.write(data)
        os.replace(path + ".tmp", path)
        print("%s: %dx%d, %d bytes" % (path, width, height, len(data)))


if __name__ == "__main__":
    main()
