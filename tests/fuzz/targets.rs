//! The fuzz targets (issue #66): each takes bytes into one of the decoders a stranger's data
//! reaches, and on through what the node or the trainer does next, as the product runs it.
//! An input may be refused with an error; it must never panic nor allocate without bound.

use irl_costmap::bag::{BagReader, BagWriter, Qos};
use irl_costmap::grid::{channel, point_cloud, AccumulationConfig, FeatureGrid, GridSpec};
use irl_costmap::msgs::geometry_msgs::TransformStamped;
use irl_costmap::msgs::grid_map_msgs::GridMap;
use irl_costmap::msgs::nav_msgs::Odometry;
use irl_costmap::msgs::sensor_msgs::PointCloud2;
use irl_costmap::msgs::std_msgs::Header;
use irl_costmap::msgs::tf2_msgs::TFMessage;
use irl_costmap::msgs::{self as cdr, builtin_interfaces::Time};
use irl_costmap::pipeline::{CostFunction, CostMapper, FeatureSource, Input, OutputConfig};
use irl_costmap::prior::PriorConfig;
use irl_costmap::tf::{FramesConfig, Rigid};
use std::path::Path;

/// How a target's inputs are laid out, which decides how they are mutated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layout {
    /// CDR: 4-byte aligned lengths and numbers after a 4-byte encapsulation header.
    Cdr,
    /// A binary file format (MCAP, safetensors): little-endian lengths and offsets.
    Binary,
    /// YAML text.
    Text,
}

pub struct Target {
    pub name: &'static str,
    pub layout: Layout,
    /// Valid inputs to start from.
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// Feeds one input through; an `Err` is a refusal, which is fine.
    pub run: fn(&[u8]) -> Result<(), String>,
}

pub const TARGETS: &[Target] = &[
    Target { name: "grid_map", layout: Layout::Cdr, seeds: grid_map_seeds, run: grid_map },
    Target { name: "point_cloud", layout: Layout::Cdr, seeds: point_cloud_seeds, run: point_cloud_input },
    Target { name: "odometry", layout: Layout::Cdr, seeds: odometry_seeds, run: odometry },
    Target { name: "tf_message", layout: Layout::Cdr, seeds: tf_seeds, run: tf_message },
    Target { name: "mcap", layout: Layout::Binary, seeds: mcap_seeds, run: mcap },
    Target { name: "model_file", layout: Layout::Binary, seeds: model_seeds, run: model_file },
    Target { name: "node_params", layout: Layout::Text, seeds: node_params_seeds, run: node_params },
    Target { name: "train_params", layout: Layout::Text, seeds: train_params_seeds, run: train_params },
];

/// A small grid, so that a run costs well under a millisecond.
const SPEC: GridSpec = GridSpec { rows: 40, cols: 40, resolution: 0.25 };

fn header(stamp_ns: u64, frame: &str) -> Header {
    Header { stamp: Time::from_nanos(stamp_ns), frame_id: frame.into() }
}

fn source(frames: FramesConfig) -> FeatureSource {
    FeatureSource::new(SPEC, AccumulationConfig::default(), frames, 0.0, 0.1, channel::ALL.to_vec())
}

fn mapper() -> CostMapper {
    CostMapper {
        cost: CostFunction::Manual(PriorConfig::default()),
        output: OutputConfig::default(),
        publish_raw: true,
        frame: Default::default(),
    }
}

/// Features through the cost map, as the node does.
fn map(source: &mut FeatureSource, input: &Input) -> Result<(), String> {
    let features = source.features(input).map_err(|e| e.to_string())?;
    mapper().process(&features).map(drop).map_err(|e| e.to_string())
}

fn encoded<T: irl_costmap::msgs::RosMessage>(msg: &T) -> Vec<u8> {
    cdr::encode(msg).expect("a seed encodes")
}

fn seed_grid() -> FeatureGrid {
    let mut grid = FeatureGrid::empty(header(1_000_000_000, "base_link"), SPEC);
    for c in 0..channel::ALL.len() {
        for (k, v) in grid.channel_mut(c).iter_mut().enumerate() {
            *v = ((k * 7 + c * 13) % 17) as f32 * 0.1;
        }
    }
    grid.channel_mut(channel::OBSERVED).fill(1.0);
    grid
}

fn grid_map_seeds() -> Vec<Vec<u8>> {
    vec![encoded(&seed_grid().to_grid_map()), encoded(&FeatureGrid::empty(header(5, "odom"), SPEC).to_grid_map())]
}

fn grid_map(bytes: &[u8]) -> Result<(), String> {
    let msg: GridMap = cdr::decode(bytes).map_err(|e| e.to_string())?;
    map(&mut source(FramesConfig::default()), &Input::GridMap(msg))
}

fn seed_cloud(frame: &str) -> PointCloud2 {
    point_cloud(header(1_000_000_000, frame), &[[1.5, 0.5, 0.4, 10.0], [-3.0, 2.0, 1.2, 80.0], [4.0, -1.0, 0.05, 30.0]])
}

fn point_cloud_seeds() -> Vec<Vec<u8>> {
    vec![encoded(&seed_cloud("base_link"))]
}

/// The odometry that places a cloud stamped as `header`.
fn odometry_at(header: &Header) -> Odometry {
    Odometry { header: header.clone(), ..Default::default() }
}

fn point_cloud_input(bytes: &[u8]) -> Result<(), String> {
    let cloud: PointCloud2 = cdr::decode(bytes).map_err(|e| e.to_string())?;
    let mut source = source(FramesConfig { sensor_pose: Some([0.4, 0.0, 1.8, 0.0, 0.0, 0.0]), ..FramesConfig::default() });
    source.odometry(&odometry_at(&cloud.header)).map_err(|e| e.to_string())?;
    map(&mut source, &Input::PointCloud(cloud))
}

fn odometry_seeds() -> Vec<Vec<u8>> {
    let mut odom = odometry_at(&header(1_000_000_000, "odom"));
    odom.pose.pose.position.x = 3.0;
    odom.pose.pose.orientation.z = 0.3826834;
    odom.pose.pose.orientation.w = 0.9238795;
    vec![encoded(&odom)]
}

fn odometry(bytes: &[u8]) -> Result<(), String> {
    let odom: Odometry = cdr::decode(bytes).map_err(|e| e.to_string())?;
    let mut source = source(FramesConfig { sensor_pose: Some([0.0; 6]), ..FramesConfig::default() });
    source.odometry(&odom).map_err(|e| e.to_string())?;
    let mut cloud = seed_cloud("base_link");
    cloud.header.stamp = odom.header.stamp;
    map(&mut source, &Input::PointCloud(cloud))
}

fn tf_seeds() -> Vec<Vec<u8>> {
    let edge = |parent: &str, child: &str, pose| TransformStamped {
        header: header(1_000_000_000, parent),
        child_frame_id: child.into(),
        transform: Rigid::from_xyz_rpy(pose).to_msg(),
    };
    vec![encoded(&TFMessage {
        transforms: vec![
            edge("base_link", "lidar_mount", [0.4, 0.0, 1.5, 0.0, 0.0, 0.0]),
            edge("lidar_mount", "velodyne", [0.0, 0.0, 0.3, 0.0, 0.05, 3.1]),
        ],
    })]
}

/// The message's transforms as static and as `/tf`, then a cloud in the frame of its last
/// transform's child.
fn tf_message(bytes: &[u8]) -> Result<(), String> {
    let msg: TFMessage = cdr::decode(bytes).map_err(|e| e.to_string())?;
    let mut source = source(FramesConfig::default());
    let stored = [true, false].map(|is_static| source.transforms(&msg, is_static).map_err(|e| e.to_string()));
    let frame = msg.transforms.last().map_or("velodyne", |t| t.child_frame_id.as_str());
    let cloud = seed_cloud(frame);
    source.odometry(&odometry_at(&cloud.header)).map_err(|e| e.to_string())?;
    let mapped = map(&mut source, &Input::PointCloud(cloud));
    stored.into_iter().collect::<Result<Vec<()>, String>>().and(mapped)
}

fn mcap_seeds() -> Vec<Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    let mut writer = BagWriter::create(&bag).unwrap();
    let grids = writer.add_topic::<GridMap>("/lidar/grid", &[Qos::sensor_data(5)]).unwrap();
    let odom = writer.add_topic::<Odometry>("/odom", &[Qos::sensor_data(50)]).unwrap();
    for k in 0..3u64 {
        writer.write(odom, k * 100_000_000, &odometry_at(&header(k * 100_000_000, "odom"))).unwrap();
    }
    writer
        .write(
            grids,
            200_000_000,
            &FeatureGrid::empty(header(200_000_000, "base_link"), GridSpec { rows: 8, cols: 8, resolution: 0.25 }).to_grid_map(),
        )
        .unwrap();
    writer.finish().unwrap();
    let file = std::fs::read_dir(&bag).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "mcap")).unwrap();
    vec![std::fs::read(file).unwrap()]
}

/// A bare `.mcap` file: its summary scanned, then every message decoded by its type.
fn mcap(bytes: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let file = dir.path().join("fuzzed.mcap");
    std::fs::write(&file, bytes).map_err(|e| e.to_string())?;
    let reader = BagReader::open(&file).map_err(|e| e.to_string())?;
    let info = reader.info(|_, _| {}).map_err(|e| e.to_string());
    for msg in reader.messages(&[]) {
        let msg = msg.map_err(|e| e.to_string())?;
        let _ = match msg.type_name() {
            "grid_map_msgs/msg/GridMap" => msg.decode::<GridMap>().map(drop),
            "nav_msgs/msg/Odometry" => msg.decode::<Odometry>().map(drop),
            "sensor_msgs/msg/PointCloud2" => msg.decode::<PointCloud2>().map(drop),
            _ => Ok(()),
        };
    }
    info.map(drop)
}

fn model_seeds() -> Vec<Vec<u8>> {
    vec![std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/shipped.safetensors")).unwrap()]
}

fn model_file(bytes: &[u8]) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let file = dir.path().join("fuzzed.safetensors");
    std::fs::write(&file, bytes).map_err(|e| e.to_string())?;
    irl_costmap::model::CostModel::load(&file, &irl_costmap::device()).map(drop).map_err(|e| e.to_string())
}

fn params_file(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("params").join(name)).unwrap()
}

/// `bytes` as a params file in a scratch directory, for `f`.
fn with_params_file<T>(bytes: &[u8], f: impl FnOnce(&Path) -> Result<T, String>) -> Result<T, String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let file = dir.path().join("fuzzed.yaml");
    std::fs::write(&file, bytes).map_err(|e| e.to_string())?;
    f(&file)
}

fn node_params_seeds() -> Vec<Vec<u8>> {
    vec![params_file("costmap_node.yaml")]
}

/// A params file as the node reads it (`--params-file`), its model made the manual prior so
/// that a run costs no model load.
fn node_params(bytes: &[u8]) -> Result<(), String> {
    with_params_file(bytes, |file| {
        let args = [
            "costmap_node",
            "--ros-args",
            "--params-file",
            file.to_str().unwrap(),
            "-p",
            "model:=manual",
            "-p",
            "grid.rows:=40",
            "-p",
            "grid.cols:=40",
        ];
        let (_, ros) = irl_costmap::node::ros_args::split(args.iter().map(Into::into)).map_err(|e| e.to_string())?;
        irl_costmap::node::configure(&ros, &irl_costmap::device()).map(drop).map_err(|e| e.to_string())
    })
}

fn train_params_seeds() -> Vec<Vec<u8>> {
    ["train.yaml", "anchor_weights.yaml", "expert_prior.yaml"].map(params_file).to_vec()
}

/// A params file as `costmap_train --params` reads it, and the config's checks.
fn train_params(bytes: &[u8]) -> Result<(), String> {
    with_params_file(bytes, |file| {
        let config = irl_costmap::params::load_layers::<irl_costmap::learn::train::TrainConfig>(&[file], "costmap_train")
            .map_err(|e| e.to_string())?;
        config.validate().map_err(|e| e.to_string())
    })
}
