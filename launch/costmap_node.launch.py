"""Starts costmap_node beside a planner stack.

    ros2 launch launch/costmap_node.launch.py [params_file:=...] [model:=...] [use_sim_time:=true]

costmap_node is a plain executable (not an ament package), so the launch file runs it by path:
set IRL_COSTMAP_BIN to the binary (default: target/release/costmap_node of this checkout).
Nav2 consumes the map with the StaticLayer settings in launch/nav2_costmap.yaml.
"""
import os
from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

ROOT = Path(__file__).resolve().parents[1]


def generate_launch_description():
    binary = os.environ.get("IRL_COSTMAP_BIN", str(ROOT / "target" / "release" / "costmap_node"))
    params_file = LaunchConfiguration("params_file")
    model = LaunchConfiguration("model")
    use_sim_time = LaunchConfiguration("use_sim_time")
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=str(ROOT / "params" / "costmap_node.yaml")),
        DeclareLaunchArgument("model", default_value=str(ROOT / "models" / "shipped.safetensors"),
                              description="a model file, or `manual` for the prior"),
        DeclareLaunchArgument("use_sim_time", default_value="false"),
        ExecuteProcess(
            cmd=[binary, "--ros-args",
                 "-r", "__node:=irl_costmap",
                 "--params-file", params_file,
                 "-p", ["model:=", model],
                 "-p", ["use_sim_time:=", use_sim_time]],
            name="irl_costmap",
            output="screen",
            # ros2 launch stops it with SIGINT; the node exits cleanly on it.
            sigterm_timeout="5",
        ),
    ])
