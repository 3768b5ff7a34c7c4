#!/usr/bin/python3
"""A task-specific scorer for eq-canon --scores: where the block's L points, from the height map.

Reads an orbit stream on stdin, as `eq-orbit -g G -o pam` writes it (|G| RGBA frames per input
frame, in element order), and prints one JSON line per input frame, {"scores": [...]}, one score
per element. The block is what stands tall in the height map (the alpha channel: the block is
BLOCK_HEIGHT, the mat FIXTURE_HEIGHT, the table 0); its weight w = clip((a - 2 FIXTURE_HEIGHT) /
(BLOCK_HEIGHT - 2 FIXTURE_HEIGHT), 0, 1) per pixel, so resampled edges count by their share. An
element's score is the direction of the block's third moment about its own centroid,
    v = sum_p w(p) d(p) |d(p)|^2,  d(p) = p - centroid (x right, y up, as displayed),
as the cosine of v's angle to "up": the L is chiral, so v points one way along the L whatever
its pose, and the element whose v points most nearly up wins. The score depends on the element
image alone, so the scores of a turned scene are the scores of the scene with its elements
relabelled (up to resampling): an equivariant canonicalizer, by construction, that sees which
way the L points. A frame without a block scores 0 everywhere (a tie: eq-canon takes the first).

Usage: eq-orbit -g C16 --disk-mask -o pam SCENES | block_scorer.py 16 > scores.jsonl
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import task  # noqa: E402


def die(message):
    """One line on stderr and exit status 2, as the eq tools do for bad input."""
    sys.stderr.write("block_scorer.py: %s\n" % message)
    sys.exit(2)


def read_pam(stream):
    """The next PAM frame of `stream` as an H x W x D uint8 array, or None at the end."""
    header = {}
    line = stream.readline()
    if not line:
        return None
    if line.strip() != b"P7":
        die("not a PAM frame: %r" % line[:20])
    while True:
        line = stream.readline()
        if not line:
            die("a PAM header cut short")
        if line.strip() == b"ENDHDR":
            break
        key, _, value = line.strip().partition(b" ")
        header[key] = value
    w, h, d = int(header[b"WIDTH"]), int(header[b"HEIGHT"]), int(header[b"DEPTH"])
    if int(header[b"MAXVAL"]) != 255:
        die("expected 8-bit frames")
    data = stream.read(w * h * d)
    if len(data) != w * h * d:
        die("a PAM frame cut short")
    return np.frombuffer(data, np.uint8).reshape(h, w, d)


def score(image):
    low = 2.0 * task.FIXTURE_HEIGHT
    w = np.clip((image[..., -1].astype(float) - low) / (task.BLOCK_HEIGHT - low), 0.0, 1.0)
    mass = w.sum()
    if mass <= 0:
        return 0.0
    ys, xs = np.mgrid[0:image.shape[0], 0:image.shape[1]].astype(float)
    dx = xs - (w * xs).sum() / mass
    dy = -(ys - (w * ys).sum() / mass)
    r2 = dx * dx + dy * dy
    v = np.array([(w * dx * r2).sum(), (w * dy * r2).sum()])
    norm = np.hypot(v[0], v[1])
    return 0.0 if norm == 0 else float(v[1] / norm)


def main():
    if len(sys.argv) != 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 1:
        die("usage: block_scorer.py ORDER (the number of elements per frame)")
    order = int(sys.argv[1])
    stream = sys.stdin.buffer
    while True:
        scores = []
        for i in range(order):
            image = read_pam(stream)
            if image is None:
                if i:
                    die("the stream ends inside an orbit")
                return
            scores.append(score(image))
        sys.stdout.write(json.dumps({"scores": scores}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
