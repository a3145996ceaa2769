#!/usr/bin/env bash
# The package way (issue #67 item 1): build this checkout as a ROS 2 package with colcon in a
# temporary workspace, check the installed tree, and run the installed node, with the installed
# params file and model, against a Cyclone DDS peer inside a network namespace of its own.
# Reuses the release build: the workspace's build/irl_costmap is this checkout's target/, so
# colcon's `cargo build --release` finds everything fresh (run after `cargo build --release` or
# `cargo test --release`; on a cold target it builds the whole crate).
# Needs colcon-core, colcon-ros, colcon-ros-cargo, cargo-ament-build (pip), cyclonedds (pip) and
# iproute2, as root; .ci/run installs them.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
ws=$(mktemp -d /tmp/irl_costmap_ws.XXXXXX)
ns=irlc_colcon_$$
node_pid=
cleanup() {
  [ -n "$node_pid" ] && kill -INT "$node_pid" 2> /dev/null && wait "$node_pid" 2> /dev/null || true
  ip netns del "$ns" 2> /dev/null || true
  rm -rf "$ws"
}
trap cleanup EXIT
fail() { echo "colcon_check: $*" >&2; exit 1; }

mkdir -p "$ws/src" "$ws/build"
ln -s "$repo" "$ws/src/irl_costmap"
ln -s "$repo/target" "$ws/build/irl_costmap"
start=$(date +%s)
(cd "$ws" && colcon build --event-handlers console_direct- --cargo-args --release --locked) \
  || fail "colcon build failed (log: $ws/log)"
echo "colcon build: $(( $(date +%s) - start )) s"

# The installed tree, as `ros2 run`, `ros2 launch` and ament_index look it up.
prefix=$ws/install/irl_costmap
for f in lib/irl_costmap/costmap_node lib/irl_costmap/costmap_train lib/irl_costmap/costmap_sim; do
  [ -x "$prefix/$f" ] || fail "no executable $f in the install prefix"
done
for f in share/ament_index/resource_index/packages/irl_costmap share/irl_costmap/package.xml \
    share/irl_costmap/launch/costmap_node.launch.py share/irl_costmap/launch/nav2_costmap.yaml \
    share/irl_costmap/params/costmap_node.yaml share/irl_costmap/models/shipped.safetensors; do
  [ -f "$prefix/$f" ] || fail "no $f in the install prefix"
done
python3 -m py_compile "$prefix/share/irl_costmap/launch/costmap_node.launch.py"
# The share directory as the launch file finds it (ament_index_python, through AMENT_PREFIX_PATH
# as the workspace's setup script sets it).
share=$(AMENT_PREFIX_PATH=$prefix python3 -c \
  'from ament_index_python.packages import get_package_share_directory as g; print(g("irl_costmap"))')
[ "$share" = "$prefix/share/irl_costmap" ] || fail "ament_index finds the share directory at $share"

# The installed node with the installed params and model, in a namespace, as the launch file
# starts it, serving a Cyclone DDS peer: every frame's cost map comes back.
ip netns add "$ns"
ip netns exec "$ns" ip link set lo up
bag=$repo/bags/city_s7_d00
result=$ws/peer.json
ip netns exec "$ns" "$prefix/lib/irl_costmap/costmap_node" --ros-args -r __node:=irl_costmap \
  --params-file "$share/params/costmap_node.yaml" -p "model:=$share/models/shipped.safetensors" \
  -p use_sim_time:=true > "$ws/node.log" 2>&1 &
node_pid=$!
ip netns exec "$ns" python3 "$repo/tests/peers/cyclone_peer.py" check --frames 3 --bag "$bag" --out "$result" \
  || { cat "$ws/node.log" >&2; fail "the installed node did not serve the peer"; }
kill -INT "$node_pid"
wait "$node_pid" || { cat "$ws/node.log" >&2; fail "the installed node did not exit cleanly on SIGINT"; }
node_pid=
python3 - "$result" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
maps = r["costmaps"]
assert len(maps) >= 3, f"{len(maps)} cost maps for 3 frames"
assert all(m["frame_id"] == "base_link" for m in maps), [m["frame_id"] for m in maps]
print(f"the installed node served {len(maps)} cost maps")
PY
echo "colcon_check: passed in $(( $(date +%s) - start )) s"
