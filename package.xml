<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- A ROS 2 package built with colcon-ros-cargo (`colcon build`): cargo-ament-build installs the
     binaries to lib/irl_costmap/ and Cargo.toml's [package.metadata.ros] directories to
     share/irl_costmap/ (docs/node.md, "In a ROS 2 workspace"). -->
<package format="3">
  <name>irl_costmap</name>
  <version>0.1.0</version>
  <description>Learned navigation cost maps for ROS 2: an MS-FCN trained by MaxEnt deep IRL from rosbag2 drives, served as nav_msgs/OccupancyGrid for Nav2.</description>
  <maintainer email="irl_costmap@example.invalid">irl_costmap developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The node speaks DDS itself (ros2-client, RustDDS) and encodes its messages in Rust, so no
       ROS package is needed to build it; these are the interfaces it uses, for the ROS tools that
       read its topics (ros2 topic, rviz2, ros2 bag) and for rosdep. -->
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>grid_map_msgs</exec_depend>
  <exec_depend>nav2_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <!-- launch/costmap_node.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
