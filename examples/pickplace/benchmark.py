#!/usr/bin/python3
"""benchmark.py: does wrapping a few-demonstration policy in eq-tools make it work on turned scenes?

    benchmark.py [--out DIR] [--tests N] [--demos 1,10,100] [--groups C4,C8] [--upright N]

Generates the task of task.py (seeded; nothing is downloaded), trains policy.py from 1, 10 and
100 demonstrations whose scenes lie in the "seen" range of orientations (object and fixture
yaws within 20 degrees of upright), and measures the success rate on N test scenes of three
kinds: seen (same range), unseen by quarter turns (seen scenes turned by 90, 180 or 270
degrees) and unseen at any angle (turned by 30 to 330 degrees); the three sets are the same
base scenes, turned. Methods:

  raw          the policy as it is
  augmented    the policy trained on each demonstration and its three quarter turns (the usual
               alternative: 4 times the data, images turned with np.rot90, actions with them)
  SCORER-GROUP the same policy trained on canonicalized demonstrations (eq-canon --records
               turns the images and brings the actions into the canonical frame) and run
               wrapped: eq-canon | policy.py act | eq-uncanon, with the built-in scorer
               (moments) or a scorer fitted by eq-fit on upright scenes (fitted), for C4 and C8

Prints the table (success %, the paper's layout), writes DIR/results.json, a bar chart
DIR/bars.png and a contact sheet of a few episodes DIR/episodes.png, and runs eq-check on the
wrapped policy (exit status of the whole: 0 when eq-check confirms equivariance, 1 when not,
2 on trouble). The tools are found on PATH, or in $EQ_BIN.
"""

import argparse
import io
import json
import math
import os
import shutil
import subprocess
import sys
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
SEEDS = {"demos": 1, "seen": 2, "unseen-90": 3, "unseen-any": 4, "upright": 5}
TEST_SETS = ["seen", "unseen-90", "unseen-any"]


def tool(name):
    if os.environ.get("EQ_BIN"):
        path = os.path.join(os.environ["EQ_BIN"], name)
        if os.access(path, os.X_OK):
            return path
    found = shutil.which(name) or shutil.which(os.path.join(HERE, "..", "..", "build", name))
    if not found:
        raise SystemExit("benchmark.py: %s is not on PATH (set EQ_BIN)" % name)
    return found


def run(argv, stdin=None):
    """Runs argv, returns its stdout; stops the benchmark with its stderr when it fails."""
    p = subprocess.run(argv, input=stdin, capture_output=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr.decode(errors="replace"))
        raise SystemExit("benchmark.py: %s failed (exit %d)" % (" ".join(argv), p.returncode))
    return p.stdout


def png_bytes(image):
    buf = io.BytesIO()
    Image.fromarray(image, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def make_set(kind, n):
    """n scenes of `kind` with their rendered observations (PNG bytes). The three test sets
    share their base scenes (seen), so that they differ only by the turn (and sensor noise)."""
    base = "seen" if kind in TEST_SETS else kind
    rng = np.random.default_rng(SEEDS[base])
    scenes = [task.sample_scene(rng) for _ in range(n)]
    turns = np.random.default_rng(SEEDS[kind] + 100)
    if kind == "unseen-90":
        scenes = [s.turned(math.pi / 2 * int(turns.integers(1, 4))) for s in scenes]
    elif kind == "unseen-any":
        scenes = [s.turned(math.radians(turns.uniform(30, 330))) for s in scenes]
    noise = np.random.default_rng(SEEDS[kind] + 200)
    return scenes, [png_bytes(task.render(s, noise)) for s in scenes]


def augment(images, actions):
    """Each demonstration and its 3 quarter turns (np.rot90 of the image, the action's points
    turned with it, the relative yaw kept): the usual data augmentation, 4 times the data."""
    out_images, out_actions = [], []
    for image, a in zip(images, actions):
        for k in range(4):
            angle = math.pi / 2 * k
            out_images.append(np.ascontiguousarray(np.rot90(image, k)))
            out_actions.append({"pick": list(task.turn_point(a["pick"], angle)),
                                "place": list(task.turn_point(a["place"], angle)),
                                "yaw": a["yaw"]})
    return out_images, out_actions


def success_rate(scenes, actions):
    results = [task.outcome(s, a) for s, a in zip(scenes, actions)]
    return 100.0 * sum(ok for ok, _ in results) / len(results), results


class Wrapped:
    """The policy trained on canonicalized demonstrations and run through eq-canon/eq-uncanon."""

    def __init__(self, out, scorer_args, group):
        self.out, self.scorer_args, self.group = out, scorer_args, group

    def canonicalize(self, name, stream):
        records = os.path.join(self.out, name + ".records.jsonl")
        canon = run([tool("eq-canon"), "-g", self.group, *self.scorer_args, "-t", records],
                    stdin=stream)
        return canon, records

    def train(self, tag, demo_pngs, demo_actions):
        """Canonicalizes the demonstrations, images and actions, in eq-canon's record mode (the
        paper's training set-up), and trains the policy on them."""
        folder = os.path.join(self.out, "demos-" + tag)
        canon_folder = os.path.join(self.out, "canon-" + tag)
        os.makedirs(folder, exist_ok=True)
        os.makedirs(canon_folder, exist_ok=True)
        with open(os.path.join(folder, "demos.jsonl"), "w") as f:
            for k, (png, action) in enumerate(zip(demo_pngs, demo_actions)):
                with open(os.path.join(folder, "demo-%04d.png" % k), "wb") as g:
                    g.write(png)
                f.write(json.dumps({"image": "demo-%04d.png" % k, "action": action}) + "\n")
        out = run([tool("eq-canon"), "--records", "-g", self.group, *self.scorer_args,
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
        model = os.path.join(self.out, "model-" + tag + ".npz")
        policy.Policy.train(images, actions).save(model)
        return model

    def act(self, tag, model, test_name, stream):
        canon, records = self.canonicalize(test_name + "-" + tag, stream)
        canon_actions = run([sys.executable, os.path.join(HERE, "policy.py"), "act", model],
                            stdin=canon)
        mapped = run([tool("eq-uncanon"), "-t", records, "-s", SCHEMA], stdin=canon_actions)
        return [json.loads(line) for line in mapped.decode().splitlines()]


def fit_scorer(out, group, n_upright):
    """A scorer fitted by eq-fit on upright scenes, or None when eq-fit is not built."""
    try:
        fit = tool("eq-fit")
    except SystemExit:
        return None
    _, upright = make_set("upright", n_upright)
    model = os.path.join(out, "scorer-%s.json" % group)
    run([fit, "-g", group, "--model", model, "-"], stdin=b"".join(upright))
    return model


def bar_chart(table, methods, n_demos, path):
    """Success % per method for n_demos demonstrations: seen and unseen bars side by side."""
    w, h, left, bottom = 120 + 110 * len(methods), 320, 50, 60
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)
    colours = {"seen": (70, 110, 200), "unseen-90": (230, 120, 40), "unseen-any": (150, 150, 150)}
    scale = (h - bottom - 30) / 100.0
    for y in range(0, 101, 25):
        yy = h - bottom - y * scale
        d.line([(left, yy), (w - 10, yy)], fill=(220, 220, 220))
        d.text((10, yy - 6), "%d%%" % y, fill="black")
    for i, m in enumerate(methods):
        x0 = left + 20 + 110 * i
        for j, t in enumerate(TEST_SETS):
            v = table[m][str(n_demos)][t]
            d.rectangle([x0 + 28 * j, h - bottom - v * scale, x0 + 28 * j + 24, h - bottom],
                        fill=colours[t])
        d.text((x0, h - bottom + 8), m, fill="black")
    d.text((left, 8), "success %% with %d demonstrations" % n_demos, fill="black")
    for j, t in enumerate(TEST_SETS):
        d.rectangle([w - 330 + 110 * j, 8, w - 320 + 110 * j, 18], fill=colours[t])
        d.text((w - 316 + 110 * j, 7), t, fill="black")
    img.save(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)


def contact_sheet(scenes, streams, rows, path):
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
    img.save(path + ".tmp.png")
    os.replace(path + ".tmp.png", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "..", "out", "pickplace"))
    ap.add_argument("--tests", type=int, default=100)
    ap.add_argument("--demos", default="1,10,100")
    ap.add_argument("--groups", default="C4,C8")
    ap.add_argument("--upright", type=int, default=300, help="scenes eq-fit learns from")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 unless, with the chart's demo count, every wrapped policy's success "
                    "on scenes turned by quarter turns is within --within points of its success on "
                    "seen ones and the raw policy's is at least 20 points below")
    ap.add_argument("--within", type=float, default=5.0,
                    help="points allowed between seen and unseen-90 for --check (default 5)")
    args = ap.parse_args()
    demo_counts = [int(n) for n in args.demos.split(",")]
    groups = args.groups.split(",")
    os.makedirs(args.out, exist_ok=True)
    started = time.time()

    demo_scenes, demo_pngs = make_set("demos", max(demo_counts))
    demo_actions = [task.oracle_action(s) for s in demo_scenes]
    tests = {t: make_set(t, args.tests) for t in TEST_SETS}

    scorers = {"moments": {g: ["-m", "moments"] for g in groups}}
    fitted = {g: fit_scorer(args.out, g, args.upright) for g in groups}
    if all(fitted.values()):
        scorers["fitted"] = {g: ["-m", "fitted:" + fitted[g]] for g in groups}
    else:
        print("(eq-fit is not built: the fitted-scorer rows are left out)")

    methods = ["raw", "augmented"] + ["%s-%s" % (s, g) for s in scorers for g in groups]
    table = {m: {} for m in methods}
    actions_of = {}
    for n in demo_counts:
        scenes, pngs, acts = demo_scenes[:n], demo_pngs[:n], demo_actions[:n]
        images = policy.read_png_stream(b"".join(pngs))
        raw = policy.Policy.train(images, acts)
        aug = policy.Policy.train(*augment(images, acts))
        for t in TEST_SETS:
            test_scenes, test_pngs = tests[t]
            frames = policy.read_png_stream(b"".join(test_pngs))
            for m, p in (("raw", raw), ("augmented", aug)):
                rate, _ = success_rate(test_scenes, [p.act(f) for f in frames])
                table[m].setdefault(str(n), {})[t] = rate
                actions_of[(m, n, t)] = None
        for s in scorers:
            for g in groups:
                m = "%s-%s" % (s, g)
                w = Wrapped(args.out, scorers[s][g], g)
                model = w.train("%s-%d" % (m, n), pngs, acts)
                for t in TEST_SETS:
                    test_scenes, test_pngs = tests[t]
                    acts_t = w.act("%s-%d" % (m, n), model, t, b"".join(test_pngs))
                    rate, _ = success_rate(test_scenes, acts_t)
                    table[m].setdefault(str(n), {})[t] = rate
                    actions_of[(m, n, t)] = (model, acts_t)
        print("(%d demonstrations done, %.0f s)" % (n, time.time() - started), flush=True)

    # The table, in the paper's layout: one row per method, seen / unseen per demo count.
    head = "| method | " + " | ".join("%d demos: seen / 90 / any" % n for n in demo_counts) + " |"
    print(head)
    print("|" + "---|" * (1 + len(demo_counts)))
    for m in methods:
        cells = [" / ".join("%.0f" % table[m][str(n)][t] for t in TEST_SETS) for n in demo_counts]
        print("| %s | %s |" % (m, " | ".join(cells)))
    with open(os.path.join(args.out, "results.json.tmp"), "w") as f:
        json.dump({"tests_per_set": args.tests, "success_percent": table}, f, indent=1)
    os.replace(os.path.join(args.out, "results.json.tmp"), os.path.join(args.out, "results.json"))

    n_chart = 10 if 10 in demo_counts else demo_counts[-1]
    bar_chart(table, methods, n_chart, os.path.join(args.out, "bars.png"))

    # A few unseen episodes, raw policy against the wrapped one with the built-in scorer.
    wrapped_key = ("moments-%s" % groups[0], n_chart, "unseen-90")
    model, wrapped_actions = actions_of[wrapped_key]
    raw = policy.Policy.train(policy.read_png_stream(b"".join(demo_pngs[:n_chart])),
                              demo_actions[:n_chart])
    test_scenes, test_pngs = tests["unseen-90"]
    frames = policy.read_png_stream(b"".join(test_pngs[:6]))
    rows = []
    for k in range(min(6, len(frames))):
        ra = raw.act(frames[k])
        label = "raw %s / wrapped %s" % ("ok" if task.outcome(test_scenes[k], ra)[0] else "fail",
                                         "ok" if task.outcome(test_scenes[k],
                                                              wrapped_actions[k])[0] else "fail")
        rows.append((k, ra, wrapped_actions[k], label))
    contact_sheet(test_scenes, test_pngs, rows, os.path.join(args.out, "episodes.png"))

    # eq-check: the wrapped policy (trained on canonical demonstrations) on a few test scenes.
    for k in range(3):
        with open(os.path.join(args.out, "check-%d.png" % k), "wb") as f:
            f.write(tests["seen"][1][k])
    check = [tool("eq-check"), "policy", "-g", groups[0], "-s", SCHEMA,
             *[os.path.join(args.out, "check-%d.png" % k) for k in range(3)], "--",
             sys.executable, os.path.join(HERE, "policy.py"), "act", model]
    print("$ eq-check policy -g %s ... (wrapped policy, %d demonstrations, 3 test scenes)"
          % (groups[0], n_chart), flush=True)
    status = subprocess.run(check).returncode
    print("(all done in %.0f s; figures in %s)" % (time.time() - started, args.out))
    if status >= 2:
        return 2
    claims_hold = status == 0
    if args.check:
        row = lambda m: table[m][str(n_chart)]
        for m in methods[2:]:
            if abs(row(m)["seen"] - row(m)["unseen-90"]) > args.within:
                print("check: %s: unseen-90 is not within %g points of seen" % (m, args.within))
                claims_hold = False
        if row("raw")["seen"] - row("raw")["unseen-90"] < 20:
            print("check: raw: unseen-90 is not 20 points below seen")
            claims_hold = False
        print("check: %s" % ("the claims hold" if claims_hold else "a claim does NOT hold"))
    return 0 if claims_hold else 1


if __name__ == "__main__":
    sys.exit(main())
