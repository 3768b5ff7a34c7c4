"""The eq-serve tests' oracles, written from the formulas (conventions section 5 and the sources
named), independently of eq-tools, in plain Python (math only: no numpy, no scipy):

  quarter_turn_pixel(v, k)    a pixel vector under k quarter turns counter-clockwise as
                              displayed (np.rot90): (vx, vy) -> (vy, -vx) per turn (y down);
  rz(angle, v)                a world vector turned about +z: (x, y, z) -> (x c - y s, x s + y c, z);
  exp_so3(w), log_so3(R)      Rodrigues' formula and its inverse;
  turn_axis_angle_delta(a, w) a base-frame axis-angle delta under a world turn: the rotation
                              R = Exp(w) conjugated, Rz R Rz^T, read back as an axis-angle
                              vector (so the test does not assume the shortcut Rz w);
  libero_turn(action, angle)  LIBERO's 7-D OSC_POSE action in environment units under a world
                              turn about +z: position delta and rotation delta turned, gripper kept;
  oft_unnormalize / oft_normalize   OpenVLA-OFT's q01/q99 formulas (moojink/openvla-oft
                              213c5ff, modeling_prismatic.py _unnormalize_actions, and the
                              training normalisation of prismatic/vla/datasets/rlds/utils/
                              data_utils.py without its clip), on the masked components;
  world_angle(from_canonical) the world turn of a transform record's from_canonical for a
                              north-up calibration [[1, 0, 0], [0, -1, 0]] (world (x, -y)):
                              the pixel matrix [[c, s], [-s, c]] (conventions section 1,
                              counter-clockwise as displayed by +t) is the world turn Rz(+t).
"""
import math


def quarter_turn_pixel(v, k):
    x, y = v
    for _ in range(k % 4):
        x, y = y, -x
    return x, y


def rz(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return [v[0] * c - v[1] * s, v[0] * s + v[1] * c, v[2]]


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def _rz_matrix(angle):
    c, s = math.cos(angle), math.sin(angle)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def exp_so3(w):
    theta = math.sqrt(sum(x * x for x in w))
    if theta < 1e-12:
        return [[1.0, -w[2], w[1]], [w[2], 1.0, -w[0]], [-w[1], w[0], 1.0]]
    kx, ky, kz = (x / theta for x in w)
    c, s, v = math.cos(theta), math.sin(theta), 1.0 - math.cos(theta)
    return [[c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s],
            [ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s],
            [kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v]]


def log_so3(r):
    cos_theta = max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0))
    theta = math.acos(cos_theta)
    vee = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    if theta < 1e-9:
        return [x / 2.0 for x in vee]
    if math.pi - theta < 1e-6:
        raise ValueError("the oracle's log is not defined this close to pi")
    return [x * theta / (2.0 * math.sin(theta)) for x in vee]


def turn_axis_angle_delta(angle, w):
    turn = _rz_matrix(angle)
    return log_so3(_matmul(_matmul(turn, exp_so3(w)), _transpose(turn)))


def libero_turn(action, angle):
    a = list(action)
    return rz(angle, a[0:3]) + turn_axis_angle_delta(angle, a[3:6]) + a[6:]


def oft_unnormalize(n, q01, q99, mask):
    return [0.5 * (x + 1.0) * (hi - lo + 1e-8) + lo if m else x
            for x, lo, hi, m in zip(n, q01, q99, mask)]


def oft_normalize(a, q01, q99, mask):
    return [2.0 * (x - lo) / (hi - lo + 1e-8) - 1.0 if m else x
            for x, lo, hi, m in zip(a, q01, q99, mask)]


def world_angle(from_canonical):
    return math.atan2(from_canonical[0][1], from_canonical[0][0])


def gap(a, b):
    return max(abs(x - y) for x, y in zip(a, b))
