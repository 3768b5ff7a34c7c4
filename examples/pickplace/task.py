"""task.py: a deterministic top-down pick-and-place task, Ravens-like, with no downloads.

The scene: a table seen from above by an orthographic camera, an L-shaped block (red, 40 mm
high) and an L-shaped target fixture (a green mat, 2 mm high) at random positions and
orientations. The task: pick the block and place it on the fixture, CLIPort-style: a pick
pixel, a place pixel and a place yaw relative to the pick (the block turns by the yaw about the
pick point and the pick point moves to the place point).

The observation is one 128 x 128 RGBA PNG: RGB is the colour, A is the height map in units of
0.5 mm (A = 80 on the block, 4 on the fixture, 0 on the table), so that one transform turns
colour and height together.

Calibration (stated, Ravens layout: image rows along world x, columns along world y):
    world x = 0.25 + (row + 0.5) * PIXEL_SIZE,  world y = -0.25 + (col + 0.5) * PIXEL_SIZE,
    PIXEL_SIZE = 0.5 / 128 = 0.00390625 m,  workspace [0.25, 0.75] x [-0.25, 0.25].
Pixels are [x, y] = [column, row] with integer pixel centres; angles are radians,
counter-clockwise as displayed (eq(7)). All geometry below is in pixels; the calibration is
what a robot would use to turn the pixels into metres.

Success: the pick pixel lies on the block, and the block's pose after the move (centroid
within TOLERANCE_PX of the fixture's, yaw within TOLERANCE_DEG of the fixture's) matches.
"""

import math

import numpy as np

SIZE = 128
PIXEL_SIZE = 0.5 / SIZE
CENTRE = (SIZE - 1) / 2.0
CELL = 8.0  # side of one square of the L, in pixels
# The L: four unit cells in the object frame (u along the object's x axis, v along its y),
# three in a row and one on top of the first: chiral, so no turn or mirror maps it onto itself.
CELLS = np.array([(0, 0), (1, 0), (2, 0), (0, 1)], dtype=float)
CENTROID = CELLS.mean(axis=0)  # (0.75, 0.25) cells: on the block, in cell (1, 0)
FIXTURE_SCALE = 1.15  # the mat is a little larger than the block
TOLERANCE_PX = 4.0
TOLERANCE_DEG = 15.0

TABLE_RGB = (96, 92, 88)
BLOCK_RGB = (205, 45, 40)
FIXTURE_RGB = (50, 160, 70)
BLOCK_HEIGHT = 80  # 40 mm in 0.5 mm units
FIXTURE_HEIGHT = 4  # 2 mm

SEEN_RANGE_DEG = 20.0  # object and fixture yaws of "seen" scenes lie in [-20, 20] degrees
PLACEMENT_RADIUS = 38.0  # centres lie in this disk about the image centre, so turns keep them in
MIN_SEPARATION = 38.0


def wrap_angle(a):
    """a wrapped into (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def turn_point(p, angle, centre=(CENTRE, CENTRE)):
    """p turned counter-clockwise (as displayed) by `angle` about `centre`, in [x, y] pixels:
    p' = c + [[cos, sin], [-sin, cos]] (p - c) (eq(7), y grows downward)."""
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = p[0] - centre[0], p[1] - centre[1]
    return (centre[0] + c * dx + s * dy, centre[1] - s * dx + c * dy)


class Scene:
    """Block and fixture poses: centroids [x, y] in pixels, yaws in radians (CCW as displayed)."""

    def __init__(self, block_xy, block_yaw, fixture_xy, fixture_yaw):
        self.block_xy = tuple(block_xy)
        self.block_yaw = block_yaw
        self.fixture_xy = tuple(fixture_xy)
        self.fixture_yaw = fixture_yaw

    def turned(self, angle):
        """The whole scene turned by `angle` about the image centre."""
        return Scene(turn_point(self.block_xy, angle), self.block_yaw + angle,
                     turn_point(self.fixture_xy, angle), self.fixture_yaw + angle)

    def to_json(self):
        return {"block_xy": list(self.block_xy), "block_yaw": self.block_yaw,
                "fixture_xy": list(self.fixture_xy), "fixture_yaw": self.fixture_yaw}

    @staticmethod
    def from_json(d):
        return Scene(d["block_xy"], d["block_yaw"], d["fixture_xy"], d["fixture_yaw"])


def sample_scene(rng, yaw_range_deg=SEEN_RANGE_DEG):
    """A scene with both yaws uniform in [-range, range] degrees, centres in the placement disk."""
    def centre():
        r = PLACEMENT_RADIUS * math.sqrt(rng.uniform())
        t = rng.uniform(0, 2 * math.pi)
        return (CENTRE + r * math.cos(t), CENTRE + r * math.sin(t))

    while True:
        b, f = centre(), centre()
        if math.dist(b, f) >= MIN_SEPARATION:
            break
    yaw = lambda: math.radians(rng.uniform(-yaw_range_deg, yaw_range_deg))
    return Scene(b, yaw(), f, yaw())


def _l_mask(xy, yaw, scale, supersample=4):
    """Fraction of each pixel covered by the L with centroid `xy` and orientation `yaw`."""
    offsets = (np.arange(supersample) + 0.5) / supersample - 0.5  # symmetric about 0
    # Every point of the L lies within 2 cells of its centroid (the farthest corner is 1.9 cells
    # away), so only the pixels of that window are sampled; the rest stay 0.
    reach = 2 * CELL * scale + 2
    x0, x1 = max(0, int(xy[0] - reach)), min(SIZE, int(xy[0] + reach) + 2)
    y0, y1 = max(0, int(xy[1] - reach)), min(SIZE, int(xy[1] + reach) + 2)
    full = np.zeros((SIZE, SIZE))
    if x0 >= x1 or y0 >= y1:
        return full
    ys, xs = np.mgrid[y0:y1, x0:x1].astype(float)
    cover = np.zeros(xs.shape)
    c, s = math.cos(yaw), math.sin(yaw)
    cell = CELL * scale
    for oy in offsets:
        for ox in offsets:
            dx, dy = xs + ox - xy[0], ys + oy - xy[1]
            # Object frame: turn (dx, dy) back by -yaw. With y down, a CCW turn by t maps the
            # object axis u to (cos t, -sin t) and v (up in the object) to (-sin t, -cos t).
            u = (c * dx - s * dy) / cell + CENTROID[0]
            v = (-s * dx - c * dy) / cell + CENTROID[1]
            iu, iv = np.floor(u + 0.5), np.floor(v + 0.5)
            inside = np.zeros_like(u, dtype=bool)
            for cu, cv in CELLS:
                inside |= (iu == cu) & (iv == cv)
            cover += inside
    full[y0:y1, x0:x1] = cover / supersample**2
    return full


def render(scene, rng):
    """The RGBA observation (SIZE x SIZE x 4, uint8) of `scene`; `rng` draws the sensor noise."""
    fixture = _l_mask(scene.fixture_xy, scene.fixture_yaw, FIXTURE_SCALE)
    block = _l_mask(scene.block_xy, scene.block_yaw, 1.0)
    rgb = np.empty((SIZE, SIZE, 3))
    rgb[:] = TABLE_RGB
    rgb = rgb * (1 - fixture[..., None]) + np.array(FIXTURE_RGB) * fixture[..., None]
    rgb = rgb * (1 - block[..., None]) + np.array(BLOCK_RGB) * block[..., None]
    rgb += rng.normal(0, 3.0, rgb.shape)
    height = FIXTURE_HEIGHT * fixture * (1 - block) + BLOCK_HEIGHT * block
    out = np.concatenate([rgb, height[..., None]], axis=2)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def oracle_action(scene):
    """The demonstration: pick the block's centroid, place it on the fixture's, turned by the
    yaw between them (relative, in (-pi, pi])."""
    return {"pick": [float(scene.block_xy[0]), float(scene.block_xy[1])],
            "place": [float(scene.fixture_xy[0]), float(scene.fixture_xy[1])],
            "yaw": wrap_angle(scene.fixture_yaw - scene.block_yaw)}


def on_block(scene, p):
    """Whether pixel point p lies on the block (within the L, by its geometry)."""
    c, s = math.cos(scene.block_yaw), math.sin(scene.block_yaw)
    dx, dy = p[0] - scene.block_xy[0], p[1] - scene.block_xy[1]
    u = (c * dx - s * dy) / CELL + CENTROID[0]
    v = (-s * dx - c * dy) / CELL + CENTROID[1]
    return any(abs(u - cu) <= 0.5 and abs(v - cv) <= 0.5 for cu, cv in CELLS)


def outcome(scene, action):
    """(success, reason): the block moved by `action` against the fixture."""
    pick, place, yaw = action["pick"], action["place"], float(action["yaw"])
    if not on_block(scene, pick):
        return False, "missed the block"
    # The block turns by yaw about the pick point, and the pick point goes to the place point.
    offset = (scene.block_xy[0] - pick[0], scene.block_xy[1] - pick[1])
    moved = turn_point((place[0] + offset[0], place[1] + offset[1]), yaw, centre=place)
    position_error = math.dist(moved, scene.fixture_xy)
    yaw_error = abs(math.degrees(wrap_angle(scene.block_yaw + yaw - scene.fixture_yaw)))
    if position_error > TOLERANCE_PX:
        return False, "placed %.1f px off" % position_error
    if yaw_error > TOLERANCE_DEG:
        return False, "turned %.0f degrees off" % yaw_error
    return True, "placed"
