#!/usr/bin/python3
"""Small demonstration datasets for tests/cli/eq-fit_dataset.sh and cli/torch/eq-fit_torch_dataset.sh,
from the sample photographs of python3-skimage, written with h5py, python3-protobuf and PIL
(independent of eq-tools), and the same frames exported as image files: the other route into
eq-fit, which the dataset route must match byte for byte.

  fit_dataset_fixture.py make PYDIR DIR

A "demo" is a camera sliding over one photograph: step t is the 48 x 48 crop at (6t, 4t) of
the photograph scaled to 160 pixels wide, upright. DIR gets
  train.hdf5      data/demo_<i>/obs/agentview_rgb (T x 48 x 48 x 3 uint8, chunked, gzip), one
                  demo per photograph (6 steps), with obs/eye_in_hand_rgb, obs/ee_pos and actions
  small.hdf5      two demos of 40 x 40 crops (5 steps, contiguous): another size in another file
  frames/         every step of train.hdf5 then small.hdf5 as NNNN.png, in that order
  even/           steps 0, 2, 4 of each demo of train.hdf5 (for --every 2)
  rlds/x-train.tfrecord-0000K-of-00002
                  the demos of train.hdf5 as RLDS episodes, "steps/observation/image" PNG in
                  shard 0 and JPEG in shard 1, with steps/action
  rlds-frames/    the shards' encoded images as NNNN.png / NNNN.jpg, the very bytes
  held/           upright crops the training never saw (the camera between two steps of a
                  demo) as up_<k>.png, and each turned by j quarter turns as turn_<k>_<j>.png
  bad/            float.hdf5 (agentview_rgb of float32), empty.hdf5 (demos of 0 steps),
                  huge.hdf5 (one 100000 x 100000 image announced, no pixel stored),
                  crc-train.tfrecord (a data byte flipped), empty-train.tfrecord (no record),
                  cut.hdf5 (the first half of train.hdf5)
"""
import io
import os
import sys

import h5py
import numpy as np
from PIL import Image

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from rlds_fixture import write_shard  # noqa: E402  (its framing and CRC-32C, Python's)

PHOTOS = "/usr/lib/python3/dist-packages/skimage/data"
NAMES = ["astronaut", "chelsea", "coffee", "motorcycle_left"]
STEPS = 6


def encode(pixels, kind):
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format=kind, **({"quality": 92} if kind == "JPEG" else {}))
    return out.getvalue()


def photo(name):
    image = Image.open(f"{PHOTOS}/{name}.png").convert("RGB")
    return np.asarray(image.resize((160, round(160 * image.height / image.width)), Image.LANCZOS))


def demo(picture, side, steps, x0=0, y0=0):
    return np.stack([picture[y0 + 4 * t:y0 + 4 * t + side, x0 + 6 * t:x0 + 6 * t + side]
                     for t in range(steps)])


def write_png(path, pixels):
    Image.fromarray(pixels).save(path, format="PNG")


def make(pydir, out):
    sys.path.insert(0, pydir)
    from tensorflow.core.example import example_pb2 as pb
    for sub in ("frames", "even", "rlds", "rlds-frames", "held", "bad"):
        os.makedirs(f"{out}/{sub}", exist_ok=True)
    rng = np.random.default_rng(5)
    pictures = [photo(n) for n in NAMES]
    demos = [demo(p, 48, STEPS) for p in pictures]
    small = [demo(p, 40, 5, 30, 20) for p in pictures[:2]]
    frames = []
    with h5py.File(f"{out}/train.hdf5", "w") as f:
        data = f.create_group("data")
        for i, images in enumerate(demos):
            g = data.create_group(f"demo_{i}")
            g.create_dataset("obs/agentview_rgb", data=images, chunks=(2, 48, 48, 3),
                             compression="gzip")
            g.create_dataset("obs/eye_in_hand_rgb", data=images[:, ::-1].copy())
            g.create_dataset("obs/ee_pos", data=rng.normal(size=(STEPS, 3)))
            g.create_dataset("actions", data=rng.uniform(-1, 1, (STEPS, 7)))
            frames += list(images)
            for t in range(0, STEPS, 2):
                write_png(f"{out}/even/{i}_{t}.png", images[t])
    with h5py.File(f"{out}/small.hdf5", "w") as f:
        for i, images in enumerate(small):
            f.create_dataset(f"data/demo_{i}/obs/agentview_rgb", data=images)
            frames += list(images)
    for n, pixels in enumerate(frames):
        write_png(f"{out}/frames/{n:04d}.png", pixels)

    n = 0
    for shard, (kind, part) in enumerate((("PNG", demos[:2]), ("JPEG", demos[2:]))):
        records = []
        for images in part:
            ex = pb.Example()
            encoded = [encode(p, kind) for p in images]
            ex.features.feature["steps/observation/image"].bytes_list.value.extend(encoded)
            ex.features.feature["steps/action"].float_list.value.extend(
                rng.uniform(-1, 1, 7 * len(images)).astype(np.float32).tolist())
            ex.features.feature["steps/language_instruction"].bytes_list.value.extend(
                [b"look around"] * len(images))
            records.append(ex.SerializeToString())
            for data in encoded:
                with open(f"{out}/rlds-frames/{n:04d}.{'png' if kind == 'PNG' else 'jpg'}", "wb") as f:
                    f.write(data)
                n += 1
        write_shard(f"{out}/rlds/x-train.tfrecord-{shard:05d}-of-00002", records)

    k = 0
    for p in pictures:
        for x0, y0 in ((9, 6), (21, 14)):  # between steps 1 and 2, 3 and 4
            up = p[y0:y0 + 48, x0:x0 + 48]
            write_png(f"{out}/held/up_{k}.png", up)
            for j in range(4):
                write_png(f"{out}/held/turn_{k}_{j}.png", np.rot90(up, j).copy())
            k += 1

    with h5py.File(f"{out}/bad/float.hdf5", "w") as f:
        f.create_dataset("data/demo_0/obs/agentview_rgb", data=demos[0].astype(np.float32))
    with h5py.File(f"{out}/bad/huge.hdf5", "w") as f:  # announced, never written: a few kB
        f.create_dataset("data/demo_0/obs/agentview_rgb", shape=(1, 100000, 100000, 3),
                         dtype=np.uint8, chunks=(1, 64, 64, 3))
    with h5py.File(f"{out}/bad/empty.hdf5", "w") as f:
        f.create_dataset("data/demo_0/obs/agentview_rgb", data=np.zeros((0, 48, 48, 3), np.uint8))
    raw = bytearray(open(f"{out}/rlds/x-train.tfrecord-00000-of-00002", "rb").read())
    raw[len(raw) // 2] ^= 0x10
    open(f"{out}/bad/crc-train.tfrecord", "wb").write(bytes(raw))
    open(f"{out}/bad/empty-train.tfrecord", "wb").close()
    whole = open(f"{out}/train.hdf5", "rb").read()
    open(f"{out}/bad/cut.hdf5", "wb").write(whole[:len(whole) // 2])


if __name__ == "__main__":
    if sys.argv[1:2] == ["make"] and len(sys.argv) == 4:
        make(sys.argv[2], sys.argv[3])
    else:
        sys.exit("usage: fit_dataset_fixture.py make PYDIR DIR")
