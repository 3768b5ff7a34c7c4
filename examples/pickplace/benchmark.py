#!/usr/bin/python3
"""benchmark.py: does wrapping a few-demonstration policy in eq-tools make it work on turned scenes?

    benchmark.py [--small] [--out DIR] [--tests N] [--demos 1,10,100] [--groups C4,C8,C16]
                 [--upright N] [--angle-tests K] [--epochs E] [--jobs J]

Generates the task of task.py (seeded; nothing is downloaded), trains policy.py from 1, 10 and
100 demonstrations whose scenes lie in the "seen" range of orientations (object and fixture
yaws within 20 degrees of upright), and measures the success rate on N test scenes of three
kinds: seen (same range), unseen by quarter turns (seen scenes turned by 90, 180 or 270
degrees) and unseen at any angle (turned by 30 to 330 degrees); the three sets are the same
base scenes, turned. Every rate comes with its 95 % Wilson interval. Methods:

  raw           the policy as it is
  augmented     the policy trained on each demonstration and its three quarter turns (the usual
                alternative: 4 times the data, images turned with np.rot90, actions with them)
  augmented-CN  the same with the N turns of the group CN (C8, C16: N times the data, images
                turned bilinearly about the centre, the corners filled with the table's colour)
  SCORER-GROUP  the same policy trained on canonicalized demonstrations (eq-canon --records
                turns the images and brings the actions into the canonical frame) and run
                wrapped: eq-canon | policy.py act | eq-uncanon, with the built-in scorer
                (moments) or a scorer fitted by eq-fit on upright scenes for that group
                (fitted); groups other than C4 are run with --disk-mask (fitted with it too),
                so that every element, the identity included, sees the same disk of the table
  gcnn-GROUP    the same, wrapped with a group-equivariant CNN trained by eq-fit --network gcnn
                on the same upright scenes as the fitted rows, for that group and its orbit
                options (nothing task-specific: the canonicalization prior only); run as
                -m torchscript:MODEL.pt
  refcnn-C8     the same with eq-fit --network refcnn: a plain CNN and a learned reference
                vector (Eq.Bot's second variant, the paper's RQ4), for C8
  block-GROUP   the same, wrapped with a task-specific scorer written outside eq-tools:
                block_scorer.py scores each element of eq-orbit's stream by where the block's
                L points in the height map, and eq-canon takes its scores (--scores); the
                demonstrations go through eq-canon -t and eq-uncanon --inverse

For each wrapped row it also measures the residual turn on the unseen-any set: how far the
canonical pose of a turned scene is from the canonical pose of the same scene unturned (the turn
the canonicalizer leaves for the policy to absorb; 0 for a perfect canonicalizer of C4 turns;
for CN at any angle, a consistent canonicalizer leaves less than one step, 360/N degrees, with
a triangular distribution: median abs 0.29 and 90th percentile 0.68 of a step). Then success against the test
angle (0 to 360 degrees in steps of 15, K scenes each) for raw, augmented, and the best wrapped
rows with each scorer (and the augmentation by their group).

Prints the tables, writes DIR/results.json, DIR/bars.png (success with intervals),
DIR/angles.png (success against angle), DIR/residuals.png (each unseen-any episode at its
residual turn, green when it succeeded) and DIR/episodes.png (a contact sheet), and runs
eq-check on a wrapped policy (exit status of the whole: 0 when eq-check confirms equivariance, 1
when not, 2 on trouble). --small is the size `make demo` runs (10 demonstrations, 50 scenes per
set, 6 per test angle). The tools are found on PATH, or in $EQ_BIN.
"""

import argparse
import concurrent.futures
import io
import json
import math
import os
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
from PIL import Image, ImageDraw

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import policy  # noqa: E402
import task  # noqa: E402

SCHEMA = json.dumps({"fields": [{"path": "/pick", "type": "pixel_point"},
                                {"path": "/place", "type": "pixel_point"},
                                {"path": "/yaw", "type": "invariant"}]})
SEEDS = {"demos": 1, "seen": 2, "unseen-90": 3, "unseen-any": 4, "upright": 5, "angles": 6}
TEST_SETS = ["seen", "unseen-90", "unseen-any"]
SWEEP_DEG = list(range(0, 361, 15))
PRESETS = {"small": {"tests": 50, "demos": "10", "upright": 150, "angle_tests": 6, "epochs": 20},
           "full": {"tests": 100, "demos": "1,10,100", "upright": 300, "angle_tests": 20,
                    "epochs": 30}}


def tool(name):
    if os.environ.get("EQ_BIN"):
        path = os.path.join(os.environ["EQ_BIN"], name)
        if os.access(path, os.X_OK):
            return path
    found = shutil.which(name) or shutil.which(os.path.join(HERE, "..", "..", "build", name))
    if not found:
        raise SystemExit("benchmark.py: %s is not on PATH (set EQ_BIN)" % name)
    return found


def run(argv, stdin=None, cpu=None):
    """Runs argv, returns its stdout; stops the benchmark with its stderr when it fails. With
    cpu (a list), appends the CPU seconds (user + system) the process spent: its own, not the
    other runs' at the same time (os.wait4 reaps it with its resource usage)."""
    p = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)

    def feed():
        try:
            p.stdin.write(stdin or b"")
        except BrokenPipeError:
            pass
        finally:
            p.stdin.close()

    err = []
    threads = [threading.Thread(target=feed),
               threading.Thread(target=lambda: err.append(p.stderr.read()))]
    for t in threads:
        t.start()
    out = p.stdout.read()
    for t in threads:
        t.join()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    p.stdout.close()
    p.stderr.close()
    if p.returncode != 0:
        sys.stderr.write(err[0].decode(errors="replace"))
        raise SystemExit("benchmark.py: %s failed (exit %d)" % (" ".join(argv), p.returncode))
    if cpu is not None:
        cpu.append(usage.ru_utime + usage.ru_stime)
    return out


def run_piped(first, second, stdin, cpu=None):
    """first | second, as run() runs one process: `stdin` goes to first, whose stdout streams
    into second (the orbit of a set is never held here: at C16 it is 16 frames per scene);
    returns second's stdout, stops the benchmark when either fails, and appends both processes'
    CPU seconds to cpu."""
    p1 = subprocess.Popen(first, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE)
    p2 = subprocess.Popen(second, stdin=p1.stdout, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE)
    p1.stdout.close()  # second holds the pipe now; first sees EPIPE if second stops early

    def feed():
        try:
            p1.stdin.write(stdin or b"")
        except BrokenPipeError:
            pass
        finally:
            p1.stdin.close()

    errs = [[], []]
    threads = [threading.Thread(target=feed)] + [
        threading.Thread(target=lambda p=p, e=e: e.append(p.stderr.read()))
        for p, e in ((p1, errs[0]), (p2, errs[1]))]
    for t in threads:
        t.start()
    out = p2.stdout.read()
    for t in threads:
        t.join()
    seconds = []
    for p in (p1, p2):
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        p.stdout.close()
        p.stderr.close()
        seconds.append(usage.ru_utime + usage.ru_stime)
    # The second's failure first: the first then only saw its pipe close.
    for p, argv, err in ((p2, second, errs[1]), (p1, first, errs[0])):
        if p.returncode != 0:
            sys.stderr.write(err[0].decode(errors="replace"))
            raise SystemExit("benchmark.py: %s failed (exit %d)" % (" ".join(argv), p.returncode))
    if cpu is not None:
        cpu.extend(seconds)
    return out


def png_bytes(image):
    buf = io.BytesIO()
    Image.fromarray(image, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def wilson(successes, n, z=1.96):
    """The Wilson score interval (low, high) of a rate, as fractions in [0, 1]; (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # The ends are exact at 0 and n successes (rounding would leave 1e-17 or 1 - 1e-16).
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def group_order(group):
    """N of the rotation group CN."""
    if len(group) < 2 or group[0] not in "cC" or not group[1:].isdigit():
        raise SystemExit("benchmark.py: only rotation groups CN are benchmarked, not %r" % group)
    return int(group[1:])


def orbit_args(group):
    """eq-canon/eq-fit orbit options of a group: inexact groups see the inscribed disk only."""
    return ["-g", group] + ([] if 4 % group_order(group) == 0 else ["--disk-mask"])


def make_set(kind, n, turn_deg=None):
    """n scenes of `kind` with their rendered observations (PNG bytes). The test sets share
    their base scenes (seen), so that they differ only by the turn (and sensor noise); with
    turn_deg, the base scenes turned by that angle (the sweep over test angles)."""
    base = "seen" if kind in TEST_SETS or turn_deg is not None else kind
    rng = np.random.default_rng(SEEDS[base])
    scenes = [task.sample_scene(rng) for _ in range(n)]
    turns = np.random.default_rng(SEEDS[kind] + 100)
    if turn_deg is not None:
        scenes = [s.turned(math.radians(turn_deg)) for s in scenes]
    elif kind == "unseen-90":
        scenes = [s.turned(math.pi / 2 * int(turns.integers(1, 4))) for s in scenes]
    elif kind == "unseen-any":
        scenes = [s.turned(math.radians(turns.uniform(30, 330))) for s in scenes]
    noise = np.random.default_rng(SEEDS[kind] + 200 + (turn_deg or 0) * 1000)
    return scenes, [png_bytes(task.render(s, noise)) for s in scenes]


def augment(images, actions, n_turns=4):
    """Each demonstration and its n_turns - 1 turns by 360/n_turns degrees about the image centre,
    the action's points turned with it and the relative yaw kept: data augmentation by the group
    C(n_turns), n_turns times the data. Quarter turns are np.rot90 (exact); other turns are
    bilinear, the corners that come into view filled with the table's colour (height 0)."""
    out_images, out_actions = [], []
    fill = tuple(task.TABLE_RGB) + (0,)
    for image, a in zip(images, actions):
        for k in range(n_turns):
            angle = 2 * math.pi * k / n_turns
            if (4 * k) % n_turns == 0:
                turned = np.ascontiguousarray(np.rot90(image, 4 * k // n_turns))
            else:
                pil = Image.fromarray(image.astype(np.uint8), "RGBA")
                turned = np.asarray(pil.rotate(math.degrees(angle), resample=Image.BILINEAR,
                                               fillcolor=fill)).astype(np.float32)
            out_images.append(turned)
            out_actions.append({"pick": list(task.turn_point(a["pick"], angle)),
                                "place": list(task.turn_point(a["place"], angle)),
                                "yaw": a["yaw"]})
    return out_images, out_actions


def rotation_of(record):
    """The turn (radians, CCW as displayed) of a transform record's to_canonical."""
    m = record["to_canonical"]
    return math.atan2(m[0][1], m[0][0])


def residual_turns(seen_scenes, seen_records, turned_scenes, turned_records):
    """Degrees, per scene: the block's yaw in the canonical frame of the turned scene minus its
    yaw in the canonical frame of the same scene unturned, wrapped into (-180, 180]."""
    out = []
    for s0, r0, s1, r1 in zip(seen_scenes, seen_records, turned_scenes, turned_records):
        y0 = s0.block_yaw + rotation_of(r0)
        y1 = s1.block_yaw + rotation_of(r1)
        out.append(math.degrees(task.wrap_angle(y1 - y0)))
    return out


class Method:
    """One row: a policy model and how it is run on a frame stream."""

    def __init__(self, name, out, examples, group=None, scorer_args=None, scores_program=None):
        self.name, self.out, self.examples = name, out, examples
        self.group, self.scorer_args = group, scorer_args
        self.scores_program = scores_program  # argv of a scorer of eq-orbit's PAM stream
        self.model = None

    @property
    def wrapped(self):
        return self.scorer_args is not None or self.scores_program is not None

    def scoring(self, name, stream, cpu=None):
        """eq-canon's scoring options for `stream`: the scorer's, or --scores FILE, FILE written
        by the external scorer from eq-orbit's stream of the frames' orbits."""
        if self.scores_program is None:
            return self.scorer_args
        scores = run_piped([tool("eq-orbit"), *orbit_args(self.group), "-o", "pam"],
                           self.scores_program, stream, cpu)
        path = os.path.join(self.out, "%s-%s.scores.jsonl" % (name, self.name))
        with open(path + ".tmp", "wb") as f:
            f.write(scores)
        os.replace(path + ".tmp", path)
        return ["--scores", path]

    def train(self, tag, demo_pngs, demo_actions):
        if not self.wrapped:
            images = policy.read_png_stream(b"".join(demo_pngs))
            n_turns = 1 if self.group is None else group_order(self.group)
            images, actions = augment(images, demo_actions, n_turns)
            model = policy.Policy.train(images, actions)
            self.examples = len(model.pick_features)
        else:
            images, actions = self.canonical_demos(tag, demo_pngs, demo_actions)
            model = policy.Policy.train(images, actions)
            self.examples = len(model.pick_features)
        self.model = os.path.join(self.out, "model-%s-%s.npz" % (self.name, tag))
        model.save(self.model)

    def canonical_demos(self, tag, demo_pngs, demo_actions):
        """The demonstrations, images and actions, canonicalized in eq-canon's record mode (the
        paper's training set-up); with an external scorer, eq-canon -t on the images and
        eq-uncanon --inverse on the actions (--records takes no --scores)."""
        if self.scores_program is not None:
            stream = b"".join(demo_pngs)
            records = os.path.join(self.out, "demos-%s-%s.records.jsonl" % (self.name, tag))
            canon = run([tool("eq-canon"), *orbit_args(self.group),
                         *self.scoring("demos-" + tag, stream), "-t", records], stdin=stream)
            lines = "".join(json.dumps(a) + "\n" for a in demo_actions).encode()
            mapped = run([tool("eq-uncanon"), "--inverse", "-t", records, "-s", SCHEMA],
                         stdin=lines)
            return (policy.read_png_stream(canon),
                    [json.loads(x) for x in mapped.decode().splitlines()])
        folder = os.path.join(self.out, "demos-%s-%s" % (self.name, tag))
        canon_folder = os.path.join(self.out, "canon-%s-%s" % (self.name, tag))
        os.makedirs(folder, exist_ok=True)
        os.makedirs(canon_folder, exist_ok=True)
        with open(os.path.join(folder, "demos.jsonl"), "w") as f:
            for k, (png, action) in enumerate(zip(demo_pngs, demo_actions)):
                with open(os.path.join(folder, "demo-%04d.png" % k), "wb") as g:
                    g.write(png)
                f.write(json.dumps({"image": "demo-%04d.png" % k, "action": action}) + "\n")
        out = run([tool("eq-canon"), "--records", *orbit_args(self.group), *self.scorer_args,
                   "-f", "/action/pick=pixel_point", "-f", "/action/place=pixel_point",
                   "--overwrite", "-O", canon_folder, os.path.join(folder, "demos.jsonl")])
        images, actions = [], []
        for line in out.decode().splitlines():
            record = json.loads(line)
            path = record["image"]
            if not os.path.isabs(path) and not os.path.exists(path):
                path = os.path.join(canon_folder, path)
            with open(path, "rb") as g:
                images.extend(policy.read_png_stream(g.read()))
            actions.append(record["action"])
        return images, actions

    def act(self, test_name, stream):
        """(actions, transform records or None, CPU seconds) on a stream of PNG frames: the
        policy program as a pipeline of processes, and the CPU time they spent, start-up
        included (Python and numpy load once per stream, the eq tools once per stream)."""
        cpu = []
        act = [sys.executable, os.path.join(HERE, "policy.py"), "act", self.model]
        if not self.wrapped:
            lines = run(act, stdin=stream, cpu=cpu)
            return [json.loads(x) for x in lines.decode().splitlines()], None, sum(cpu)
        records = os.path.join(self.out, "%s-%s.records.jsonl" % (test_name, self.name))
        canon = run([tool("eq-canon"), *orbit_args(self.group),
                     *self.scoring(test_name, stream, cpu), "-t", records], stdin=stream, cpu=cpu)
        canon_actions = run(act, stdin=canon, cpu=cpu)
        mapped = run([tool("eq-uncanon"), "-t", records, "-s", SCHEMA], stdin=canon_actions,
                     cpu=cpu)
        with open(records) as f:
            recs = [json.loads(line) for line in f if line.strip()]
        return [json.loads(line) for line in mapped.decode().splitlines()], recs, sum(cpu)


def fit_scorer(out, group, upright):
    """A scorer fitted by eq-fit on the upright scenes (PNG bytes) with the group's orbit
    options, or None when eq-fit is not built."""
    try:
        fit = tool("eq-fit")
    except SystemExit:
        return None
    model = os.path.join(out, "scorer-%s.json" % group)
    run([fit, *orbit_args(group), "--model", model, "-"], stdin=b"".join(upright))
    return model


def train_network(out, network, group, upright, epochs):
    """(model, eq-fit's report) of a network trained by eq-fit --network on the upright scenes
    with the group's orbit options, or None when the TorchScript plug-in is not built (eq-fit
    then says so and exits 2)."""
    try:
        fit = tool("eq-fit")
    except SystemExit:
        return None
    model = os.path.join(out, "%s-%s.pt" % (network, group))
    argv = [fit, "--network", network, *orbit_args(group), "--epochs", str(epochs),
            "--model", model, "-"]
    p = subprocess.run(argv, input=b"".join(upright), capture_output=True)
    if p.returncode != 0:
        if b"plug-in" in p.stderr and b"eq_torch.so" in p.stderr:
            return None
        sys.stderr.write(p.stderr.decode(errors="replace"))
        raise SystemExit("benchmark.py: %s failed (exit %d)" % (" ".join(argv), p.returncode))
    return model, json.loads(p.stdout)


def save_png(img, path):
    img.save(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)


SET_COLOURS = {"seen": (70, 110, 200), "unseen-90": (230, 120, 40), "unseen-any": (150, 150, 150)}


def bar_chart(table, methods, n_demos, path):
    """Success % per method for n_demos demonstrations, the three test sets side by side, each
    bar with its 95 % Wilson interval."""
    step = 100
    w, h, left, bottom = 80 + step * len(methods), 340, 50, 60
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)
    scale = (h - bottom - 40) / 100.0
    for y in range(0, 101, 25):
        yy = h - bottom - y * scale
        d.line([(left, yy), (w - 10, yy)], fill=(220, 220, 220))
        d.text((10, yy - 6), "%d%%" % y, fill="black")
    for i, m in enumerate(methods):
        x0 = left + 12 + step * i
        for j, t in enumerate(TEST_SETS):
            cell = table[m][str(n_demos)][t]
            xa = x0 + 26 * j
            d.rectangle([xa, h - bottom - cell["rate"] * scale, xa + 22, h - bottom],
                        fill=SET_COLOURS[t])
            lo, hi = cell["ci95"]
            xm = xa + 11
            d.line([(xm, h - bottom - lo * scale), (xm, h - bottom - hi * scale)], fill="black")
            for v in (lo, hi):
                d.line([(xm - 4, h - bottom - v * scale), (xm + 4, h - bottom - v * scale)],
                       fill="black")
        d.text((x0, h - bottom + 8 + 12 * (i % 2)), m, fill="black")
    n = table[methods[0]][str(n_demos)]["seen"]["n"]
    d.text((left, 8), "success %% with %d demonstrations, %d scenes per set, 95%% Wilson intervals"
           % (n_demos, n), fill="black")
    for j, t in enumerate(TEST_SETS):
        d.rectangle([left + 110 * j, 24, left + 10 + 110 * j, 34], fill=SET_COLOURS[t])
        d.text((left + 14 + 110 * j, 23), t, fill="black")
    save_png(img, path)


CURVE_COLOURS = [(200, 40, 40), (230, 150, 30), (140, 90, 200), (30, 140, 200), (40, 160, 80),
                 (100, 100, 100)]


def angle_chart(sweep, path):
    """Success % against the test angle, one line per method, with 95 % intervals as whiskers."""
    w, h, left, bottom, top = 800, 400, 50, 40, 66
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)
    sx = (w - left - 20) / 360.0
    sy = (h - bottom - top) / 100.0
    X = lambda a: left + a * sx
    Y = lambda v: h - bottom - v * sy
    for y in range(0, 101, 25):
        d.line([(left, Y(y)), (w - 20, Y(y))], fill=(220, 220, 220))
        d.text((10, Y(y) - 6), "%d%%" % y, fill="black")
    for a in range(0, 361, 45):
        d.line([(X(a), Y(0)), (X(a), Y(100))], fill=(235, 235, 235))
        d.text((X(a) - 8, h - bottom + 6), "%d" % a, fill="black")
    d.text((w // 2 - 60, h - 18), "test angle (degrees)", fill="black")
    methods = list(sweep["success"])
    for i, m in enumerate(methods):
        colour = CURVE_COLOURS[i % len(CURVE_COLOURS)]
        pts = [(X(a), Y(c["rate"])) for a, c in zip(sweep["angles_deg"], sweep["success"][m])]
        d.line(pts, fill=colour, width=2)
        for (x, y), c in zip(pts, sweep["success"][m]):
            off = (i - len(methods) / 2) * 1.5
            d.line([(x + off, Y(c["ci95"][0])), (x + off, Y(c["ci95"][1]))], fill=colour)
            d.ellipse([x - 3, y - 3, x + 3, y + 3], fill=colour)
        # A curve equal to an earlier one is drawn over it: the legend says so.
        same = [e for e in methods[:i] if sweep["success"][e] == sweep["success"][m]]
        label = m + (" (= %s)" % same[0] if same else "")
        lx, ly = left + 240 * (i % 3), 22 + 16 * (i // 3)
        d.rectangle([lx, ly, lx + 10, ly + 10], fill=colour)
        d.text((lx + 14, ly - 1), label, fill="black")
    d.text((left, 6), "success against test angle, %d demonstrations, %d scenes per angle"
           % (sweep["demos"], sweep["scenes_per_angle"]), fill="black")
    save_png(img, path)


def residual_chart(residuals, path):
    """Each unseen-any episode of each wrapped row at its residual turn (degrees), green when it
    succeeded, red when not."""
    rows = list(residuals)
    w, left, row_h, top = 820, 110, 36, 30
    h = top + row_h * len(rows) + 40
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)
    sx = (w - left - 20) / 360.0
    X = lambda a: left + (a + 180) * sx
    for a in range(-180, 181, 45):
        d.line([(X(a), top), (X(a), h - 40)], fill=(225, 225, 225))
        d.text((X(a) - 10, h - 36), "%d" % a, fill="black")
    d.line([(X(0), top), (X(0), h - 40)], fill=(150, 150, 150))
    d.text((w // 2 - 150, h - 20), "residual turn on unseen-any scenes (degrees)", fill="black")
    d.text((left, 8), "each episode: green succeeded, red failed", fill="black")
    for i, m in enumerate(rows):
        y0 = top + row_h * i + row_h / 2
        d.text((6, y0 - 6), m, fill="black")
        rng = np.random.default_rng(i)
        for r, ok in zip(residuals[m]["deg"], residuals[m]["success"]):
            jitter = rng.uniform(-row_h / 3, row_h / 3)
            colour = (40, 170, 60) if ok else (220, 40, 40)
            d.ellipse([X(r) - 2, y0 + jitter - 2, X(r) + 2, y0 + jitter + 2], fill=colour)
    save_png(img, path)


def contact_sheet(streams, rows, path):
    """A few episodes: the observation with the raw (red) and wrapped (cyan) actions drawn."""
    frames = policy.read_png_stream(b"".join(streams))
    cell = task.SIZE * 2
    img = Image.new("RGB", (cell * len(rows), cell + 40), "white")
    d = ImageDraw.Draw(img)
    for i, (k, raw_action, wrapped_action, label) in enumerate(rows):
        obs = Image.fromarray(frames[k][..., :3].astype(np.uint8)).resize((cell, cell),
                                                                          Image.NEAREST)
        img.paste(obs, (i * cell, 0))
        for a, colour in ((raw_action, (255, 60, 60)), (wrapped_action, (0, 230, 230))):
            px, py = (a["pick"][0] + 0.5) * 2 + i * cell, (a["pick"][1] + 0.5) * 2
            qx, qy = (a["place"][0] + 0.5) * 2 + i * cell, (a["place"][1] + 0.5) * 2
            d.ellipse([px - 5, py - 5, px + 5, py + 5], outline=colour, width=2)
            d.line([(px, py), (qx, qy)], fill=colour, width=1)
            d.rectangle([qx - 5, qy - 5, qx + 5, qy + 5], outline=colour, width=2)
        d.text((i * cell + 4, cell + 4), label, fill="black")
    save_png(img, path)


def rate_cell(oks):
    k, n = sum(bool(x) for x in oks), len(oks)
    lo, hi = wilson(k, n)
    return {"rate": 100.0 * k / n if n else 0.0, "successes": k, "n": n,
            "ci95": [100.0 * lo, 100.0 * hi]}


def fmt(cell):
    return "%.0f [%.0f-%.0f]" % (cell["rate"], cell["ci95"][0], cell["ci95"][1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--small", action="store_true",
                    help="the size make demo runs: %s" % PRESETS["small"])
    ap.add_argument("--out", default=os.path.join(HERE, "..", "out", "pickplace"))
    ap.add_argument("--tests", type=int, help="test scenes per set (100; 50 with --small)")
    ap.add_argument("--demos", help="demonstration counts (1,10,100; 10 with --small)")
    ap.add_argument("--groups", default="C4,C8,C16")
    ap.add_argument("--upright", type=int, help="scenes eq-fit learns from (300; 150 --small)")
    ap.add_argument("--angle-tests", type=int,
                    help="scenes per test angle of the sweep, 0 for no sweep (20; 6 --small)")
    ap.add_argument("--epochs", type=int,
                    help="epochs of the networks eq-fit trains (30; 20 with --small)")
    ap.add_argument("--jobs", type=int, default=2, help="method runs at once (default 2)")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 unless, with the chart's demo count, every wrapped policy's success "
                    "on scenes turned by quarter turns is within --within points of its success on "
                    "seen ones and the raw policy's is at least 20 points below")
    ap.add_argument("--within", type=float, default=5.0,
                    help="points allowed between seen and unseen-90 for --check (default 5)")
    args = ap.parse_args()
    preset = PRESETS["small" if args.small else "full"]
    for k, v in preset.items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    demo_counts = [int(n) for n in args.demos.split(",")]
    groups = args.groups.split(",")
    for g in groups:
        group_order(g)
    os.makedirs(args.out, exist_ok=True)
    started = time.time()
    pool = concurrent.futures.ThreadPoolExecutor(max(1, args.jobs))

    demo_scenes, demo_pngs = make_set("demos", max(demo_counts))
    demo_actions = [task.oracle_action(s) for s in demo_scenes]
    tests = {t: make_set(t, args.tests) for t in TEST_SETS}

    scorers = {"moments": {g: ["-m", "moments"] for g in groups}}
    _, upright = make_set("upright", args.upright)
    fitted = dict(zip(groups, pool.map(lambda g: fit_scorer(args.out, g, upright), groups)))
    if all(fitted.values()):
        scorers["fitted"] = {g: ["-m", "fitted:" + fitted[g]] for g in groups}
    else:
        print("(eq-fit is not built: the fitted-scorer rows are left out)")
    # The networks eq-fit trains from the same upright scenes: a G-CNN for every group, the
    # reference-vector CNN for C8.
    wanted = [("gcnn", g) for g in groups] + [("refcnn", g) for g in groups if g == "C8"]
    trained = dict(zip(wanted, pool.map(
        lambda w: train_network(args.out, w[0], w[1], upright, args.epochs), wanted)))
    networks = {}
    if all(trained.values()):
        for (network, g), (model, report) in trained.items():
            scorers.setdefault(network, {})[g] = ["-m", "torchscript:" + model]
            networks["%s-%s" % (network, g)] = report
    else:
        print("(the TorchScript plug-in is not built: the gcnn and refcnn rows are left out)")

    block = {g: [sys.executable, os.path.join(HERE, "block_scorer.py"), str(group_order(g))]
             for g in groups}
    scorer_names = list(scorers) + ["block"]

    def methods_for():
        ms = [Method("raw", args.out, 0), Method("augmented", args.out, 0, group="C4")]
        ms += [Method("augmented-" + g, args.out, 0, group=g) for g in groups if g != "C4"]
        ms += [Method("%s-%s" % (s, g), args.out, 0, group=g, scorer_args=scorers[s][g])
               for s in scorers for g in groups if g in scorers[s]]
        ms += [Method("block-" + g, args.out, 0, group=g, scores_program=block[g])
               for g in groups]
        return ms

    names = [m.name for m in methods_for()]
    table = {m: {} for m in names}
    examples = {m: {} for m in names}
    seconds = {m: {} for m in names}
    residuals = {}
    runs = {}
    n_chart = 10 if 10 in demo_counts else demo_counts[-1]
    chart_methods = None
    for n in demo_counts:
        ms = methods_for()
        tag = "%d" % n
        list(pool.map(lambda m: m.train(tag, demo_pngs[:n], demo_actions[:n]), ms))
        jobs = {(m.name, t): pool.submit(m.act, "%s-%s" % (t, tag), b"".join(tests[t][1]))
                for m in ms for t in TEST_SETS}
        for m in ms:
            examples[m.name][tag] = m.examples
            spent, frames = 0.0, 0
            for t in TEST_SETS:
                acts, recs, secs = jobs[(m.name, t)].result()
                oks = [task.outcome(s, a)[0] for s, a in zip(tests[t][0], acts)]
                table[m.name].setdefault(tag, {})[t] = rate_cell(oks)
                runs[(m.name, n, t)] = (acts, recs, oks)
                spent, frames = spent + secs, frames + len(acts)
            seconds[m.name][tag] = 1000.0 * spent / frames
            if m.wrapped and n == n_chart:
                _, seen_recs, _ = runs[(m.name, n, "seen")]
                _, any_recs, any_oks = runs[(m.name, n, "unseen-any")]
                deg = residual_turns(tests["seen"][0], seen_recs, tests["unseen-any"][0],
                                     any_recs)
                residuals[m.name] = {"deg": deg, "success": any_oks}
        if n == n_chart:
            chart_methods = ms
        print("(%d demonstrations done, %.0f s)" % (n, time.time() - started), flush=True)

    print("\nSuccess %% [95%% Wilson interval], %d test scenes per set (seen / unseen 90 / "
          "unseen any):\n" % args.tests)
    print("| method | " + " | ".join("%d demos" % n for n in demo_counts) + " |")
    print("|" + "---|" * (1 + len(demo_counts)))
    for m in names:
        cells = [" / ".join(fmt(table[m][str(n)][t]) for t in TEST_SETS) for n in demo_counts]
        print("| %s | %s |" % (m, " | ".join(cells)))

    print("\nStored examples (patches per pick and per place) and CPU time per action (ms, "
          "user + system, the whole pipeline of processes):\n")
    print("| method | " + " | ".join("%d demos" % n for n in demo_counts) + " |")
    print("|" + "---|" * (1 + len(demo_counts)))
    for m in names:
        print("| %s | %s |" % (m, " | ".join("%d ex, %.0f ms" % (examples[m][str(n)],
                                                                   seconds[m][str(n)])
                                             for n in demo_counts)))

    if networks:
        print("\nNetworks trained by eq-fit --network on the %d upright scenes (%d epochs; 20 %% "
              "held out):\n" % (args.upright, args.epochs))
        print("| row | parameters | model bytes | training s | train identity | held-out identity |")
        print("|---|---|---|---|---|---|")
        for m, r in networks.items():
            print("| %s | %d | %d | %.1f | %.1f %% | %.1f %% |" % (
                m, r["parameters"], r["model_bytes"], r["seconds"],
                100 * r["train_identity_rate"], 100 * r["held_out_identity_rate"]))

    print("\nResidual turn on unseen-any (what the canonicalizer leaves; %d demonstrations), "
          "beside success:\n" % n_chart)
    print("| method | median abs | 90th pct abs | within 10 deg | success within 10 deg | "
          "success beyond | unseen-any success |")
    print("|---|---|---|---|---|---|---|")
    residual_summary = {}
    for m, r in residuals.items():
        a = np.abs(np.array(r["deg"]))
        ok = np.array(r["success"], bool)
        near = a <= 10.0
        summary = {"median_abs_deg": float(np.median(a)),
                   "p90_abs_deg": float(np.percentile(a, 90)),
                   "share_within_10_deg": float(near.mean()),
                   "success_within_10_deg": rate_cell(list(ok[near])),
                   "success_beyond_10_deg": rate_cell(list(ok[~near]))}
        residual_summary[m] = summary
        print("| %s | %.1f | %.1f | %.0f %% | %s (%d) | %s (%d) | %s |" % (
            m, summary["median_abs_deg"], summary["p90_abs_deg"],
            100 * summary["share_within_10_deg"], fmt(summary["success_within_10_deg"]),
            int(near.sum()), fmt(summary["success_beyond_10_deg"]), int((~near).sum()),
            fmt(table[m][str(n_chart)]["unseen-any"])))

    # The sweep: raw, augmented, and for each scorer its best row on unseen-any with the
    # augmentation by the same group.
    row = lambda m: table[m][str(n_chart)]
    sweep_names = ["raw", "augmented"]
    best = {}
    for s in scorer_names:
        best[s] = max(("%s-%s" % (s, g) for g in groups if s == "block" or g in scorers[s]),
                      key=lambda m: (row(m)["unseen-any"]["rate"], row(m)["seen"]["rate"]))
        g = best[s].split("-", 1)[1]
        if g != "C4" and "augmented-" + g not in sweep_names:
            sweep_names.append("augmented-" + g)
    sweep_names += [best[s] for s in scorer_names]
    sweep = None
    if args.angle_tests > 0:
        by_name = {m.name: m for m in chart_methods}
        sets = {a: make_set("angles", args.angle_tests, turn_deg=a) for a in SWEEP_DEG}
        # One stream per method, every angle's scenes in turn (one start-up per method).
        stream = b"".join(png for a in SWEEP_DEG for png in sets[a][1])
        jobs = {m: pool.submit(by_name[m].act, "angles-%d" % n_chart, stream)
                for m in sweep_names}
        sweep = {"demos": n_chart, "scenes_per_angle": args.angle_tests, "angles_deg": SWEEP_DEG,
                 "success": {}}
        k = args.angle_tests
        for m in sweep_names:
            acts = jobs[m].result()[0]
            sweep["success"][m] = [
                rate_cell([task.outcome(s, x)[0]
                           for s, x in zip(sets[a][0], acts[i * k:(i + 1) * k])])
                for i, a in enumerate(SWEEP_DEG)]
        print("\nSuccess %% against test angle (%d scenes per angle, %d demonstrations):\n"
              % (args.angle_tests, n_chart))
        print("| angle | " + " | ".join(sweep_names) + " |")
        print("|" + "---|" * (1 + len(sweep_names)))
        for i, a in enumerate(SWEEP_DEG):
            print("| %d | %s |" % (a, " | ".join("%.0f" % sweep["success"][m][i]["rate"]
                                                 for m in sweep_names)))
        angle_chart(sweep, os.path.join(args.out, "angles.png"))

    with open(os.path.join(args.out, "results.json.tmp"), "w") as f:
        json.dump({"tests_per_set": args.tests, "success_percent": table, "networks": networks,
                   "stored_examples": examples, "cpu_ms_per_action": seconds,
                   "residual_turn": {m: dict(residual_summary[m], **residuals[m])
                                     for m in residuals},
                   "sweep": sweep}, f, indent=1)
    os.replace(os.path.join(args.out, "results.json.tmp"), os.path.join(args.out, "results.json"))

    bar_chart(table, names, n_chart, os.path.join(args.out, "bars.png"))
    if residuals:
        residual_chart(residuals, os.path.join(args.out, "residuals.png"))

    # A few unseen-any episodes, raw policy against the best wrapped row.
    wrapped_name = max(best.values(), key=lambda m: (row(m)["unseen-any"]["rate"],
                                                     row(m)["seen"]["rate"]))
    raw_acts = runs[("raw", n_chart, "unseen-any")][0]
    wrapped_acts = runs[(wrapped_name, n_chart, "unseen-any")][0]
    test_scenes, test_pngs = tests["unseen-any"]
    rows = []
    for k in range(min(6, len(test_scenes))):
        label = "raw %s / wrapped %s" % (
            "ok" if task.outcome(test_scenes[k], raw_acts[k])[0] else "fail",
            "ok" if task.outcome(test_scenes[k], wrapped_acts[k])[0] else "fail")
        rows.append((k, raw_acts[k], wrapped_acts[k], label))
    contact_sheet(test_pngs[:6], rows, os.path.join(args.out, "episodes.png"))
    pool.shutdown()

    # eq-check: the wrapped policy (trained on canonical demonstrations) on a few test scenes.
    c4 = [m for m in chart_methods if m.name == "moments-%s" % groups[0]][0]
    for k in range(3):
        with open(os.path.join(args.out, "check-%d.png" % k), "wb") as f:
            f.write(tests["seen"][1][k])
    check = [tool("eq-check"), "policy", *orbit_args(groups[0]), "-s", SCHEMA,
             *[os.path.join(args.out, "check-%d.png" % k) for k in range(3)], "--",
             sys.executable, os.path.join(HERE, "policy.py"), "act", c4.model]
    print("\n$ eq-check policy %s ... (wrapped policy, %d demonstrations, 3 test scenes)"
          % (" ".join(orbit_args(groups[0])), n_chart), flush=True)
    status = subprocess.run(check).returncode
    print("(all done in %.0f s; figures in %s)" % (time.time() - started, args.out))
    if status >= 2:
        return 2
    claims_hold = status == 0
    if args.check:
        for m in [x for x in names if x.split("-")[0] in scorer_names]:
            if abs(row(m)["seen"]["rate"] - row(m)["unseen-90"]["rate"]) > args.within:
                print("check: %s: unseen-90 is not within %g points of seen" % (m, args.within))
                claims_hold = False
        if row("raw")["seen"]["rate"] - row("raw")["unseen-90"]["rate"] < 20:
            print("check: raw: unseen-90 is not 20 points below seen")
            claims_hold = False
        print("check: %s" % ("the claims hold" if claims_hold else "a claim does NOT hold"))
    return 0 if claims_hold else 1


if __name__ == "__main__":
    sys.exit(main())
