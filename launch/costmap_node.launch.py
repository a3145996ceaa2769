"""Starts costmap_node beside a planner stack, from an installed irl_costmap package.

    ros2 launch irl_costmap costmap_node.launch.py [namespace:=robot1] [use_sim_time:=true]
        [lifecycle:=true] [params_file:=...] [model:=...]

The defaults are the package's own: share/irl_costmap/params/costmap_node.yaml and the shipped
model share/irl_costmap/models/shipped.safetensors. In a namespace the node's relative topics
move with it (lidar/grid, lidar/points, odom, ~/costmap) and /tf, /tf_static are remapped to
the namespace's tf, tf_static, as Nav2's bring-up does. With lifecycle:=true it is a managed
node for a lifecycle manager's node_names (docs/node.md, "A managed node"). Nav2 reads the map with the StaticLayer
settings in share/irl_costmap/launch/nav2_costmap.yaml (docs/node.md, "Beside Nav2").
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("irl_costmap")
    namespace = LaunchConfiguration("namespace")
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="", description="the robot's namespace"),
        DeclareLaunchArgument("params_file", default_value=os.path.join(share, "params", "costmap_node.yaml")),
        DeclareLaunchArgument("model", default_value=os.path.join(share, "models", "shipped.safetensors"),
                              description="a model file, or `manual` for the prior"),
        DeclareLaunchArgument("use_sim_time", default_value="false"),
        DeclareLaunchArgument("lifecycle", default_value="false", description="a managed node"),
        Node(
            package="irl_costmap",
            executable="costmap_node",
            name="irl_costmap",
            namespace=namespace,
            parameters=[LaunchConfiguration("params_file"),
                        {"model": LaunchConfiguration("model"),
                         "use_sim_time": LaunchConfiguration("use_sim_time"),
                         "lifecycle": LaunchConfiguration("lifecycle")}],
            remappings=[("/tf", "tf"), ("/tf_static", "tf_static")],
            output="screen",
            # ros2 launch stops it with SIGINT; the node exits cleanly on it.
            sigterm_timeout="5",
        ),
    ])
