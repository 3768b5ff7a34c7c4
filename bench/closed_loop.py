#!/usr/bin/python3
"""closed_loop.py: the other ways to wrap a persistent policy in a closed loop, for
bench/closed_loop.sh to time beside the eq-canon | policy | eq-uncanon pipeline.

    closed_loop.py per-step GROUP FORMAT SCHEMA [SCORER] -- POLICY [ARG...]
    closed_loop.py python GROUP FORMAT [MODEL.onnx PRE.json] -- POLICY [ARG...]

Both are stream filters (frames in, one JSON action line out per frame, the stream protocol of
eq(7) CLOSED LOOP) around POLICY, itself a persistent stream filter started once:
  per-step  for every frame, one eq-canon process (-g GROUP -o FORMAT -t, the built-in scorer
            or -m SCORER) turns the frame, the policy answers the canonical frame, and one
            eq-uncanon process (-s SCHEMA) maps the answer back: the way of a user without
            stream records, paying two process start-ups per step;
  python    the same canonicalization in this process with numpy and OpenCV's Python module
            (bench/reference.py's first-moment scorer, or cv2.dnn running MODEL.onnx with its
            pre-processing file; C4 by np.rot90, other groups by cv2.warpAffine about the
            canvas centre), and the pick point and angle mapped back by the inverse turn.
eq-canon and eq-uncanon are taken from EQ_BIN (default: PATH).
"""
import json
import math
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(os.path.dirname(here), "examples", "closedloop"))
import eqstream  # noqa: E402


def tool(name):
    folder = os.environ.get("EQ_BIN")
    return os.path.join(folder, name) if folder else name


class Policy:
    """The persistent policy: one frame in, one line out."""

    def __init__(self, argv):
        self.child = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def act(self, frame_bytes):
        self.child.stdin.write(frame_bytes)
        self.child.stdin.flush()
        line = self.child.stdout.readline()
        if not line:
            raise SystemExit("closed_loop.py: the policy closed its output")
        return line

    def close(self):
        self.child.stdin.close()
        self.child.wait()


def per_step(args, policy, out):
    group, fmt, schema = args[0], args[1], args[2]
    scorer = ["-m", args[3]] if len(args) > 3 else []
    folder = tempfile.mkdtemp(prefix="closed-loop-")
    record = os.path.join(folder, "t.json")
    for frame in eqstream.read_frames(sys.stdin.buffer, decode=False):
        canonical = subprocess.run([tool("eq-canon"), "-g", group, "-o", fmt, "-t", record] +
                                   scorer, input=frame.data, stdout=subprocess.PIPE,
                                   check=True).stdout
        answer = policy.act(canonical)
        mapped = subprocess.run([tool("eq-uncanon"), "-t", record, "-s", schema], input=answer,
                                stdout=subprocess.PIPE, check=True).stdout
        out.write(mapped)
        out.flush()


def python_loop(args, policy, out):
    import cv2
    import numpy as np
    import reference
    cv2.setNumThreads(1)
    group, fmt = args[0], args[1]
    n = int(group[1:])
    if len(args) > 2:
        reference.CNN.update(kind="dnn", model=args[2], pre=json.load(open(args[3])))
        score = lambda orbit: list(reference.cnn_scores(fmt, orbit))  # noqa: E731
    else:
        score = lambda orbit: [reference.moment_score(e) for e in orbit]  # noqa: E731
    for frame in eqstream.read_frames(sys.stdin.buffer, decode=False):
        image = reference.decode(fmt, frame.data)
        canvas = reference.to_square(image)
        side = canvas.shape[0]
        centre = ((side - 1) / 2, (side - 1) / 2)
        if n == 4:
            orbit = [np.ascontiguousarray(np.rot90(canvas, k)) for k in range(4)]
        else:
            orbit = [cv2.warpAffine(canvas, cv2.getRotationMatrix2D(centre, 360.0 * k / n, 1.0),
                                    (side, side), flags=cv2.INTER_LINEAR) for k in range(n)]
        scores = score(orbit)
        best = int(np.argmax(scores))
        action = json.loads(policy.act(reference.encode(fmt, orbit[best])))
        # Back to the input's pixels: the inverse turn about the centre, then the canvas offset.
        theta = 2 * math.pi * best / n
        c, s = math.cos(theta), math.sin(theta)
        dx, dy = action["pick"][0] - centre[0], action["pick"][1] - centre[1]
        x, y = centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy
        h, w = image.shape[:2]
        action["pick"] = [x - (side - w) // 2, y - (side - h) // 2]
        action["angle"] = math.remainder(action["angle"] - theta, 2 * math.pi)
        out.write((json.dumps(action, separators=(",", ":")) + "\n").encode())
        out.flush()


def main(argv):
    split = argv.index("--")
    mode, args, policy_argv = argv[1], argv[2:split], argv[split + 1:]
    policy = Policy(policy_argv)
    out = sys.stdout.buffer
    {"per-step": per_step, "python": python_loop}[mode](args, policy, out)
    policy.close()


if __name__ == "__main__":
    main(sys.argv)
