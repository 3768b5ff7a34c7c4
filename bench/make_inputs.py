#!/usr/bin/python3
"""Makes the inputs of bench/run.sh from Debian's sample photos: a 224x224 PNG photo, streams of
224x224 photos as concatenated PNG and PAM, and 28x28 grey frames (the size of Fashion-MNIST digits) as PAM.
Usage: make_inputs.py SKIMAGE_DATA_DIR OUT_DIR"""
import io
import sys

import numpy as np
from PIL import Image

data, out = sys.argv[1], sys.argv[2]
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


frames = [photos[i % len(photos)].rotate(0) for i in range(200)]
write_stream(f"{out}/photos224.png", frames, png)
write_stream(f"{out}/photos224.pam", [np.asarray(f) for f in frames] * 10, pam)
small = [np.asarray(p.convert("L").resize((28, 28), Image.BOX)) for p in photos]
write_stream(f"{out}/gray28.pam", [small[i % len(small)] for i in range(20000)], pam)
