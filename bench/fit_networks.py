#!/usr/bin/python3
"""eq-fit's networks on the pick-and-place benchmark's scenes: training time, size, and the
per-frame time of -m torchscript: against torch's own (issue 27, item 4).

    bench/fit_networks.py [--build DIR] [--upright 300] [--frames 300] [--runs 5]
                          [--threads 1,2] [--rows gcnn-C4,gcnn-C8,gcnn-C16,refcnn-C8]

For each row: eq-fit --network trains on the benchmark's upright scenes (examples/pickplace,
seeded, its default epochs and options, the group's orbit options: --disk-mask off the grid),
on 1 and 2 intra-op threads; wall and CPU seconds (the process's own, os.wait4), the parameter
count, the model's bytes, the identity rates. Then inference on unseen-any test scenes, one
intra-op thread, in CPU time (user + system: on these shared machines a process's own CPU
time moves far less with the load than its wall time, and both sides run on one thread):
eq-score's per-frame time as whole processes, (t(N frames) - t(1 frame)) / (N - 1), medians of
--runs (libtorch's load, 0.5 to 0.9 s and varying by 0.1 to 0.3 s, cancels out only with
hundreds of frames); torch's, in one Python process (time.process_time) with the model loaded
by torch.jit.load and frozen (as eq-score's plug-in does) and not frozen, per frame the canvas
(cut to the disk off the grid), the pre-processing of the model's file and the forward pass:
one pass of the canvas for gcnn (kind group), the orbit in one batch for refcnn (kind
reference; turned with cv2.warpAffine, bilinear, as eq-tools turns it), decoding excluded;
median over frames. Prints a markdown table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(SRC, "examples", "pickplace"))
sys.path.insert(0, HERE)


def cpu_timed(argv, stdin):
    """(stdout, wall seconds, user + system seconds of the process)."""
    start = time.perf_counter()
    p = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    # The input is written by a thread while the output is read: eq-score's records fill the
    # pipe before it has read every frame, so writing all the input first deadlocks. (Not
    # communicate(): it reaps the process, and os.wait4 gives its CPU time.)
    def feed():
        p.stdin.write(stdin)
        p.stdin.close()
    writer = threading.Thread(target=feed)
    writer.start()
    err_reader = threading.Thread(target=lambda: errs.append(p.stderr.read()))
    errs = []
    err_reader.start()
    out = p.stdout.read()
    writer.join()
    err_reader.join()
    err = errs[0]
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.stderr.write(err.decode(errors="replace"))
        raise SystemExit("fit_networks.py: %s failed" % " ".join(argv))
    return out, wall, usage.ru_utime + usage.ru_stime


def torch_frame_ms(model, pre, pngs, group, disk, freeze):
    """Median per-frame ms of torch on the frames (see the module's docstring)."""
    import cv2
    import numpy as np
    import torch
    import reference
    reference.keep_heap()
    torch.set_num_threads(1)
    reference.CNN.clear()
    reference.CNN.update(pre=pre)
    net = torch.jit.load(model)
    net.eval()
    if freeze:
        net = torch.jit.freeze(net)
    n = int(group[1:])
    frames = [reference.decode("png", png) for png in pngs]
    side = frames[0].shape[0]
    c = (side - 1) / 2
    yy, xx = np.mgrid[0:side, 0:side]
    inside = ((xx - c) ** 2 + (yy - c) ** 2 <= (side / 2) ** 2)[..., None]
    times = []
    for frame in frames:
        start = time.process_time()
        canvas = reference.to_square(frame)
        if disk:
            canvas = canvas * inside.astype(canvas.dtype)
        if pre["kind"] == "group":
            orbit = [canvas]
        else:
            orbit = []
            for k in range(n):
                if (4 * k) % n == 0:
                    orbit.append(np.ascontiguousarray(np.rot90(canvas, 4 * k // n)))
                else:
                    m = cv2.getRotationMatrix2D((c, c), 360.0 * k / n, 1.0)
                    turned = cv2.warpAffine(canvas, m, (side, side), flags=cv2.INTER_LINEAR)
                    orbit.append(turned * inside.astype(turned.dtype) if disk else turned)
        x = reference.cnn_input("png", orbit)
        with torch.inference_mode():
            out = net(torch.from_numpy(x)).numpy()
        int(np.argmax(out.reshape(-1)))
        times.append(time.process_time() - start)
    return 1000 * statistics.median(times[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(SRC, "build"))
    ap.add_argument("--upright", type=int, default=300)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--rows", default="gcnn-C4,gcnn-C8,gcnn-C16,refcnn-C8")
    args = ap.parse_args()
    import benchmark  # examples/pickplace
    fit = os.path.join(args.build, "eq-fit")
    score = os.path.join(args.build, "eq-score")
    _, upright = benchmark.make_set("upright", args.upright)
    _, tests = benchmark.make_set("unseen-any", args.frames)
    stream = b"".join(upright)
    work = tempfile.mkdtemp(prefix="eq-fit-networks-")
    print("| row | threads | training wall s | CPU s | parameters | model bytes | train / "
          "held-out identity | eq-score CPU ms/frame | torch CPU ms/frame (frozen / not) | "
          "eq / torch frozen |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in args.rows.split(","):
        network, group = row.split("-")
        orbit = benchmark.orbit_args(group)
        disk = "--disk-mask" in orbit
        for threads in [int(t) for t in args.threads.split(",")]:
            model = os.path.join(work, "%s-%d.pt" % (row, threads))
            out, wall, cpu = cpu_timed([fit, "--network", network, *orbit, "--intra-threads",
                                        str(threads), "--model", model, "-"], stream)
            report = json.loads(out)
            cells = ["%.1f" % wall, "%.1f" % cpu, "%d" % report["parameters"],
                     "%d" % report["model_bytes"],
                     "%.1f / %.1f %%" % (100 * report["train_identity_rate"],
                                         100 * report["held_out_identity_rate"])]
            if threads == 1:
                scorer = ["-m", "torchscript:" + model]
                one, many = [], []
                for _ in range(args.runs):
                    one.append(cpu_timed([score, *orbit, *scorer], tests[0])[2])
                    many.append(cpu_timed([score, *orbit, *scorer], b"".join(tests))[2])
                eq_ms = 1000 * (statistics.median(many) - statistics.median(one)) / (
                    len(tests) - 1)
                with open(os.path.splitext(model)[0] + ".json") as f:
                    pre = json.load(f)
                frozen = torch_frame_ms(model, pre, tests, group, disk, True)
                plain = torch_frame_ms(model, pre, tests, group, disk, False)
                cells += ["%.2f" % eq_ms, "%.2f / %.2f" % (frozen, plain),
                          "%.2fx" % (eq_ms / frozen)]
            else:
                cells += ["", "", ""]
            print("| %s | %d | %s |" % (row, threads, " | ".join(cells)), flush=True)
    print("\n(load: %s)" % open("/proc/loadavg").read().strip())


if __name__ == "__main__":
    main()
