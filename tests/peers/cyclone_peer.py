"""A ROS 2 peer on Eclipse Cyclone DDS (the DDS under rclpy), for testing and benchmarking
costmap_node over real DDS. Run it only inside a private network namespace.

  cyclone_peer.py check --bag BAG --frames N --out JSON [--points-node NAME] [--parameters]
      publishes GridMap frames from BAG (and bad ones between them), /clock, and point clouds
      to a second node; calls the parameter services as rmw_cyclonedds does; records every
      cost map, diagnostics, /rosout and a late joiner's map.
  cyclone_peer.py bench --bag BAG --rate HZ --seconds S --out JSON
      publishes frames at HZ and records the latency from publish to cost map received.
  cyclone_peer.py bond --out JSON [--seconds S]
      listens on /bond as Nav2's lifecycle manager does (bond/msg/Status) until a heartbeat
      breaks the bond (active false) or S seconds pass; records every heartbeat.

Message types are the ROS 2 Humble/Jazzy definitions as final (plain CDR) IDL structs.
"""

import argparse
import copy
import json
import math
import os
import random
import sys
import threading
import time
from dataclasses import dataclass

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from rosbags.rosbag2 import Reader


def ros_type(pkg, name):
    return f"{pkg}::msg::dds_::{name}_"


@dataclass
@annotate.final
class Time(IdlStruct, typename=ros_type("builtin_interfaces", "Time")):
    sec: types.int32
    nanosec: types.uint32


@dataclass
@annotate.final
class Header(IdlStruct, typename=ros_type("std_msgs", "Header")):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class Point(IdlStruct, typename=ros_type("geometry_msgs", "Point")):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename=ros_type("geometry_msgs", "Quaternion")):
    x: types.float64
    y: types.float64
    z: types.float64
    w: types.float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename=ros_type("geometry_msgs", "Pose")):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class MultiArrayDimension(IdlStruct, typename=ros_type("std_msgs", "MultiArrayDimension")):
    label: str
    size: types.uint32
    stride: types.uint32


@dataclass
@annotate.final
class MultiArrayLayout(IdlStruct, typename=ros_type("std_msgs", "MultiArrayLayout")):
    dim: types.sequence[MultiArrayDimension]
    data_offset: types.uint32


@dataclass
@annotate.final
class Float32MultiArray(IdlStruct, typename=ros_type("std_msgs", "Float32MultiArray")):
    layout: MultiArrayLayout
    data: types.sequence[types.float32]


@dataclass
@annotate.final
class GridMapInfo(IdlStruct, typename=ros_type("grid_map_msgs", "GridMapInfo")):
    resolution: types.float64
    length_x: types.float64
    length_y: types.float64
    pose: Pose


@dataclass
@annotate.final
class GridMap(IdlStruct, typename=ros_type("grid_map_msgs", "GridMap")):
    header: Header
    info: GridMapInfo
    layers: types.sequence[str]
    basic_layers: types.sequence[str]
    data: types.sequence[Float32MultiArray]
    outer_start_index: types.uint16
    inner_start_index: types.uint16


@dataclass
@annotate.final
class MapMetaData(IdlStruct, typename=ros_type("nav_msgs", "MapMetaData")):
    map_load_time: Time
    resolution: types.float32
    width: types.uint32
    height: types.uint32
    origin: Pose


@dataclass
@annotate.final
class OccupancyGrid(IdlStruct, typename=ros_type("nav_msgs", "OccupancyGrid")):
    header: Header
    info: MapMetaData
    data: types.sequence[types.int8]


@dataclass
@annotate.final
class CostmapMetaData(IdlStruct, typename=ros_type("nav2_msgs", "CostmapMetaData")):
    map_load_time: Time
    update_time: Time
    layer: str
    resolution: types.float32
    size_x: types.uint32
    size_y: types.uint32
    origin: Pose


@dataclass
@annotate.final
class Costmap(IdlStruct, typename=ros_type("nav2_msgs", "Costmap")):
    header: Header
    metadata: CostmapMetaData
    data: types.sequence[types.uint8]


@dataclass
@annotate.final
class PoseWithCovariance(IdlStruct, typename=ros_type("geometry_msgs", "PoseWithCovariance")):
    pose: Pose
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
class Vector3(IdlStruct, typename=ros_type("geometry_msgs", "Vector3")):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
class Transform(IdlStruct, typename=ros_type("geometry_msgs", "Transform")):
    translation: Vector3
    rotation: Quaternion


@dataclass
@annotate.final
class TransformStamped(IdlStruct, typename=ros_type("geometry_msgs", "TransformStamped")):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
@annotate.final
class TFMessage(IdlStruct, typename=ros_type("tf2_msgs", "TFMessage")):
    transforms: types.sequence[TransformStamped]


@dataclass
@annotate.final
class Twist(IdlStruct, typename=ros_type("geometry_msgs", "Twist")):
    linear: Vector3
    angular: Vector3


@dataclass
@annotate.final
class TwistWithCovariance(IdlStruct, typename=ros_type("geometry_msgs", "TwistWithCovariance")):
    twist: Twist
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
class Odometry(IdlStruct, typename=ros_type("nav_msgs", "Odometry")):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


@dataclass
@annotate.final
class Clock(IdlStruct, typename=ros_type("rosgraph_msgs", "Clock")):
    clock: Time


@dataclass
@annotate.final
class KeyValue(IdlStruct, typename=ros_type("diagnostic_msgs", "KeyValue")):
    key: str
    value: str


@dataclass
@annotate.final
class DiagnosticStatus(IdlStruct, typename=ros_type("diagnostic_msgs", "DiagnosticStatus")):
    level: types.uint8
    name: str
    message: str
    hardware_id: str
    values: types.sequence[KeyValue]


@dataclass
@annotate.final
class DiagnosticArray(IdlStruct, typename=ros_type("diagnostic_msgs", "DiagnosticArray")):
    header: Header
    status: types.sequence[DiagnosticStatus]


@dataclass
@annotate.final
class Log(IdlStruct, typename=ros_type("rcl_interfaces", "Log")):
    stamp: Time
    level: types.uint8
    name: str
    msg: str
    file: str
    function: str
    line: types.uint32


@dataclass
@annotate.final
class PointField(IdlStruct, typename=ros_type("sensor_msgs", "PointField")):
    name: str
    offset: types.uint32
    datatype: types.uint8
    count: types.uint32


@dataclass
@annotate.final
class PointCloud2(IdlStruct, typename=ros_type("sensor_msgs", "PointCloud2")):
    header: Header
    height: types.uint32
    width: types.uint32
    fields: types.sequence[PointField]
    is_bigendian: bool
    point_step: types.uint32
    row_step: types.uint32
    data: types.sequence[types.uint8]
    is_dense: bool


@dataclass
@annotate.final
class TruncatedGridMap(IdlStruct, typename=ros_type("grid_map_msgs", "GridMap")):
    """A GridMap that stops after its header: bytes that do not decode as a GridMap."""
    header: Header


# Parameter services as rmw_cyclonedds carries them: a request and a reply topic, each sample
# led by the client's id and a sequence number (its cdds_request_header_t) that the reply echoes.
def srv_type(name, part):
    return f"rcl_interfaces::srv::dds_::{name}_{part}_"


@dataclass
@annotate.final
class ParameterValue(IdlStruct, typename=ros_type("rcl_interfaces", "ParameterValue")):
    type: types.uint8
    bool_value: bool
    integer_value: types.int64
    double_value: types.float64
    string_value: str
    byte_array_value: types.sequence[types.uint8]
    bool_array_value: types.sequence[bool]
    integer_array_value: types.sequence[types.int64]
    double_array_value: types.sequence[types.float64]
    string_array_value: types.sequence[str]


@dataclass
@annotate.final
class Parameter(IdlStruct, typename=ros_type("rcl_interfaces", "Parameter")):
    name: str
    value: ParameterValue


@dataclass
@annotate.final
class SetParametersResult(IdlStruct, typename=ros_type("rcl_interfaces", "SetParametersResult")):
    successful: bool
    reason: str


@dataclass
@annotate.final
class ListParametersResult(IdlStruct, typename=ros_type("rcl_interfaces", "ListParametersResult")):
    names: types.sequence[str]
    prefixes: types.sequence[str]


@dataclass
@annotate.final
class ListParametersRequest(IdlStruct, typename=srv_type("ListParameters", "Request")):
    client_guid: types.uint64
    seq: types.int64
    prefixes: types.sequence[str]
    depth: types.uint64


@dataclass
@annotate.final
class ListParametersResponse(IdlStruct, typename=srv_type("ListParameters", "Response")):
    client_guid: types.uint64
    seq: types.int64
    result: ListParametersResult


@dataclass
@annotate.final
class GetParametersRequest(IdlStruct, typename=srv_type("GetParameters", "Request")):
    client_guid: types.uint64
    seq: types.int64
    names: types.sequence[str]


@dataclass
@annotate.final
class GetParametersResponse(IdlStruct, typename=srv_type("GetParameters", "Response")):
    client_guid: types.uint64
    seq: types.int64
    values: types.sequence[ParameterValue]


@dataclass
@annotate.final
class SetParametersRequest(IdlStruct, typename=srv_type("SetParameters", "Request")):
    client_guid: types.uint64
    seq: types.int64
    parameters: types.sequence[Parameter]


@dataclass
@annotate.final
class SetParametersResponse(IdlStruct, typename=srv_type("SetParameters", "Response")):
    client_guid: types.uint64
    seq: types.int64
    results: types.sequence[SetParametersResult]


@dataclass
@annotate.final
class SetParametersAtomicallyRequest(IdlStruct, typename=srv_type("SetParametersAtomically", "Request")):
    client_guid: types.uint64
    seq: types.int64
    parameters: types.sequence[Parameter]


@dataclass
@annotate.final
class SetParametersAtomicallyResponse(IdlStruct, typename=srv_type("SetParametersAtomically", "Response")):
    client_guid: types.uint64
    seq: types.int64
    result: SetParametersResult


RELIABLE = Policy.Reliability.Reliable(max_blocking_time=duration(seconds=1))
LATCHED_READER = Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(500))
VOLATILE_READER = Qos(RELIABLE, Policy.Durability.Volatile, Policy.History.KeepLast(500))
WRITER = Qos(RELIABLE, Policy.Durability.Volatile, Policy.History.KeepLast(1))


def stamp_of(t):
    return [t.sec, t.nanosec]


def read_frames(bag, count):
    """The first `count` /lidar/grid messages of a bag, decoded from their CDR bytes."""
    frames = []
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic == "/lidar/grid"]
        for _, _, raw in reader.messages(connections=conns):
            frames.append(GridMap.deserialize(bytes(raw)))
            if len(frames) == count:
                break
    if not frames:
        sys.exit(f"{bag}: no /lidar/grid messages")
    return frames


def bad_frames(good):
    """Grids the node must drop, each with its own stamp: (what, message)."""
    def variant(k):
        m = copy.deepcopy(good)
        m.header.stamp = Time(sec=good.header.stamp.sec + 500, nanosec=k)
        return m

    missing = variant(1)
    keep = [i for i, name in enumerate(missing.layers) if name != "intensity"]
    missing.layers = [missing.layers[i] for i in keep]
    missing.data = [missing.data[i] for i in keep]
    short = variant(2)
    short.data[0].data = short.data[0].data[:-10]
    inf = variant(3)
    inf.data[2].data[123] = math.inf
    huge = variant(4)
    huge.info.length_x = huge.info.length_y = 31623 * huge.info.resolution
    return [("missing layer", missing), ("short data", short), ("infinity", inf), ("10^9 cells", huge)]


def wait_matched(writer, what, timeout=30.0):
    end = time.time() + timeout
    while not writer.get_matched_subscriptions():
        if time.time() > end:
            sys.exit(f"no subscriber matched {what} within {timeout} s: is the node running?")
        time.sleep(0.05)


class Collector:
    """Takes samples from a reader on a thread; `wait(pred)` returns the first new match."""

    def __init__(self, reader, keep=lambda s: True):
        self.reader, self.keep, self.samples, self.times = reader, keep, [], []
        self.cond = threading.Condition()
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.stop:
            got = self.reader.take(N=100)
            now = time.perf_counter()
            with self.cond:
                for s in got:
                    if self.keep(s):
                        self.samples.append(s)
                        self.times.append(now)
                if got:
                    self.cond.notify_all()
            if not got:
                time.sleep(0.001)

    def wait(self, pred, timeout):
        end = time.time() + timeout
        with self.cond:
            while True:
                for s, t in zip(self.samples, self.times):
                    if pred(s):
                        return s, t
                left = end - time.time()
                if left <= 0:
                    return None, None
                self.cond.wait(left)


def is_sample(s):
    return not hasattr(s, "sample_info") or s.sample_info.valid_data


def costmap_record(m):
    return {
        "stamp": stamp_of(m.header.stamp),
        "frame_id": m.header.frame_id,
        "width": m.info.width,
        "height": m.info.height,
        "resolution": m.info.resolution,
        "origin": [m.info.origin.position.x, m.info.origin.position.y],
        "data_hex": bytes(v & 0xFF for v in m.data).hex(),
    }


def publish_until(writer, msg, collector, stamp, timeout=10.0, before=lambda: None):
    """Publishes `msg` and waits for the cost map with its stamp (republishing every 2 s,
    each time after calling `before`)."""
    end = time.time() + timeout
    while time.time() < end:
        before()
        sent = time.perf_counter()
        writer.write(msg)
        got, at = collector.wait(lambda s: stamp_of(s.header.stamp) == stamp, 2.0)
        if got is not None:
            return got, (at - sent) * 1e3
    sys.exit(f"no cost map for the frame stamped {stamp} within {timeout} s")


# The lidar on the vehicle, as robot_state_publisher would announce it on /tf_static: 1.9 m up,
# 0.4 m ahead, turned round (yaw pi).
LIDAR_FRAME, LIDAR_AT = "velodyne", (0.4, 0.0, 1.9)


def tf_static():
    t = TransformStamped(header=Header(stamp=Time(sec=0, nanosec=0), frame_id="base_link"), child_frame_id=LIDAR_FRAME,
                         transform=Transform(translation=Vector3(x=LIDAR_AT[0], y=LIDAR_AT[1], z=LIDAR_AT[2]),
                                             rotation=Quaternion(x=0.0, y=0.0, z=1.0, w=0.0)))
    return TFMessage(transforms=[t])


def cloud(stamp_sec, point_step=16, frame_id=LIDAR_FRAME):
    """A wall 5 m ahead of the vehicle and ground points around it, as x, y, z, intensity
    float32 in the lidar's frame (turned round: x points back)."""
    import struct
    rng = random.Random(stamp_sec)
    pts = [(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-0.05, 0.05), 10.0) for _ in range(3000)]
    pts += [(5.0 + rng.uniform(0, 0.2), rng.uniform(-3, 3), rng.uniform(0.0, 1.5), 50.0) for _ in range(1000)]
    pts = [(LIDAR_AT[0] - x, LIDAR_AT[1] - y, z - LIDAR_AT[2], i) for x, y, z, i in pts]
    data = b"".join(struct.pack("<4f", *p) for p in pts)
    fields = [PointField(name=n, offset=4 * i, datatype=7, count=1) for i, n in enumerate(["x", "y", "z", "intensity"])]
    return PointCloud2(header=Header(stamp=Time(sec=stamp_sec, nanosec=0), frame_id=frame_id), height=1, width=len(pts),
                       fields=fields, is_bigendian=False, point_step=point_step, row_step=point_step * len(pts),
                       data=list(data), is_dense=True)


def odometry(stamp_sec):
    """The vehicle standing at the origin of `odom` (point clouds are placed by odometry)."""
    zero = Vector3(x=0.0, y=0.0, z=0.0)
    pose = Pose(position=Point(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
    return Odometry(header=Header(stamp=Time(sec=stamp_sec, nanosec=0), frame_id="odom"), child_frame_id="base_link",
                    pose=PoseWithCovariance(pose=pose, covariance=[0.0] * 36),
                    twist=TwistWithCovariance(twist=Twist(linear=zero, angular=zero), covariance=[0.0] * 36))


def value(type, **v):
    empty = dict(bool_value=False, integer_value=0, double_value=0.0, string_value="", byte_array_value=[], bool_array_value=[],
                 integer_array_value=[], double_array_value=[], string_array_value=[])
    return ParameterValue(type=type, **{**empty, **v})


def double(v):
    return value(3, double_value=v)


def boolean(v):
    return value(1, bool_value=v)


def call(dp, service, request_type, response_type, request, seq, timeout=10.0):
    """One call of the node's `service` as an rmw_cyclonedds client makes it; the reply must echo
    the request's header."""
    client_guid = 0x1122334455667788
    replies = Collector(DataReader(dp, Topic(dp, f"rr/irl_costmap/{service}Reply", response_type), qos=VOLATILE_READER), is_sample)
    writer = DataWriter(dp, Topic(dp, f"rq/irl_costmap/{service}Request", request_type), qos=WRITER)
    wait_matched(writer, f"rq/irl_costmap/{service}Request")
    end = time.time() + timeout
    while time.time() < end:
        writer.write(request_type(client_guid=client_guid, seq=seq, **request))
        reply, _ = replies.wait(lambda r: r.seq == seq, 1.0)
        if reply is not None:
            if reply.client_guid != client_guid:
                sys.exit(f"{service}: the reply names client {reply.client_guid:#x}, not {client_guid:#x}")
            return reply
    sys.exit(f"{service}: no reply within {timeout} s")


def outcomes(set_response):
    return [[r.successful, r.reason] for r in set_response.results]


def parameters(dp):
    listed = call(dp, "list_parameters", ListParametersRequest, ListParametersResponse, {"prefixes": [], "depth": 0}, seq=1)
    got = call(dp, "get_parameters", GetParametersRequest, GetParametersResponse, {"names": ["model", "trust_radius"]}, seq=2)
    sets = [Parameter(name="trust_radius", value=double(8.0)), Parameter(name="grid.resolution", value=double(0.5))]
    set_ = call(dp, "set_parameters", SetParametersRequest, SetParametersResponse, {"parameters": sets}, seq=3)
    after = call(dp, "get_parameters", GetParametersRequest, GetParametersResponse, {"names": ["trust_radius"]}, seq=4)
    # All or nothing: one value out of its range refuses the others with it.
    atomic = lambda sets, seq: call(dp, "set_parameters_atomically", SetParametersAtomicallyRequest,
                                    SetParametersAtomicallyResponse, {"parameters": sets}, seq=seq).result
    refused = atomic([Parameter(name="trust_radius", value=double(7.0)), Parameter(name="threshold", value=double(1.5))], 5)
    after_refused = call(dp, "get_parameters", GetParametersRequest, GetParametersResponse, {"names": ["trust_radius"]}, seq=6)
    accepted = atomic([Parameter(name="trust_radius", value=double(9.0)), Parameter(name="footprint_radius", value=double(2.0))], 7)
    after_accepted = call(dp, "get_parameters", GetParametersRequest, GetParametersResponse, {"names": ["trust_radius"]}, seq=8)
    # Back to 8 m, so that the frames after these calls are mapped as before.
    call(dp, "set_parameters", SetParametersRequest, SetParametersResponse,
         {"parameters": [Parameter(name="trust_radius", value=double(8.0))]}, seq=9)
    return {"names": list(listed.result.names), "model": got.values[0].string_value, "trust_radius": got.values[1].double_value,
            "set": outcomes(set_), "trust_radius_after": after.values[0].double_value,
            "atomic_refused": [refused.successful, refused.reason], "after_refused": after_refused.values[0].double_value,
            "atomic_accepted": [accepted.successful, accepted.reason], "after_accepted": after_accepted.values[0].double_value}


def raw_switched_on(dp, grid_writer, costmaps, frame):
    """Sets `publish_raw` while the node runs, then sends `frame` again under a new stamp: its
    nav2_msgs/Costmap must come on ~/costmap_raw beside its OccupancyGrid."""
    raws = Collector(DataReader(dp, Topic(dp, "rt/irl_costmap/costmap_raw", Costmap), qos=LATCHED_READER), is_sample)
    set_ = call(dp, "set_parameters", SetParametersRequest, SetParametersResponse,
                {"parameters": [Parameter(name="publish_raw", value=boolean(True))]}, seq=5)
    frame = copy.deepcopy(frame)
    frame.header.stamp = Time(sec=frame.header.stamp.sec + 1000, nanosec=frame.header.stamp.nanosec)
    stamp = stamp_of(frame.header.stamp)
    occupancy, _ = publish_until(grid_writer, frame, costmaps, stamp)
    raw, _ = raws.wait(lambda s: stamp_of(s.header.stamp) == stamp, 10.0)
    return {"set": outcomes(set_), "costmap": costmap_record(occupancy),
            "raw": None if raw is None else {"stamp": stamp_of(raw.header.stamp), "layer": raw.metadata.layer,
                                             "size": [raw.metadata.size_x, raw.metadata.size_y], "data_hex": bytes(raw.data).hex()}}


def check(args):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    costmaps = Collector(DataReader(dp, Topic(dp, "rt/irl_costmap/costmap", OccupancyGrid), qos=LATCHED_READER), is_sample)
    diagnostics = Collector(DataReader(dp, Topic(dp, "rt/diagnostics", DiagnosticArray), qos=VOLATILE_READER), is_sample)
    rosout = Collector(DataReader(dp, Topic(dp, "rt/rosout", Log), qos=VOLATILE_READER), is_sample)
    grid_writer = DataWriter(dp, Topic(dp, "rt/lidar/grid", GridMap), qos=WRITER)
    clock_writer = DataWriter(dp, Topic(dp, "rt/clock", Clock), qos=WRITER)
    frames = read_frames(args.bag, args.frames)
    wait_matched(grid_writer, "rt/lidar/grid")
    wait_matched(clock_writer, "rt/clock")

    # Sim time: /clock runs from 1000 s in steps of 50 ms, published every 50 ms.
    clock_range, clock_stop = [None, None], threading.Event()

    def tick():
        k = 0
        while not clock_stop.is_set():
            t = Time(sec=1000 + k // 20, nanosec=(k % 20) * 50_000_000)
            clock_writer.write(Clock(clock=t))
            clock_range[0] = clock_range[0] or stamp_of(t)
            clock_range[1] = stamp_of(t)
            k += 1
            time.sleep(0.05)

    threading.Thread(target=tick, daemon=True).start()

    received, latencies, truncated_sent, bad_sent = [], [], 0, 0
    ours = lambda d: [s for s in d.status if s.name == "irl_costmap: cost map pipeline"]

    def bad_frames_at_least(n):
        return lambda d: any(kv.key == "bad_frames_total" and int(kv.value) >= n for s in ours(d) for kv in s.values)

    for i, frame in enumerate(frames):
        got, ms = publish_until(grid_writer, frame, costmaps, stamp_of(frame.header.stamp))
        received.append(costmap_record(got))
        latencies.append(ms)
        if i == 0:
            # Bad frames between good ones, each sent until /diagnostics counts it (a
            # best-effort sample may be lost; the count comes within a period, 1 s).
            for k, (what, bad) in enumerate(bad_frames(frame)):
                for _ in range(5):
                    grid_writer.write(bad)
                    bad_sent += 1
                    if diagnostics.wait(bad_frames_at_least(k + 1), 2.5)[0] is not None:
                        break
                else:
                    sys.exit(f"the bad frame ({what}) was never counted in /diagnostics")
            # A message that does not decode: another participant's writer of the same type
            # name with only a header (DDS matches by name; the node's decoder refuses it).
            dp2 = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
            truncated = DataWriter(dp2, Topic(dp2, "rt/lidar/grid", TruncatedGridMap), qos=WRITER)
            wait_matched(truncated, "rt/lidar/grid (truncated)")
            # Until the node says so on /rosout: its (best-effort) reader may not know the new
            # writer yet when the first one goes out.
            undecodable = lambda l: l.name == "irl_costmap" and "does not decode" in l.msg
            for _ in range(20):
                truncated.write(TruncatedGridMap(header=Header(stamp=Time(sec=1700000600, nanosec=0), frame_id="base_link")))
                truncated_sent += 1
                if rosout.wait(undecodable, 0.5)[0] is not None:
                    break

    points = None
    if args.points_node:
        points_maps = Collector(DataReader(dp, Topic(dp, f"rt/{args.points_node}/costmap", OccupancyGrid), qos=LATCHED_READER), is_sample)
        points_writer = DataWriter(dp, Topic(dp, "rt/lidar/points", PointCloud2), qos=WRITER)
        odom_writer = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=WRITER)
        # Latched, as robot_state_publisher sends it: written once, before the node's reader
        # may know of it; transient local delivers it all the same.
        tf_writer = DataWriter(dp, Topic(dp, "rt/tf_static", TFMessage),
                               qos=Qos(RELIABLE, Policy.Durability.TransientLocal, Policy.History.KeepLast(1)))
        tf_writer.write(tf_static())
        wait_matched(points_writer, "rt/lidar/points")
        wait_matched(odom_writer, "rt/odom")
        def send_odometry():
            # Again before every try: the node's best-effort reader may not know this writer
            # yet when the first ones go out (it keeps the first of equal stamps).
            for t in range(2000, 2003):
                odom_writer.write(odometry(t))
            time.sleep(0.2)

        # A cloud of a frame that TF does not know: dropped with a warning naming it, no map.
        unknown = lambda l: l.name == "irl_costmap_points" and "no transform from `os_sensor`" in l.msg
        for _ in range(20):
            send_odometry()
            points_writer.write(cloud(1999, frame_id="os_sensor"))
            if rosout.wait(unknown, 0.5)[0] is not None:
                break
        else:
            sys.exit("no warning on /rosout for a cloud in a frame without a transform")
        # A cloud 10 s before any odometry: no pose to place it at, dropped and said.
        no_odometry = lambda l: l.name == "irl_costmap_points" and "no odometry within" in l.msg
        for _ in range(20):
            points_writer.write(cloud(1990))
            if rosout.wait(no_odometry, 0.5)[0] is not None:
                break
        else:
            sys.exit("no warning on /rosout for a cloud without odometry")
        first, _ = publish_until(points_writer, cloud(2000), points_maps, [2000, 0], before=send_odometry)
        points_writer.write(cloud(2001, point_step=8))  # fields reach past the point step
        time.sleep(0.4)
        after, _ = publish_until(points_writer, cloud(2002), points_maps, [2002, 0])
        points = {"first": costmap_record(first), "after_bad": costmap_record(after),
                  "stamps": [stamp_of(s.header.stamp) for s in points_maps.samples]}

    # The parameter services, with the node's RMW_IMPLEMENTATION=rmw_cyclonedds_cpp.
    params = parameters(dp) if args.parameters else None
    raw = raw_switched_on(dp, grid_writer, costmaps, frames[-1]) if args.parameters else None

    # A subscriber that joins now still gets the last map (transient local, depth 1).
    late = Collector(DataReader(dp, Topic(dp, "rt/irl_costmap/costmap", OccupancyGrid), qos=LATCHED_READER), is_sample)
    late_map, _ = late.wait(lambda s: True, 10.0)
    # Until the node reports every map, and twice under sim time (bounded, not a fixed sleep).
    maps_sent = len(frames) + (raw is not None)
    reported = lambda d: any(kv.key == "maps_published_total" and kv.value == str(maps_sent) for s in ours(d) for kv in s.values)
    if diagnostics.wait(reported, 20.0)[0] is None:
        sys.exit(f"no diagnostics reporting {maps_sent} maps within 20 s")
    sim_stamped = lambda: sum(1 for d in diagnostics.samples if ours(d) and d.header.stamp.sec >= 1000)
    end = time.time() + 20.0
    while sim_stamped() < 2 and time.time() < end:
        time.sleep(0.1)
    clock_stop.set()
    result = {
        "costmaps": received,
        "latencies_ms": latencies,
        "all_costmap_stamps": [stamp_of(s.header.stamp) for s in costmaps.samples],
        "bad_frames": [what for what, _ in bad_frames(frames[0])],
        "truncated_sent": truncated_sent,
        "bad_sent": bad_sent,
        "late_joiner_stamps": [stamp_of(s.header.stamp) for s in late.samples],
        "late_joiner_first": None if late_map is None else stamp_of(late_map.header.stamp),
        "clock_range": clock_range,
        "diagnostics": [{"stamp": stamp_of(d.header.stamp),
                         "status": [{"level": s.level, "name": s.name, "message": s.message,
                                     "values": {kv.key: kv.value for kv in s.values}} for s in d.status]}
                        for d in diagnostics.samples],
        "rosout": [
            {"stamp": stamp_of(r.stamp), "level": r.level, "name": r.name, "msg": r.msg, "file": r.file, "line": r.line}
            for r in rosout.samples
        ],
        "points": points,
        "parameters": params,
        "raw": raw,
    }
    with open(args.out, "w") as f:
        json.dump(result, f)


def bench(args):
    """Frames at a fixed rate, each with a fresh stamp; latency = publish -> cost map taken."""
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    costmaps = Collector(DataReader(dp, Topic(dp, "rt/irl_costmap/costmap", OccupancyGrid), qos=LATCHED_READER), is_sample)
    diagnostics = Collector(DataReader(dp, Topic(dp, "rt/diagnostics", DiagnosticArray), qos=VOLATILE_READER), is_sample)
    writer = DataWriter(dp, Topic(dp, "rt/lidar/grid", GridMap), qos=WRITER)
    frames = read_frames(args.bag, 30)
    wait_matched(writer, "rt/lidar/grid")
    sent = {}
    period = 1.0 / args.rate
    start = time.perf_counter()
    k = 0
    while time.perf_counter() - start < args.seconds:
        msg = frames[k % len(frames)]
        msg.header.stamp = Time(sec=3000 + k // 1000, nanosec=(k % 1000) * 1000)
        sent[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = time.perf_counter()
        writer.write(msg)
        k += 1
        # Keep the collector's list short during long floods.
        with costmaps.cond:
            done = [(stamp_of(s.header.stamp), t) for s, t in zip(costmaps.samples, costmaps.times)]
            costmaps.samples.clear()
            costmaps.times.clear()
        for st, t in done:
            if tuple(st) in sent:
                sent[tuple(st)] = (sent[tuple(st)], t)
        next_at = start + k * period
        time.sleep(max(0.0, next_at - time.perf_counter()))
    time.sleep(1.0)
    with costmaps.cond:
        for s, t in zip(costmaps.samples, costmaps.times):
            st = tuple(stamp_of(s.header.stamp))
            if st in sent and not isinstance(sent[st], tuple):
                sent[st] = (sent[st], t)
    lat = sorted((v[1] - v[0]) * 1e3 for v in sent.values() if isinstance(v, tuple))
    # The node's own view: arrival of a frame -> its map published, p50 per diagnostics period.
    def node_p50s(key):
        return [float(kv.value) for d in diagnostics.samples for st in d.status for kv in st.values
                if st.name == "irl_costmap: cost map pipeline" and kv.key == key and kv.value != "n/a"]

    stages = {stage: node_p50s(f"{stage}_ms_p50") for stage in ["decode", "features", "forward", "values", "publish"]}
    with open(args.out, "w") as f:
        json.dump({"sent": k, "received": len(lat), "latencies_ms": lat, "node_latency_ms_p50": node_p50s("latency_ms_p50"),
                   "node_stage_ms_p50": stages,
                   "node_status": [[st.level, st.message, {kv.key: kv.value for kv in st.values}]
                                   for d in diagnostics.samples for st in d.status if st.name == "irl_costmap: cost map pipeline"]}, f)


@dataclass
@annotate.final
class BondStatus(IdlStruct, typename=ros_type("bond", "Status")):
    header: Header
    id: str
    instance_id: str
    active: bool
    heartbeat_timeout: types.float32
    heartbeat_period: types.float32


def bond(args):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    # bondcpp's subscription: reliable, volatile, depth 100.
    heartbeats = Collector(DataReader(dp, Topic(dp, "rt/bond", BondStatus), qos=VOLATILE_READER), is_sample)
    broken, at = heartbeats.wait(lambda s: not s.active, args.seconds)
    with heartbeats.cond:
        got = [{"t": t, "id": s.id, "instance_id": s.instance_id, "active": s.active,
                "heartbeat_timeout": s.heartbeat_timeout, "heartbeat_period": s.heartbeat_period}
               for s, t in zip(heartbeats.samples, heartbeats.times)]
    with open(args.out, "w") as f:
        json.dump({"heartbeats": got, "broken": broken is not None}, f)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check")
    c.add_argument("--bag", required=True)
    c.add_argument("--frames", type=int, default=5)
    c.add_argument("--out", required=True)
    c.add_argument("--points-node")
    c.add_argument("--parameters", action="store_true", help="call the node's parameter services (rmw_cyclonedds's mapping)")
    b = sub.add_parser("bench")
    b.add_argument("--bag", required=True)
    b.add_argument("--rate", type=float, default=10.0)
    b.add_argument("--seconds", type=float, default=10.0)
    b.add_argument("--out", required=True)
    d = sub.add_parser("bond")
    d.add_argument("--seconds", type=float, default=60.0)
    d.add_argument("--out", required=True)
    args = p.parse_args()
    {"check": check, "bench": bench, "bond": bond}[args.command](args)


if __name__ == "__main__":
    main()
