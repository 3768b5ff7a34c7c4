#!/usr/bin/python3
"""Makes the inputs of bench/run.sh from Debian's sample photos and Debian's Fashion-MNIST: a
224x224 PNG photo; streams of 224x224 photos as concatenated PNG and PAM; 28x28 grey frames as
PAM; Fashion-MNIST test digits as PNG and PAM streams; a record stream of 320x160 RGB images with
height maps (PNG + PFM files). Each stream's frame count goes to NAME.count.
Usage: make_inputs.py SKIMAGE_DATA_DIR OUT_DIR [FASHION_MNIST_DIR]"""
import gzip
import io
import json
import os
import sys

import numpy as np
from PIL import Image

data, out = sys.argv[1], sys.argv[2]
# EQ_BENCH_SCALE scales every stream down (for a quick run on a busy machine).
scale = float(os.environ.get("EQ_BENCH_SCALE", "1"))


def n(count):
    return max(1, int(count * scale))

names = ["astronaut", "chelsea", "coffee", "motorcycle_left", "camera", "ihc"]
photos = []
for name in names:
    im = Image.open(f"{data}/{name}.png").convert("RGB")
    side = min(im.size)
    im = im.crop((0, 0, side, side)).resize((224, 224), Image.LANCZOS)
    photos.append(im)
photos[0].save(f"{out}/photo224.png")


def pam(array):
    h, w = array.shape[:2]
    depth = 1 if array.ndim == 2 else array.shape[2]
    tupltype = {1: "GRAYSCALE", 3: "RGB"}[depth]
    header = f"P7\nWIDTH {w}\nHEIGHT {h}\nDEPTH {depth}\nMAXVAL 255\nTUPLTYPE {tupltype}\nENDHDR\n"
    return header.encode() + array.astype(np.uint8).tobytes()


def write_stream(path, frames, encode):
    with open(path, "wb") as f:
        for frame in frames:
            f.write(encode(frame))
    with open(path + ".count", "w") as f:
        f.write(str(len(frames)))


def png(im):
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    return buf.getvalue()


frames = [photos[i % len(photos)].rotate(0) for i in range(n(200))]
write_stream(f"{out}/photos224.png", frames, png)
write_stream(f"{out}/photos224.pam", [np.asarray(f) for f in frames] * 10, pam)
small = [np.asarray(p.convert("L").resize((28, 28), Image.BOX)) for p in photos]
write_stream(f"{out}/gray28.pam", [small[i % len(small)] for i in range(n(20000))], pam)


# Fashion-MNIST test digits (Debian's dataset-fashion-mnist), when installed.
fashion = sys.argv[3] if len(sys.argv) > 3 else "/usr/share/datasets/fashion-mnist"
idx = f"{fashion}/t10k-images-idx3-ubyte.gz"
if os.path.exists(idx):
    with gzip.open(idx) as f:
        raw = f.read()
    count = int.from_bytes(raw[4:8], "big")
    digits = np.frombuffer(raw, np.uint8, count=count * 784, offset=16).reshape(count, 28, 28)
    write_stream(f"{out}/fashion.pam", list(digits[:n(10000)]), pam)
    write_stream(f"{out}/fashion.png", [Image.fromarray(d) for d in digits[:n(5000)]], png)

# 320x160 RGB observations with height maps, by path (the record stream row).
os.makedirs(f"{out}/rec/rgb", exist_ok=True)
os.makedirs(f"{out}/rec/depth", exist_ok=True)
wide = [np.asarray(p.resize((320, 160), Image.BILINEAR)) for p in photos]
yy, xx = np.mgrid[0:160, 0:320]
with open(f"{out}/rec/records.jsonl", "w") as records:
    for i in range(n(200)):
        rgb = np.roll(wide[i % len(wide)], 7 * i, axis=1)
        Image.fromarray(rgb).save(f"{out}/rec/rgb/{i:04d}.png")
        height = (0.001 * ((xx + 5 * i) % 320) + 0.0005 * yy).astype("<f4")
        with open(f"{out}/rec/depth/{i:04d}.pfm", "wb") as f:
            f.write(b"Pf\n320 160\n-1.0\n" + np.flipud(height).tobytes())
        records.write(json.dumps({"image": f"rgb/{i:04d}.png", "height": f"depth/{i:04d}.pfm",
                                  "action": {"pick": [10 + i % 300, 20 + i % 140]}}) + "\n")
with open(f"{out}/rec/records.jsonl.count", "w") as f:
    f.write(str(n(200)))
