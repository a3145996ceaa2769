//! The cost-map node's adapters around [`crate::pipeline::CostMapper`]: its parameters and
//! ROS command line, the DDS node ([`dds`]) and offline bag replay ([`replay`]).
//!
//! Both adapters are configured the same way ([`configure`]) and run the same pipeline, so a
//! replayed bag shows exactly what the node would have published.

pub mod dds;
mod endpoint;
mod latest;
mod lifecycle;
mod log;
mod parameter_services;
pub mod parameters;
pub mod replay;
pub mod ros_args;
mod stats;

pub use endpoint::NodeError;
pub use latest::LatestSlot;
pub use stats::{FrameTimes, PipelineStats};

use crate::grid::{AccumulationConfig, GridSpec};
use crate::model::ModelError;
use crate::params::ParamsError;
use crate::pipeline::{CostFunction, CostMapper, FeatureSource, NonFiniteCost, OutputConfig, OutputFrame};
use crate::prior::PriorConfig;
use crate::tf::FramesConfig;
use crate::topics;
use parameters::{ParameterTable, PARAMETERS};
use ros_args::{NodeNames, RosArgs, RosArgsError};
use serde::{Deserialize, Serialize};

/// The node's name unless `-r __node:=` says otherwise.
pub const NODE_NAME: &str = "irl_costmap";
/// Input topics per `input.kind`, relative as rclcpp nodes name them, so that `__ns:=` and
/// `-r` move them (in the root namespace they are the recorded [`topics::GRID`] and
/// [`topics::POINTS`]).
pub const GRID_TOPIC: &str = "lidar/grid";
pub const POINTS_TOPIC: &str = "lidar/points";
/// Output topics, under the node's name.
pub const COSTMAP_TOPIC: &str = "~/costmap";
pub const COSTMAP_RAW_TOPIC: &str = "~/costmap_raw";
pub const DIAGNOSTICS_TOPIC: &str = topics::DIAGNOSTICS;
pub const CLOCK_TOPIC: &str = topics::CLOCK;
/// Odometry that places point clouds (`input.kind: point_cloud`), relative ([`topics::ODOM`]
/// in the root namespace).
pub const ODOM_TOPIC: &str = "odom";
/// Where the lidar sits on the vehicle (`input.kind: point_cloud`): absolute, as tf2's
/// listeners read them (a namespaced bring-up remaps `/tf:=tf`, as Nav2's launch files do);
/// so are `/clock` and `/diagnostics`, as rclcpp's time source and diagnostic_updater use them.
pub const TF_STATIC_TOPIC: &str = topics::TF_STATIC;
pub const TF_TOPIC: &str = topics::TF;
/// A managed node's (`lifecycle: true`) transitions, under its name, and the bond with its
/// lifecycle manager, relative as nav2_util's managed nodes name it.
pub const TRANSITION_EVENT_TOPIC: &str = "~/transition_event";
pub const BOND_TOPIC: &str = "bond";

/// Which message the node reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputKind {
    /// `grid_map_msgs/GridMap` on `/lidar/grid`, layers named as the feature channels.
    GridMap,
    /// `sensor_msgs/PointCloud2` on `/lidar/points`, gridded in the node.
    PointCloud,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InputParams {
    pub kind: InputKind,
    /// The vehicle frame: point clouds are gridded and their maps published in it.
    pub base_frame: String,
    /// Where the clouds' frame sits in the vehicle frame (x y z m, roll pitch yaw rad),
    /// standing in for `/tf_static`; absent: TF.
    pub sensor_pose: Option<[f64; 6]>,
    /// Height of the ground plane in the vehicle frame (m).
    pub ground_z: f32,
    /// The past revolutions a grid holds: point clouds are accumulated so (with `/odom`); a
    /// GridMap is declared to hold so. Absent: the model file's; another window than the
    /// model's is refused at start.
    pub accumulation: Option<AccumulationConfig>,
    /// A point cloud without odometry within this many seconds of its stamp is dropped.
    pub odom_tolerance: f32,
    /// A message stamped more than this many seconds ahead of the node's clock is dropped.
    pub max_stamp_ahead: f32,
    /// The GridMap layer each feature channel is read from.
    pub layers: LayerNames,
}

/// The GridMap layer of each feature channel (`input.layers.<channel>`): the channel's own name
/// by default, as costmap_sim records them; a mapper's names otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LayerNames {
    pub max_z: String,
    pub min_z: String,
    pub mean_z: String,
    pub range_z: String,
    pub count: String,
    pub intensity: String,
    pub observed: String,
    pub recency: String,
    pub surface_z: String,
    pub thickness: String,
    pub headroom: String,
    pub gap_below: String,
}

impl Default for LayerNames {
    fn default() -> Self {
        let [max_z, min_z, mean_z, range_z, count, intensity, observed, recency, surface_z, thickness, headroom, gap_below] =
            crate::grid::CHANNELS.map(String::from);
        LayerNames { max_z, min_z, mean_z, range_z, count, intensity, observed, recency, surface_z, thickness, headroom, gap_below }
    }
}

impl LayerNames {
    /// The layer names in the order of [`crate::grid::CHANNELS`].
    pub fn in_channel_order(&self) -> [&str; crate::grid::CHANNELS.len()] {
        [
            &self.max_z,
            &self.min_z,
            &self.mean_z,
            &self.range_z,
            &self.count,
            &self.intensity,
            &self.observed,
            &self.recency,
            &self.surface_z,
            &self.thickness,
            &self.headroom,
            &self.gap_below,
        ]
    }
}

impl Default for InputParams {
    fn default() -> Self {
        let frames = FramesConfig::default();
        InputParams {
            kind: InputKind::GridMap,
            base_frame: frames.base_frame,
            sensor_pose: frames.sensor_pose,
            ground_z: 0.0,
            accumulation: None,
            odom_tolerance: 0.1,
            max_stamp_ahead: crate::grid::DEFAULT_MAX_AHEAD,
            layers: LayerNames::default(),
        }
    }
}

impl InputParams {
    pub fn frames(&self) -> FramesConfig {
        FramesConfig { base_frame: self.base_frame.clone(), sensor_pose: self.sensor_pose }
    }
}

/// Where the maps are published.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputParams {
    pub frame: OutputFrame,
}

/// Every parameter of the node; [`parameters::PARAMETERS`] describes each, and this struct's
/// [`Default`] is each one's default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeParams {
    /// A model file, or `manual` for the prior alone.
    pub model: String,
    pub input: InputParams,
    pub output: OutputParams,
    /// The grid every frame must have; absent: the model file's (200 x 200 at 0.25 m for the
    /// prior).
    pub grid: Option<GridSpec>,
    /// Lethal at and above this cost; absent: the model file's (1 for the prior: its obstacles).
    pub threshold: Option<f32>,
    /// Free (0) at and below this cost; absent: the model file's (0 for the prior).
    pub free_level: Option<f32>,
    pub trinary: bool,
    pub trust_radius: f32,
    pub footprint_radius: f32,
    /// What a cell whose cost is not finite is published as: lethal or unknown, never free.
    pub non_finite_cost: NonFiniteCost,
    /// Also publish `nav2_msgs/Costmap` on `~/costmap_raw`.
    pub publish_raw: bool,
    /// Stamp logs and diagnostics with `/clock` (rosgraph_msgs/Clock) instead of the wall clock.
    pub use_sim_time: bool,
    /// Seconds between two `/diagnostics` messages.
    pub diagnostics_period: f64,
    /// A managed node: unconfigured at start, driven by a lifecycle manager.
    pub lifecycle: bool,
    /// The manual prior's parameters (for `model: manual`).
    pub prior: PriorConfig,
}

impl Default for NodeParams {
    fn default() -> Self {
        let output = OutputConfig::default();
        NodeParams {
            model: "manual".into(),
            input: InputParams::default(),
            output: OutputParams::default(),
            grid: None,
            threshold: None,
            free_level: None,
            trinary: output.trinary,
            trust_radius: output.trust_radius,
            footprint_radius: output.footprint_radius,
            non_finite_cost: output.non_finite,
            publish_raw: false,
            use_sim_time: false,
            diagnostics_period: 1.0,
            lifecycle: false,
            prior: PriorConfig::default(),
        }
    }
}

impl NodeParams {
    /// The output settings these parameters give over `model`'s (the cost function's): its
    /// threshold and free level where `threshold` and `free_level` are unset, and its range
    /// offsets.
    pub fn output(&self, model: OutputConfig) -> OutputConfig {
        OutputConfig {
            threshold: self.threshold.unwrap_or(model.threshold),
            free_level: self.free_level.unwrap_or(model.free_level),
            trinary: self.trinary,
            trust_radius: self.trust_radius,
            footprint_radius: self.footprint_radius,
            non_finite: self.non_finite_cost,
            range_offsets: model.range_offsets,
        }
    }
}

/// Why the node cannot start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error(transparent)]
    RosArgs(#[from] RosArgsError),
    #[error(transparent)]
    ParamsFile(#[from] ParamsError),
    #[error("parameters of {node}: {source}")]
    Params { node: String, source: serde_yaml_ng::Error },
    #[error("parameter `model`: {0}")]
    Model(#[from] ModelError),
    #[error("parameter `{name}`: {why}")]
    Invalid { name: &'static str, why: String },
}

/// A configured node: its names, parameters and pipeline, before any DDS or bag is touched.
#[derive(Debug)]
pub struct Configured {
    pub names: NodeNames,
    /// Every parameter as the node runs with it (the model file's threshold, free level, grid
    /// and window filled in), each checked against its rule.
    pub parameters: ParameterTable,
    /// Input messages -> features (stateful: point clouds accumulate).
    pub source: FeatureSource,
    pub mapper: CostMapper,
    /// Params files that have no section for this node (ROS ignores them; we say so).
    /// What the start should warn about: params files without a section for the node,
    /// parameters it has not and ROS arguments it ignores (rcl accepts both).
    pub warnings: Vec<String>,
}

impl Configured {
    pub fn params(&self) -> &NodeParams {
        self.parameters.params()
    }

    /// The input topic for the configured `input.kind`, resolved and remapped.
    pub fn input_topic(&self) -> Result<String, RosArgsError> {
        self.names.resolve(match self.params().input.kind {
            InputKind::GridMap => GRID_TOPIC,
            InputKind::PointCloud => POINTS_TOPIC,
        })
    }
}

/// A node's names and parameters as its ROS arguments give them, before a model is read.
#[derive(Debug)]
pub struct Named {
    pub names: NodeNames,
    pub params: NodeParams,
    /// What the start should warn about: params files without a section for the node,
    /// parameters it has not and ROS arguments it ignores (rcl accepts both).
    pub warnings: Vec<String>,
}

/// Reads the ROS arguments into the node's names and parameters (params files, then `-p`).
pub fn read_params(ros: &RosArgs) -> Result<Named, StartError> {
    let names = ros.node_name(NODE_NAME)?;
    let fq_name = names.fully_qualified();
    let (mut layers, files_without_section) = ros.params(&fq_name)?;
    let mut warnings: Vec<String> =
        files_without_section.iter().map(|f| format!("params file {} has no section for {fq_name} or /**", f.display())).collect();
    let known = PARAMETERS.map(|p| p.name);
    warnings.extend(layers.remove_unknown(&known).iter().map(|name| format!("parameter `{name}` is not one of this node's: ignored")));
    warnings.extend(ros.ignored.iter().map(|arg| format!("ROS argument `{arg}` has no use in this node: ignored")));
    let params: NodeParams = layers.parse().map_err(|source| StartError::Params { node: fq_name, source })?;
    Ok(Named { names, params, warnings })
}

/// Reads the ROS arguments into a node: names, parameters (params files, then `-p`), and the
/// pipeline with its model loaded and checked. Every problem is an error here, at start.
pub fn configure(ros: &RosArgs, device: &burn::tensor::Device) -> Result<Configured, StartError> {
    let Named { names, params, warnings } = read_params(ros)?;
    let invalid = |name, why: String| Err(StartError::Invalid { name, why });
    let cost = CostFunction::load(&params.model, params.prior, device)?;
    let output = params.output(cost.output());
    let accumulation = params.input.accumulation.unwrap_or(cost.accumulation(AccumulationConfig::default()));
    let grid = params.grid.unwrap_or(cost.grid());
    // What the node runs with, the model file's values filled in: what its parameter services
    // show, and what every parameter's rule is checked on.
    let params = NodeParams {
        threshold: Some(output.threshold),
        free_level: Some(output.free_level),
        grid: Some(grid),
        input: InputParams { accumulation: Some(accumulation), ..params.input.clone() },
        ..params
    };
    let parameters =
        ParameterTable::new(params).map_err(|(name, why)| StartError::Invalid { name, why })?.with_model_info(cost.provenance());
    let trained = cost.accumulation(accumulation);
    if let Err(why) = accumulation.accepts(&trained, cost.model_channels()) {
        return invalid("input.accumulation.window", why);
    }
    if grid.cells() > crate::grid::MAX_GRID_CELLS {
        return invalid("grid", format!("{grid}: more than {} cells", crate::grid::MAX_GRID_CELLS));
    }
    if (grid.resolution - cost.grid().resolution).abs() > 1e-6 && matches!(cost, CostFunction::Model(_)) {
        return invalid(
            "grid.resolution",
            format!("{} m, but the model was trained at {} m per cell", grid.resolution, cost.grid().resolution),
        );
    }
    let input = &parameters.params().input;
    if let Err(why) = input.frames().validate() {
        return invalid("input.base_frame", why);
    }
    let source = FeatureSource::new(grid, accumulation, input.frames(), input.ground_z, input.odom_tolerance, cost.input_channels())
        .with_layers(input.layers.in_channel_order());
    // A GridMap's pose in the odometry frame is not known here.
    if parameters.params().output.frame == OutputFrame::Odom && input.kind != InputKind::PointCloud {
        return invalid(
            "output.frame",
            "odom: maps are placed in the odometry frame by the odometry that places point clouds (input.kind: point_cloud); a GridMap is published in its own frame".into(),
        );
    }
    let mapper = CostMapper { cost, output, publish_raw: parameters.params().publish_raw, frame: parameters.params().output.frame };
    Ok(Configured { names, parameters, source, mapper, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configure_line(line: &str) -> Result<Configured, StartError> {
        let (_, ros) = ros_args::split(line.split_whitespace().map(Into::into)).unwrap();
        configure(&ros, &crate::device())
    }

    #[test]
    fn the_shipped_params_file_is_complete_and_valid() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/params/costmap_node.yaml");
        let node =
            configure_line(&format!("n --ros-args --params-file {file} -p model:=manual -p input.kind:=point_cloud -p grid.rows:=100"))
                .unwrap();
        assert!(node.warnings.is_empty(), "{:?}", node.warnings);
        assert_eq!(node.params().input.kind, InputKind::PointCloud);
        assert_eq!((node.source.grid.rows, node.source.grid.cols), (100, 200));
        assert_eq!(node.input_topic().unwrap(), "/lidar/points");
        // The file's values, every one spelled out, are the defaults.
        let text = std::fs::read_to_string(file).unwrap();
        let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
        let mut from_file: NodeParams = serde_yaml_ng::from_value(doc["irl_costmap"]["ros__parameters"].clone()).unwrap();
        from_file.model = "manual".into();
        from_file.grid = None;
        from_file.threshold = None;
        assert_eq!(from_file, NodeParams::default());
    }

    /// The inputs and outputs follow the namespace, as an rclcpp node's relative names do;
    /// TF, the clock and diagnostics stay absolute; in the root namespace the inputs are the
    /// topics a drive records.
    #[test]
    fn a_namespace_moves_the_inputs_and_outputs_but_not_tf_or_the_clock() {
        let node = configure_line("n --ros-args -p model:=manual -r __ns:=/robot1").unwrap();
        let resolve = |name| node.names.resolve(name).unwrap();
        assert_eq!(node.input_topic().unwrap(), "/robot1/lidar/grid");
        assert_eq!(
            [POINTS_TOPIC, ODOM_TOPIC, COSTMAP_TOPIC, COSTMAP_RAW_TOPIC].map(resolve),
            ["/robot1/lidar/points", "/robot1/odom", "/robot1/irl_costmap/costmap", "/robot1/irl_costmap/costmap_raw"]
        );
        assert_eq!(
            [TF_TOPIC, TF_STATIC_TOPIC, CLOCK_TOPIC, DIAGNOSTICS_TOPIC].map(resolve),
            ["/tf", "/tf_static", "/clock", "/diagnostics"]
        );
        let root = configure_line("n --ros-args -p model:=manual -r odom:=/robot1/odometry/filtered").unwrap();
        let resolve = |name| root.names.resolve(name).unwrap();
        assert_eq!([GRID_TOPIC, POINTS_TOPIC, ODOM_TOPIC].map(resolve), [topics::GRID, topics::POINTS, "/robot1/odometry/filtered"]);
    }

    #[test]
    fn the_prior_marks_its_obstacles_lethal_and_grades_the_unknown() {
        use crate::grid::{channel, FeatureGrid};
        let node = configure_line("n --ros-args -p model:=manual").unwrap();
        assert_eq!(node.mapper.output.threshold, 1.0);
        let mut g = FeatureGrid::empty(Default::default(), node.source.grid);
        let wall = 100 * 200 + 120; // 5 m ahead
        g.channel_mut(channel::OBSERVED)[wall] = 1.0;
        g.channel_mut(channel::RANGE_Z)[wall] = 1.0;
        let map = node.mapper.process(&g).unwrap().costmap;
        assert_eq!(
            (map.data[wall], map.data[wall - 4], map.data[0]),
            (100, 49, -1),
            "obstacle, unobserved within the trust radius, far corner"
        );
    }

    /// As rcl: another node's keys (a shared `/**` section), a typo and rcl's arguments the
    /// node has no use for are warned about by name and ignored; the known ones still apply.
    #[test]
    fn unknown_parameters_and_unused_ros_arguments_are_warned_about_and_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("nav2_params.yaml");
        let shared = "/**:\n  ros__parameters:\n    use_sim_time: true\n    controller_frequency: 20.0\n";
        std::fs::write(
            &file,
            format!("{shared}irl_costmap:\n  ros__parameters:\n    trinary: true\n    prior:\n      inflation_radus: 0.5\n"),
        )
        .unwrap();
        let line = format!("n --ros-args --params-file {} -p model:=manual -p modle:=x --enclave /secure", file.display());
        let node = configure_line(&line).unwrap();
        assert!(node.params().use_sim_time && node.params().trinary && node.params().model == "manual");
        assert_eq!(
            node.warnings,
            [
                "parameter `controller_frequency` is not one of this node's: ignored",
                "parameter `prior.inflation_radus` is not one of this node's: ignored",
                "parameter `modle` is not one of this node's: ignored",
                "ROS argument `--enclave /secure` has no use in this node: ignored",
            ]
        );
    }

    #[test]
    fn bad_parameters_stop_the_start() {
        let err = |line: &str| configure_line(line).unwrap_err().to_string();
        assert!(err("n --ros-args -p model:=/nonexistent.safetensors").contains("/nonexistent.safetensors"));
        assert!(err("n --ros-args -p threshold:=0").contains("threshold"));
        assert!(err("n --ros-args -p input.kind:=laser").contains("unknown variant `laser`"));
        assert!(err("n --ros-args -p diagnostics_period:=0").contains("diagnostics_period"));
        assert!(err("n --ros-args -p grid.rows:=0").contains("grid"));
        assert!(err("n --ros-args -p free_level:=1.5").contains("free_level"));
        let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/shipped.safetensors");
        assert!(err(&format!("n --ros-args -p model:={model} -p grid.resolution:=0.5")).contains("trained at 0.25 m"));
        let window = err(&format!("n --ros-args -p model:={model} -p input.accumulation.window:=0.5"));
        assert!(window.contains("a window of 0.5 s, but the model was trained on grids of 2 s"), "{window}");
        let frame = err("n --ros-args -p output.frame:=odom");
        assert!(frame.contains("output.frame") && frame.contains("input.kind: point_cloud"), "{frame}");
        assert!(configure_line("n --ros-args -p output.frame:=odom -p input.kind:=point_cloud").is_ok());
    }

    /// An untrained model of `channels`, with a neutral normalisation, written to `dir`.
    fn untrained_model(dir: &std::path::Path, channels: &[&str]) -> String {
        use crate::model::{CostModel, ModelHeader};
        let channels: Vec<String> = channels.iter().map(|c| c.to_string()).collect();
        let header =
            ModelHeader { free_level: 0.1, ..ModelHeader::untrained(channels, GridSpec::default(), AccumulationConfig::default()) };
        let path = dir.join("untrained.safetensors");
        CostModel::new(header, &crate::device()).save(&path).unwrap();
        path.display().to_string()
    }

    /// A GridMap of a simulated-like grid without the surface layers, as an elevation-mapping
    /// node or a bag of the version before them sends it.
    fn height_layers_only() -> crate::pipeline::Input {
        use crate::grid::{FeatureGrid, HEIGHT_CHANNELS};
        let mut grid = FeatureGrid::empty(Default::default(), GridSpec::default());
        let wall = 100 * 200 + 120;
        grid.channel_mut(crate::grid::channel::OBSERVED)[wall] = 1.0;
        grid.channel_mut(crate::grid::channel::RANGE_Z)[wall] = 1.0;
        let mut msg = grid.to_grid_map();
        let keep: Vec<bool> = msg.layers.iter().map(|l| HEIGHT_CHANNELS.contains(&l.as_str())).collect();
        msg.data = msg.data.into_iter().zip(&keep).filter(|(_, k)| **k).map(|(d, _)| d).collect();
        msg.layers.retain(|l| HEIGHT_CHANNELS.contains(&l.as_str()));
        crate::pipeline::Input::GridMap(msg)
    }

    #[test]
    fn a_model_of_the_height_channels_maps_grid_maps_without_the_surface_layers() {
        let dir = tempfile::tempdir().unwrap();
        let model = untrained_model(dir.path(), &crate::grid::HEIGHT_CHANNELS);
        let mut node = configure_line(&format!("n --ros-args -p model:={model}")).unwrap();
        assert_eq!(node.mapper.cost.model_channels(), crate::grid::HEIGHT_CHANNELS);
        let grid = node.source.features(&height_layers_only()).unwrap();
        assert!(grid.channel(crate::grid::channel::SURFACE_Z).iter().all(|v| v.is_nan()), "absent, and never read as a value");
        let map = node.mapper.process(&grid).unwrap().costmap;
        assert!(map.data.iter().all(|v| (-1..=100).contains(v)));
        // Its grids need no vehicle height: another one is accepted.
        assert!(configure_line(&format!("n --ros-args -p model:={model} -p input.accumulation.vehicle_height:=3.0")).is_ok());
    }

    /// A mapper's own layer names, as `input.layers` maps them to the channels: the same
    /// features as the channels' names give; without the map the layers are missing, by name.
    #[test]
    fn input_layers_read_a_mappers_own_layer_names() {
        use crate::pipeline::Input;
        let dir = tempfile::tempdir().unwrap();
        let model = untrained_model(dir.path(), &crate::grid::HEIGHT_CHANNELS);
        let Input::GridMap(mut msg) = height_layers_only() else { unreachable!() };
        let expected = configure_line(&format!("n --ros-args -p model:={model}")).unwrap().source.features(&Input::GridMap(msg.clone()));
        for layer in msg.layers.iter_mut() {
            *layer = match layer.as_str() {
                "range_z" => "elevation_range".into(),
                "observed" => "is_valid".into(),
                other => other.into(),
            };
        }
        let renamed = Input::GridMap(msg);
        let mapped = format!("n --ros-args -p model:={model} -p input.layers.range_z:=elevation_range -p input.layers.observed:=is_valid");
        // Bit for bit: the absent surface channels are NaN in both.
        let bits = |g: crate::grid::FeatureGrid| g.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert!(bits(configure_line(&mapped).unwrap().source.features(&renamed).unwrap()) == bits(expected.unwrap()));
        let err = configure_line(&format!("n --ros-args -p model:={model}")).unwrap().source.features(&renamed).unwrap_err().to_string();
        assert!(err.contains(r#"lacks layer(s) ["range_z", "observed"]"#) && err.contains("elevation_range"), "{err}");
    }

    #[test]
    fn a_model_of_the_surface_channels_refuses_what_lacks_them_or_another_vehicle_height() {
        let dir = tempfile::tempdir().unwrap();
        let model = untrained_model(dir.path(), &crate::grid::CHANNELS);
        let mut node = configure_line(&format!("n --ros-args -p model:={model}")).unwrap();
        let err = node.source.features(&height_layers_only()).unwrap_err().to_string();
        assert!(err.contains("surface_z") && err.contains("gap_below"), "names the missing layers: {err}");
        let err =
            configure_line(&format!("n --ros-args -p model:={model} -p input.accumulation.vehicle_height:=3.0")).unwrap_err().to_string();
        assert!(err.contains("a vehicle height of 3 m, but the model was trained on surfaces for 2 m"), "{err}");
    }
}
