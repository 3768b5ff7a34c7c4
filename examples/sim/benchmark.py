#!/usr/bin/python3
"""benchmark.py: a learned pick-and-place policy in MuJoCo, in closed loop, raw and wrapped.

    benchmark.py [--small] [--out DIR] [--tests N] [--demos 1,10,100] [--groups C4,C8,C16]
                 [--steps S] [--angle-tests K] [--jobs J]
                 [--scorers moments,fitted,gcnn] [--no-serve]

The paper's experiment on the tabletop of this folder (README.md): the scripted expert writes
demonstrations of upright scenes (the layout turned within +-10 degrees); policy.py, a small
CLIPort-like CNN, learns from 1, 10 and 100 of them by behaviour cloning; every method then plays
100 episodes (--tests) of each test set in closed loop, in physics: seen (upright, like the
demonstrations), unseen-90 (the same scenes turned by 90, 180 or 270 degrees) and unseen-any
(turned by 30 to 330 degrees). The expert's own success on every set comes first: physics makes
some placements fail that geometry would pass, and it bounds every row. Methods:

  raw            policy.py trained on the demonstrations, run as it is
  augmented      trained on rotated copies of the same demonstrations: every sample turned by
                 its own random angle at every step (equal data, equal steps; its wall time is
                 reported beside the others')
  SCORER-GROUP   trained on the demonstrations canonicalized by eq-canon --records, run as
                 eq-canon -t FIFO | policy.py act | eq-uncanon -t FIFO inside the loop (tabletop
                 run --canon), with the built-in moments scorer or a scorer eq-fit fitted on
                 upright scenes (fitted: every frame of the expert's episodes of 1000 upright
                 scenes, --upright); C8 and C16 with --disk-mask
  gcnn-GROUP     the G-CNN canonicalizer of eq-fit's network training (issue 27: eq-fit
                 --network gcnn, run with -m torchscript:MODEL.pt), fitted on the same upright
                 scenes: a separate step, left out (with a line saying so) while eq-fit has no
                 --network
  ROW via eq-serve  the best wrapped row at 10 demonstrations (or the small run's one), with the
                 policy served over openpi's websocket protocol (policy.py serve-openpi) behind
                 eq-serve -p openpi, the environment as its client (openpi_client.py): it must
                 give the same successes as the filters

Every wrapped run's step log is audited with eq-check runs (the transform re-derived from the
observation, the executed action from the canonical one); the table says whether each audit
passed. Each rate has its 95 % Wilson interval. Then success against the test angle (0 to 345
degrees in steps of 15, --angle-tests scenes each) for raw, augmented and the best wrapped row
of each scorer, as DIR/angles.png; DIR/episodes.png, a contact sheet of a few unseen-any
episodes (first and last frame, raw against wrapped); DIR/results.json.

--small is what `make demo-sim` runs (10 demonstrations, 30 episodes per set, C4 and C16, a
coarse sweep). Training is policy.py's (300 steps of 16 on one thread per model); models are
cached under DIR/cache by what they were trained on (so a row whose canonicalizer leaves the
demonstrations as they were trains nothing new). The tools are found in $EQ_BIN or on PATH.
Exit status 0 when every audit passed and the eq-serve row matched the filters, 1 when not,
2 on trouble.
"""

import argparse
import concurrent.futures
import importlib.util
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
from PIL import Image, ImageDraw

HERE = os.path.dirname(os.path.abspath(__file__))
PY = "/usr/bin/python3"
POLICY = os.path.join(HERE, "policy.py")
SCHEMA = {"fields": [{"path": "/pick", "type": "pixel_point"},
                     {"path": "/place", "type": "pixel_point"},
                     {"path": "/yaw", "type": "invariant"}]}
# What eq-serve's schema sees: openpi's {"actions": 1 x 5} (policy.py serve-openpi).
SERVE_SCHEMA = {"fields": [{"path": "/actions/*", "type": "pixel_point", "slice": [0, 2]},
                           {"path": "/actions/*", "type": "pixel_point", "slice": [2, 4]}]}
SEEDS = {"demos": 1, "tests": 2, "upright": 3, "angles": 4}
TEST_SETS = ["seen", "unseen-90", "unseen-any"]
PRESETS = {"small": {"tests": 30, "demos": "10", "groups": "C4,C16", "upright": 1000,
                     "angle_tests": 4, "angle_step": 30},
           "full": {"tests": 100, "demos": "1,10,100", "groups": "C4,C8,C16", "upright": 1000,
                    "angle_tests": 10, "angle_step": 15}}


def load_pickplace():
    """The charts and interval helpers of the pick-and-place benchmark (examples/pickplace)."""
    path = os.path.join(os.path.dirname(HERE), "pickplace", "benchmark.py")
    spec = importlib.util.spec_from_file_location("pickplace_benchmark", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


pp = load_pickplace()


def tool(name, required=True):
    if os.environ.get("EQ_BIN"):
        path = os.path.join(os.environ["EQ_BIN"], name)
        if os.access(path, os.X_OK):
            return path
    found = shutil.which(name) or shutil.which(os.path.join(HERE, "..", "..", "build", name))
    if not found and required:
        raise SystemExit("benchmark.py: %s is not built (set EQ_BIN to the build folder)" % name)
    return found


def run(argv, stdin=None, stdout_path=None):
    """Runs argv; returns its stdout (or writes it to stdout_path); stops the benchmark with its
    stderr when it fails."""
    temporary = "%s.tmp%d" % (stdout_path, threading.get_ident()) if stdout_path else None
    out = open(temporary, "wb") if stdout_path else subprocess.PIPE
    p = subprocess.run(argv, input=stdin, stdout=out, stderr=subprocess.PIPE)
    if stdout_path:
        out.close()
    if p.returncode != 0:
        sys.stderr.write(p.stderr.decode(errors="replace")[-3000:])
        raise SystemExit("benchmark.py: %s failed (exit %d)" % (" ".join(argv[:6]), p.returncode))
    if stdout_path:
        os.replace(temporary, stdout_path)
        return None
    return p.stdout


def write_json(path, value):
    with open(path + ".tmp", "w") as f:
        json.dump(value, f, indent=1)
    os.replace(path + ".tmp", path)


def orbit_args(group):
    return pp.orbit_args(group)


class Method:
    def __init__(self, name, group=None, scorer=None, augment=False):
        self.name, self.group, self.scorer, self.augment = name, group, scorer, augment

    @property
    def wrapped(self):
        return self.scorer is not None

    def canon_options(self):
        return orbit_args(self.group) + self.scorer


class Bench:
    def __init__(self, args):
        self.args = args
        self.out = os.path.abspath(args.out)
        os.makedirs(self.out, exist_ok=True)
        self.tabletop = tool("tabletop")
        self.pool = concurrent.futures.ThreadPoolExecutor(max(1, args.jobs))
        self.schema_path = os.path.join(self.out, "schema.json")
        write_json(self.schema_path, SCHEMA)
        self.timings = {}

    def path(self, *parts):
        return os.path.join(self.out, *parts)

    def fresh(self, *parts):
        p = self.path(*parts)
        if os.path.exists(p):
            shutil.rmtree(p)
        return p

    # -- scenes and demonstrations ------------------------------------------------------------

    def scenes(self, name, seed, count, set_name):
        p = self.path("scenes-%s.jsonl" % name)
        run([self.tabletop, "scenes", "--seed", str(seed), "--count", str(count),
             "--set", set_name, "--prefix", name + "-"], stdout_path=p)
        return p

    def expert(self, scenes, name, demos=False):
        folder = self.fresh("expert-" + name)
        run([self.tabletop, "expert", "--scenes", scenes, "-O", folder] +
            (["--demos"] if demos else []))
        with open(os.path.join(folder, "episodes.jsonl")) as f:
            episodes = [json.loads(x) for x in f]
        return folder, [e["success"] for e in episodes]

    def demo_sets(self, counts):
        """demos-N.jsonl: the steps of the first N successful expert episodes."""
        need = max(counts)
        scenes = self.scenes("demos", SEEDS["demos"], need + max(5, need // 5), "seen")
        folder, oks = self.expert(scenes, "demos", demos=True)
        by_scene = {}
        with open(os.path.join(folder, "demos.jsonl")) as f:
            for line in f:
                r = json.loads(line)
                by_scene.setdefault(r["scene"], []).append(line)
        order = list(by_scene)
        if len(order) < need:
            raise SystemExit("benchmark.py: the expert succeeded on %d of the demonstration "
                             "scenes, fewer than %d" % (len(order), need))
        sets = {}
        for n in counts:
            p = os.path.join(folder, "demos-%d.jsonl" % n)
            with open(p, "w") as f:
                f.writelines(line for s in order[:n] for line in by_scene[s])
            sets[n] = p
        return sets, oks

    def upright_frames(self):
        """What the fitted canonicalizers learn from: the frames the policy is shown in upright
        scenes, every step of the expert's episodes (a block already on its pad too), as one
        PNG stream."""
        scenes = self.scenes("upright", SEEDS["upright"], self.args.upright, "seen")
        folder, _ = self.expert(scenes, "upright", demos=True)
        with open(os.path.join(folder, "demos.jsonl")) as f:
            images = [json.loads(line)["image"] for line in f]
        return b"".join(open(os.path.join(folder, name), "rb").read() for name in images)

    def fit(self, group, stream):
        model = self.path("scorer-%s.json" % group)
        start = time.monotonic()
        run([tool("eq-fit"), *orbit_args(group), "--model", model, "-"], stdin=stream)
        self.timings["eq-fit " + group] = time.monotonic() - start
        return ["-m", "fitted:" + model]

    def fit_gcnn(self, group, stream):
        """The G-CNN canonicalizer of eq-fit's network training (issue 27), on the same upright
        frames: a TorchScript model for -m torchscript:."""
        model = self.path("scorer-gcnn-%s.pt" % group)
        start = time.monotonic()
        run([tool("eq-fit"), "--network", "gcnn", *orbit_args(group), "--model", model, "-"],
            stdin=stream)
        self.timings["eq-fit --network gcnn " + group] = time.monotonic() - start
        return ["-m", "torchscript:" + model]

    # -- training -----------------------------------------------------------------------------

    def training_records(self, m, n, demos):
        if not m.wrapped:
            return demos
        folder = self.fresh("canon-%s-%d" % (m.name, n))
        os.makedirs(folder)
        records = folder + ".jsonl"
        run([tool("eq-canon"), "--records", *m.canon_options(),
             "-f", "/action/pick=pixel_point", "-f", "/action/place=pixel_point",
             "--overwrite", "-O", folder, demos], stdout_path=records)
        # The canonical images' paths as eq-canon wrote them, made absolute for policy.py.
        lines = []
        with open(records) as f:
            for line in f:
                r = json.loads(line)
                if not os.path.isabs(r["image"]):
                    r["image"] = os.path.join(folder, os.path.basename(r["image"]))
                lines.append(json.dumps(r) + "\n")
        with open(records, "w") as f:
            f.writelines(lines)
        return records

    def train(self, m, n, demos):
        records = self.training_records(m, n, demos)
        model = self.path("model-%s-%d.pt" % (m.name, n))
        argv = [PY, POLICY, "train", "--records", records, "--model", model,
                "--steps", str(self.args.steps), "--cache", self.path("cache")]
        if m.augment:
            argv.append("--augment")
        meta = json.loads(run(argv).decode().strip().splitlines()[-1])
        return model, meta

    # -- closed loop ----------------------------------------------------------------------------

    def play(self, m, model, scenes, tag):
        folder = self.fresh("runs", "%s-%s" % (m.name, tag))
        argv = [self.tabletop, "run", "--scenes", scenes, "-O", folder, "--timeout", "60"]
        if m.wrapped:
            argv += ["--canon", " ".join(m.canon_options()), "--schema", self.schema_path,
                     "--eq-bin", os.path.dirname(tool("eq-canon"))]
        argv += ["--", PY, POLICY, "act", model]
        start = time.monotonic()
        run(argv)
        seconds = time.monotonic() - start
        episodes = read_episodes(folder)
        audit = self.audit(m, folder, executed_steps(episodes)) if m.wrapped else None
        return {"folder": folder, "success": [e["success"] for e in episodes],
                "faults": sum(e["fault"] is not None for e in episodes), "seconds": seconds,
                "audit": audit, "episodes": episodes}

    def audit(self, m, folder, steps):
        """eq-check runs on the run's step logs (which must hold every executed step)."""
        log = os.path.join(folder, "log")
        logs = b"".join(open(os.path.join(log, f), "rb").read()
                        for f in sorted(os.listdir(log)) if f.endswith(".jsonl"))
        p = subprocess.run([tool("eq-check"), "runs", *m.canon_options(), "-s", self.schema_path,
                            "--root", log, "--json", "-"], input=logs, capture_output=True)
        try:
            report = json.loads(p.stdout.decode().strip().splitlines()[-1])
        except (ValueError, IndexError):
            report = {}
        records = logs.count(b"\n")
        return {"status": p.returncode, "records": records, "steps": steps,
                "pass": p.returncode == 0 and report.get("pass", False) and records == steps > 0,
                "flagged": len(report.get("flagged", [])) if isinstance(report, dict) else None}

    def serve_row(self, m, model, scenes, tag):
        """The policy behind eq-serve over openpi's protocol, the environment as the client."""
        folder = self.fresh("runs", "%s-%s-serve" % (m.name, tag))
        os.makedirs(folder)
        serve_schema = os.path.join(folder, "serve-schema.json")
        write_json(serve_schema, SERVE_SCHEMA)
        port_file = os.path.join(folder, "server.port")
        server = subprocess.Popen([PY, POLICY, "serve-openpi", model, "--port-file", port_file],
                                  stderr=open(os.path.join(folder, "server.err"), "wb"),
                                  start_new_session=True)
        proxy = None
        try:
            deadline = time.monotonic() + 120
            while not os.path.exists(port_file):
                if server.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("benchmark.py: policy.py serve-openpi did not start (%s)"
                                     % os.path.join(folder, "server.err"))
                time.sleep(0.1)
            port = open(port_file).read().strip()
            proxy_err = os.path.join(folder, "eq-serve.err")
            proxy = subprocess.Popen([tool("eq-serve"), "-p", "openpi", "-u",
                                      "ws://127.0.0.1:" + port, "--port", "0", "--log",
                                      os.path.join(folder, "serve-log"), *m.canon_options(),
                                      "-s", serve_schema],
                                     stderr=open(proxy_err, "wb"), start_new_session=True)
            proxy_port = None
            while proxy_port is None:  # "eq-serve: openpi proxy listening on ws://HOST:PORT ..."
                if proxy.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("benchmark.py: eq-serve did not start: %s"
                                     % open(proxy_err).read()[-500:])
                found = re.search(r"listening on ws://127\.0\.0\.1:(\d+)", open(proxy_err).read())
                proxy_port = found.group(1) if found else None
                time.sleep(0.1)
            run_folder = os.path.join(folder, "run")
            start = time.monotonic()
            run([self.tabletop, "run", "--scenes", scenes, "-O", run_folder, "--timeout", "60",
                 "--", PY, os.path.join(HERE, "openpi_client.py"),
                 "ws://127.0.0.1:" + proxy_port])
            seconds = time.monotonic() - start
        finally:
            for p in (proxy, server):
                if p is not None and p.poll() is None:
                    os.killpg(p.pid, signal.SIGTERM)
                    try:
                        p.wait(10)
                    except subprocess.TimeoutExpired:
                        os.killpg(p.pid, signal.SIGKILL)
                        p.wait()
        episodes = read_episodes(run_folder)
        log = os.path.join(folder, "serve-log")
        steps = executed_steps(episodes)
        logged = count_lines(os.path.join(log, "steps.jsonl"))
        # The executed actions in eq-serve's log are float32, as the client got them; its
        # lines say so ("executed_float32"), and eq-check runs compares them in float32, so its
        # default tolerances hold.
        p = subprocess.run([tool("eq-check"), "runs", *m.canon_options(), "-s",
                            os.path.join(log, "schema.json"),
                            "--json", os.path.join(log, "steps.jsonl")], capture_output=True)
        return {"folder": folder, "success": [e["success"] for e in episodes],
                "faults": sum(e["fault"] is not None for e in episodes), "seconds": seconds,
                "audit": {"status": p.returncode, "records": logged, "steps": steps,
                          "pass": p.returncode == 0 and logged == steps > 0},
                "episodes": episodes}


def gcnn_available():
    """Whether eq-fit trains networks (--network gcnn, issue 27) and the TorchScript plug-in
    that runs them is there."""
    p = subprocess.run([tool("eq-fit"), "--help"], capture_output=True, text=True)
    return "--network" in p.stdout


def executed_steps(episodes):
    """Actions the environment executed: every action of an episode without a fault, all but
    the last of one with a fault (the step that failed executed nothing)."""
    return sum(e["actions"] - (e["fault"] is not None) for e in episodes)


def count_lines(path):
    try:
        with open(path, "rb") as f:
            return sum(1 for line in f if line.strip())
    except OSError:
        return 0


def read_episodes(folder):
    with open(os.path.join(folder, "episodes.jsonl")) as f:
        return [json.loads(x) for x in f if x.strip()]


def cell(oks):
    return pp.rate_cell(oks)


def fmt(c):
    return pp.fmt(c)


def contact_sheet(rows, path):
    """Rows of episodes: for each, the first and the last frame of the raw run and of the
    wrapped run, captioned with the outcome."""
    cellw = 96 * 2
    img = Image.new("RGB", (cellw * 4 + 30, (cellw + 18) * len(rows) + 22), "white")
    d = ImageDraw.Draw(img)
    for j, title in enumerate(["raw: first", "raw: last", "wrapped: first", "wrapped: last"]):
        d.text((j * cellw + (20 if j >= 2 else 0) + 4, 4), title, fill="black")
    for i, (label, frames, captions) in enumerate(rows):
        y = 22 + i * (cellw + 18)
        for j, frame in enumerate(frames):
            rgb = np.asarray(Image.open(frame))[..., :3]
            tile = Image.fromarray(rgb).resize((cellw, cellw), Image.NEAREST)
            img.paste(tile, (j * cellw + (20 if j >= 2 else 0), y))
        d.text((4, y + cellw + 2), label + "   " + captions, fill="black")
    pp.save_png(img, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--small", action="store_true", help="the size make demo-sim runs")
    ap.add_argument("--out", default=os.path.join(HERE, "..", "out", "sim"))
    ap.add_argument("--tests", type=int, help="episodes per test set (100; 30 --small)")
    ap.add_argument("--demos", help="demonstration counts (1,10,100; 10 --small)")
    ap.add_argument("--groups", help="C4,C8,C16 (C4,C16 --small)")
    ap.add_argument("--scorers", default="moments,fitted,gcnn",
                    help="moments, fitted, gcnn (the last when eq-fit has --network)")
    ap.add_argument("--upright", type=int, help="upright scenes whose expert frames eq-fit learns from (1000)")
    ap.add_argument("--steps", type=int, default=300, help="training steps per model")
    ap.add_argument("--angle-tests", type=int, help="scenes per sweep angle, 0 for none")
    ap.add_argument("--angle-step", type=int, help="degrees between sweep angles")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-serve", action="store_true", help="leave out the eq-serve row")
    args = ap.parse_args()
    preset = PRESETS["small" if args.small else "full"]
    for k, v in preset.items():
        if getattr(args, k, None) is None:
            setattr(args, k, v)
    counts = [int(x) for x in args.demos.split(",")]
    groups = args.groups.split(",")
    for g in groups:
        pp.group_order(g)
    scorer_names = args.scorers.split(",")
    started = time.monotonic()
    b = Bench(args)

    # 1. Scenes; the expert on every set; the demonstrations.
    tests = {t: b.scenes(t, SEEDS["tests"], args.tests, t) for t in TEST_SETS}
    expert_jobs = {t: b.pool.submit(b.expert, tests[t], t) for t in TEST_SETS}
    demos_job = b.pool.submit(b.demo_sets, counts)
    expert = {t: cell(expert_jobs[t].result()[1]) for t in TEST_SETS}
    demos, demo_oks = demos_job.result()
    print("expert: " + " / ".join("%s %s" % (t, fmt(expert[t])) for t in TEST_SETS) +
          " (demonstration scenes: %d of %d)" % (sum(demo_oks), len(demo_oks)), flush=True)

    # 2. Scorers.
    scorers = {}
    if "moments" in scorer_names:
        scorers["moments"] = {g: ["-m", "moments"] for g in groups}
    upright = b.upright_frames() if {"fitted", "gcnn"} & set(scorer_names) else None
    if "fitted" in scorer_names:
        fits = {g: b.pool.submit(b.fit, g, upright) for g in groups}
        scorers["fitted"] = {g: fits[g].result() for g in groups}
    # The G-CNN rows: a separate step, for eq-fit's network training (issue 27) when it is there.
    if "gcnn" in scorer_names:
        if gcnn_available():
            fits = {g: b.pool.submit(b.fit_gcnn, g, upright) for g in groups}
            scorers["gcnn"] = {g: fits[g].result() for g in groups}
        else:
            print("(the G-CNN rows are left out: this eq-fit has no --network gcnn, the network "
                  "training of issue 27)", flush=True)

    methods = [Method("raw"), Method("augmented", augment=True)]
    methods += [Method("%s-%s" % (s, g), g, scorers[s][g]) for s in scorers for g in groups]
    print("(scorers ready, %.0f s)" % (time.monotonic() - started), flush=True)

    # 3. Train every method for every demo count, then play every test set.
    results = {m.name: {} for m in methods}
    models = {}
    train_jobs = {(m.name, n): b.pool.submit(b.train, m, n, demos[n])
                  for n in counts for m in methods}
    for (name, n), job in train_jobs.items():
        models[(name, n)] = job.result()
    print("(trained, %.0f s)" % (time.monotonic() - started), flush=True)
    play_jobs = {(m.name, n, t): b.pool.submit(b.play, m, models[(m.name, n)][0], tests[t],
                                               "%d-%s" % (n, t))
                 for n in counts for m in methods for t in TEST_SETS}
    for (name, n, t), job in play_jobs.items():
        results[name].setdefault(n, {})[t] = job.result()
    print("(played, %.0f s)" % (time.monotonic() - started), flush=True)

    row = lambda name, n: {t: cell(results[name][n][t]["success"]) for t in TEST_SETS}
    n_chart = 10 if 10 in counts else counts[-1]
    wrapped = [m for m in methods if m.wrapped]
    best = {}
    for s in scorers:
        best[s] = max((m for m in wrapped if m.name.startswith(s + "-")),
                      key=lambda m: (row(m.name, n_chart)["unseen-any"]["rate"],
                                     row(m.name, n_chart)["seen"]["rate"]))
    best_all = max(best.values(), key=lambda m: (row(m.name, n_chart)["unseen-any"]["rate"],
                                                 row(m.name, n_chart)["seen"]["rate"]))
    by_name = {m.name: m for m in methods}

    # 4. The eq-serve row: the best wrapped row on unseen-any, served.
    serve = None
    if not args.no_serve and tool("eq-serve", required=False):
        serve = b.serve_row(best_all, models[(best_all.name, n_chart)][0], tests["unseen-any"],
                            "%d-unseen-any" % n_chart)
        filters = results[best_all.name][n_chart]["unseen-any"]["success"]
        serve["same_as_filters"] = serve["success"] == filters
        serve["episodes_differing"] = [i for i, (a, c) in enumerate(zip(serve["success"],
                                                                        filters)) if a != c]
        print("(eq-serve row, %.0f s)" % (time.monotonic() - started), flush=True)

    # 5. The sweep over test angles.
    sweep = None
    if args.angle_tests > 0:
        angles = list(range(0, 360, args.angle_step))
        sweep_names = ["raw", "augmented"] + [best[s].name for s in scorers]
        sets = {a: b.scenes("angle%d" % a, SEEDS["angles"], args.angle_tests, "angle:%d" % a)
                for a in angles}
        allp = b.path("scenes-sweep.jsonl")
        with open(allp, "w") as f:
            for a in angles:
                f.write(open(sets[a]).read())
        jobs = {name: b.pool.submit(b.play, by_name[name], models[(name, n_chart)][0], allp,
                                    "%d-sweep" % n_chart) for name in sweep_names}
        sweep = {"demos": n_chart, "scenes_per_angle": args.angle_tests, "angles_deg": angles,
                 "success": {}}
        k = args.angle_tests
        for name in sweep_names:
            oks = jobs[name].result()["success"]
            sweep["success"][name] = [cell(oks[i * k:(i + 1) * k]) for i in range(len(angles))]
        pp.angle_chart(sweep, b.path("angles.png"))

    # 6. The contact sheet: unseen-any episodes, raw against the best wrapped row.
    raw_eps = results["raw"][n_chart]["unseen-any"]["episodes"]
    wr_eps = results[best_all.name][n_chart]["unseen-any"]["episodes"]
    picks = [i for i in range(len(raw_eps)) if wr_eps[i]["success"] and not raw_eps[i]["success"]]
    picks = (picks[:3] + [i for i in range(len(raw_eps)) if i not in picks[:3]])[:4]
    sheet = []
    for i in picks:
        frames, caps = [], []
        for name, eps in (("raw", raw_eps), (best_all.name, wr_eps)):
            folder = results[name][n_chart]["unseen-any"]["folder"]
            frames += [os.path.join(folder, "log", "%04d-1.png" % i),
                       os.path.join(folder, eps[i]["final_observation"])]
            caps.append("%s %s in %d" % (name, "ok" if eps[i]["success"] else "failed",
                                         eps[i]["actions"]))
        sheet.append(("%s (turn %.0f deg)" % (raw_eps[i]["scene"],
                                              math.degrees(raw_eps[i]["turn"]) % 360),
                      frames, ", ".join(caps)))
    contact_sheet(sheet, b.path("episodes.png"))

    # 7. The tables.
    print("\nSuccess %% [95%% Wilson interval], %d episodes per set (seen / unseen-90 / "
          "unseen-any), closed loop in MuJoCo:\n" % args.tests)
    print("| method | " + " | ".join("%d demos" % n for n in counts) + " |")
    print("|" + "---|" * (1 + len(counts)))
    print("| expert (scripted, bounds every row) | %s |" % " | ".join(
        [" / ".join(fmt(expert[t]) for t in TEST_SETS)] * len(counts)))
    audits_ok = True
    for m in methods:
        cells = []
        for n in counts:
            r = row(m.name, n)
            text = " / ".join(fmt(r[t]) for t in TEST_SETS)
            if m.wrapped:
                passed = all(results[m.name][n][t]["audit"]["pass"] for t in TEST_SETS)
                audits_ok &= passed
                text += "" if passed else " (eq-check runs: FAIL)"
            cells.append(text)
        print("| %s | %s |" % (m.name, " | ".join(cells)))
    if serve:
        print("| %s via eq-serve (openpi), unseen-any only | %s |" % (
            best_all.name, " | ".join(fmt(cell(serve["success"])) if n == n_chart else "-"
                                      for n in counts)))
    print("\nTraining (s of one thread; 'cached' = the same inputs as a row above) and playing "
          "(s per set of %d episodes):\n" % args.tests)
    print("| method | " + " | ".join("%d demos" % n for n in counts) + " |")
    print("|" + "---|" * (1 + len(counts)))
    for m in methods:
        cells = []
        for n in counts:
            meta = models[(m.name, n)][1]
            play = np.mean([results[m.name][n][t]["seconds"] for t in TEST_SETS])
            cells.append("%.0f%s / %.0f" % (meta["seconds"], " cached" if meta.get("cached")
                                            else "", play))
        print("| %s | %s |" % (m.name, " | ".join(cells)))
    audits = {m.name: {n: {t: results[m.name][n][t]["audit"] for t in TEST_SETS}
                       for n in counts} for m in wrapped}
    n_records = sum(a["records"] for m in audits.values() for x in m.values()
                    for a in x.values())
    print("\neq-check runs: %d wrapped runs, %d logged steps: %s" % (
        sum(len(x) for m in audits.values() for x in m.values()), n_records,
        "every audit passed" if audits_ok else "an audit FAILED (results.json says which)"))
    if serve:
        print("eq-serve row (%s, %d demos, unseen-any): %s, audit %s; the filters' row gave %s"
              % (best_all.name, n_chart, fmt(cell(serve["success"])),
                 "passed" if serve["audit"]["pass"] else "FAILED",
                 fmt(row(best_all.name, n_chart)["unseen-any"])) +
              ("" if serve["same_as_filters"] else "; episodes differing: %s"
               % serve["episodes_differing"]))
    if sweep:
        print("\nSuccess %% against the test angle (%d scenes per angle, %d demos):\n"
              % (args.angle_tests, n_chart))
        names = list(sweep["success"])
        print("| angle | " + " | ".join(names) + " |")
        print("|" + "---|" * (1 + len(names)))
        for i, a in enumerate(sweep["angles_deg"]):
            print("| %d | %s |" % (a, " | ".join("%.0f" % sweep["success"][x][i]["rate"]
                                                 for x in names)))
    strip = lambda r: {k: v for k, v in r.items() if k != "episodes"}
    write_json(b.path("results.json"), {
        "episodes_per_set": args.tests, "demos": counts, "steps": args.steps,
        "expert": expert,
        "success": {m.name: {str(n): row(m.name, n) for n in counts} for m in methods},
        "runs": {m.name: {str(n): {t: strip(results[m.name][n][t]) for t in TEST_SETS}
                          for n in counts} for m in methods},
        "training": {m.name: {str(n): models[(m.name, n)][1] for n in counts} for m in methods},
        "serve": strip(serve) if serve else None, "sweep": sweep, "timings": b.timings,
        "seconds": time.monotonic() - started})
    print("\n(all done in %.0f s; figures in %s)" % (time.monotonic() - started, b.out))
    b.pool.shutdown()
    ok = audits_ok and (serve is None or (serve["same_as_filters"] and serve["audit"]["pass"]))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
