#!/usr/bin/python3
"""Makes the 224x224 ONNX CNN of bench/run.sh: a small untrained (seeded, random weights) torch
network that gives one score per 224x224 RGB image, written as

  DIR/cnn224.onnx   the network (opset 11, which OpenCV 4.6's dnn module reads; the batch
                    dimension is dynamic, so a whole orbit goes through in one forward pass)
  DIR/cnn224.json   its eq-tools pre-processing file (kind "scalar", see eq(7))
  DIR/cnn224.pt     its state_dict, so that bench/reference.py's torch mode runs the same network

The weights are random: the figures are timings, the scores mean nothing, and eq-canon and the
references need only agree on them. Deterministic (torch.manual_seed); nothing is downloaded.
About 5 M multiply-adds per image, 20 M per C4 orbit.

Usage: make_cnn.py DIR          (importable: bench/reference.py takes Cnn224 and PREPROCESSING)
"""
import json
import os
import sys

import torch

SEED = 20260315
SIDE = 224

# The pre-processing eq-canon applies (and bench/reference.py repeats): samples / 255, RGB order,
# ImageNet's mean and std per channel, no resize for 224x224 canvases.
PREPROCESSING = {
    "kind": "scalar",
    "group": "C4",
    "input_size": [SIDE, SIDE],
    "resize": "area",
    "channels": "rgb",
    "scale": 1.0 / 255.0,
    "mean": [0.485, 0.456, 0.406],
    "std": [0.229, 0.224, 0.225],
    "layout": "nchw",
    "output": "score",
}


class Cnn224(torch.nn.Module):
    """Four strided 3x3 conv layers (one max pool), global average pool, linear: (B, 1)."""

    def __init__(self):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(3, 8, 3, stride=2, padding=1)    # 8 x 112 x 112
        self.pool = torch.nn.MaxPool2d(2)                              # 8 x 56 x 56
        self.conv2 = torch.nn.Conv2d(8, 16, 3, stride=2, padding=1)   # 16 x 28 x 28
        self.conv3 = torch.nn.Conv2d(16, 32, 3, stride=2, padding=1)  # 32 x 14 x 14
        self.conv4 = torch.nn.Conv2d(32, 32, 3, stride=2, padding=1)  # 32 x 7 x 7
        self.gap = torch.nn.AdaptiveAvgPool2d(1)                       # exported as GlobalAveragePool
        self.head = torch.nn.Linear(32, 1)

    def forward(self, x):
        x = self.pool(torch.relu(self.conv1(x)))
        x = torch.relu(self.conv2(x))
        x = torch.relu(self.conv3(x))
        x = torch.relu(self.conv4(x))
        return self.head(torch.flatten(self.gap(x), 1))


def make(seed=SEED):
    torch.manual_seed(seed)
    model = Cnn224()
    model.eval()
    return model


def main(argv):
    if len(argv) != 2:
        raise SystemExit(__doc__)
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    model = make()
    torch.save(model.state_dict(), os.path.join(out, "cnn224.pt"))
    with torch.no_grad():
        torch.onnx.export(model, torch.zeros(4, 3, SIDE, SIDE), os.path.join(out, "cnn224.onnx"),
                          opset_version=11, input_names=["input"], output_names=["score"],
                          dynamic_axes={"input": {0: "batch"}, "score": {0: "batch"}})
    with open(os.path.join(out, "cnn224.json"), "w") as f:
        json.dump(PREPROCESSING, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv)
