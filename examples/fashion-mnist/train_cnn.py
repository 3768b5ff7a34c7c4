#!/usr/bin/python3
"""Train the ONNX canonicalization CNN for Fashion-MNIST and export it for eq-tools.

A small three-layer CNN gives one score per image. It is trained with the canonicalization
prior (Mondal et al. 2023): for an upright training image I, the scores of the C4 orbit
(torch.rot90(I, k), k = 0..3, the sense of conventions section 1) go through a softmax, and
the cross-entropy with target k = 0 (the identity) is minimised. Only upright images and no
labels are used. The network is exported as cnn.onnx with the pre-processing file cnn.json
(kind "scalar": one score per orbit element, the orbit scored in one batched forward pass), so
that

    eq-canon -g C4 -m onnx:examples/fashion-mnist/cnn.onnx frames.pgm

canonicalizes with it. The script ends by printing the identity rate that torch itself
measures on the 10,000 test images turned by every element of C4 (the fraction whose argmax
turns them back to upright).

Data: Debian's dataset-fashion-mnist (/usr/share/datasets/fashion-mnist). Deterministic: fixed
seeds, two threads, deterministic algorithms. About 2-4 minutes on two idle cores.

Usage: examples/fashion-mnist/train_cnn.py [--epochs N] [--out DIR]
"""
import argparse
import gzip
import json
import os
import sys
import time

import numpy as np
import torch

DATA = "/usr/share/datasets/fashion-mnist"


def read_idx_images(path):
    with gzip.open(path, "rb") as f:
        raw = f.read()
    magic, count, rows, cols = np.frombuffer(raw[:16], dtype=">u4")
    if magic != 2051:
        sys.exit(f"train_cnn.py: {path} is not an IDX image file (magic {magic})")
    return np.frombuffer(raw[16:], dtype=np.uint8).reshape(count, rows, cols)


class ScoreCnn(torch.nn.Module):
    """Three conv layers and a linear read-out: one score per 1x28x28 image in [0, 1]."""

    def __init__(self):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(1, 8, 3, padding=1)
        self.conv2 = torch.nn.Conv2d(8, 16, 3, padding=1)
        self.conv3 = torch.nn.Conv2d(16, 32, 3, padding=1)
        self.pool = torch.nn.MaxPool2d(2)
        self.head = torch.nn.Linear(32 * 7 * 7, 1)

    def forward(self, x):
        x = self.pool(torch.relu(self.conv1(x)))  # 8 x 14 x 14
        x = self.pool(torch.relu(self.conv2(x)))  # 16 x 7 x 7
        x = torch.relu(self.conv3(x))
        return self.head(torch.flatten(x, 1))  # (B, 1)


def orbit_scores(model, images):
    """(B, 4) scores of the C4 orbit of a (B, 1, H, W) batch: column k scores rot90(I, k)."""
    orbit = torch.cat([torch.rot90(images, k, dims=(2, 3)) for k in range(4)])
    return model(orbit).view(4, -1).t()


def identity_rate(model, images, batch=1000):
    """Fraction of the images turned by every element of C4 that the argmax turns back."""
    hits = 0
    with torch.no_grad():
        for start in range(0, len(images), batch):
            upright = images[start:start + batch]
            for turn in range(4):
                turned = torch.rot90(upright, turn, dims=(2, 3))
                chosen = orbit_scores(model, turned).argmax(dim=1)
                hits += int(((chosen + turn) % 4 == 0).sum())
    return hits / (4 * len(images))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    args = parser.parse_args()

    torch.manual_seed(20260314)
    torch.set_num_threads(2)
    torch.use_deterministic_algorithms(True)
    generator = torch.Generator().manual_seed(7)

    def load(name):
        pixels = read_idx_images(os.path.join(DATA, name)).astype(np.float32) / 255.0
        return torch.from_numpy(pixels).unsqueeze(1)

    train = load("train-images-idx3-ubyte.gz")
    test = load("t10k-images-idx3-ubyte.gz")
    held_out = train[-5000:]
    train = train[:-5000]

    model = ScoreCnn()
    optimiser = torch.optim.Adam(model.parameters(), lr=3e-3)
    batch = 128
    steps = args.epochs * (len(train) // batch)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=3e-3, total_steps=steps)
    target = torch.zeros(batch, dtype=torch.long)  # the identity element, k = 0
    started = time.time()
    for epoch in range(args.epochs):
        model.train()
        order = torch.randperm(len(train), generator=generator)
        total = 0.0
        for step in range(len(train) // batch):
            images = train[order[step * batch:(step + 1) * batch]]
            loss = torch.nn.functional.cross_entropy(orbit_scores(model, images), target)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            total += float(loss)
        model.eval()
        print(f"epoch {epoch + 1}: loss {total / (len(train) // batch):.4f}, "
              f"held-out identity rate {identity_rate(model, held_out[:2000]):.4f}, "
              f"{time.time() - started:.0f} s", flush=True)

    model.eval()
    onnx_path = os.path.join(args.out, "cnn.onnx")
    torch.onnx.export(model, torch.zeros(4, 1, 28, 28), onnx_path, opset_version=11,
                      input_names=["input"], output_names=["score"],
                      dynamic_axes={"input": {0: "batch"}, "score": {0: "batch"}})
    preprocessing = {
        "kind": "scalar",
        "group": "C4",
        "input_size": [28, 28],
        "resize": "area",
        "channels": "grey",
        "scale": 1.0 / 255.0,
        "mean": [0.0],
        "std": [1.0],
        "layout": "nchw",
        "output": "score",
    }
    with open(os.path.join(args.out, "cnn.json"), "w") as f:
        json.dump(preprocessing, f, indent=2)
        f.write("\n")
    print(f"test identity rate (torch, C4, {4 * len(test)} turned images): "
          f"{identity_rate(model, test):.4f}")
    print(f"wrote {onnx_path} ({os.path.getsize(onnx_path)} bytes) and cnn.json")


if __name__ == "__main__":
    main()
