#!/usr/bin/env python3
"""The `rosbags` side of the bag round-trip tests (tests/bags_rosbags.rs).

    rosbags_peer.py read BAG OUT.json   every message of BAG (AnyReader) as JSON
    rosbags_peer.py write BAG IN.json   the messages of IN.json written as a rosbag2 MCAP bag
    rosbags_peer.py summary BAG OUT.json  per topic its type and count, and the facts of a
                                        simulated drive (grid layers and sizes, stamps, poses)

Messages are plain JSON objects keyed by ROS field names. Standard types use rosbags' own
ROS 2 Humble definitions; grid_map_msgs and nav2_msgs, which rosbags does not ship, are
registered from the project's msg/ files.
"""
import json
import sys
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Nodetype

MSG_DIR = Path(__file__).resolve().parents[2] / "msg"
DTYPES = {
    "bool": np.bool_, "byte": np.uint8, "char": np.uint8, "uint8": np.uint8, "int8": np.int8,
    "uint16": np.uint16, "int16": np.int16, "uint32": np.uint32, "int32": np.int32,
    "uint64": np.uint64, "int64": np.int64, "float32": np.float32, "float64": np.float64,
}


def typestore():
    """Humble's types, and each vendored type that rosbags does not ship (grid_map_msgs,
    nav2_msgs, bond) from the project's own definition."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    for path in sorted(MSG_DIR.glob("*/*.msg")):
        name = f"{path.parent.name}/msg/{path.stem}"
        if name not in store.fielddefs:
            store.register(get_types_from_msg(path.read_text(), name))
    return store


def to_plain(value):
    if hasattr(value, "__dataclass_fields__"):
        return {k: to_plain(getattr(value, k)) for k in value.__dataclass_fields__ if k != "__msgtype__"}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def from_plain(store, msgtype, plain):
    _, fields = store.fielddefs[msgtype]
    kwargs = {}
    for name, (kind, detail) in fields:
        value = plain[name]
        if kind == Nodetype.BASE:
            kwargs[name] = value
        elif kind == Nodetype.NAME:
            kwargs[name] = from_plain(store, detail, value)
        else:  # ARRAY or SEQUENCE
            (sub_kind, sub_detail), _ = detail
            if sub_kind == Nodetype.BASE and sub_detail[0] in DTYPES:
                kwargs[name] = np.array(value, dtype=DTYPES[sub_detail[0]])
            elif sub_kind == Nodetype.BASE:
                kwargs[name] = list(value)
            else:
                kwargs[name] = [from_plain(store, sub_detail, v) for v in value]
    return store.types[msgtype](**kwargs)


def read(bag, out):
    store = typestore()
    rows = []
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        for conn, timestamp, raw in reader.messages(connections=reader.connections):
            msg = reader.deserialize(raw, conn.msgtype)
            rows.append({"topic": conn.topic, "type": conn.msgtype, "timestamp": timestamp, "msg": to_plain(msg)})
    Path(out).write_text(json.dumps(rows))


def write(bag, inp):
    store = typestore()
    rows = json.loads(Path(inp).read_text())
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {}
        for row in rows:
            key = (row["topic"], row["type"])
            if key not in conns:
                conns[key] = writer.add_connection(row["topic"], row["type"], typestore=store)
            msg = from_plain(store, row["type"], row["msg"])
            writer.write(conns[key], row["timestamp"], store.serialize_cdr(msg, row["type"]))


def summary(bag, out):
    topics, grid, stamps, odom = {}, None, {}, []
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        for conn in reader.connections:
            topics[conn.topic] = {"type": conn.msgtype, "count": conn.msgcount}
        for conn, timestamp, raw in reader.messages(connections=reader.connections):
            if conn.topic == "/clock":
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.msgtype == "tf2_msgs/msg/TFMessage":
                edges = [[t.header.frame_id, t.child_frame_id, t.transform.translation.x, t.transform.translation.z,
                          t.transform.rotation.w] for t in msg.transforms]
                topics[conn.topic].setdefault("transforms", []).extend(edges)
                continue
            stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            stamps.setdefault(conn.topic, []).append([timestamp, stamp, msg.header.frame_id])
            if conn.topic == "/lidar/grid" and grid is None:
                grid = {
                    "layers": list(msg.layers),
                    "resolution": msg.info.resolution,
                    "length": [msg.info.length_x, msg.info.length_y],
                    "layer_sizes": [len(d.data) for d in msg.data],
                }
            if conn.topic == "/odom":
                p = msg.pose.pose.position
                odom.append([p.x, p.y])
            if conn.topic == "/lidar/points" and "points" not in topics[conn.topic]:
                topics[conn.topic]["points"] = msg.width * msg.height
    Path(out).write_text(json.dumps({"topics": topics, "grid": grid, "stamps": stamps, "odom": odom}))


if __name__ == "__main__":
    command, bag, path = sys.argv[1:4]
    {"read": read, "write": write, "summary": summary}[command](bag, path)
