#!/usr/bin/python3
"""The Python way, for bench/run.sh: the job eq-canon does, written as a user would with numpy and
OpenCV's Python module (Debian's python3-opencv; torch for the CNN row).

For each frame: decode, take the C4 orbit (np.rot90 on the square canvas), score every element
with a simple first-moment scorer (the centroid's offset from the centre, upwards, in canvas
widths: eq-canon's built-in scorer, computed naively per element), take the argmax, encode the
canonical image in the input's format and write it, with one JSON line per frame.

  reference.py stream FILE OUT JSONL [-j N]     a concatenated PNG or PAM stream
  reference.py records FILE ROOT OUTDIR [-j N]  JSON Lines {"image", "height"}; writes
                                                OUTDIR/<image>, OUTDIR/<height>, records on stdout
  reference.py one FILE OUT JSONL               one image (the whole-process latency row)
  reference.py cnn FILE OUT JSONL MODEL.onnx {dnn|torch}
                                                the same with a CNN scoring the orbit in one batch
-j N runs N worker processes (multiprocessing, output in input order).
"""
import json
import sys
import time

import cv2
import numpy as np

cv2.setNumThreads(1)


def split_stream(data):
    """Yields (format, bytes) for each frame of a concatenated PNG or PAM stream."""
    pos = 0
    n = len(data)
    while pos < n:
        if data.startswith(b"\x89PNG", pos):
            end = pos + 8
            while True:
                length = int.from_bytes(data[end:end + 4], "big")
                kind = data[end + 4:end + 8]
                end += 12 + length
                if kind == b"IEND":
                    break
            yield "png", data[pos:end]
            pos = end
        elif data.startswith(b"P7", pos):
            hdr_end = data.index(b"ENDHDR\n", pos) + 7
            fields = dict(line.split(b" ", 1) for line in data[pos + 3:hdr_end - 7].split(b"\n") if b" " in line)
            w, h, d = int(fields[b"WIDTH"]), int(fields[b"HEIGHT"]), int(fields[b"DEPTH"])
            end = hdr_end + w * h * d
            yield "pam", data[pos:end]
            pos = end
        else:
            raise SystemExit("reference.py: unknown frame at byte %d" % pos)


def decode(fmt, blob):
    if fmt == "png":
        image = cv2.imdecode(np.frombuffer(blob, np.uint8), cv2.IMREAD_UNCHANGED)
        return image  # BGR order; the scorer sums channels, so the order does not matter
    hdr_end = blob.index(b"ENDHDR\n") + 7
    fields = dict(line.split(b" ", 1) for line in blob[3:hdr_end - 7].split(b"\n") if b" " in line)
    w, h, d = int(fields[b"WIDTH"]), int(fields[b"HEIGHT"]), int(fields[b"DEPTH"])
    a = np.frombuffer(blob, np.uint8, count=w * h * d, offset=hdr_end).reshape(h, w, d)
    return a[:, :, 0] if d == 1 else a


def encode(fmt, image):
    if fmt == "png":
        return cv2.imencode(".png", image)[1].tobytes()
    h, w = image.shape[:2]
    d = 1 if image.ndim == 2 else image.shape[2]
    kind = {1: "GRAYSCALE", 3: "RGB"}[d]
    header = f"P7\nWIDTH {w}\nHEIGHT {h}\nDEPTH {d}\nMAXVAL 255\nTUPLTYPE {kind}\nENDHDR\n"
    return header.encode() + np.ascontiguousarray(image).tobytes()


def to_square(image):
    h, w = image.shape[:2]
    side = max(h, w)
    if h == w:
        return image
    canvas = np.zeros((side, side) + image.shape[2:], image.dtype)
    y, x = (side - h) // 2, (side - w) // 2
    canvas[y:y + h, x:x + w] = image
    return canvas


def moment_score(element):
    intensity = element.astype(np.float64)
    if intensity.ndim == 3:
        intensity = intensity.sum(axis=2)
    mass = intensity.sum()
    if mass == 0:
        return 0.0
    side = intensity.shape[1]
    ys = np.arange(intensity.shape[0], dtype=np.float64) - (intensity.shape[0] - 1) / 2
    cy = (intensity.sum(axis=1) * ys).sum() / mass
    return -cy / side


def canonicalize(image):
    orbit = [np.rot90(to_square(image), k) for k in range(4)]
    scores = [moment_score(e) for e in orbit]
    best = int(np.argmax(scores))
    return orbit[best], {"element": best, "scores": scores}


def stream_job(item):
    fmt, blob = item
    canonical, record = canonicalize(decode(fmt, blob))
    return encode(fmt, canonical), json.dumps(record)


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    kind, dims, scale, rest = data.split(b"\n", 3)
    w, h = map(int, dims.split())
    return np.flipud(np.frombuffer(rest, "<f4", count=w * h).reshape(h, w))


def write_pfm(path, array):
    h, w = array.shape
    with open(path, "wb") as f:
        f.write(b"Pf\n%d %d\n-1.0\n" % (w, h))
        f.write(np.flipud(array).astype("<f4").tobytes())


RECORD_ARGS = {}


def record_job(line):
    import os
    root, out = RECORD_ARGS["root"], RECORD_ARGS["out"]
    record = json.loads(line)
    image = cv2.imread(os.path.join(root, record["image"]), cv2.IMREAD_UNCHANGED)
    canonical, eq = canonicalize(image)
    height = np.rot90(to_square(read_pfm(os.path.join(root, record["height"]))), eq["element"])
    os.makedirs(os.path.dirname(os.path.join(out, record["image"])), exist_ok=True)
    os.makedirs(os.path.dirname(os.path.join(out, record["height"])), exist_ok=True)
    cv2.imwrite(os.path.join(out, record["image"]), canonical)
    write_pfm(os.path.join(out, record["height"]), np.ascontiguousarray(height))
    record["eq"] = eq
    return json.dumps(record)


def jobs_arg(argv):
    return int(argv[argv.index("-j") + 1]) if "-j" in argv else 1


def run(items, job, jobs, emit):
    if jobs == 1:
        for item in items:
            emit(job(item))
        return
    import multiprocessing
    with multiprocessing.Pool(jobs) as pool:
        for result in pool.imap(job, items, chunksize=16):
            emit(result)


def cnn_scores(net, kind, orbit):
    batch = np.stack([e.astype(np.float32) / 255.0 for e in orbit])[:, None, :, :]
    if kind == "dnn":
        net.setInput(batch)
        return net.forward().reshape(len(orbit), -1)[:, 0]
    import torch
    with torch.no_grad():
        return net(torch.from_numpy(batch)).numpy().reshape(len(orbit), -1)[:, 0]


def main(argv):
    start = time.perf_counter()  # after the imports: the figure is the work alone
    try:
        work(argv)
    finally:
        sys.stderr.write("reference.py: elapsed %.6f\n" % (time.perf_counter() - start))


def work(argv):
    mode = argv[1]
    if mode in ("stream", "one"):
        with open(argv[2], "rb") as f:
            items = list(split_stream(f.read())) if mode == "stream" else [("png", f.read())]
        with open(argv[3], "wb") as out, open(argv[4], "w") as jsonl:
            def emit(result):
                out.write(result[0])
                jsonl.write(result[1] + "\n")
            run(items, stream_job, jobs_arg(argv), emit)
    elif mode == "records":
        RECORD_ARGS.update(root=argv[3], out=argv[4])
        with open(argv[2]) as f:
            lines = [line for line in f if line.strip()]
        run(lines, record_job, jobs_arg(argv), lambda line: sys.stdout.write(line + "\n"))
    elif mode == "cnn":
        kind = argv[6]
        if kind == "dnn":
            net = cv2.dnn.readNetFromONNX(argv[5])
        else:
            raise SystemExit("reference.py: the torch row needs the model's torch definition")
        with open(argv[2], "rb") as f:
            items = list(split_stream(f.read()))
        with open(argv[3], "wb") as out, open(argv[4], "w") as jsonl:
            for fmt, blob in items:
                image = decode(fmt, blob)
                orbit = [np.rot90(to_square(image), k) for k in range(4)]
                scores = cnn_scores(net, kind, orbit)
                best = int(np.argmax(scores))
                out.write(encode(fmt, orbit[best]))
                jsonl.write(json.dumps({"element": best, "scores": scores.tolist()}) + "\n")
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
