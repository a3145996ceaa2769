#!/usr/bin/env python3
"""Peer of benches/mdp.rs: soft value iteration + policy + forward pass on the 8-connected grid
in vectorised numpy, with the definitions of docs/design.md section 3.

    numpy_mdp.py COST.f32 ROWS COLS PATH.u32 ALPHA BETA RUNS
prints "<median seconds> <nll> <sweeps>".
"""
import sys
import time

import numpy as np

ACTIONS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def shifted(a, dr, dc, fill):
    """out[r, c] = a[r + dr, c + dc], `fill` outside."""
    out = np.full_like(a, fill)
    rows, cols = a.shape
    out[max(0, -dr):rows - max(0, dr), max(0, -dc):cols - max(0, dc)] = a[max(0, dr):rows + min(0, dr) or None, max(0, dc):cols + min(0, dc) or None]
    return out


def demo_loss(cost, path, alpha, beta, tol=1e-4, max_iters=1000, svf_per_cell=4, svf_tol=1e-4):
    rows, cols = cost.shape
    q = beta + alpha * cost
    lens = [np.sqrt(2.0) if dr and dc else 1.0 for dr, dc in ACTIONS]
    goal = divmod(path[-1], cols)
    v = np.full((rows, cols), -np.inf, np.float32)
    v[goal] = 0
    sweeps = 0
    for sweeps in range(1, max_iters + 1):
        terms = np.stack([shifted(v - l * q, dr, dc, -np.inf) for (dr, dc), l in zip(ACTIONS, lens)])
        m = terms.max(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            new = m + np.log(np.exp(terms - np.where(np.isfinite(m), m, 0)).sum(axis=0))
        new[goal] = 0
        finite = np.isfinite(new) & np.isfinite(v)
        done = np.isfinite(new).all() and np.abs(new - v)[finite].max() < tol
        v = new
        if done:
            break
    terms = np.stack([shifted(v - l * q, dr, dc, -np.inf) for (dr, dc), l in zip(ACTIONS, lens)])
    with np.errstate(invalid="ignore"):
        pi = np.exp(terms - v)
    pi[:, goal[0], goal[1]] = 0
    nll = 0.0
    for s, t in zip(path[:-1], path[1:]):
        (r, c), (r2, c2) = divmod(s, cols), divmod(t, cols)
        nll -= np.log(pi[ACTIONS.index((r2 - r, c2 - c)), r, c])
    d = np.zeros((rows, cols), np.float32)
    d[divmod(path[0], cols)] = 1
    expected = np.zeros_like(d)
    for _ in range(int(np.ceil(svf_per_cell * len(path)))):
        moved = [d * pi[a] for a in range(8)]
        nxt = sum(shifted(m, -dr, -dc, 0) for m, (dr, dc) in zip(moved, ACTIONS))
        expected += sum(l * shifted(m, -dr, -dc, 0) for m, (dr, dc), l in zip(moved, ACTIONS, lens))
        nxt[goal] = 0
        d = nxt
        if d.sum() < svf_tol:
            break
    mu = np.zeros_like(d)
    for s, t in zip(path[:-1], path[1:]):
        (r, c), (r2, c2) = divmod(s, cols), divmod(t, cols)
        mu[r2, c2] += np.sqrt(2.0) if r != r2 and c != c2 else 1.0
    return nll, alpha * (mu - expected), sweeps


def main():
    cost_file, rows, cols, path_file, alpha, beta, runs = sys.argv[1:8]
    rows, cols = int(rows), int(cols)
    cost = np.fromfile(cost_file, dtype="<f4").reshape(rows, cols)
    path = np.fromfile(path_file, dtype="<u4").tolist()
    times = []
    for _ in range(int(runs)):
        start = time.perf_counter()
        nll, _, sweeps = demo_loss(cost, path, float(alpha), float(beta))
        times.append(time.perf_counter() - start)
    print(f"{np.median(times):.6f} {nll:.4f} {sweeps}")


if __name__ == "__main__":
    main()
