#!/usr/bin/env python3
"""Peer of benches/train_step.rs and benches/forward.rs: the same MS-FCN in PyTorch on the CPU.

    torch_msfcn.py step ROWS COLS WIDTH CHANNELS RUNS [BATCH]
        prints "<forward s> <train step s>" (medians) for random weights; the train step is
        forward, loss = sum(c * g) with a fixed g (the MEDIRL gradient injection), backward,
        Adam with weight decay, on a batch of BATCH (default 1); the forward is batch 1.
    torch_msfcn.py forward MODEL.safetensors INPUT.f32 ROWS COLS RUNS OUTPUT.f32
        loads our model file's weights (its keys are PyTorch's), runs the forward pass on the
        normalised input (float32, [channels, ROWS, COLS], as many channels as the weights
        take), prints the median seconds and writes the costs for comparison.
"""
import json
import struct
import sys
import time

import numpy as np

import torch
import torch.nn as nn
import torch.nn.functional as F


class MsFcn(nn.Module):
    def __init__(self, in_channels, width=16):
        super().__init__()
        conv = lambda i, o, k: nn.Conv2d(i, o, k, padding=k // 2)
        self.full_5x5 = conv(in_channels, width, 5)
        self.full_3x3 = conv(width, width, 3)
        self.coarse_3x3_a = conv(width, width, 3)
        self.coarse_3x3_b = conv(width, width, 3)
        self.mix_1x1 = conv(2 * width, width, 1)
        self.out_1x1 = conv(width, 1, 1)

    def forward(self, x):
        rows, cols = x.shape[-2:]
        full = torch.sigmoid(self.full_3x3(torch.sigmoid(self.full_5x5(x))))
        coarse = F.max_pool2d(full, 2)
        coarse = torch.sigmoid(self.coarse_3x3_b(torch.sigmoid(self.coarse_3x3_a(coarse))))
        up = F.interpolate(coarse, size=(rows, cols), mode="bilinear", align_corners=False)
        return torch.sigmoid(self.out_1x1(torch.sigmoid(self.mix_1x1(torch.cat([full, up], 1)))))


def median(xs):
    return sorted(xs)[len(xs) // 2]


def load_safetensors(path):
    """The tensors of a SafeTensors file (8-byte header length, JSON header, raw data)."""
    raw = open(path, "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    out = {}
    for key, t in header.items():
        if key == "__metadata__":
            continue
        assert t["dtype"] == "F32", t
        start, end = t["data_offsets"]
        out[key] = torch.from_numpy(np.frombuffer(raw[8 + n + start:8 + n + end], dtype=np.float32).reshape(t["shape"]).copy())
    return out


def forward(model, input_file, rows, cols, runs, output_file):
    weights = load_safetensors(model)
    width, channels = weights["full_5x5.weight"].shape[:2]
    net = MsFcn(channels, width)
    net.load_state_dict(weights)
    net.eval()
    x = torch.from_numpy(np.fromfile(input_file, dtype=np.float32).reshape(1, channels, rows, cols))
    times = []
    with torch.no_grad():
        for _ in range(runs):
            t = time.perf_counter()
            y = net(x)
            times.append(time.perf_counter() - t)
    y.numpy().astype(np.float32).tofile(output_file)
    print(f"{median(times):.6f}")


def main():
    if sys.argv[1] == "forward":
        model, input_file, rows, cols, runs, output_file = sys.argv[2:8]
        forward(model, input_file, int(rows), int(cols), int(runs), output_file)
        return
    assert sys.argv[1] == "step", __doc__
    rows, cols, width, channels, runs = (int(a) for a in sys.argv[2:7])
    batch = int(sys.argv[7]) if len(sys.argv) > 7 else 1
    torch.manual_seed(0)
    net = MsFcn(channels, width)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    x1 = torch.randn(1, channels, rows, cols)
    x = torch.randn(batch, channels, rows, cols)
    g = torch.randn(batch, 1, rows, cols)
    fwd, step = [], []
    for _ in range(runs):
        with torch.no_grad():
            t = time.perf_counter()
            net(x1)
            fwd.append(time.perf_counter() - t)
        t = time.perf_counter()
        opt.zero_grad()
        (net(x) * g).sum().backward()
        opt.step()
        step.append(time.perf_counter() - t)
    print(f"{median(fwd):.6f} {median(step):.6f}")


if __name__ == "__main__":
    main()
