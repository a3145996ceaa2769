#!/usr/bin/env python3
"""Where a model publishes the corner cases lethal: per corner case, the share of its observed
cells that a replay (`costmap_node replay`) publishes lethal, split by where the vehicle stood
(on the ground, or above it: up a ramp or on its platform), beside the truly free cells whose
surface is more than 0.2 m above the vehicle's ground plane (a ramp's platform, the stairs
tile's gentle ramp and terrace). Experiments E98-E103
(docs/experiments/oracle_slope_e97_e103.md).

    scripts/corner_shares.py DRIVE REPLAY [DRIVE REPLAY ...]

DRIVE is a simulator bag (with /ground_truth/*), REPLAY the bag `costmap_node replay --bag
DRIVE` wrote; frames are paired by stamp. Needs rosbags and numpy.
"""
import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader

# The project's one rosbags type store (grid_map_msgs registered from msg/): the bag tests' peer's.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "peers"))
from rosbags_peer import typestore  # noqa: E402
# src/topics.rs: CornerCase.
CASES = {1: "stairs", 2: "grass", 3: "bollard core", 4: "bollard surroundings", 5: "slope", 6: "underpass floor"}
LETHAL = 100
# The vehicle stands above the ground when its odometry is this high (m).
ABOVE_GROUND = 0.02


def stamp(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def grid_map_layer(msg, name):
    """A GridMap layer in the OccupancyGrid's row-major order (docs/decisions/0001)."""
    array = msg.data[msg.layers.index(name)]
    size_x, size_y = round(msg.info.length_x / msg.info.resolution), round(msg.info.length_y / msg.info.resolution)
    if msg.outer_start_index or msg.inner_start_index:
        raise SystemExit("circular start indices are not read here")
    values = np.asarray(array.data, dtype=np.float32)
    column_major = not array.layout.dim or array.layout.dim[0].label == "column_index"
    values = values.reshape(size_y, size_x) if column_major else values.reshape(size_x, size_y).T
    return values[::-1, ::-1]


def read(bag, store, layers=True):
    """Per stamp: the occupancy grids of `bag` by topic and (with `layers`) the lidar grid's
    observed and surface_z; and the odometry's (stamp, z)."""
    frames, odom = {}, []
    with Reader(bag) as reader:
        for con, _, raw in reader.messages():
            if con.topic == "/odom":
                msg = store.deserialize_cdr(raw, con.msgtype)
                odom.append((stamp(msg), msg.pose.pose.position.z))
            elif con.msgtype == "nav_msgs/msg/OccupancyGrid":
                msg = store.deserialize_cdr(raw, con.msgtype)
                grid = np.asarray(msg.data, dtype=np.int16).reshape(msg.info.height, msg.info.width)
                frames.setdefault(stamp(msg), {})[con.topic] = grid
            elif con.topic == "/lidar/grid" and layers:
                msg = store.deserialize_cdr(raw, con.msgtype)
                planes = {name: grid_map_layer(msg, name) for name in ("observed", "surface_z")}
                frames.setdefault(stamp(msg), {}).update(planes)
    return frames, np.array(odom) if odom else np.zeros((0, 2))


def main(pairs):
    store = typestore()
    # (case, where) -> [cells, published lethal]
    tally = {}
    for drive, replay in pairs:
        truth, odom = read(drive, store)
        if len(odom) == 0:
            sys.exit(f"{drive}: no /odom messages, so no vehicle height to split its frames by")
        published, _ = read(replay, store, layers=False)
        for t, frame in truth.items():
            maps = [g for topic, g in published.get(t, {}).items() if topic.endswith("costmap")]
            if not maps or "/ground_truth/corner_cases" not in frame:
                continue
            lethal = maps[0] == LETHAL
            where = "above" if odom[np.argmin(abs(odom[:, 0] - t)), 1] > ABOVE_GROUND else "ground"
            observed, case, cost = frame["observed"] > 0, frame["/ground_truth/corner_cases"], frame["/ground_truth/cost"]
            masks = {name: observed & (case == k) for k, name in CASES.items()}
            masks["raised free (surface > 0.2 m)"] = observed & (case == 0) & (cost == 0) & (frame["surface_z"] > 0.2)
            for name, mask in masks.items():
                for key in ((name, where), (name, "all")):
                    cells = tally.setdefault(key, [0, 0])
                    cells[0] += int(mask.sum())
                    cells[1] += int((mask & lethal).sum())
    print("| observed cells | published lethal: all | vehicle on the ground | vehicle above it |")
    print("|---|---|---|---|")
    for name in [*CASES.values(), "raised free (surface > 0.2 m)"]:
        row = [tally.get((name, w), [0, 0]) for w in ("all", "ground", "above")]
        cells = ["n/a" if n == 0 else f"{100 * hit / n:.0f} % of {n}" for n, hit in row]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    args = sys.argv[1:]
    if not args or len(args) % 2:
        raise SystemExit(__doc__)
    main(list(zip(args[::2], args[1::2])))
