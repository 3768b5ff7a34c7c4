"""A deliberately non-equivariant policy of the image moments, for the eq-serve tests.

features(image): the centroid of the brightness relative to the image centre ((W-1)/2, (H-1)/2),
in units of the width, and the mass. action(...) is a fixed affine map of them to a 7-D action,
with constant terms that no turn of the image turns: turning the scene does NOT turn the
action, so only a proxy that canonicalizes makes it equivariant.
"""
import math

import numpy as np


def features(image):
    g = np.asarray(image, dtype=np.float64)
    if g.ndim == 3:
        g = g.mean(axis=2)
    h, w = g.shape
    m = g.sum() + 1e-9
    ys, xs = np.mgrid[0:h, 0:w]
    dx = ((xs * g).sum() / m - (w - 1) / 2) / w
    dy = ((ys * g).sum() / m - (h - 1) / 2) / w
    return dx, dy, g.mean() / 255


def action(image, step=0, wrist=None):
    dx, dy, mass = features(image)
    wx, wy = (0.0, 0.0) if wrist is None else features(wrist)[:2]
    s = 1.0 + 0.1 * step
    return np.array([s * (2.0 * dx + 0.3 * dy + 0.2) + 0.5 * wx, s * (1.5 * dy - 0.4 * dx) + 0.5 * wy,
                     0.05 + 0.01 * step, 0.01, -0.02, 3.0 * dx + 0.1 + 0.05 * step, mass],
                    dtype=np.float32)


def scene(size=224, seed=7):
    """An asymmetric RGB test scene: a few soft blobs on a dark table."""
    rng = np.random.default_rng(seed)
    ys, xs = np.mgrid[0:size, 0:size]
    img = np.zeros((size, size, 3))
    for _ in range(5):
        cx, cy = rng.uniform(0.15, 0.85, 2) * size
        r = rng.uniform(0.05, 0.15) * size
        colour = rng.uniform(60, 255, 3)
        img += np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * r * r))[..., None] * colour
    return np.clip(img, 0, 255).astype(np.uint8)


def turned(chunk, k):
    """The tests' oracle: rho(r^k) on a chunk of these actions, r the quarter turn
    counter-clockwise as displayed (np.rot90): a pixel vector (components 0, 1) goes
    (vx, vy) -> (vy, -vx) and the planar angle (component 5) gains pi/2, per turn."""
    out = np.asarray(chunk, dtype=np.float64).copy()
    for _ in range(k):
        vx, vy = out[:, 0].copy(), out[:, 1].copy()
        out[:, 0], out[:, 1] = vy, -vx
        out[:, 5] += math.pi / 2
    return out
