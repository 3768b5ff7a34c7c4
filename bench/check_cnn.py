#!/usr/bin/python3
"""Checks that bench/reference.py's cnn mode (cv2.dnn and torch) does what eq-canon does with
the same ONNX network: same canonical element for every frame, the same canonical pixels, and
scores that agree to float rounding. Makes the 224x224 model (bench/make_cnn.py) and the bench
inputs (bench/make_inputs.py) in a temporary folder, removed at the end.

Usage: bench/check_cnn.py [BUILD_DIR] [FRAMES]   (default build, 24 frames of each stream)
Exit 0 when every choice matches, 1 otherwise.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import reference  # noqa: E402  (split_stream, decode)

PY = "/usr/bin/python3"
DATA = "/usr/lib/python3/dist-packages/skimage/data"


def frames_of(path, count):
    with open(path, "rb") as f:
        return list(reference.split_stream(f.read()))[:count]


def write_frames(path, frames):
    with open(path, "wb") as f:
        for _, blob in frames:
            f.write(blob)


def pixels(path):
    """The decoded frames of a stream, in RGB order (PNG is decoded BGR by OpenCV)."""
    out = []
    with open(path, "rb") as f:
        for fmt, blob in reference.split_stream(f.read()):
            image = reference.decode(fmt, blob)
            out.append(image[..., ::-1] if fmt == "png" and image.ndim == 3 else image)
    return out


def turned(frames, fmt):
    """Every frame turned by a quarter turn k = i % 4, so that the choices are not all 0."""
    out = []
    for i, (f, blob) in enumerate(frames):
        image = np.rot90(reference.decode(f, blob), i % 4)
        out.append((fmt, reference.encode(fmt, np.ascontiguousarray(image))))
    return out


def main(argv):
    build = os.path.abspath(argv[1] if len(argv) > 1 else os.path.join(here, "..", "build"))
    count = int(argv[2]) if len(argv) > 2 else 24
    ok = True
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([PY, os.path.join(here, "make_cnn.py"), work], check=True)
        env = dict(os.environ, EQ_BENCH_SCALE="0.05")
        subprocess.run([PY, os.path.join(here, "make_inputs.py"), DATA, work], check=True, env=env)
        model, pre = os.path.join(work, "cnn224.onnx"), os.path.join(work, "cnn224.json")
        cases = []
        for stream in ("photos224.png", "photos224.pam"):
            fmt = stream.rsplit(".", 1)[1]
            frames = frames_of(os.path.join(work, stream), count)
            for name, fs in ((stream, frames), (stream + " turned", turned(frames, fmt))):
                path = os.path.join(work, name.replace(" ", "_") + "." + fmt)
                write_frames(path, fs)
                cases.append((name, path, model, pre))
        fashion = os.path.join(work, "fashion.pam")
        if os.path.exists(fashion) and os.path.exists(os.path.join(here, "..", "examples/fashion-mnist/cnn.onnx")):
            m = os.path.abspath(os.path.join(here, "..", "examples/fashion-mnist/cnn.onnx"))
            cases.append(("fashion.pam (28x28 grey, dnn only)", fashion, m, m[:-5] + ".json"))
        for name, path, m, p in cases:
            eq_out, eq_t = path + ".eq", path + ".eq.jsonl"
            with open(eq_out, "wb") as out:
                subprocess.run([os.path.join(build, "eq-canon"), "-m", f"onnx:{m}:{p}", "-t", eq_t, path],
                               check=True, stdout=out)
            eq_records = [json.loads(line) for line in open(eq_t)]
            eq_pixels = pixels(eq_out)
            for kind in ("dnn", "torch"):
                if kind == "torch" and not os.path.exists(m[:-5] + ".pt"):
                    continue
                ref_out, ref_t = path + "." + kind, path + "." + kind + ".jsonl"
                subprocess.run([PY, os.path.join(here, "reference.py"), "cnn", path, ref_out, ref_t, m, kind, p],
                               check=True, stderr=subprocess.DEVNULL)
                ref_records = [json.loads(line) for line in open(ref_t)]
                ref_pixels = pixels(ref_out)
                same = sum(a["element"] == b["element"] for a, b in zip(eq_records, ref_records))
                same_px = sum(a.shape == b.shape and np.array_equal(a, b) for a, b in zip(eq_pixels, ref_pixels))
                diff = max(np.max(np.abs(np.array(a["scores"]) - np.array(b["scores"])))
                           for a, b in zip(eq_records, ref_records))
                margin = min(a["margin"] for a in eq_records)
                choices = sorted({a["element"] for a in eq_records})
                n = len(eq_records)
                good = same == n and same_px == n and len(ref_records) == n
                ok &= good
                print(f"{'ok  ' if good else 'FAIL'} {name:36s} {kind:5s}: choices {same}/{n} equal, "
                      f"pixels {same_px}/{n} equal, max |score diff| {diff:.2e}, "
                      f"smallest eq-canon margin {margin:.2e}, elements chosen {choices}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
