//! Bags round trip through the real `rosbags` Python library, both ways, for every message
//! type the project reads or writes: every field must come back equal.

use irl_costmap::bag::{BagMessage, BagReader, BagWriter, Qos};
use irl_costmap::msgs::bond::Status;
use irl_costmap::msgs::builtin_interfaces::Time;
use irl_costmap::msgs::diagnostic_msgs::*;
use irl_costmap::msgs::geometry_msgs::*;
use irl_costmap::msgs::grid_map_msgs::*;
use irl_costmap::msgs::lifecycle_msgs::{State, Transition, TransitionDescription, TransitionEvent};
use irl_costmap::msgs::nav2_msgs::*;
use irl_costmap::msgs::nav_msgs::*;
use irl_costmap::msgs::rosgraph_msgs::Clock;
use irl_costmap::msgs::sensor_msgs::*;
use irl_costmap::msgs::std_msgs::*;
use irl_costmap::msgs::tf2_msgs::TFMessage;
use irl_costmap::msgs::RosMessage;
use std::fmt::Debug;

mod common;
use common::rosbags_peer as peer;

/// Writes the sample to a bag at a time stamp.
type WriteSample = Box<dyn Fn(&mut BagWriter, u64)>;

/// One message type's sample: how to write it, and how to check what came back.
struct Case {
    topic: String,
    type_name: &'static str,
    json: serde_json::Value,
    write: WriteSample,
    check_json: Box<dyn Fn(&serde_json::Value)>,
    check_bag: Box<dyn Fn(&BagMessage)>,
}

fn case<T: RosMessage + PartialEq + Debug + Clone + 'static>(value: T) -> Case {
    let topic = format!("/sample/{}", T::TYPE_NAME.rsplit('/').next().unwrap());
    let (v1, v2, v3) = (value.clone(), value.clone(), value.clone());
    let t = topic.clone();
    Case {
        topic,
        type_name: T::TYPE_NAME,
        json: serde_json::to_value(&value).unwrap(),
        write: Box::new(move |bag, time| {
            let topic = bag.add_topic::<T>(&t, &[Qos::reliable(10)]).unwrap();
            bag.write(topic, time, &v1).unwrap();
        }),
        check_json: Box::new(move |json| {
            let back: T = serde_json::from_value(json.clone()).unwrap();
            assert_eq!(back, v2, "{} as rosbags read it", T::TYPE_NAME);
        }),
        check_bag: Box::new(move |msg| {
            assert_eq!(msg.decode::<T>().unwrap(), v3, "{} as rosbags wrote it", T::TYPE_NAME);
        }),
    }
}

fn header(sec: i32) -> Header {
    Header { stamp: Time { sec, nanosec: 123_456_789 }, frame_id: "base_link".into() }
}

fn pose() -> Pose {
    Pose { position: Point { x: 1.5, y: -2.25, z: 0.125 }, orientation: Quaternion { x: 0.1, y: -0.2, z: 0.3, w: 0.927 } }
}

fn covariance(scale: f64) -> [f64; 36] {
    std::array::from_fn(|k| k as f64 * scale - 1.0)
}

fn multi_array() -> Float32MultiArray {
    Float32MultiArray {
        layout: MultiArrayLayout {
            dim: vec![
                MultiArrayDimension { label: "column_index".into(), size: 2, stride: 6 },
                MultiArrayDimension { label: "row_index".into(), size: 3, stride: 3 },
            ],
            data_offset: 0,
        },
        data: vec![0.5, -1.25, 3.0e-3, 7.0, f32::MAX, -0.0],
    }
}

fn cases() -> Vec<Case> {
    let transform = Transform {
        translation: Vector3 { x: 0.4, y: 0.0, z: 1.9 },
        rotation: Quaternion { x: 0.0, y: 0.02617695, z: 0.99965732, w: 0.0 },
    };
    let time = Time { sec: 1_700_000_000, nanosec: 999_999_999 };
    let field = |name: &str, offset| PointField { name: name.into(), offset, datatype: PointField::FLOAT32, count: 1 };
    let key_value = KeyValue { key: "input rate (Hz)".into(), value: "10.0 ✓".into() };
    let status = DiagnosticStatus {
        level: DiagnosticStatus::WARN,
        name: "irl_costmap: pipeline".into(),
        message: "2 frames dropped".into(),
        hardware_id: "cpu0".into(),
        values: vec![key_value.clone(), KeyValue { key: "latency".into(), value: "".into() }],
    };
    let map_info = MapMetaData { map_load_time: time, resolution: 0.25, width: 3, height: 2, origin: pose() };
    let costmap_meta = CostmapMetaData {
        map_load_time: time,
        update_time: Time { sec: 5, nanosec: 6 },
        layer: "irl".into(),
        resolution: 0.25,
        size_x: 3,
        size_y: 2,
        origin: pose(),
    };
    let grid_info = GridMapInfo { resolution: 0.25, length_x: 0.75, length_y: 0.5, pose: pose() };
    vec![
        case(time),
        case(header(7)),
        case(Point { x: 1.0, y: -2.0, z: 1e-9 }),
        case(Vector3 { x: -0.5, y: 0.25, z: 1e6 }),
        case(Quaternion { x: 0.0, y: 0.0, z: 0.38268343236, w: 0.92387953251 }),
        case(pose()),
        case(PoseStamped { header: header(8), pose: pose() }),
        case(PoseWithCovariance { pose: pose(), covariance: covariance(0.5) }),
        case(transform),
        case(TransformStamped { header: header(16), child_frame_id: "velodyne".into(), transform }),
        case(TFMessage {
            transforms: vec![
                TransformStamped { header: header(16), child_frame_id: "velodyne".into(), transform },
                TransformStamped { header: header(17), child_frame_id: "base_link".into(), transform: Transform::default() },
            ],
        }),
        case(Twist { linear: Vector3 { x: 2.0, y: 0.0, z: 0.0 }, angular: Vector3 { x: 0.0, y: 0.0, z: -0.3 } }),
        case(TwistWithCovariance { twist: Twist::default(), covariance: covariance(0.25) }),
        case(map_info.clone()),
        case(OccupancyGrid { header: header(9), info: map_info, data: vec![-1, 0, 50, 98, 100, -128] }),
        case(Odometry {
            header: Header { frame_id: "odom".into(), ..header(10) },
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance { pose: pose(), covariance: covariance(1.0) },
            twist: TwistWithCovariance { twist: Twist::default(), covariance: covariance(2.0) },
        }),
        case(Path { header: header(11), poses: vec![PoseStamped { header: header(11), pose: pose() }, PoseStamped::default()] }),
        case(field("intensity", 12)),
        case(PointCloud2 {
            header: header(12),
            height: 1,
            width: 2,
            fields: vec![field("x", 0), field("y", 4), field("z", 8), field("intensity", 12)],
            is_bigendian: false,
            point_step: 16,
            row_step: 32,
            data: (0..32u8).map(|b| b.wrapping_mul(37)).collect(),
            is_dense: true,
        }),
        case(grid_info.clone()),
        case(GridMap {
            header: header(13),
            info: grid_info,
            layers: vec!["max_z".into(), "intensity".into()],
            basic_layers: vec!["max_z".into()],
            data: vec![multi_array(), Float32MultiArray { data: vec![1.0; 6], ..multi_array() }],
            outer_start_index: 1,
            inner_start_index: 2,
        }),
        case(multi_array()),
        case(multi_array().layout),
        case(multi_array().layout.dim[1].clone()),
        case(Clock { clock: time }),
        case(costmap_meta.clone()),
        case(Costmap { header: header(14), metadata: costmap_meta, data: vec![0, 126, 252, 253, 254, 255] }),
        case(key_value),
        case(status.clone()),
        case(DiagnosticArray { header: header(15), status: vec![status.clone(), status] }),
        case(Status {
            header: header(16),
            id: "irl_costmap".into(),
            instance_id: "0f8e2c1a-4b3d-4e5f-9a6b-7c8d9e0f1a2b".into(),
            active: true,
            heartbeat_timeout: 4.0,
            heartbeat_period: 0.1,
        }),
        case(State { id: 3, label: "active".into() }),
        case(Transition { id: 30, label: "transition_success".into() }),
        case(TransitionDescription {
            transition: Transition { id: 3, label: "activate".into() },
            start_state: State { id: 2, label: "inactive".into() },
            goal_state: State { id: 13, label: "activating".into() },
        }),
        case(TransitionEvent {
            timestamp: 1_700_000_000_123_456_789,
            transition: Transition { id: 4, label: "deactivate".into() },
            start_state: State { id: 3, label: "active".into() },
            goal_state: State { id: 14, label: "deactivating".into() },
        }),
    ]
}

#[test]
fn every_message_type_covered() {
    // The vendored definitions, msg/<pkg>/<Type>.msg, each named pkg/msg/Type.
    let mut vendored = Vec::new();
    for pkg in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/msg")).unwrap() {
        let pkg = pkg.unwrap().path();
        for file in std::fs::read_dir(&pkg).unwrap() {
            let file = file.unwrap().path();
            let (pkg, ty) = (pkg.file_name().unwrap().to_string_lossy(), file.file_stem().unwrap().to_string_lossy());
            vendored.push(format!("{pkg}/msg/{ty}"));
        }
    }
    vendored.sort();
    let mut covered: Vec<String> = cases().iter().map(|c| c.type_name.to_string()).collect();
    covered.sort();
    covered.dedup();
    assert_eq!(covered, vendored, "one case per vendored .msg file");
}

#[test]
fn our_bag_reads_in_rosbags() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("ours");
    let cases = cases();
    let mut writer = BagWriter::create(&bag).unwrap();
    for (k, case) in cases.iter().enumerate() {
        (case.write)(&mut writer, 1_000 + k as u64);
    }
    writer.finish().unwrap();

    let json = dir.path().join("read.json");
    peer("read", &bag, &json);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    assert_eq!(rows.len(), cases.len(), "rosbags reads every message");
    for (row, (k, case)) in rows.iter().zip(cases.iter().enumerate()) {
        assert_eq!(row["topic"], case.topic.as_str());
        assert_eq!(row["type"], case.type_name);
        assert_eq!(row["timestamp"], 1_000 + k as u64);
        (case.check_json)(&row["msg"]);
    }
}

#[test]
fn rosbags_bag_reads_in_ours() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases();
    let rows: Vec<serde_json::Value> = cases
        .iter()
        .enumerate()
        .map(|(k, c)| serde_json::json!({"topic": c.topic, "type": c.type_name, "timestamp": 50 + k, "msg": c.json}))
        .collect();
    let json = dir.path().join("write.json");
    std::fs::write(&json, serde_json::to_string(&rows).unwrap()).unwrap();
    let bag = dir.path().join("theirs");
    peer("write", &bag, &json);

    let reader = BagReader::open(&bag).unwrap();
    let messages: Vec<BagMessage> = reader.messages(&[]).collect::<Result<_, _>>().unwrap();
    assert_eq!(messages.len(), cases.len());
    for (msg, (k, case)) in messages.iter().zip(cases.iter().enumerate()) {
        assert_eq!(msg.topic(), case.topic);
        assert_eq!(msg.type_name(), case.type_name);
        assert_eq!(msg.log_time, 50 + k as u64);
        (case.check_bag)(msg);
    }
    let info = reader.info(|_, _| {}).unwrap();
    assert_eq!(info.message_count(), cases.len() as u64);
    assert_eq!(info.time_span(), Some((50, 50 + cases.len() as u64 - 1)));
}
