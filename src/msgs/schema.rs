//! The vendored `.msg` definitions and the rosbag2 schema text built from them.

/// Every vendored definition, by `pkg/Type`.
const DEFINITIONS: &[(&str, &str)] = &[
    ("bond/Status", include_str!("../../msg/bond/Status.msg")),
    ("builtin_interfaces/Time", include_str!("../../msg/builtin_interfaces/Time.msg")),
    ("diagnostic_msgs/DiagnosticArray", include_str!("../../msg/diagnostic_msgs/DiagnosticArray.msg")),
    ("diagnostic_msgs/DiagnosticStatus", include_str!("../../msg/diagnostic_msgs/DiagnosticStatus.msg")),
    ("diagnostic_msgs/KeyValue", include_str!("../../msg/diagnostic_msgs/KeyValue.msg")),
    ("geometry_msgs/Point", include_str!("../../msg/geometry_msgs/Point.msg")),
    ("geometry_msgs/Pose", include_str!("../../msg/geometry_msgs/Pose.msg")),
    ("geometry_msgs/PoseStamped", include_str!("../../msg/geometry_msgs/PoseStamped.msg")),
    ("geometry_msgs/PoseWithCovariance", include_str!("../../msg/geometry_msgs/PoseWithCovariance.msg")),
    ("geometry_msgs/Quaternion", include_str!("../../msg/geometry_msgs/Quaternion.msg")),
    ("geometry_msgs/Transform", include_str!("../../msg/geometry_msgs/Transform.msg")),
    ("geometry_msgs/TransformStamped", include_str!("../../msg/geometry_msgs/TransformStamped.msg")),
    ("geometry_msgs/Twist", include_str!("../../msg/geometry_msgs/Twist.msg")),
    ("geometry_msgs/TwistWithCovariance", include_str!("../../msg/geometry_msgs/TwistWithCovariance.msg")),
    ("geometry_msgs/Vector3", include_str!("../../msg/geometry_msgs/Vector3.msg")),
    ("grid_map_msgs/GridMap", include_str!("../../msg/grid_map_msgs/GridMap.msg")),
    ("grid_map_msgs/GridMapInfo", include_str!("../../msg/grid_map_msgs/GridMapInfo.msg")),
    ("lifecycle_msgs/State", include_str!("../../msg/lifecycle_msgs/State.msg")),
    ("lifecycle_msgs/Transition", include_str!("../../msg/lifecycle_msgs/Transition.msg")),
    ("lifecycle_msgs/TransitionDescription", include_str!("../../msg/lifecycle_msgs/TransitionDescription.msg")),
    ("lifecycle_msgs/TransitionEvent", include_str!("../../msg/lifecycle_msgs/TransitionEvent.msg")),
    ("nav2_msgs/Costmap", include_str!("../../msg/nav2_msgs/Costmap.msg")),
    ("nav2_msgs/CostmapMetaData", include_str!("../../msg/nav2_msgs/CostmapMetaData.msg")),
    ("nav_msgs/MapMetaData", include_str!("../../msg/nav_msgs/MapMetaData.msg")),
    ("nav_msgs/OccupancyGrid", include_str!("../../msg/nav_msgs/OccupancyGrid.msg")),
    ("nav_msgs/Odometry", include_str!("../../msg/nav_msgs/Odometry.msg")),
    ("nav_msgs/Path", include_str!("../../msg/nav_msgs/Path.msg")),
    ("rosgraph_msgs/Clock", include_str!("../../msg/rosgraph_msgs/Clock.msg")),
    ("sensor_msgs/PointCloud2", include_str!("../../msg/sensor_msgs/PointCloud2.msg")),
    ("sensor_msgs/PointField", include_str!("../../msg/sensor_msgs/PointField.msg")),
    ("tf2_msgs/TFMessage", include_str!("../../msg/tf2_msgs/TFMessage.msg")),
    ("std_msgs/Float32MultiArray", include_str!("../../msg/std_msgs/Float32MultiArray.msg")),
    ("std_msgs/Header", include_str!("../../msg/std_msgs/Header.msg")),
    ("std_msgs/MultiArrayDimension", include_str!("../../msg/std_msgs/MultiArrayDimension.msg")),
    ("std_msgs/MultiArrayLayout", include_str!("../../msg/std_msgs/MultiArrayLayout.msg")),
];

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32", "float64", "string",
    "wstring",
];

/// The `.msg` text of `pkg/Type` or `pkg/msg/Type`.
pub fn msg_text(type_name: &str) -> Option<&'static str> {
    let (pkg, name) = super::split_type_name(type_name);
    DEFINITIONS.iter().find(|(key, _)| key.split_once('/') == Some((pkg, name))).map(|(_, text)| *text)
}

/// The message types a `.msg` text refers to, in field order (`pkg/Type`; the vendored files
/// always qualify them).
fn field_types(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .map(|line| line.split('#').next().unwrap_or("").trim())
        .filter(|line| !line.is_empty() && !line.contains('='))
        .filter_map(|line| line.split_whitespace().next())
        .map(|ty| ty.split('[').next().unwrap_or(ty))
        .filter(|ty| !PRIMITIVES.contains(ty) && !ty.starts_with("string<"))
}

/// The rosbag2 `ros2msg` schema of `type_name`: its text, then every dependency (depth first,
/// each once) after a line of 80 `=` and `MSG: pkg/Type`. `None` for a type not vendored.
pub fn schema_text(type_name: &str) -> Option<String> {
    let mut out = msg_text(type_name)?.trim_end().to_string();
    out.push('\n');
    let mut seen: Vec<&str> = Vec::new();
    let mut stack: Vec<&str> = field_types(msg_text(type_name)?).collect();
    stack.reverse();
    while let Some(dep) = stack.pop() {
        if seen.contains(&dep) {
            continue;
        }
        seen.push(dep);
        let text = msg_text(dep)?;
        out.push_str(&"=".repeat(80));
        out.push_str("\nMSG: ");
        out.push_str(dep);
        out.push('\n');
        out.push_str(text.trim_end());
        out.push('\n');
        let mut nested: Vec<&str> = field_types(text).collect();
        nested.reverse();
        stack.extend(nested);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_dependency_is_vendored() {
        for (name, _) in DEFINITIONS {
            assert!(schema_text(name).is_some(), "{name} refers to a type without a .msg file");
        }
    }

    #[test]
    fn schema_lists_each_dependency_once_after_separators() {
        let s = schema_text("nav_msgs/msg/OccupancyGrid").unwrap();
        let deps: Vec<&str> = s.lines().filter_map(|l| l.strip_prefix("MSG: ")).collect();
        assert_eq!(
            deps,
            [
                "std_msgs/Header",
                "builtin_interfaces/Time",
                "nav_msgs/MapMetaData",
                "geometry_msgs/Pose",
                "geometry_msgs/Point",
                "geometry_msgs/Quaternion"
            ]
        );
        assert_eq!(s.lines().filter(|l| *l == "=".repeat(80)).count(), deps.len());
    }
}
