#!/usr/bin/python3
"""An external scorer for eq-canon --scores: reads an orbit stream, prints one score line per orbit.

  eq-orbit -g C4 -o pam IMAGE | top_light.py -n 4 > scores.jsonl
  eq-canon -g C4 --scores scores.jsonl IMAGE > canonical.png

Reads binary netpbm frames (P5, P6 or P7 PAM, 8 or 16 bits) from standard input: |G| frames per
input frame, in element order, as eq-orbit writes them. The score of an element is how much
brighter its top half is than its bottom half ("light comes from above"): the mean grey level of
the rows above the middle minus that of the rows below it, over the largest sample value, so in
[-1, 1]. For each input frame it prints the |G| scores as one JSON array, which is what
eq-canon --scores reads. Any program that does this (a PyTorch network, say) is a scorer.

Exit status 2, with one line on stderr, for a stream that is not whole orbits of netpbm frames.
"""
import argparse
import json
import sys

import numpy as np


def fail(message):
    print(f"top_light.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_token(stream):
    token = b""
    while True:
        c = stream.read(1)
        if not c:
            return token
        if c == b"#" and not token:
            stream.readline()
            continue
        if c.isspace():
            if token:
                return token
            continue
        token += c


def read_frame(stream):
    """The next frame as an array (rows, cols, channels), or None at the end."""
    magic = read_token(stream)
    if not magic:
        return None
    if magic in (b"P5", b"P6"):
        width, height, maxval = (int(read_token(stream)) for _ in range(3))
        depth = 1 if magic == b"P5" else 3
    elif magic == b"P7":
        fields = {}
        while True:
            line = stream.readline()
            if not line:
                fail("a PAM header ends early")
            words = line.split()
            if words and words[0] == b"ENDHDR":
                break
            if words and not words[0].startswith(b"#"):
                fields[words[0]] = words[1] if len(words) > 1 else b""
        width, height = int(fields[b"WIDTH"]), int(fields[b"HEIGHT"])
        depth, maxval = int(fields[b"DEPTH"]), int(fields[b"MAXVAL"])
    else:
        fail(f"frame is not binary netpbm (P5, P6, P7): magic {magic!r}")
    dtype = np.dtype(">u2") if maxval > 255 else np.dtype("u1")
    size = width * height * depth * dtype.itemsize
    data = stream.read(size)
    if len(data) != size:
        fail(f"a {width}x{height} frame is cut short")
    return np.frombuffer(data, dtype=dtype).reshape(height, width, depth), maxval


def score(image, maxval):
    grey = image[:, :, : min(image.shape[2], 3)].astype(np.float64).mean(axis=2)
    half = grey.shape[0] // 2
    if half == 0:
        return 0.0
    return float((grey[:half].mean() - grey[-half:].mean()) / maxval)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", "--orbit-size", type=int, required=True,
                        help="frames per orbit: |G| of eq-orbit's group")
    args = parser.parse_args()
    if args.orbit_size < 1:
        fail(f"the orbit size must be at least 1, not {args.orbit_size}")
    stdin = sys.stdin.buffer
    scores = []
    while (frame := read_frame(stdin)) is not None:
        scores.append(score(*frame))
        if len(scores) == args.orbit_size:
            print(json.dumps(scores), flush=True)
            scores = []
    if scores:
        fail(f"the stream ends inside an orbit ({len(scores)} of {args.orbit_size} frames)")


if __name__ == "__main__":
    main()
