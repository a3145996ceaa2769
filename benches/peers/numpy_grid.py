#!/usr/bin/env python3
"""Peer of benches/bags.rs: the same per-cell gridding as irl_costmap::grid in numpy.

    numpy_grid.py POINTS.f32 ROWS COLS RES RUNS   prints the median seconds of RUNS runs
POINTS.f32 holds N x 4 little-endian float32 (x, y, z, intensity).
"""
import sys
import time

import numpy as np


def grid(points, rows, cols, res):
    x, y, z, inten = points.T
    ok = np.isfinite(points).all(axis=1)
    col = np.floor((x + cols * res / 2) / res)
    row = np.floor((y + rows * res / 2) / res)
    ok &= (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    idx = (row[ok] * cols + col[ok]).astype(np.int64)
    z, inten = z[ok], inten[ok]
    n = rows * cols
    count = np.bincount(idx, minlength=n).astype(np.float32)
    max_z = np.full(n, -np.inf, np.float32)
    min_z = np.full(n, np.inf, np.float32)
    np.maximum.at(max_z, idx, z)
    np.minimum.at(min_z, idx, z)
    seen = count > 0
    safe = np.where(seen, count, 1)
    mean_z = np.bincount(idx, weights=z, minlength=n) / safe
    mean_i = np.bincount(idx, weights=inten, minlength=n) / safe
    out = np.zeros((7, n), np.float32)
    out[0, seen], out[1, seen] = max_z[seen], min_z[seen]
    out[2], out[3] = mean_z, np.where(seen, max_z - min_z, 0)
    out[4], out[5], out[6] = np.log1p(count), mean_i, seen
    return out.reshape(7, rows, cols)


def main():
    path, rows, cols, res, runs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    points = np.fromfile(path, dtype="<f4").reshape(-1, 4)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        grid(points, rows, cols, res)
        times.append(time.perf_counter() - start)
    print(f"{np.median(times):.6f}")


if __name__ == "__main__":
    main()
