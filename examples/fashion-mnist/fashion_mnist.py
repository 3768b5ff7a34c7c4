#!/usr/bin/python3
"""Fashion-MNIST for the eq-tools evaluation: frame streams in, identity rates out.

  fashion_mnist.py extract --train N --test M DIR
      writes DIR/train.pgm, the first N upright training images, DIR/test.pgm, the first M
      test images upright, and DIR/test-c4.pgm, those each turned by every element of C4
      (image-major: image 0 turned by k = 0, 1, 2, 3, then image 1, ...), turned with numpy's
      rot90 (counter-clockwise as displayed, the sense of eq(7)). All are streams of 28x28
      binary PGM (P5) frames. (The C8 test stream is eq-orbit's: evaluate.sh.)
  fashion_mnist.py rate RECORDS
      reads the JSON Lines records eq-score wrote for a test stream of CN (test-c4.pgm, or
      eq-orbit's C8 stream) and prints the identity rate: the fraction of frames k (0-based)
      whose estimated pose g_est is k mod N, i.e. the frames the scorer turns back to upright.
      Prints "hits frames rate".

Data: Debian's dataset-fashion-mnist, /usr/share/datasets/fashion-mnist (no download).
"""
import argparse
import gzip
import json
import os
import sys

import numpy as np

DATA = "/usr/share/datasets/fashion-mnist"


def fail(message):
    sys.exit(f"fashion_mnist.py: {message}")


def read_images(name, count):
    path = os.path.join(DATA, name)
    try:
        with gzip.open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        fail(f"cannot read '{path}': {e} (install dataset-fashion-mnist)")
    magic, total, rows, cols = np.frombuffer(raw[:16], dtype=">u4")
    if magic != 2051:
        fail(f"'{path}' is not an IDX image file (magic {magic})")
    if count > total:
        fail(f"'{path}' has {total} images, not {count}")
    return np.frombuffer(raw[16:], dtype=np.uint8).reshape(total, rows, cols)[:count]


def write_pgm_stream(path, images):
    with open(path, "wb") as f:
        for image in images:
            h, w = image.shape
            f.write(b"P5\n%d %d\n255\n" % (w, h))
            f.write(np.ascontiguousarray(image).tobytes())


def extract(args):
    os.makedirs(args.dir, exist_ok=True)
    write_pgm_stream(os.path.join(args.dir, "train.pgm"), read_images("train-images-idx3-ubyte.gz", args.train))
    test = read_images("t10k-images-idx3-ubyte.gz", args.test)
    write_pgm_stream(os.path.join(args.dir, "test.pgm"), test)
    write_pgm_stream(os.path.join(args.dir, "test-c4.pgm"),
                     (np.rot90(image, k) for image in test for k in range(4)))


def rate(args):
    hits = frames = 0
    order = None
    with open(args.records) as f:
        for line in f:
            if not line.strip():
                continue
            record = json.loads(line)
            group = record.get("group", "")
            if order is None:
                if not (group.startswith("C") and group[1:].isdigit()):
                    fail(f"'{args.records}' line 1 is not a record of a rotation group CN")
                order = int(group[1:])
            elif group != "C%d" % order:
                fail(f"'{args.records}' line {frames + 1} is not a C{order} record")
            hits += record["g_est"] == frames % order
            frames += 1
    if frames == 0 or frames % order:
        fail(f"'{args.records}' has {frames} records, not a multiple of {order}")
    print(hits, frames, f"{hits / frames:.4f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    e = sub.add_parser("extract")
    e.add_argument("--train", type=int, default=10000)
    e.add_argument("--test", type=int, default=10000)
    e.add_argument("dir")
    e.set_defaults(run=extract)
    r = sub.add_parser("rate")
    r.add_argument("records")
    r.set_defaults(run=rate)
    args = parser.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
