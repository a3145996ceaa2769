#!/usr/bin/env python3
"""Peer of benches/bags.rs: the same per-cell gridding as irl_costmap::grid in numpy, all twelve
channels (the heights, and the surfaces from each cell's vertical intervals, as
docs/design.md section 2 defines them), for one cloud measured from the grid's centre.

    numpy_grid.py POINTS.f32 ROWS COLS RES VEHICLE_HEIGHT RUNS OUT.f32
prints the median seconds of RUNS runs and writes the grid (12 x ROWS x COLS little-endian
float32, channel-major) to OUT.f32, for the bench to compare with its own.
POINTS.f32 holds N x 4 little-endian float32 (x, y, z, intensity).
"""
import sys
import time

import numpy as np

MIN_GAP, GAP_PER_METRE, MAX_HEADROOM = 0.3, 0.0465, 4.0


def grid(points, rows, cols, res, vehicle_height):
    x, y, z, inten = points.T
    ok = np.isfinite(points).all(axis=1)
    col = (x + np.float32(cols * res / 2)) / np.float32(res)
    row = (y + np.float32(rows * res / 2)) / np.float32(res)
    ok &= (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
    idx = (row[ok].astype(np.int64) * cols + col[ok].astype(np.int64))
    z, inten, rng = z[ok], inten[ok], np.hypot(x[ok], y[ok])
    n = rows * cols
    count = np.bincount(idx, minlength=n)
    max_z = np.full(n, -np.inf, np.float32)
    min_z = np.full(n, np.inf, np.float32)
    np.maximum.at(max_z, idx, z)
    np.minimum.at(min_z, idx, z)
    seen = count > 0
    safe = np.where(seen, count, 1)
    out = np.zeros((12, n), np.float32)
    out[0, seen], out[1, seen] = max_z[seen], min_z[seen]
    out[2] = np.bincount(idx, weights=z, minlength=n) / safe
    out[3] = np.where(seen, max_z - min_z, 0)
    out[4], out[6], out[7] = np.log1p(count), seen, seen  # one cloud: recency 1 where seen
    out[5] = np.bincount(idx, weights=inten, minlength=n) / safe

    # The surfaces: each cell's returns sorted by height; two neighbours in height split the
    # cell's intervals when farther apart than max(MIN_GAP, GAP_PER_METRE * range); the first
    # gap of at least the vehicle's height ends the surface (its top below the gap).
    order = np.lexsort((z, idx))
    zs, rs, cs = z[order], rng[order], idx[order]
    m = len(zs)
    same = cs[1:] == cs[:-1]
    gap = zs[1:] - zs[:-1]
    stop = same & (gap >= vehicle_height)
    split = same & (gap > np.maximum(MIN_GAP, GAP_PER_METRE * np.maximum(rs[1:], rs[:-1])))
    first = np.ones(m, bool)
    first[1:] = ~same
    starts = np.where(first, np.arange(m), 0)
    starts[1:] = np.where(split, np.arange(1, m), starts[1:])
    interval_start = np.maximum.accumulate(starts)
    # Each seen cell's end: its first stop, else its last return.
    last = np.ones(m, bool)
    last[:-1] = ~same
    end = np.full(n, m, np.int64)
    np.minimum.at(end, cs[1:][stop], np.nonzero(stop)[0])
    stopped = end < m
    end_of_cell = np.zeros(n, np.int64)
    end_of_cell[cs[last]] = np.nonzero(last)[0]
    end, stopped = np.where(stopped, end, end_of_cell)[seen], stopped[seen]
    bottom = interval_start[end]
    below = ~first[bottom]
    out[8, seen] = zs[end]
    out[9, seen] = zs[end] - zs[bottom]
    out[10, seen] = np.where(stopped, np.minimum(gap[np.minimum(end, m - 2)], MAX_HEADROOM), MAX_HEADROOM)
    out[11, seen] = np.where(below, zs[bottom] - zs[np.maximum(bottom - 1, 0)], 0)
    return out.reshape(12, rows, cols)


def main():
    path, rows, cols, res = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    vehicle_height, runs, out = float(sys.argv[5]), int(sys.argv[6]), sys.argv[7]
    points = np.fromfile(path, dtype="<f4").reshape(-1, 4)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        result = grid(points, rows, cols, res, vehicle_height)
        times.append(time.perf_counter() - start)
    result.astype("<f4").tofile(out)
    print(f"{np.median(times):.6f}")


if __name__ == "__main__":
    main()
