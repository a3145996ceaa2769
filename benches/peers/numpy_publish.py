#!/usr/bin/env python3
"""Peer of benches/forward.rs: the node's published values (docs/design.md section 2, with a model's
range offsets) in numpy, the OccupancyGrid and Nav2's raw costmap of one frame's costs.

    numpy_publish.py COST.f32 OBSERVED.f32 OFFSETS.f32 ROWS COLS RES THRESHOLD FREE TRUST FOOTPRINT RUNS OUT.i8
        prints the median seconds of RUNS runs and writes the OccupancyGrid data then the raw
        costmap's (as int8 / uint8 bytes) for comparison. OFFSETS holds 32 bands x 8 sectors.
The grid's geometry (each cell's distance and offset) is computed once, as a node with a fixed
grid would; only the per-frame work is timed.
"""
import sys
import time

import numpy as np


def geometry(rows, cols, res, offsets):
    x = (np.arange(cols, dtype=np.float32) + 0.5) * res - cols * res / 2
    y = (np.arange(rows, dtype=np.float32) + 0.5) * res - rows * res / 2
    xs, ys = np.meshgrid(x, y)
    distance = np.hypot(xs, ys).ravel()
    band = np.minimum((distance / 0.5).astype(np.int64), offsets.shape[0] - 1)
    turns = np.arctan2(ys, xs).ravel() / (2 * np.pi) + 0.5 / offsets.shape[1]
    sector = (np.mod(turns, 1.0) * offsets.shape[1]).astype(np.int64) % offsets.shape[1]
    return distance, offsets[band, sector]


def publish(cost, observed, distance, offset, threshold, free, trust, footprint):
    c = cost - offset
    above = c >= threshold
    graded = np.where(above, 1.0, np.clip((c - free) / (threshold - free), 0.0, 1.0))
    lethal = above & (distance >= footprint)
    unknown = (observed == 0) & (distance > trust)
    occupancy = np.round(98 * graded).astype(np.int8)
    occupancy[lethal] = 100
    occupancy[unknown] = -1
    raw = np.round(252 * graded).astype(np.uint8)
    raw[lethal] = 254
    raw[unknown] = 255
    return occupancy, raw


def main():
    cost_file, observed_file, offsets_file = sys.argv[1:4]
    rows, cols = int(sys.argv[4]), int(sys.argv[5])
    res, threshold, free, trust, footprint = map(float, sys.argv[6:11])
    runs, out = int(sys.argv[11]), sys.argv[12]
    cost = np.fromfile(cost_file, dtype="<f4")
    observed = np.fromfile(observed_file, dtype="<f4")
    offsets = np.fromfile(offsets_file, dtype="<f4").reshape(32, 8)
    distance, offset = geometry(rows, cols, res, offsets)
    times = []
    for _ in range(runs + 1):
        t = time.perf_counter()
        occupancy, raw = publish(cost, observed, distance, offset, threshold, free, trust, footprint)
        times.append(time.perf_counter() - t)
    print(np.median(times[1:]))
    with open(out, "wb") as f:
        f.write(occupancy.tobytes())
        f.write(raw.tobytes())


if __name__ == "__main__":
    main()
