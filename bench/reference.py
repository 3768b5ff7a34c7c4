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
  reference.py cnn FILE OUT JSONL MODEL.onnx {dnn|torch} [PRE.json] [-j N]
                                                the same with a CNN scoring the orbit in one batch:
                                                dnn runs MODEL.onnx with cv2.dnn; torch runs the
                                                network of bench/make_cnn.py (Cnn224) with the
                                                weights of MODEL.pt (the state_dict beside it).
                                                Both apply the pre-processing of PRE.json (default
                                                MODEL.json; eq(7)) as eq-canon does: samples times
                                                scale, alpha dropped, grey/RGB/BGR, resize to
                                                input_size, (v - mean[c]) / std[c], NCHW.
-j N runs N worker processes (multiprocessing, output in input order); every process runs
OpenCV (and torch) on one thread.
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


CNN = {}  # per process: "kind", "model", "pre" (the pre-processing file), "net" (loaded lazily)


def cnn_net():
    """The network of this process, loaded on first use (so that -j N workers load their own)."""
    if "net" not in CNN:
        model, kind = CNN["model"], CNN["kind"]
        if kind == "dnn":
            net = cv2.dnn.readNetFromONNX(model)
            net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
            net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
        else:
            import os
            import torch
            weights = os.path.splitext(model)[0] + ".pt"
            if not os.path.exists(weights):
                raise SystemExit("reference.py: the torch row needs %s (the state_dict of "
                                 "bench/make_cnn.py's Cnn224)" % weights)
            sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
            from make_cnn import Cnn224
            torch.set_num_threads(1)
            net = Cnn224()
            net.load_state_dict(torch.load(weights))
            net.eval()
        CNN["net"] = net
    return CNN["net"]


def keep_heap():
    """Asks glibc's malloc to serve blocks up to 32 MB from the heap and keep its top (up to
    256 MB) instead of giving it back after every frame (M_MMAP_THRESHOLD, M_TRIM_THRESHOLD,
    M_TOP_PAD). Without it, torch's few-MB activations are returned to the kernel and
    faulted in again on every forward pass: on the 224x224 PAM stream, torch took 5 times as
    long (16.7 s against 2.9 s for 400 frames, most of it system time), which measures the
    allocator, not torch. cv2.dnn gains a little from it too. Set before -j N forks."""
    import ctypes
    try:
        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD: activations from the heap, not mmap
        libc.mallopt(-1, 256 << 20)  # M_TRIM_THRESHOLD: and the heap not trimmed after each
        libc.mallopt(-2, 64 << 20)  # M_TOP_PAD
    except (OSError, AttributeError):
        pass


def cnn_input(fmt, orbit):
    """The (N, C, H, W) float32 batch of an orbit, pre-processed as eq-canon does
    (lib/eq/score/onnx_preprocessing.cpp): samples * scale, alpha dropped, grey or colour in the
    file's channel order, resized to input_size, then (v - mean[c]) / std[c]."""
    pre = CNN["pre"]
    x = np.stack(orbit)  # (N, H, W) or (N, H, W, C): the file's samples
    scale = pre.get("scale", {np.dtype(np.uint8): 1 / 255, np.dtype(np.uint16): 1 / 65535}.get(x.dtype, 1.0))
    if x.ndim == 4 and x.shape[3] == 2:
        x = x[..., 0]  # grey + alpha
    elif x.ndim == 4:
        x = x[..., 2::-1] if fmt == "png" else x[..., :3]  # RGB order (imdecode gives BGR), no alpha
    x = x[:, None] if x.ndim == 3 else x.transpose(0, 3, 1, 2)
    x = np.ascontiguousarray(x, np.float32)  # NCHW
    x *= np.float32(scale)
    channels = pre["channels"]
    if channels in ("grey", "gray") and x.shape[1] == 3:
        x = (0.299 * x[:, 0] + 0.587 * x[:, 1] + 0.114 * x[:, 2]).astype(np.float32)[:, None]
    elif channels not in ("grey", "gray") and x.shape[1] == 1:
        x = np.repeat(x, 3, axis=1)
    if channels == "bgr":
        x = np.ascontiguousarray(x[:, ::-1])
    w, h = pre.get("input_size", (x.shape[3], x.shape[2]))
    if (h, w) != x.shape[2:]:
        interp = {"area": cv2.INTER_AREA, "linear": cv2.INTER_LINEAR,
                  "nearest": cv2.INTER_NEAREST}[pre.get("resize", "area")]
        x = np.stack([[cv2.resize(plane, (w, h), interpolation=interp) for plane in e] for e in x])
    c = x.shape[1]

    def per_channel(key, fallback):
        v = pre.get(key, fallback)
        v = v if isinstance(v, list) else [v]
        return np.array(v * c if len(v) == 1 else v, np.float64).reshape(1, c, 1, 1)

    std, mean = per_channel("std", 1.0), per_channel("mean", 0.0)
    x *= (1 / std).astype(np.float32)
    x -= (mean / std).astype(np.float32)
    return x


def cnn_scores(fmt, orbit):
    net = cnn_net()
    batch = cnn_input(fmt, orbit)
    if CNN["kind"] == "dnn":
        net.setInput(batch)
        out = net.forward(CNN["pre"]["output"]) if "output" in CNN["pre"] else net.forward()
        return out.reshape(len(orbit), -1)[:, 0].astype(np.float64)
    import torch
    with torch.no_grad():
        return net(torch.from_numpy(batch)).numpy().reshape(len(orbit), -1)[:, 0].astype(np.float64)


def cnn_job(item):
    fmt, blob = item
    canvas = to_square(decode(fmt, blob))
    orbit = [np.rot90(canvas, k) for k in range(4)]
    scores = cnn_scores(fmt, orbit)
    best = int(np.argmax(scores))
    return encode(fmt, orbit[best]), json.dumps({"element": best, "scores": scores.tolist()})


def main(argv):
    if argv[1:2] == ["cnn"] and argv[6:7] == ["torch"]:
        import torch  # noqa: F401 (an import too, not the work)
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
        rest = [a for i, a in enumerate(argv[7:]) if a != "-j" and (i == 0 or argv[7:][i - 1] != "-j")]
        kind = argv[6]
        if kind not in ("dnn", "torch"):
            raise SystemExit(__doc__)
        model = argv[5]
        import os
        with open(rest[0] if rest else os.path.splitext(model)[0] + ".json") as f:
            CNN.update(kind=kind, model=model, pre=json.load(f))
        keep_heap()
        with open(argv[2], "rb") as f:
            items = list(split_stream(f.read()))
        with open(argv[3], "wb") as out, open(argv[4], "w") as jsonl:
            def emit(result):
                out.write(result[0])
                jsonl.write(result[1] + "\n")
            run(items, cnn_job, jobs_arg(argv), emit)
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
