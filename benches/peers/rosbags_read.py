#!/usr/bin/env python3
"""Peer of benches/bags.rs: read and deserialize every message of TOPIC in BAG with rosbags.

    rosbags_read.py BAG TOPIC RUNS   prints one line per run: "<seconds> <messages>"
"""
import sys
import time
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


def main():
    bag, topic, runs = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    store = get_typestore(Stores.ROS2_HUMBLE)
    for _ in range(runs):
        start = time.perf_counter()
        count = 0
        with AnyReader([bag], default_typestore=store) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            for conn, _, raw in reader.messages(connections=conns):
                msg = reader.deserialize(raw, conn.msgtype)
                count += len(msg.data)
        print(f"{time.perf_counter() - start:.6f} {count}", flush=True)


if __name__ == "__main__":
    main()
