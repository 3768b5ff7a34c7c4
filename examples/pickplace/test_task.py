#!/usr/bin/python3
"""Unit tests of the benchmark's task (success test, scene generator, renderer) and of its
statistics, against cases computed by hand (run by tests/cli/pickplace_task.sh):

    /usr/bin/python3 -m unittest discover -s examples/pickplace -p 'test_*.py'
"""

import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchmark  # noqa: E402
import block_scorer  # noqa: E402
import task  # noqa: E402


def scene(block_yaw_deg=10.0, fixture_yaw_deg=-5.0):
    return task.Scene((50.0, 60.0), math.radians(block_yaw_deg), (80.0, 70.0),
                      math.radians(fixture_yaw_deg))


def on_mat(s):
    """The action that puts the block exactly on the mat: pick its centroid, place it on the
    mat's centroid, turn by the difference of yaws (here -15 degrees)."""
    return {"pick": [50.0, 60.0], "place": [80.0, 70.0], "yaw": math.radians(-15.0)}


class Outcome(unittest.TestCase):
    def test_block_exactly_on_the_mat_succeeds(self):
        self.assertEqual(task.outcome(scene(), on_mat(scene())), (True, "placed"))

    def test_the_oracle_is_the_action_on_the_mat(self):
        a = task.oracle_action(scene())
        self.assertEqual(a["pick"], [50.0, 60.0])
        self.assertEqual(a["place"], [80.0, 70.0])
        self.assertAlmostEqual(a["yaw"], math.radians(-15.0))

    def test_five_pixels_off_fails(self):
        a = on_mat(scene())
        a["place"] = [85.0, 70.0]  # the centroid lands 5 px right of the mat's
        self.assertEqual(task.outcome(scene(), a), (False, "placed 5.0 px off"))
        a["place"] = [80.0, 65.0]  # 5 px above
        self.assertEqual(task.outcome(scene(), a), (False, "placed 5.0 px off"))

    def test_three_pixels_off_succeeds(self):  # within the 4 px tolerance
        a = on_mat(scene())
        a["place"] = [80.0, 73.0]
        self.assertTrue(task.outcome(scene(), a)[0])

    def test_turned_twenty_degrees_fails(self):
        a = on_mat(scene())
        a["yaw"] = math.radians(-15.0 + 20.0)
        self.assertEqual(task.outcome(scene(), a), (False, "turned 20 degrees off"))
        a["yaw"] = math.radians(-15.0 - 20.0)
        self.assertEqual(task.outcome(scene(), a), (False, "turned 20 degrees off"))

    def test_turned_ten_degrees_succeeds(self):  # within 15 degrees
        a = on_mat(scene())
        a["yaw"] = math.radians(-5.0)
        self.assertTrue(task.outcome(scene(), a)[0])

    def test_a_pick_beside_the_block_fails(self):
        a = on_mat(scene())
        a["pick"] = [30.0, 60.0]  # 20 px left of the centroid: off the L
        self.assertEqual(task.outcome(scene(), a), (False, "missed the block"))

    def test_a_pick_off_the_centroid_moves_the_block_with_it(self):
        # Upright block and mat (yaw 0), pick 4 px right of the centroid (still in cell (1, 0)
        # of the L, which spans u in [0.5, 1.5] cells = [-2, 6] px right of the centroid).
        s = task.Scene((50.0, 60.0), 0.0, (80.0, 70.0), 0.0)
        a = {"pick": [54.0, 60.0], "place": [84.0, 70.0], "yaw": 0.0}
        self.assertEqual(task.outcome(s, a), (True, "placed"))
        # Placing the pick point on the mat's centroid leaves the block's centroid 4 px left.
        a["place"] = [80.0, 70.0]
        self.assertEqual(task.outcome(s, a), (True, "placed"))
        a["place"] = [79.0, 70.0]
        self.assertEqual(task.outcome(s, a), (False, "placed 5.0 px off"))
        # Turned by a quarter turn about the pick point, the block's centroid goes from 4 px
        # left of the pick to 4 px below it (CCW as displayed, y down): placed at (80, 66) the
        # centroid lands on the mat's, but the yaw is 90 degrees off.
        a = {"pick": [54.0, 60.0], "place": [80.0, 66.0], "yaw": math.pi / 2}
        self.assertEqual(task.outcome(s, a), (False, "turned 90 degrees off"))


class Geometry(unittest.TestCase):
    def test_turn_point_is_counter_clockwise_as_displayed(self):
        c = task.CENTRE
        x, y = task.turn_point((c + 10, c), math.pi / 2)  # right of centre goes up (y smaller)
        self.assertAlmostEqual(x, c)
        self.assertAlmostEqual(y, c - 10)
        x, y = task.turn_point((c, c - 10), math.pi / 2)  # up goes left
        self.assertAlmostEqual(x, c - 10)
        self.assertAlmostEqual(y, c)

    def test_a_turned_scene_turns_both_poses(self):
        c = task.CENTRE
        s = task.Scene((c + 10, c), 0.1, (c, c + 20), -0.2).turned(math.pi)
        self.assertAlmostEqual(s.block_xy[0], c - 10)
        self.assertAlmostEqual(s.block_xy[1], c)
        self.assertAlmostEqual(s.fixture_xy[0], c)
        self.assertAlmostEqual(s.fixture_xy[1], c - 20)
        self.assertAlmostEqual(s.block_yaw, 0.1 + math.pi)
        self.assertAlmostEqual(s.fixture_yaw, -0.2 + math.pi)

    def test_wrap_angle(self):
        self.assertAlmostEqual(task.wrap_angle(math.radians(190)), math.radians(-170))
        self.assertAlmostEqual(task.wrap_angle(-math.pi), math.pi)
        self.assertAlmostEqual(task.wrap_angle(math.radians(-30)), math.radians(-30))

    def test_on_block_follows_the_l(self):
        # Yaw 0, centroid (40, 40): cell (u, v) has its centre at
        # (40 + 8 (u - 0.75), 40 - 8 (v - 0.25)), v up.
        s = task.Scene((40.0, 40.0), 0.0, (90.0, 90.0), 0.0)
        for xy in [(34, 42), (42, 42), (50, 42), (34, 34)]:  # cells (0,0) (1,0) (2,0) (0,1)
            self.assertTrue(task.on_block(s, xy), xy)
        for xy in [(42, 34), (50, 34), (26, 42), (34, 50)]:  # (1,1) (2,1) (-1,0) (0,-1)
            self.assertFalse(task.on_block(s, xy), xy)


class Scenes(unittest.TestCase):
    def test_generated_scenes_lie_in_the_seen_range(self):
        rng = np.random.default_rng(7)
        for _ in range(200):
            s = task.sample_scene(rng)
            for yaw in (s.block_yaw, s.fixture_yaw):
                self.assertLessEqual(abs(math.degrees(yaw)), task.SEEN_RANGE_DEG)
            for xy in (s.block_xy, s.fixture_xy):
                self.assertLessEqual(math.dist(xy, (task.CENTRE, task.CENTRE)),
                                     task.PLACEMENT_RADIUS + 1e-9)
            self.assertGreaterEqual(math.dist(s.block_xy, s.fixture_xy), task.MIN_SEPARATION)

    def test_generation_is_seeded(self):
        a = task.sample_scene(np.random.default_rng(3)).to_json()
        b = task.sample_scene(np.random.default_rng(3)).to_json()
        self.assertEqual(a, b)

    def test_render_draws_block_mat_and_table(self):
        # Upright block with its centroid at (40.5, 40.5): the edges of its cells fall between
        # pixels (cell (0, 0) covers x 31..38, y 39..46; (1, 0) x 39..46; (2, 0) x 47..54;
        # (0, 1) x 31..38, y 31..38), so it covers 4 x 64 = 256 whole pixels. Mat at (90, 90).
        s = task.Scene((40.5, 40.5), 0.0, (90.0, 90.0), 0.0)
        image = task.render(s, np.random.default_rng(0))
        self.assertEqual(image.shape, (128, 128, 4))
        height = image[..., 3]  # no sensor noise on the height
        for x, y in [(31, 39), (38, 46), (42, 42), (54, 46), (34, 31), (38, 38)]:
            self.assertEqual(height[y, x], task.BLOCK_HEIGHT, (x, y))
            self.assertGreater(int(image[y, x, 0]), 180)  # red
        for x, y in [(30, 42), (55, 42), (42, 38), (34, 30), (34, 47)]:  # just outside
            self.assertEqual(height[y, x], 0, (x, y))
        self.assertEqual(int((height == task.BLOCK_HEIGHT).sum()), 256)
        self.assertEqual(int((height > task.FIXTURE_HEIGHT).sum()), 256)  # nothing else is tall
        self.assertEqual(height[90, 88], task.FIXTURE_HEIGHT)  # inside the mat's cell (1, 0)
        self.assertEqual(height[5, 5], 0)

    def test_the_mat_covers_its_area(self):
        # 4 cells of (8 x 1.15) px: 338.56 px^2, up to the supersampling of the edges.
        cover = task._l_mask((90.0, 90.0), 0.3, task.FIXTURE_SCALE)
        self.assertAlmostEqual(float(cover.sum()), 4 * (8 * 1.15)**2, delta=3.0)

    def test_render_of_a_quarter_turned_scene_is_the_image_turned(self):
        c = task.CENTRE
        s = task.Scene((c - 20.5, c + 10.5), 0.0, (c + 20.5, c - 15.5), 0.0)
        a = task.render(s, np.random.default_rng(0))[..., 3]
        b = task.render(s.turned(math.pi / 2), np.random.default_rng(0))[..., 3]
        np.testing.assert_array_equal(np.rot90(a), b)


class Statistics(unittest.TestCase):
    def test_wilson_interval(self):
        # 5 of 10, z = 1.96: centre 0.5, half width 1.96 sqrt(0.025 + 0.0096) / 1.38416.
        lo, hi = benchmark.wilson(5, 10)
        self.assertAlmostEqual(lo, 0.2366, places=4)
        self.assertAlmostEqual(hi, 0.7634, places=4)
        # 0 of 10: [0, 3.8416 / 13.8416].
        lo, hi = benchmark.wilson(0, 10)
        self.assertEqual(lo, 0.0)
        self.assertAlmostEqual(hi, 0.2775, places=4)
        lo, hi = benchmark.wilson(10, 10)
        self.assertAlmostEqual(lo, 1 - 0.2775, places=4)
        self.assertEqual(hi, 1.0)
        for k in range(7):  # every rate inside its interval, the ends included
            lo, hi = benchmark.wilson(k, 6)
            self.assertTrue(0.0 <= lo <= k / 6 <= hi <= 1.0, (k, lo, hi))

    def test_augmented_quarter_turns_carry_their_actions(self):
        image = np.zeros((128, 128, 4), np.float32)
        image[40, 90] = 255  # a lit pixel at [x, y] = [90, 40]
        a = {"pick": [90.0, 40.0], "place": [90.0, 40.0], "yaw": 0.3}
        images, actions = benchmark.augment([image], [a], 8)
        self.assertEqual(len(images), 8)
        for k in (0, 2, 4, 6):  # the quarter turns are exact: the pixel is where the point is
            x, y = actions[k]["pick"]
            self.assertEqual(images[k][int(round(y)), int(round(x)), 0], 255, k)
            self.assertAlmostEqual(actions[k]["yaw"], 0.3)
        # 45 degrees CCW about (63.5, 63.5): [90, 10] is (26.5, -23.5) from the centre and goes
        # to (63.5 + c 26.5 - c 23.5, 63.5 - c 26.5 - c 23.5) = (65.62, 28.14), c = cos 45.
        x, y = actions[1]["pick"]
        self.assertAlmostEqual(x, 65.6213, places=3)
        self.assertAlmostEqual(y, 28.1447, places=3)
        peak = np.unravel_index(np.argmax(images[1][..., 0]), (128, 128))
        self.assertLessEqual(math.dist((peak[1], peak[0]), (x, y)), 1.0)

    def test_residual_turn_of_a_consistent_canonicalizer_is_zero(self):
        def record(deg):
            t = math.radians(deg)
            return {"to_canonical": [[math.cos(t), math.sin(t), 0], [-math.sin(t), math.cos(t), 0]]}
        s = task.Scene((50.0, 60.0), math.radians(10), (80.0, 70.0), 0.0)
        turned = s.turned(math.radians(100))
        # Canonical pose of s: turned by 0; of the turned scene: turned back by 90, leaving 10.
        r = benchmark.residual_turns([s], [record(0)], [turned], [record(-90)])
        self.assertAlmostEqual(r[0], 10.0)
        r = benchmark.residual_turns([s], [record(0)], [turned], [record(-100)])
        self.assertAlmostEqual(r[0], 0.0)


def block_only(yaw_deg, xy=(64.0, 64.0)):
    """An RGBA frame whose height map holds the block alone (colours flat), at yaw_deg."""
    image = np.zeros((task.SIZE, task.SIZE, 4), np.uint8)
    mask = task._l_mask(xy, math.radians(yaw_deg), 1.0)
    image[..., 3] = np.rint(task.BLOCK_HEIGHT * mask).astype(np.uint8)
    return image


def pam(image):
    h, w, d = image.shape
    return (b"P7\nWIDTH %d\nHEIGHT %d\nDEPTH %d\nMAXVAL 255\nTUPLTYPE RGB_ALPHA\nENDHDR\n"
            % (w, h, d)) + image.tobytes()


class BlockScorer(unittest.TestCase):
    # By hand: the L's four unit cells centred at (0,0), (1,0), (2,0), (0,1) (object frame, v
    # up) have their centroid at (0.75, 0.25); about it the third moment sum d |d|^2 of the cell
    # centres is (0.75, 0.25), and a full square adds c / 3 per cell, which sums to 0. So at yaw
    # 0 the moment points 18.43 degrees above +x, and its cosine to "up" is 0.25 / |(0.75,
    # 0.25)| = 0.3162; at yaw t, sin(18.43 degrees + t).
    def test_the_score_is_where_the_l_points_by_hand(self):
        base = math.degrees(math.atan2(0.25, 0.75))
        for yaw in (0.0, 30.0, 90.0, 200.0):
            self.assertAlmostEqual(block_scorer.score(block_only(yaw)),
                                   math.sin(math.radians(base + yaw)), delta=0.01, msg=yaw)

    def test_a_quarter_turn_turns_the_moment(self):
        image = block_only(37.0, (50.0, 70.0))
        a = block_scorer.score(image)
        b = block_scorer.score(np.ascontiguousarray(np.rot90(image)))  # CCW as displayed
        # cos(t + 90) = -sin(t): a^2 + b^2 = 1, and the turned moment points further round.
        self.assertAlmostEqual(a * a + b * b, 1.0, places=9)
        c = block_scorer.score(np.ascontiguousarray(np.rot90(image, 2)))
        self.assertAlmostEqual(c, -a, places=9)

    def test_the_mat_and_the_table_do_not_count(self):
        image = block_only(10.0)
        with_mat = image.copy()
        with_mat[..., 3] = np.maximum(image[..., 3], np.rint(
            task.FIXTURE_HEIGHT * task._l_mask((30.0, 30.0), 1.0, task.FIXTURE_SCALE)).astype(np.uint8))
        with_mat[..., :3] = 200
        self.assertEqual(block_scorer.score(image), block_scorer.score(with_mat))
        self.assertEqual(block_scorer.score(np.zeros_like(image)), 0.0)

    def test_a_stream_of_orbits_gives_one_line_per_frame(self):
        import io
        import json
        frames = [block_only(y) for y in (0.0, 90.0, 180.0, 270.0)]
        stdin = io.BytesIO(b"".join(pam(f) for f in frames))
        stdout = io.StringIO()
        old = sys.argv, sys.stdin, sys.stdout
        sys.argv = ["block_scorer.py", "2"]
        sys.stdin = io.TextIOWrapper(stdin)
        sys.stdout = stdout
        try:
            block_scorer.main()
        finally:
            sys.argv, sys.stdin, sys.stdout = old
        lines = [json.loads(x)["scores"] for x in stdout.getvalue().splitlines()]
        self.assertEqual(len(lines), 2)
        self.assertEqual(lines[0], [block_scorer.score(frames[0]), block_scorer.score(frames[1])])

    def test_bad_input_is_one_line_and_exit_2(self):
        import subprocess
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "block_scorer.py")
        for argv, stdin, text in (
                (["2"], pam(block_only(0.0)), "the stream ends inside an orbit"),
                (["2"], b"P6\n1 1\n255\nabc", "not a PAM frame"),
                (["2"], pam(block_only(0.0))[:-5], "a PAM frame cut short"),
                (["x"], b"", "usage: block_scorer.py ORDER")):
            p = subprocess.run([sys.executable, script, *argv], input=stdin, capture_output=True)
            self.assertEqual(p.returncode, 2, text)
            self.assertEqual(p.stdout, b"", text)
            lines = p.stderr.decode().splitlines()
            self.assertEqual(len(lines), 1, p.stderr)
            self.assertTrue(lines[0].startswith("block_scorer.py: ") and text in lines[0], lines)


if __name__ == "__main__":
    unittest.main()
