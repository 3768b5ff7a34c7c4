#!/usr/bin/python3
"""Fixtures and independent oracles for the record-stream CLI tests (tests/cli/records_*.sh).

  records_fixture.py make DIR
      DIR/rgb/000K.png     chelsea.png cut to 225x225 and turned by K quarter turns (np.rot90)
      DIR/depth/000K.pfm   a height map of the same size, turned the same way
      DIR/wide/000K.png    coffee.png cut to 320x160, turned by K half turns
      DIR/records.jsonl    one record per K = 0..3: {"id", "image", "height", "action", "z"}
                           with the action's pick point turned with its image
      DIR/wide.jsonl       the same for the 320x160 images (no height)
  records_fixture.py check DIR OUT OUT.jsonl
      checks eq-canon --records output against numpy: every canonical image is np.rot90 of its
      input by the recorded element, identical for all turned copies, the heights turned the
      same way, the picks mapped to one canonical point, the fields in their order.

Nothing here uses eq-tools: np.rot90 and the hand-derived point map are the oracles.
"""
import json
import os
import sys

import numpy as np
from PIL import Image

DATA = "/usr/lib/python3/dist-packages/skimage/data"
PICK = (40.0, 17.0)  # (x, y) in the upright 225x225 image


def write_pfm(path, array):
    h, w = array.shape
    with open(path, "wb") as f:
        f.write(b"Pf\n%d %d\n-1.0\n" % (w, h))
        f.write(np.flipud(array).astype("<f4").tobytes())


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts = data.split(b"\n", 3)
    assert parts[0] == b"Pf", parts[0]
    w, h = map(int, parts[1].split())
    scale = float(parts[2])
    dtype = "<f4" if scale < 0 else ">f4"
    return np.flipud(np.frombuffer(parts[3], dtype=dtype, count=w * h).reshape(h, w))


def turn_point(p, side, k):
    """(x, y) under k counter-clockwise quarter turns of a side x side image, as np.rot90 turns
    pixels: (x, y) -> (y, side - 1 - x)."""
    x, y = p
    for _ in range(k % 4):
        x, y = y, side - 1 - x
    return (x, y)


def make(folder):
    for sub in ("rgb", "depth", "wide"):
        os.makedirs(os.path.join(folder, sub), exist_ok=True)
    photo = np.asarray(Image.open(f"{DATA}/chelsea.png").convert("RGB"))[:225, 100:325]
    yy, xx = np.mgrid[0:225, 0:225]
    height = (0.01 * xx + 0.002 * yy * yy / 225.0 + (xx > 150) * 0.5).astype(np.float32)
    wide = np.asarray(Image.open(f"{DATA}/coffee.png").convert("RGB"))[:160, :320]
    with open(os.path.join(folder, "records.jsonl"), "w") as rec, \
            open(os.path.join(folder, "wide.jsonl"), "w") as wrec:
        for k in range(4):
            Image.fromarray(np.ascontiguousarray(np.rot90(photo, k))).save(f"{folder}/rgb/000{k}.png")
            write_pfm(f"{folder}/depth/000{k}.pfm", np.ascontiguousarray(np.rot90(height, k)))
            pick = turn_point(PICK, 225, k)
            rec.write(json.dumps({"id": k, "image": f"rgb/000{k}.png", "height": f"depth/000{k}.pfm",
                                  "action": {"pick": list(pick), "gripper": 1}, "z": "keep"}) + "\n")
            Image.fromarray(np.ascontiguousarray(np.rot90(wide, 2 * (k % 2)))).save(
                f"{folder}/wide/000{k}.png")
            wrec.write(json.dumps({"image": f"wide/000{k}.png", "k": k}) + "\n")


def fail(message):
    print("FAIL " + message)
    sys.exit(1)


def check(folder, out, out_jsonl):
    with open(out_jsonl) as f:
        records = [json.loads(line) for line in f]
    if len(records) != 4:
        fail(f"{len(records)} output records, not 4")
    canon = None
    elements = []
    for k, r in enumerate(records):
        if list(r.keys()) != ["id", "image", "height", "action", "z", "eq"]:
            fail(f"record {k}: keys {list(r.keys())}")
        if r["id"] != k or r["z"] != "keep" or r["action"]["gripper"] != 1:
            fail(f"record {k}: unknown fields changed: {r}")
        if r["image"] != f"rgb/000{k}.png" or r["height"] != f"depth/000{k}.pfm":
            fail(f"record {k}: output names {r['image']} {r['height']}")
        e = r["eq"]["element"]
        elements.append(e)
        rgb_in = np.asarray(Image.open(f"{folder}/rgb/000{k}.png"))
        rgb_out = np.asarray(Image.open(f"{out}/rgb/000{k}.png"))
        if not np.array_equal(rgb_out, np.rot90(rgb_in, e)):
            fail(f"record {k}: the canonical image is not np.rot90(input, {e})")
        h_in = read_pfm(f"{folder}/depth/000{k}.pfm")
        h_out = read_pfm(f"{out}/depth/000{k}.pfm")
        if not np.array_equal(h_out, np.rot90(h_in, e)):
            fail(f"record {k}: the canonical height is not np.rot90(height, {e})")
        if canon is None:
            canon = rgb_out
        elif not np.array_equal(canon, rgb_out):
            fail(f"record {k}: the canonical image differs from record 0's")
        want = turn_point(turn_point(PICK, 225, k), 225, e)
        got = r["action"]["pick"]
        if abs(got[0] - want[0]) > 1e-9 or abs(got[1] - want[1]) > 1e-9:
            fail(f"record {k}: canonical pick {got}, want {want}")
    for k, e in enumerate(elements):
        if e != (elements[0] - k) % 4:
            fail(f"elements {elements}: not e_k = e_0 - k mod 4")
    print("ok: elements", elements)


if __name__ == "__main__":
    if sys.argv[1] == "make":
        make(sys.argv[2])
    elif sys.argv[1] == "check":
        check(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit("usage: records_fixture.py make DIR | check DIR OUT OUT.jsonl")
