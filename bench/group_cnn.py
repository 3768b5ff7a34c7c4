#!/usr/bin/python3
"""The e2cnn-like group network of bench/run.sh's group rows, and torch's and cv2.dnn's own
per-frame time on it.

The network is a plain-torch copy of what a user of e2cnn builds and exports (issue 15): three
5x5 group convolutions of 8 regular fields of C4 or C8 (a lifting layer from RGB, then two
field-to-field layers), each followed by a batch norm shared within each field (e2cnn's
InnerBatchNorm) and ReLU, then the mean over pixels and fields: |G| activations, eq-tools'
"group" kind. Filters are rotated copies: by quarter turns exactly (torch.rot90); for C8 the odd
elements' filters are the 45-degree bilinear rotation of the base filter, turned by quarter turns,
so the network is exactly equivariant under C8's C4 subgroup (which is what the probe checks)
and approximately under the rest, like e2cnn's sampled steerable filters. Random seeded weights:
the figures are timings. About 0.22 G multiply-adds per 64x64 frame for C4, 0.86 G for C8 (12 times that at 224x224).

  group_cnn.py make DIR
      writes DIR/e2c{4,8}_{64,canvas}.{pt,onnx,json}: the TorchScript module (torch.jit.script,
      frozen), the ONNX export (opset 11, dynamic batch, height and width) and the eq-tools
      pre-processing file ("64": input_size [64, 64], area resize; "canvas": fed at the canvas)
  group_cnn.py time FRAMES.pam MODEL.{pt,onnx} PRE.json THREADS
      runs the model on every frame of the PAM stream as eq-score does (square canvas, the
      pre-processing of PRE.json, one forward pass of element 0) with torch.jit.load (.pt) or
      cv2.dnn (.onnx) on THREADS intra-op threads, and prints
      "import_ms <import torch> load_ms <model load> frame_ms <median per-frame time, canvas +
      pre-processing + forward>"
"""
import json
import math
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
FIELDS = 8
KERNEL = 5


def rotated(w, j, n):
    """w (..., k, k) turned by element j of C_n, counter-clockwise as displayed."""
    import torch
    quarter, rest = divmod(j, n // 4)
    if rest:
        angle = 2 * math.pi * rest / n
        c, s = math.cos(angle), math.sin(angle)
        flat = w.reshape(-1, 1, w.shape[-2], w.shape[-1])
        # output pixel (x, y) samples the input at R(-angle) (x, y), y down
        theta = torch.tensor([[[c, -s, 0.0], [s, c, 0.0]]], dtype=w.dtype).expand(flat.shape[0], 2, 3)
        grid = torch.nn.functional.affine_grid(theta, list(flat.shape), align_corners=True)
        w = torch.nn.functional.grid_sample(flat, grid, align_corners=True).reshape(w.shape)
    return torch.rot90(w, quarter, dims=(-2, -1))


def lift_weight(w, n):
    """(F, C, k, k) -> (F n, C, k, k): channel f n + j is w_f turned by j (field-major)."""
    import torch
    return torch.cat([torch.stack([rotated(w[f], j, n) for j in range(n)]) for f in range(w.shape[0])])


def group_weight(v, n):
    """(G, F, n, k, k) -> (G n, F n, k, k): from input channel f n + m to output g n + j, the
    filter v[g, f, (m - j) mod n] turned by j."""
    import torch
    out_f, in_f, _, k, _ = v.shape
    weight = torch.zeros(out_f * n, in_f * n, k, k)
    for g in range(out_f):
        for j in range(n):
            for f in range(in_f):
                for m in range(n):
                    weight[g * n + j, f * n + m] = rotated(v[g, f, (m - j) % n], j, n)
    return weight


def make_model(n, seed=15):
    import torch

    class GroupCnn(torch.nn.Module):
        def __init__(self):
            super().__init__()
            gen = torch.Generator().manual_seed(seed)
            self.conv1 = torch.nn.Conv2d(3, FIELDS * n, KERNEL, padding=KERNEL // 2)
            self.conv2 = torch.nn.Conv2d(FIELDS * n, FIELDS * n, KERNEL, padding=KERNEL // 2)
            self.conv3 = torch.nn.Conv2d(FIELDS * n, FIELDS * n, KERNEL, padding=KERNEL // 2)
            self.bns = torch.nn.ModuleList([torch.nn.BatchNorm2d(FIELDS * n) for _ in range(3)])
            with torch.no_grad():
                self.conv1.weight.copy_(lift_weight(torch.randn(FIELDS, 3, KERNEL, KERNEL, generator=gen) * 0.2, n))
                for conv in (self.conv2, self.conv3):
                    conv.weight.copy_(group_weight(
                        torch.randn(FIELDS, FIELDS, n, KERNEL, KERNEL, generator=gen) * (0.5 / (FIELDS * n * KERNEL)), n))
                for conv in (self.conv1, self.conv2, self.conv3):  # one bias per field
                    conv.bias.copy_((torch.randn(FIELDS, generator=gen) * 0.1).repeat_interleave(n))
                for bn in self.bns:  # InnerBatchNorm: statistics shared within each field
                    bn.running_mean.copy_((torch.rand(FIELDS, generator=gen) * 0.2).repeat_interleave(n))
                    bn.running_var.copy_((torch.rand(FIELDS, generator=gen) + 0.5).repeat_interleave(n))
                    bn.weight.copy_((torch.rand(FIELDS, generator=gen) + 0.5).repeat_interleave(n))
                    bn.bias.copy_((torch.randn(FIELDS, generator=gen) * 0.1).repeat_interleave(n))
            self.register_buffer("field_mean", torch.cat([torch.eye(n)] * FIELDS, dim=1) / FIELDS)

        def forward(self, x):
            x = torch.relu(self.bns[0](self.conv1(x)))
            x = torch.relu(self.bns[1](self.conv2(x)))
            x = torch.relu(self.bns[2](self.conv3(x)))
            pooled = torch.flatten(torch.nn.functional.adaptive_avg_pool2d(x, 1), 1)  # GlobalAveragePool
            return torch.nn.functional.linear(pooled, self.field_mean)  # (B, n): mean over fields

    model = GroupCnn()
    model.eval()
    return model


def make(out):
    import torch
    os.makedirs(out, exist_ok=True)
    for n in (4, 8):
        model = make_model(n)
        scripted = torch.jit.freeze(torch.jit.script(model))
        for size in ("64", "canvas"):
            name = os.path.join(out, f"e2c{n}_{size}")
            torch.jit.save(scripted, name + ".pt")
            with torch.no_grad():
                torch.onnx.export(model, torch.zeros(1, 3, 64, 64), name + ".onnx", opset_version=11,
                                  input_names=["input"], output_names=["activations"],
                                  dynamic_axes={"input": {0: "batch", 2: "height", 3: "width"}})
            pre = {"kind": "group", "group": f"C{n}", "channels": "rgb", "mean": 0.5, "std": 0.25}
            if size == "64":
                pre.update(input_size=[64, 64], resize="area")
            with open(name + ".json", "w") as f:
                json.dump(pre, f, indent=1)
                f.write("\n")


def time_model(stream, model_path, pre_path, threads):
    sys.path.insert(0, HERE)
    import reference  # split_stream, decode, to_square, cnn_input: eq-tools' pre-processing
    import cv2
    import numpy as np
    reference.keep_heap()
    with open(pre_path) as f:
        reference.CNN.update(pre=json.load(f))
    with open(stream, "rb") as f:
        items = list(reference.split_stream(f.read()))
    frames = [reference.decode(fmt, blob) for fmt, blob in items]  # decoding is not timed
    fmt = items[0][0]
    imported = 0.0
    if model_path.endswith(".pt"):
        start = time.perf_counter()
        import torch
        imported = time.perf_counter() - start
        torch.set_num_threads(threads)
        start = time.perf_counter()
        net = torch.jit.load(model_path)
        load = time.perf_counter() - start

        def run(batch):
            with torch.inference_mode():
                return net(torch.from_numpy(batch)).numpy()
    else:
        cv2.setNumThreads(threads)
        start = time.perf_counter()
        net = cv2.dnn.readNetFromONNX(model_path)
        net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
        net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
        load = time.perf_counter() - start

        def run(batch):
            net.setInput(batch)
            return net.forward()
    times = []
    for frame in frames:
        start = time.perf_counter()
        canvas = reference.to_square(frame)
        a = run(reference.cnn_input(fmt, [canvas]))
        int(np.argmax(a[0]))
        times.append(time.perf_counter() - start)
    steady = times[1:] if len(times) > 1 else times  # the first pass warms allocators and caches
    print("import_ms %.3f load_ms %.3f frame_ms %.3f"
          % (1000 * imported, 1000 * load, 1000 * statistics.median(steady)))


def main(argv):
    if len(argv) == 3 and argv[1] == "make":
        make(argv[2])
    elif len(argv) == 6 and argv[1] == "time":
        time_model(argv[2], argv[3], argv[4], int(argv[5]))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main(sys.argv)
