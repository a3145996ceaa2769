#!/usr/bin/env python3
"""Peer of benches/train_step.rs: the same MS-FCN in PyTorch on the CPU.

    torch_msfcn.py ROWS COLS WIDTH RUNS   prints "<forward s> <train step s>" (medians)
The train step is batch 1: forward, loss = sum(c * g) with a fixed g (the MEDIRL gradient
injection), backward, Adam with weight decay.
"""
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class MsFcn(nn.Module):
    def __init__(self, in_channels=7, width=16):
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


def main():
    rows, cols, width, runs = (int(a) for a in sys.argv[1:5])
    torch.manual_seed(0)
    net = MsFcn(width=width)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    x = torch.randn(1, 7, rows, cols)
    g = torch.randn(1, 1, rows, cols)
    fwd, step = [], []
    for _ in range(runs):
        with torch.no_grad():
            t = time.perf_counter()
            net(x)
            fwd.append(time.perf_counter() - t)
        t = time.perf_counter()
        opt.zero_grad()
        (net(x) * g).sum().backward()
        opt.step()
        step.append(time.perf_counter() - t)
    print(f"{median(fwd):.6f} {median(step):.6f}")


if __name__ == "__main__":
    main()
