"""The evaluation's metrics computed independently, by brute force with numpy, for tests/eval.rs.

  metrics_peer.py IN.json OUT.json

IN holds `positive` and `negative` scores (higher = more likely positive) and two paths `a`
and `b` of [x, y] points; OUT gets the ROC AUC (every positive-negative pair, ties half), the
average precision (precision times the recall step at each distinct score, from the top), the
best precision at recall >= 0.9, and the modified Hausdorff distance (Dubuisson and Jain:
the larger of the two mean distances to the closest point of the other path).
"""

import json
import sys

import numpy as np


def roc_auc(pos, neg):
    diff = pos[:, None] - neg[None, :]
    return float(((diff > 0).sum() + 0.5 * (diff == 0).sum()) / diff.size)


def precision_recall(pos, neg):
    points = []
    for t in sorted(set(np.concatenate([pos, neg]).tolist()), reverse=True):
        tp, fp = int((pos >= t).sum()), int((neg >= t).sum())
        points.append((tp / (tp + fp), tp / len(pos)))
    return points


def average_precision(points):
    area, previous = 0.0, 0.0
    for precision, recall in points:
        area += (recall - previous) * precision
        previous = recall
    return area


def modified_hausdorff(a, b):
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2))
    return float(max(d.min(axis=1).mean(), d.min(axis=0).mean()))


def main():
    given = json.load(open(sys.argv[1]))
    pos, neg = np.array(given["positive"], dtype=np.float64), np.array(given["negative"], dtype=np.float64)
    points = precision_recall(pos, neg)
    out = {
        "roc_auc": roc_auc(pos, neg),
        "pr_auc": average_precision(points),
        "precision_at_90_recall": max((p for p, r in points if r >= 0.9 - 1e-6), default=0.0),
        "mhd": modified_hausdorff(np.array(given["a"], dtype=np.float64), np.array(given["b"], dtype=np.float64)),
    }
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
