"""How many demonstration windows (the next 15 m of a drive, one a second) have a straight chord
from their start to their end that crosses a box, from the /odom of every bag in a folder (E84).

Usage: python3 window_chords.py BAG_FOLDER [X0 Y0 X1 Y1]
The box is in world metres; the default is the stairs scene's free-standing flight. The lawn
scene's lawn is 18 16 42 34.
"""

import sys
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

WINDOW_M = 15.0
ODOM_HZ = 50


def chord_crosses(a, b, box, steps=100):
    x0, y0, x1, y1 = box
    return any(x0 <= p[0] <= x1 and y0 <= p[1] <= y1 for p in (a + (b - a) * t for t in np.linspace(0.0, 1.0, steps)))


def positions(bag):
    with AnyReader([bag]) as reader:
        odom = [c for c in reader.connections if c.topic == "/odom"]
        msgs = (reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=odom))
        return np.array([(m.pose.pose.position.x, m.pose.pose.position.y) for m in msgs])


def main():
    box = tuple(map(float, sys.argv[2:6])) if len(sys.argv) >= 6 else (13.0, 14.0, 18.0, 24.0)
    windows = crossing = 0
    for bag in sorted(Path(sys.argv[1]).iterdir()):
        p = positions(bag)
        along = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
        for start in range(0, len(p), ODOM_HZ):
            end = np.searchsorted(along, along[start] + WINDOW_M)
            if end >= len(p):
                break
            windows += 1
            crossing += chord_crosses(p[start], p[end], box)
    print(f"{crossing} of {windows} windows have a chord across the box {box}")


if __name__ == "__main__":
    main()
