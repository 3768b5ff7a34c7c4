#!/usr/bin/python3
"""Writes the seed corpus of the libFuzzer targets: tests/fuzz/corpus/<target>/<name>.

Seeds are small, valid inputs of every kind a target reads (crops of python3-skimage's sample
photos in each format, records, schemas, record streams) plus a few near misses. They are
committed; run this script again only to change them:
    /usr/bin/python3 tests/fuzz/make_corpus.py
It writes deterministic bytes (fixed crops, no timestamps), so a second run changes nothing.
"""
import io
import json
import os
import shutil
import struct
import sys
import zlib

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")
SKIMAGE = "/usr/lib/python3/dist-packages/skimage/data"


def photo(name, x, y, w, h):
    """A w x h crop of a skimage sample photo, as a numpy array."""
    return np.asarray(Image.open(os.path.join(SKIMAGE, name)))[y:y + h, x:x + w].copy()


def png(array, mode=None, **params):
    out = io.BytesIO()
    Image.fromarray(array, mode).save(out, "PNG", **params)
    return out.getvalue()


def png16(array):
    """A 16-bit gray or RGB PNG written by hand (PIL writes 16-bit gray only)."""
    h, w = array.shape[:2]
    channels = 1 if array.ndim == 2 else array.shape[2]
    color = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    raw = b"".join(b"\0" + array[r].astype(">u2").tobytes() for r in range(h))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xffffffff))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, color, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def palette_png(array, transparent):
    """A 4-colour palette PNG, with a tRNS chunk (transparency) when `transparent`."""
    image = Image.fromarray(array).convert("P", palette=Image.ADAPTIVE, colors=4)
    out = io.BytesIO()
    image.save(out, "PNG", **({"transparency": 1} if transparent else {}))
    return out.getvalue()


def jpeg(array, quality=90):
    out = io.BytesIO()
    Image.fromarray(array).save(out, "JPEG", quality=quality)
    return out.getvalue()


def pnm(array, maxval=255):
    h, w = array.shape[:2]
    magic = b"P5" if array.ndim == 2 else b"P6"
    sample = ">u2" if maxval > 255 else "u1"
    return b"%s\n%d %d\n%d\n" % (magic, w, h, maxval) + array.astype(sample).tobytes()


def pam(array, tupltype, maxval=255):
    h, w = array.shape[:2]
    depth = 1 if array.ndim == 2 else array.shape[2]
    sample = ">u2" if maxval > 255 else "u1"
    head = b"P7\nWIDTH %d\nHEIGHT %d\nDEPTH %d\nMAXVAL %d\nTUPLTYPE %s\nENDHDR\n" % (
        w, h, depth, maxval, tupltype)
    return head + array.astype(sample).tobytes()


def pfm(array):
    h, w = array.shape[:2]
    magic = b"Pf" if array.ndim == 2 else b"PF"
    return b"%s\n%d %d\n-1.0\n" % (magic, w, h) + np.flipud(array).astype("<f4").tobytes()


def plain(array, magic):
    h, w = array.shape[:2]
    if magic == b"P1":
        body = "\n".join(" ".join("1" if v < 128 else "0" for v in row) for row in array)
        return b"P1\n# a comment\n%d %d\n" % (w, h) + body.encode() + b"\n"
    maxval = b"\n255" if magic in (b"P2", b"P3") else b""
    flat = array.reshape(h, -1)
    body = "\n".join(" ".join(str(int(v)) for v in row) for row in flat)
    return b"%s\n%d %d%s\n" % (magic, w, h, maxval) + body.encode() + b"\n"


def pbm_raw(array):
    h, w = array.shape[:2]
    bits = np.packbits(array < 128, axis=1)
    return b"P4\n%d %d\n" % (w, h) + bits.tobytes()


def images():
    """Single images of every native format, odd sizes included."""
    rgb = photo("chelsea.png", 200, 100, 5, 3)
    gray = photo("camera.png", 250, 100, 3, 5)
    rgba = photo("astronaut.png", 220, 120, 4, 4)
    rgba = np.dstack([rgba, np.arange(16, dtype=np.uint8).reshape(4, 4) * 16])
    one = photo("coins.png", 10, 10, 1, 1)
    wide16 = photo("camera.png", 0, 0, 6, 2).astype(np.uint16) * 257
    seeds = {
        "rgb.png": png(rgb),
        "gray.png": png(gray),
        "rgba.png": png(rgba),
        "gray_alpha.png": png(np.dstack([gray, gray[::-1]]), "LA"),
        "one.png": png(one),
        "palette.png": palette_png(rgb, transparent=False),
        "palette_trns.png": palette_png(rgb, transparent=True),
        "gray16.png": png16(wide16),
        "rgb16.png": png16(np.dstack([wide16, wide16[::-1], wide16[:, ::-1]])),
        "rgb.jpg": jpeg(photo("chelsea.png", 100, 100, 16, 8)),
        "gray.jpg": jpeg(photo("camera.png", 100, 100, 8, 8)),
        "gray.pgm": pnm(gray),
        "rgb.ppm": pnm(rgb),
        "rgb16.ppm": pnm(rgb.astype(np.uint16) * 257, 65535),
        "maxval7.pgm": pnm(gray // 37, 7),
        "gray.pam": pam(gray, b"GRAYSCALE"),
        "gray_alpha.pam": pam(np.dstack([gray, gray]), b"GRAYSCALE_ALPHA"),
        "rgb.pam": pam(rgb, b"RGB"),
        "rgba.pam": pam(rgba, b"RGB_ALPHA"),
        "rgba16.pam": pam(rgba.astype(np.uint16) * 257, b"RGB_ALPHA", 65535),
        "gray.pfm": pfm(gray.astype(np.float32) / 255),
        "rgb.pfm": pfm(rgb.astype(np.float32) / 255),
        "plain.pbm": plain(gray, b"P1"),
        "plain.pgm": plain(gray, b"P2"),
        "plain.ppm": plain(rgb, b"P3"),
        "raw.pbm": pbm_raw(gray),
    }
    return seeds


def streams(single):
    """Frame streams: concatenations, whitespace between netpbm frames, cut-off frames."""
    s = single
    return {
        "png_png.stream": s["rgb.png"] + s["gray.png"],
        "pam_pam_pam.stream": s["rgb.pam"] + s["rgba.pam"] + s["gray.pam"],
        "mixed.stream": s["gray.pgm"] + b"\n\n" + s["rgb.png"] + s["rgb.pfm"] + s["rgba16.pam"],
        "pnm_then_jpeg.stream": s["rgb.ppm"] + s["rgb.jpg"],
        "cut_pam.stream": s["rgb.pam"] + s["rgb.pam"][:-5],
        "cut_png.stream": s["rgb.png"] + s["rgb.png"][:30],
        "cut_header.stream": s["gray.pgm"] + b"P",
    }


def records():
    c4 = {"group": "C4", "element": 1, "g_est": 3, "angle": 1.5707963267948966,
          "angle_deg": 90.0, "mirror": False, "input_size": [5, 3], "canonical_size": [5, 5],
          "canvas": "square", "fill": 0, "interpolation": "bilinear", "disk_mask": False,
          "exact": True, "to_canonical": [[0, 1, 1], [-1, 0, 4]],
          "from_canonical": [[0, -1, 4], [1, 0, -1]], "scorer": "moments",
          "scores": [0.1, 0.9, 0.2, 0.3], "margin": 0.6, "ambiguous": False,
          "tie_tolerance": 1e-6}
    d4 = dict(c4, group="D4", element=5, g_est=5, mirror=True, angle=1.5707963267948966,
              to_canonical=[[0, -1, 4], [-1, 0, 4]], from_canonical=[[0, -1, 4], [-1, 0, 4]],
              scores=[0.1, 0.2, 0.3, 0.4, 0.5, 0.9, 0.6, 0.7], margin=0.2, note={"frame": 7})
    c1 = dict(c4, group="C1", element=0, g_est=0, angle=0.0, angle_deg=0.0,
              input_size=[3, 3], canonical_size=[3, 3], to_canonical=[[1, 0, 0], [0, 1, 0]],
              from_canonical=[[1, 0, 0], [0, 1, 0]], scores=[0.5], margin=None)
    return {name: json.dumps(r).encode() for name, r in
            {"c4.json": c4, "d4_extra.json": d4, "c1.json": c1}.items()}


def schemas():
    """Mode byte (even: schema JSON, odd: tab-separated shorthands), schema, '\\n', action."""
    pick = {"fields": [{"path": "/pick", "type": "pixel_point"},
                       {"path": "/place", "type": "pixel_point", "order": "yx"},
                       {"path": "/push", "type": "pixel_vector"},
                       {"path": "/angle", "type": "planar_angle", "units": "deg", "sense": "ccw"},
                       {"path": "/steps/*/xy", "type": "pixel_point"},
                       {"path": "/flat", "type": "pixel_point", "slice": [0, 2]},
                       {"path": "/flat", "type": "planar_angle", "slice": [2, 3]},
                       {"path": "/gripper", "type": "invariant"}],
            "name": "pick"}
    action = {"pick": [40, 12], "place": [3, 4], "push": [1.5, -2], "angle": 30,
              "steps": [{"xy": [1, 2]}, {"xy": [3, 4]}], "flat": [1, 2, 0.5], "gripper": 1}
    shorthands = "\t".join(["/pick=pixel_point", "/angle=planar_angle,units=deg,wrap=[-180,180]",
                            "/place=pixel_point,order=yx", "/gripper=invariant"])
    simple = {"pick": [1, 2], "angle": 10, "place": [5, 6], "gripper": 0}
    return {
        "schema.bin": b"\0" + json.dumps(pick).encode() + b"\n" + json.dumps(action).encode(),
        "shorthand.bin": b"\1" + shorthands.encode() + b"\n" + json.dumps(simple).encode(),
        "minimal.bin": b"\0" + b'{"fields":[]}\n{}',
    }


def json_lines(recs):
    lines = b"\n".join(recs.values()) + b"\n"
    return {
        "records.jsonl": lines,
        "blank_lines.jsonl": b"\n  \n" + lines + b"\r\n\n",
        "scores.jsonl": b'{"scores":[0.1,0.2,0.3,0.4]}\n[1,2,3]\n"text"\n3.5\nnull\n',
        "unicode.jsonl": '{"name":"caf\\u00e9 \u00e9\u20ac","x":[1e308,-0.0,1e-320]}\n'.encode(),
    }


def write(target, seeds):
    folder = os.path.join(CORPUS, target)
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    for name, data in sorted(seeds.items()):
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)


def main():
    single = images()
    recs = records()
    write("fuzz_decode_image", single)
    write("fuzz_frame_reader", dict(single, **streams(single)))
    write("fuzz_record", recs)
    write("fuzz_action_schema", schemas())
    write("fuzz_json_lines", json_lines(recs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
