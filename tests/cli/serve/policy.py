"""The models inside eq-serve's stand-in servers: deliberately NOT equivariant functions of the
image moments, so that only a proxy that canonicalizes makes the served policy equivariant.

features(image): the centroid of the brightness relative to the image centre ((W-1)/2, (H-1)/2),
in units of the width, and the mean brightness; H x W x C, or C x H x W when the first axis has
3 or fewer entries and the last more (ALOHA's channel-first cameras), or H x W.

normalized_chunk(main, extras, steps, dim): what a VLA's action head outputs, a steps x dim
float32 chunk in (-1, 1): tanh of a fixed affine map of the features of the main camera (and
of the extra cameras, with a smaller weight), with constant terms that no turn of the image
turns. Components 0 and 1 carry (dx, dy) of the main camera (and of "turn_with" cameras, whose
features add to the main one's as a second top-down view would), so that a pixel-vector or
world-vector schema on them has something to turn.

unnormalize(...): the servers' un-normalisation (the formulas of the repositories it names).
"""
import math

import numpy as np

# The order of magnitude of OpenVLA-OFT's libero_spatial_no_noops statistics (q01/q99 of the
# OSC_POSE deltas, the gripper not normalised): asymmetric bounds, so that un-normalising and
# normalising again around a turn (N R N^-1) is far from the turn R.
LIBERO_STATS = {
    "libero_spatial_no_noops": {
        "action": {
            "q01": [-0.7454732, -0.6616071, -0.9375, -0.1071429, -0.2067857, -0.1842857, 0.0],
            "q99": [0.9375, 0.8758929, 0.9321429, 0.1039286, 0.1767857, 0.1457143, 1.0],
            "mask": [True, True, True, True, True, True, False],
        },
        "proprio": {"q01": [-0.5] * 8, "q99": [0.5] * 8},
    }
}


def hwc(image):
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[0] <= 3 < a.shape[2]:
        a = np.transpose(a, (1, 2, 0))
    return a


def features(image):
    g = hwc(image).astype(np.float64)
    if g.ndim == 3:
        g = g.mean(axis=2)
    h, w = g.shape
    m = g.sum() + 1e-9
    ys, xs = np.mgrid[0:h, 0:w]
    dx = ((xs * g).sum() / m - (w - 1) / 2) / w
    dy = ((ys * g).sum() / m - (h - 1) / 2) / w
    return dx, dy, g.mean() / 255


def normalized_chunk(main, extras=(), steps=8, dim=7, turn_with=()):
    dx, dy, mass = features(main)
    for other in turn_with:
        ox, oy, _ = features(other)
        dx, dy = dx + ox, dy + oy
    ex = sum(features(e)[0] for e in extras)
    ey = sum(features(e)[1] for e in extras)
    rows = []
    for t in range(steps):
        s = 1.0 + 0.1 * t
        base = [s * (2.0 * dx + 0.3 * dy) + 0.2, s * (1.5 * dy - 0.4 * dx) - 0.1,
                0.3 + 0.02 * t + 0.2 * ex, s * (dx - dy) + 0.05, 0.5 * dy + 0.1 * ey + 0.1,
                3.0 * dx + 0.1 + 0.05 * t, 2.0 * mass - 0.5]
        while len(base) < dim:
            k = len(base)
            base.append(0.1 * math.sin(k + t) + 0.3 * dx * (k % 3) - 0.2 * dy)
        rows.append(base[:dim])
    return np.tanh(np.array(rows)).astype(np.float32)


def unnormalize_oft(normalized, stats, bounds="q99"):
    """moojink/openvla-oft 213c5ff, prismatic/extern/hf/modeling_prismatic.py
    _unnormalize_actions: 0.5 (n + 1) (high - low + 1e-8) + low on the masked components, the
    others as they are; BOUNDS_Q99 (LIBERO, Bridge) reads q01/q99, BOUNDS (ALOHA) min/max. The
    statistics are Python floats, so the result is float64."""
    lo_key, hi_key = ("q01", "q99") if bounds == "q99" else ("min", "max")
    mask = stats.get("mask", np.ones_like(stats[lo_key], dtype=bool))
    high, low = np.array(stats[hi_key]), np.array(stats[lo_key])
    return np.where(mask, 0.5 * (normalized + 1) * (high - low + 1e-8) + low, normalized)


def unnormalize_openvla(normalized, stats):
    """openvla/openvla c8f03f4, prismatic/extern/hf/modeling_prismatic.py predict_action: the
    same without the 1e-8."""
    mask = stats.get("mask", np.ones_like(stats["q01"], dtype=bool))
    high, low = np.array(stats["q99"]), np.array(stats["q01"])
    return np.where(mask, 0.5 * (normalized + 1) * (high - low) + low, normalized)


def unnormalize_openpi(normalized, q01, q99):
    """Physical-Intelligence/openpi 15a9616, src/openpi/transforms.py Unnormalize (quantiles):
    (x + 1) / 2 (q99 - q01 + 1e-6) + q01."""
    return (normalized + 1.0) / 2.0 * (q99 - q01 + 1e-6) + q01


def scene(size=224, seed=7, channels_first=False):
    """An asymmetric RGB test scene: a few soft blobs on a dark table."""
    rng = np.random.default_rng(seed)
    ys, xs = np.mgrid[0:size, 0:size]
    img = np.zeros((size, size, 3))
    for _ in range(5):
        cx, cy = rng.uniform(0.15, 0.85, 2) * size
        r = rng.uniform(0.05, 0.15) * size
        colour = rng.uniform(60, 255, 3)
        img += np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * r * r))[..., None] * colour
    img = np.clip(img, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(np.transpose(img, (2, 0, 1))) if channels_first else img


def rot90(image, k, channels_first=False):
    """np.rot90 of an image (counter-clockwise as displayed), on the H and W axes."""
    axes = (1, 2) if channels_first else (0, 1)
    return np.ascontiguousarray(np.rot90(image, k, axes=axes))
