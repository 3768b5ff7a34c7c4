#!/usr/bin/python3
"""A stream policy for tests/cli/eq-check_units.sh: PPM (P6) frames on stdin, one JSON action
per line on stdout (eq-check policy --stream --policy-format pnm).

It finds a red and a green blob (intensity-weighted centroids c1, c2, so that they move with
the image under any turn, interpolated or not) and answers the action of one schema from them:
  good     every field follows the scene: positions at c1, directions along d = c2 - c1
  broken   the same, but every field is what a policy that ignores the turn would print:
           positions 3 pixels right of c1, directions along +x, no turn, a mirrored map
  counter  good, plus the number of frames seen so far in an invariant field (not a function
           of the image: fails any audit run with --no-cache)

usage: unit_policy.py SCHEMA VARIANT INPUT_WIDTH INPUT_HEIGHT
A frame larger than INPUT_WIDTH x INPUT_HEIGHT is the square canvas the input was centred on
(a turned copy, or a canonical image): pixels are converted to world with the offset of that
placement, as eq-check's canvas calibration says.
"""
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples", "scorers"))
from top_light import read_frame  # noqa: E402  (the example scorer's netpbm frame reader)

SCHEMA, VARIANT = sys.argv[1], sys.argv[2]
INPUT_W, INPUT_H = int(sys.argv[3]), int(sys.argv[4])

# The observation's pixel-to-world maps [[a, b, c], [d, e, f]] of the schemas.
CALIBRATION = {
    "cliport": [[0.003125, 0, 0.25], [0, 0.003125, -0.5]],  # bounds + pixel_size, Ravens
    "openvla-libero": [[1, 0, 0], [0, -1, 0]],
    "rt1": [[1, 0, 0], [0, -1, 0]],
    "pusht": [[512 / 96, 0, 256 / 96], [0, 512 / 96, 256 / 96]],
    "rlbench": [[0.01, 0, -0.32], [0, -0.01, 0.32]],
    "generic": [[0.01, 0, -0.32], [0, -0.01, 0.32]],
    "ravens-map": [[0.003125, 0, 0.25], [0, 0.003125, -0.5]],
}[SCHEMA]
Q01 = [-0.5, -0.4, -0.3, -0.6, -0.5, -0.2]  # openvla-libero bounds, as in the test's stats file
Q99 = [0.5, 0.6, 0.3, 0.4, 0.5, 0.2]


def centroid(weight):
    rows, cols = np.indices(weight.shape)
    total = weight.sum()
    return np.array([(cols * weight).sum() / total, (rows * weight).sum() / total])


def to_world(p, offset):
    (a, b, c), (d, e, f) = CALIBRATION
    x, y = p - offset
    return np.array([a * x + b * y + c, d * x + e * y + f])


def world_vector(v):
    (a, b, _), (d, e, _) = CALIBRATION
    return np.array([a * v[0] + b * v[1], d * v[0] + e * v[1]])


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def quaternion_z(theta):  # xyzw
    return [0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2)]


def euler_xyz(r):  # extrinsic x, then y, then z: R = Rz(c) Ry(b) Rx(a)
    return [math.atan2(r[2, 1], r[2, 2]), -math.asin(r[2, 0]), math.atan2(r[1, 0], r[0, 0])]


def normalise(v):
    return [2 * (x - lo) / (hi - lo) - 1 for x, lo, hi in zip(v, Q01, Q99)]


def act(image, frames):
    h, w = image.shape[:2]
    offset = np.array([(w - INPUT_W) / 2, (h - INPUT_H) / 2])
    red = np.clip(image[:, :, 0] - image[:, :, 1], 0, None)
    green = np.clip(image[:, :, 1] - image[:, :, 0], 0, None)
    c1, c2 = centroid(red), centroid(green)
    d = c2 - c1
    p1 = to_world(c1, offset)
    dw = world_vector(d)
    u = dw / np.linalg.norm(dw)
    yaw = math.atan2(dw[1], dw[0])
    good = VARIANT != "broken"
    if not good:  # what a policy blind to the turn prints: fixed offsets and directions
        c1 = c1 + np.array([3.0, 0.0])
        p1 = to_world(c1, offset)
        u = np.array([1.0, 0.0])
        dw = u * np.linalg.norm(dw)
        yaw = 0.0
    tilt = rotation([u[0], u[1], 0.0], 0.3)  # about the horizontal axis along u
    if SCHEMA == "cliport":
        target = p1 + 0.5 * dw
        action = {"pose0": [[p1[0], p1[1], 0.05], [0, 0, 0, 1]],
                  "pose1": [[target[0], target[1], 0.05], quaternion_z(0.4)],
                  "pick": [c1[1], c1[0], 0.0]}
    elif SCHEMA == "openvla-libero":
        chunk = []
        for t in range(8):
            v = 0.1 * (1 + t / 8) * u
            a = 0.2 * u
            step = normalise([v[0], v[1], 0.05, a[0], a[1], 0.1]) + [1.0]
            chunk.append(step)
        action = {"actions": chunk}
    elif SCHEMA == "rt1":
        action = {"world_vector": [0.05 * u[0], 0.05 * u[1], 0.01],
                  "rotation_delta": euler_xyz(tilt), "gripper_closedness_action": [1.0]}
    elif SCHEMA == "pusht":
        action = {"action": [list(p1 + 0.25 * t * dw) for t in range(4)]}
    elif SCHEMA == "rlbench":
        action = {"action": [p1[0], p1[1], 0.8] + quaternion_z(yaw)}
    elif SCHEMA == "ravens-map":  # a heatmap with a background where the canvas has fill
        heat = 0.5 + image[:, :, 0] / 510.0
        action = {"m": (heat if good else heat[:, ::-1]).tolist()}
    else:  # generic: the types no preset has
        red_map = image[:, :, 0] / 255.0
        action = {"p": list(c1), "v": list(d if good else np.array([np.linalg.norm(d), 0.0])),
                  "a": math.atan2(-d[1], d[0]) if good else 0.0,  # ccw as displayed, y down
                  "yaw": yaw, "R": (rotation([0, 0, 1], yaw) @ rotation([1, 0, 0], 0.3)).tolist(),
                  "aa": list(0.3 * np.array([u[0], u[1], 0.0])),
                  "m": (red_map if good else red_map[:, ::-1]).tolist()}
    if VARIANT == "counter":
        action["frames"] = frames
    return action


def main():
    frames = 0
    stdin = sys.stdin.buffer
    while True:
        frame = read_frame(stdin)
        if frame is None:
            return
        image = frame[0].astype(np.float64)
        frames += 1
        print(json.dumps(act(image, frames)), flush=True)


main()
