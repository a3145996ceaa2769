"""A ROS 2 user's rclpy script against costmap_node, on the RMW that ROS 2 installs by default
(Fast DDS, rmw_fastrtps_cpp), for tests/node.rs. Run it only inside a private network namespace.

  rclpy_peer.py check --bag BAG --frames N --out JSON
  rclpy_peer.py loop --bag BAG --out JSON
  rclpy_peer.py lifecycle --bag BAG --out JSON
  rclpy_peer.py drive --bag BAG --out JSON

check replays BAG's point clouds (with its /odom, and /clock from their stamps) to the node in the
order they were recorded, each until its cost map comes back; looks at the node as a ROS 2 user does
(the graph, its topics and types, its parameters through rclpy's parameter client); sets
threshold and trinary, then sends one more frame; records what a late joiner gets,
/diagnostics, /rosout and the node's /parameter_events. Messages are rclpy's own types, decoded
from the bag's CDR bytes by rclpy's serialization. loop replays them twice in a row with
/clock, as `ros2 bag play --loop --clock` does, one odometry message stamped years ahead.
lifecycle drives a managed node (lifecycle:=true) through its lifecycle services as Nav2's
lifecycle manager does (configure, activate, deactivate, cleanup, shutdown; and one refused
request), sending clouds in each state and recording which came back as maps, every state the
node reports, its transitions offered and its ~/transition_event messages. drive publishes the
bag's clouds as a lidar driver does, best effort with SensorDataQoS (depth 5), at their recorded
rate (10 Hz) without waiting for maps, with the odometry at its own, and records the node's
counts on /diagnostics when it has taken them all.
"""

import argparse
import copy
import itertools
import json
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
from nav_msgs.msg import OccupancyGrid, Odometry
from rcl_interfaces.msg import Log, ParameterEvent
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_parameter_events, qos_profile_sensor_data
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2

NODE = "irl_costmap"
# Nav2's StaticLayer subscribes to a map so: reliable, transient local, the last one.
STATIC_LAYER = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
TIMEOUT = 20.0


class Peer:
    def __init__(self):
        self.node = rclpy.create_node("rclpy_peer")
        self.maps, self.late_maps, self.diagnostics, self.rosout, self.parameter_events = [], [], [], [], []
        self.node.create_subscription(OccupancyGrid, f"/{NODE}/costmap", self.maps.append, STATIC_LAYER)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 10)
        self.node.create_subscription(Log, "/rosout", self.rosout.append, 100)
        self.node.create_subscription(ParameterEvent, "/parameter_events", self.parameter_events.append,
                                      qos_profile_parameter_events)
        self.points = self.node.create_publisher(PointCloud2, "/lidar/points", 10)
        self.odom = self.node.create_publisher(Odometry, "/odom", 100)
        self.clock = self.node.create_publisher(Clock, "/clock", 10)

    def spin_until(self, done, what, timeout=TIMEOUT):
        end = time.time() + timeout
        while not done():
            if time.time() > end:
                raise SystemExit(f"timed out after {timeout} s waiting for {what}")
            rclpy.spin_once(self.node, timeout_sec=0.05)

    def result(self, future, what):
        self.spin_until(future.done, what)
        return future.result()

    def wait_for_map(self, maps, stamp, timeout=TIMEOUT):
        self.spin_until(lambda: any(stamp_of(m.header.stamp) == stamp for m in maps), f"the cost map stamped {stamp}", timeout)
        return next(m for m in maps if stamp_of(m.header.stamp) == stamp)

    def send_until_mapped(self, send, stamp):
        """Calls `send` until the map stamped `stamp` comes back, once a second: the node's
        best-effort readers may not know our writers yet, and it maps a resent frame once.
        Returns the map and the number of sends."""
        end = time.time() + TIMEOUT
        for sends in itertools.count(1):
            send()
            try:
                return self.wait_for_map(self.maps, stamp, timeout=1.0), sends
            except SystemExit:
                if time.time() > end:
                    raise SystemExit(f"no cost map stamped {stamp} within {TIMEOUT} s ({sends} sends)")


def stamp_of(t):
    return [t.sec, t.nanosec]


def map_record(m):
    return {"stamp": stamp_of(m.header.stamp), "frame_id": m.header.frame_id, "width": m.info.width,
            "height": m.info.height, "resolution": m.info.resolution,
            "data_hex": bytes(v & 0xFF for v in m.data).hex()}


def recorded(bag):
    """The bag's /odom and /lidar/points as rclpy messages, in recording order."""
    types = {"/odom": Odometry, "/lidar/points": PointCloud2}
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic in types]
        return [(c.topic, deserialize_message(bytes(raw), types[c.topic])) for c, _, raw in reader.messages(connections=conns)]


def check(args):
    rclpy.init()
    peer = Peer()
    node = peer.node
    peer.spin_until(lambda: (NODE, "/") in node.get_node_names_and_namespaces(), f"{NODE} in the graph")
    peer.spin_until(lambda: peer.points.get_subscription_count() > 0 and peer.odom.get_subscription_count() > 0,
                    "the node's subscriptions to /lidar/points and /odom")
    # The readers are matched before the graph ties them to the node's name (its
    # ros_discovery_info): wait for that too, or a busy machine snapshots a graph without them.
    by_node = lambda: {name for name, _ in node.get_subscriber_names_and_types_by_node(NODE, "/")}
    peer.spin_until(lambda: {"/lidar/points", "/odom", "/clock"} <= by_node(), "the node's subscriptions in the graph")
    graph = {
        "nodes": [list(n) for n in node.get_node_names_and_namespaces()],
        "topics": {name: types for name, types in node.get_topic_names_and_types()},
        "publishers": {name: types for name, types in node.get_publisher_names_and_types_by_node(NODE, "/")},
        "subscriptions": {name: types for name, types in node.get_subscriber_names_and_types_by_node(NODE, "/")},
    }

    params = AsyncParameterClient(node, NODE)
    peer.spin_until(lambda: params.services_are_ready(), "the node's parameter services")
    names = sorted(peer.result(params.list_parameters(), "list_parameters").result.names)
    values = peer.result(params.get_parameters(names), "get_parameters").values
    descriptors = peer.result(params.describe_parameters(names), "describe_parameters").descriptors
    types = peer.result(params.get_parameter_types(names), "get_parameter_types").types
    parameters = {
        n: {"value": parameter_value_to_python(v), "type": t, "description": d.description, "read_only": d.read_only}
        for n, v, d, t in zip(names, values, descriptors, types)
    }

    messages = recorded(args.bag)
    clouds = [m for topic, m in messages if topic == "/lidar/points"]
    if len(clouds) <= args.frames:
        raise SystemExit(f"{args.bag}: {len(clouds)} point clouds, need more than {args.frames}")
    received, sent, sends, odometry = [], 0, 0, []
    for topic, msg in messages:
        if topic == "/odom":
            odometry.append(msg)
            continue
        if sent == args.frames:
            # The output parameters change while the node runs: on the next map.
            sets = [Parameter("threshold", value=0.3), Parameter("trinary", value=True)]
            outcome = peer.result(params.set_parameters(sets), "set_parameters").results
            refused = peer.result(params.set_parameters([Parameter("model", value="manual"),
                                                         Parameter("threshold", value=1),
                                                         Parameter("trust_radius", value=-1.0)]), "set_parameters").results
            parameters_set = {"accepted": [[r.successful, r.reason] for r in outcome],
                              "refused": [[r.successful, r.reason] for r in refused],
                              "threshold_after": parameter_value_to_python(
                                  peer.result(params.get_parameters(["threshold"]), "get_parameters").values[0])}

        def send(cloud=msg, poses=odometry):
            # The odometry since the last cloud first, each time: a cloud is placed with it.
            for pose in poses:
                peer.odom.publish(pose)
            peer.clock.publish(Clock(clock=cloud.header.stamp))
            peer.points.publish(cloud)

        costmap, tries = peer.send_until_mapped(send, stamp_of(msg.header.stamp))
        received.append(map_record(costmap))
        sent, sends, odometry = sent + 1, sends + tries, []
        if sent == args.frames + 1:
            break

    # A subscriber that joins now gets the last map.
    node.create_subscription(OccupancyGrid, f"/{NODE}/costmap", peer.late_maps.append, STATIC_LAYER)
    last = received[-1]["stamp"]
    peer.wait_for_map(peer.late_maps, last)
    # Diagnostics stamped from our /clock, and the parameter change on /rosout.
    peer.spin_until(lambda: any(d.header.stamp.sec > 0 for d in peer.diagnostics), "diagnostics stamped from /clock")
    # Until the node counts every map it sent us (bounded, not a fixed sleep).
    maps_total = lambda d: [kv.value for s in d.status for kv in s.values if kv.key == "maps_published_total"]
    peer.spin_until(lambda: any(maps_total(d) == [str(len(received))] for d in peer.diagnostics),
                    f"diagnostics counting {len(received)} maps")
    peer.spin_until(lambda: any("parameters set" in l.msg for l in peer.rosout), "the parameter change on /rosout")
    ours = lambda: [e for e in peer.parameter_events if e.node == f"/{NODE}"]
    peer.spin_until(lambda: len(ours()) >= 2, "the node's two parameter events")
    with open(args.out, "w") as f:
        json.dump({
            "graph": graph,
            "parameters": parameters,
            "parameters_set": parameters_set,
            "costmaps": received,
            "sends": sends,
            "late_joiner_stamps": [stamp_of(m.header.stamp) for m in peer.late_maps],
            "clock_stamps": [stamp_of(c.header.stamp) for c in clouds[: args.frames + 1]],
            "diagnostics": [{"stamp": stamp_of(d.header.stamp), "status": [
                {"name": s.name, "level": int.from_bytes(s.level, "little") if isinstance(s.level, bytes) else s.level,
                 "values": {kv.key: kv.value for kv in s.values}} for s in d.status]} for d in peer.diagnostics],
            "parameter_events": [{"stamp": stamp_of(e.stamp),
                                  "changed": [[p.name, parameter_value_to_python(p.value)] for p in e.changed_parameters],
                                  "new": len(e.new_parameters), "deleted": len(e.deleted_parameters)} for e in ours()],
            "rosout": [{"name": l.name, "level": l.level, "msg": l.msg, "file": l.file, "line": l.line} for l in peer.rosout],
        }, f)
    node.destroy_node()
    rclpy.shutdown()


def loop(args):
    """The bag's clouds twice in a row with /clock following their stamps, as `ros2 bag play
    --loop --clock` sends them, and one /odom of the first pass stamped twelve years ahead:
    which clouds of each pass came back as maps (each sent until mapped, at most 3 s)."""
    rclpy.init()
    peer = Peer()
    peer.spin_until(lambda: peer.points.get_subscription_count() > 0 and peer.odom.get_subscription_count() > 0,
                    "the node's subscriptions to /lidar/points and /odom")
    messages = recorded(args.bag)
    passes = []
    for p in range(2):
        peer.maps.clear()
        clouds, odometry = [], []
        for k, (topic, msg) in enumerate(messages):
            if topic == "/odom":
                odometry.append(msg)
                if p == 0 and k == len(messages) // 3:
                    future = copy.deepcopy(msg)
                    future.header.stamp.sec += 12 * 365 * 86_400
                    odometry.append(future)
                continue

            def send(cloud=msg, poses=odometry):
                for pose in poses:
                    peer.odom.publish(pose)
                peer.clock.publish(Clock(clock=cloud.header.stamp))
                peer.points.publish(cloud)

            stamp = stamp_of(msg.header.stamp)
            if p == 0 and not clouds:
                # The first cloud of all waits for discovery as long as it takes.
                peer.send_until_mapped(send, stamp)
                mapped = True
            else:
                mapped = False
                for _ in range(3):
                    send()
                    try:
                        peer.wait_for_map(peer.maps, stamp, timeout=1.0)
                        mapped = True
                        break
                    except SystemExit:
                        pass
            clouds.append({"stamp": stamp, "mapped": mapped})
            odometry = []
        passes.append(clouds)
    with open(args.out, "w") as f:
        json.dump({"passes": passes, "future_after_message": len(messages) // 3}, f)
    peer.node.destroy_node()
    rclpy.shutdown()


def drive(args):
    rclpy.init()
    peer = Peer()
    node = peer.node
    # As a lidar driver publishes (ouster_ros, velodyne_driver: SensorDataQoS).
    points = node.create_publisher(PointCloud2, "/lidar/points", qos_profile_sensor_data)
    peer.spin_until(lambda: points.get_subscription_count() > 0 and peer.odom.get_subscription_count() > 0,
                    "the node's subscriptions to /lidar/points and /odom")
    messages = recorded(args.bag)
    # The first cloud until its map comes back (the node's best-effort reader may not know our
    # writers yet), then the rest at the recorded pace.
    first = next(k for k, (topic, _) in enumerate(messages) if topic == "/lidar/points")
    for topic, msg in messages[:first]:
        peer.odom.publish(msg)
    cloud = messages[first][1]
    peer.send_until_mapped(lambda: points.publish(cloud), stamp_of(cloud.header.stamp))
    stamps = lambda m: m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    t0, start, sent = stamps(cloud), time.time(), 1
    for topic, msg in messages[first + 1:]:
        while time.time() - start < stamps(msg) - t0:
            rclpy.spin_once(node, timeout_sec=0.002)
        if topic == "/odom":
            peer.odom.publish(msg)
        else:
            points.publish(msg)
            sent += 1
    ours = lambda d: {kv.key: kv.value for s in d.status for kv in s.values if s.name.startswith(NODE)}
    count = lambda d, key: int(ours(d).get(key, 0))
    keys = ["maps_published_total", "dropped_frames_total", "duplicate_frames_total", "bad_frames_total",
            "queue_full_dropped_total"]
    # Until a report has taken every cloud and settled each (the last may still be in the model
    # when the first such report goes out); past 20 s the last report, for the test to judge.
    settled = lambda d: count(d, "frames_received_total") >= sent and sum(count(d, k) for k in keys) >= sent
    end = time.time() + TIMEOUT
    while not any(settled(d) for d in peer.diagnostics) and time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    if not peer.diagnostics:
        raise SystemExit("no diagnostics from the node")
    last = next((d for d in peer.diagnostics if settled(d)), peer.diagnostics[-1])
    with open(args.out, "w") as f:
        json.dump({"sent": sent, "counts": ours(last), "maps": len(peer.maps)}, f)
    node.destroy_node()
    rclpy.shutdown()


def lifecycle(args):
    rclpy.init()
    peer = Peer()
    node = peer.node
    events = []
    node.create_subscription(TransitionEvent, f"/{NODE}/transition_event", events.append, 10)
    types = {"change_state": ChangeState, "get_state": GetState, "get_available_states": GetAvailableStates,
             "get_available_transitions": GetAvailableTransitions, "get_transition_graph": GetAvailableTransitions}
    clients = {name: node.create_client(t, f"/{NODE}/{name}") for name, t in types.items()}
    peer.spin_until(lambda: all(c.service_is_ready() for c in clients.values()), "the node's lifecycle services")
    call = lambda name, request=None: peer.result(clients[name].call_async(request or types[name].Request()), name)
    state = lambda: call("get_state").current_state.label
    offered = lambda: [t.transition.label for t in call("get_available_transitions").available_transitions]

    # The clouds with their odometry, one at a time: sent once (`mapped` None while no map may
    # come) or until mapped.
    clouds, odometry = [], []
    for topic, msg in recorded(args.bag):
        if topic == "/odom":
            odometry.append(msg)
        else:
            clouds.append((msg, odometry))
            odometry = []
    clouds = iter(clouds)

    def send_one():
        cloud, poses = next(clouds)
        def send():
            for pose in poses:
                peer.odom.publish(pose)
            peer.clock.publish(Clock(clock=cloud.header.stamp))
            peer.points.publish(cloud)
        return cloud, send

    def no_map_for_one(seconds=1.5):
        cloud, send = send_one()
        send()
        stamp = stamp_of(cloud.header.stamp)
        end = time.time() + seconds
        while time.time() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        return {"stamp": stamp, "mapped": any(stamp_of(m.header.stamp) == stamp for m in peer.maps)}

    def map_for_one():
        cloud, send = send_one()
        costmap, _ = peer.send_until_mapped(send, stamp_of(cloud.header.stamp))
        return {"stamp": stamp_of(costmap.header.stamp), "mapped": True}

    def change(label, transition_id=0):
        success = call("change_state", ChangeState.Request(transition=Transition(id=transition_id, label=label))).success
        return {"asked": label or transition_id, "success": success, "state": state(), "offered": offered()}

    steps = [{"asked": None, "success": None, "state": state(), "offered": offered()}]
    steps[-1]["cloud"] = no_map_for_one()
    steps.append(change("activate"))  # refused: unconfigured
    steps.append(change("", Transition.TRANSITION_CONFIGURE))
    peer.spin_until(lambda: peer.points.get_subscription_count() > 0 and peer.odom.get_subscription_count() > 0,
                    "the configured node's subscriptions to /lidar/points and /odom")
    steps[-1]["cloud"] = no_map_for_one()
    steps.append(change("activate"))
    steps[-1]["cloud"] = map_for_one()
    # A second of heartbeats on the bond for the Cyclone DDS listener.
    end = time.time() + 1.0
    while time.time() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    steps.append(change("deactivate"))
    steps[-1]["cloud"] = no_map_for_one()
    steps.append(change("cleanup"))
    steps.append(change("shutdown"))
    peer.spin_until(lambda: len(events) >= 2 * 5, "the node's ten transition events")
    with open(args.out, "w") as f:
        json.dump({
            "steps": steps,
            "available_states": [[s.id, s.label] for s in call("get_available_states").available_states],
            "graph": [[t.transition.id, t.start_state.label, t.goal_state.label]
                      for t in call("get_transition_graph").available_transitions],
            "events": [[e.transition.id, e.transition.label, e.start_state.label, e.goal_state.label, e.timestamp]
                       for e in events],
            "publishers": {name: types for name, types in node.get_publisher_names_and_types_by_node(NODE, "/")},
        }, f)
    node.destroy_node()
    rclpy.shutdown()


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    for name in ["check", "loop", "lifecycle", "drive"]:
        c = sub.add_parser(name)
        c.add_argument("--bag", required=True, help="a drive recorded with its point clouds (costmap_sim --points)")
        c.add_argument("--out", required=True, help="JSON of what was seen")
        if name == "check":
            c.add_argument("--frames", type=int, default=5, help="frames before the parameters change")
    args = p.parse_args()
    {"check": check, "loop": loop, "lifecycle": lifecycle, "drive": drive}[args.command](args)


if __name__ == "__main__":
    main()
