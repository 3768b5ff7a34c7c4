"""The test scenes of rlds_fixture.py and hdf5_fixture.py: small tables with no symmetry."""
import numpy as np

SIDE = 24


def scene(rng):
    """A bright blob off centre on a noisy table, SIDE x SIDE RGB: no symmetry, so no ties."""
    y, x = np.mgrid[0:SIDE, 0:SIDE]
    cx, cy = rng.uniform(3, SIDE - 4, 2)
    blob = 200 * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / 18.0)
    img = rng.integers(0, 40, (SIDE, SIDE, 3)) + blob[..., None] * np.array([1.0, 0.6, 0.3])
    return np.clip(img, 0, 255).astype(np.uint8)
