//! The node's parameters, each defined once: [`PARAMETERS`] gives every leaf of
//! [`NodeParams`] by its dotted name (`input.kind`) with its description, its range and
//! whether it may change while the node runs; its default is [`NodeParams::default`]'s. From
//! them come the ROS 2 parameter services' answers (`ros2 param list`, `get`, `describe`,
//! `set`), the checks at start and on every change, `params/costmap_node.yaml`
//! ([`params_file`]) and the table of docs/node.md ([`markdown_table`]); tests hold the two
//! files to what these functions write.
//!
//! The output parameters ([`Tunables`]) take effect on the next map; the others shape the model,
//! the input and the grid the node was built with, and are read only. Plain code: the DDS
//! services in [`super::parameter_services`] only carry requests here and the answers back.

use super::NodeParams;
use crate::params::Range;
use crate::pipeline::{CostMapper, NonFiniteCost, OutputConfig};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::ListParametersResult;
use ros2_client::{Parameter, ParameterValue};
use serde_yaml_ng::Value;
use std::collections::BTreeMap;

/// One parameter of the node.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// The dotted name, as `-p`, params files and the services spell it.
    pub name: &'static str,
    /// What it does, in a sentence or two: the services' description and the files' comment.
    pub description: &'static str,
    /// The values it takes.
    pub rule: Rule,
    /// For a parameter that may change while the node runs (on the next map): how a value
    /// is set, false if it is not of the parameter's type.
    pub setter: Option<Setter>,
    /// For a parameter that is unset by default (the model file's value then): the value the
    /// params file shows, commented out.
    pub example: Option<&'static str>,
    /// What an unset parameter means, for the docs' table.
    pub absent: &'static str,
}

/// Sets a parameter of [`NodeParams`] to a value; false if the value is not of its type.
pub type Setter = fn(&mut NodeParams, &ParameterValue) -> bool;

impl ParamSpec {
    /// Whether it may change while the node runs.
    pub fn tunable(&self) -> bool {
        self.setter.is_some()
    }
}

/// The values a parameter takes beyond its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Any value of its type.
    Any,
    /// A number in a range.
    Range(Range),
    /// A number from 0 up to, not including, the named parameter's value.
    Below(&'static str),
}

impl Rule {
    fn describe(self) -> String {
        match self {
            Rule::Any => String::new(),
            Rule::Range(range) => range.describe().into(),
            Rule::Below(other) => format!("in [0, {other})"),
        }
    }
}

const fn param(name: &'static str, rule: Rule, description: &'static str) -> ParamSpec {
    ParamSpec { name, description, rule, setter: None, example: None, absent: "the model file's" }
}

const fn tunable(name: &'static str, rule: Rule, setter: Setter, description: &'static str) -> ParamSpec {
    ParamSpec { name, description, rule, setter: Some(setter), example: None, absent: "the model file's" }
}

/// The setters of the tunable parameters: a number into an `f32` field, a bool into a bool.
fn set_f32(field: &mut f32, value: &ParameterValue) -> bool {
    match value {
        ParameterValue::Double(d) => *field = *d as f32,
        _ => return false,
    }
    true
}

fn set_bool(field: &mut bool, value: &ParameterValue) -> bool {
    match value {
        ParameterValue::Boolean(b) => *field = *b,
        _ => return false,
    }
    true
}

fn set_non_finite(field: &mut NonFiniteCost, value: &ParameterValue) -> bool {
    match value {
        ParameterValue::String(s) if s == "lethal" => *field = NonFiniteCost::Lethal,
        ParameterValue::String(s) if s == "unknown" => *field = NonFiniteCost::Unknown,
        _ => return false,
    }
    true
}

const fn unset(spec: ParamSpec, example: &'static str) -> ParamSpec {
    ParamSpec { example: Some(example), ..spec }
}

/// An unset parameter whose absence means something other than the model file's value.
const fn unset_meaning(spec: ParamSpec, example: &'static str, absent: &'static str) -> ParamSpec {
    ParamSpec { absent, ..unset(spec, example) }
}

const NON_NEGATIVE: Rule = Rule::Range(Range::NonNegative);
const POSITIVE: Rule = Rule::Range(Range::Positive);

/// Every parameter of the node, in the order of its params file.
pub const PARAMETERS: [ParamSpec; 45] = [
    param("model", Rule::Any, "A model file trained by costmap_train, `manual` for the hand-made prior alone, or `expert` for it with the expert rules. Relative paths are relative to the working directory; launch files pass absolute ones."),
    param("input.kind", Rule::Any, "grid_map: grid_map_msgs/GridMap on /lidar/grid with a layer per feature channel (an accumulated grid, as costmap_sim records it); point_cloud: sensor_msgs/PointCloud2 on /lidar/points (x, y, z, intensity), accumulated with nav_msgs/Odometry on /odom and gridded in the node. Remap the topics with -r."),
    param("input.base_frame", Rule::Any, "The vehicle frame (point_cloud input): each cloud is moved from its own frame into it (by input.sensor_pose, or /tf_static and /tf) before gridding, and the maps are published in it. Its z = 0 plane is the ground (a base_footprint-style frame), unless input.ground_z says otherwise."),
    unset_meaning(param("input.sensor_pose", Rule::Any, "Where the point clouds' frame sits in input.base_frame, whatever their frame id: x y z (m), roll pitch yaw (rad), as static_transform_publisher takes it. Absent: each cloud's frame is looked up on /tf_static and /tf; a cloud without a transform is dropped with a warning."), "[0.4, 0.0, 1.9, 0.0, 0.0524, 3.1416]", "TF"),
    param("input.ground_z", Rule::Any, "Height of the ground plane in input.base_frame (m), for point_cloud input."),
    unset(param("input.accumulation.window", NON_NEGATIVE, "Seconds of past lidar revolutions fused into each grid: point clouds are accumulated over it, a GridMap is declared to hold it. Absent: the model file's; a window other than the model's is refused at start."), "2.0"),
    unset(param("input.accumulation.max_scans", POSITIVE, "At most this many revolutions are kept, whatever the lidar's rate."), "32"),
    unset(param("input.accumulation.vehicle_height", POSITIVE, "A cell's surface is the lowest interval of its returns with this much free height above it (m): the surface_z, thickness, headroom and gap_below channels. Absent: the model file's; another than the model's is refused at start if the model reads those channels."), "2.0"),
    param("input.odom_tolerance", NON_NEGATIVE, "A point cloud without odometry within this many seconds of its stamp is dropped (s)."),
    param("input.max_stamp_ahead", NON_NEGATIVE, "A cloud, odometry or /tf message stamped more than this many seconds ahead of the node's clock (/clock with use_sim_time) is dropped, so that one stamp from the future cannot hold the input back. The clock going back by more than 1 s (a bag played again with --clock) clears the odometry, /tf and revolutions held, as tf2_ros does."),
    param("input.layers.max_z", Rule::Any, "The GridMap layer the max_z channel is read from (grid_map input): its own name by default, as costmap_sim records it; a mapper's layer of the same meaning otherwise (elevation_mapping: see docs/node.md). Each input.layers.<channel> likewise; the model's channels must be there, the others are ignored."),
    param("input.layers.min_z", Rule::Any, "The GridMap layer of the min_z channel."),
    param("input.layers.mean_z", Rule::Any, "The GridMap layer of the mean_z channel."),
    param("input.layers.range_z", Rule::Any, "The GridMap layer of the range_z channel."),
    param("input.layers.count", Rule::Any, "The GridMap layer of the count channel."),
    param("input.layers.intensity", Rule::Any, "The GridMap layer of the intensity channel."),
    param("input.layers.observed", Rule::Any, "The GridMap layer of the observed channel."),
    param("input.layers.recency", Rule::Any, "The GridMap layer of the recency channel."),
    param("input.layers.surface_z", Rule::Any, "The GridMap layer of the surface_z channel."),
    param("input.layers.thickness", Rule::Any, "The GridMap layer of the thickness channel."),
    param("input.layers.headroom", Rule::Any, "The GridMap layer of the headroom channel."),
    param("input.layers.gap_below", Rule::Any, "The GridMap layer of the gap_below channel."),
    unset(param("grid.rows", POSITIVE, "Cells along y of every frame (frames of another size are dropped; point clouds are gridded so). Absent: the model file's grid (200 x 200 at 0.25 m for `manual`)."), "200"),
    unset(param("grid.cols", POSITIVE, "Cells along x of every frame."), "200"),
    unset(param("grid.resolution", POSITIVE, "Metres per cell: the model's."), "0.25"),
    unset(tunable("threshold", Rule::Range(Range::UnitInterval), |p, v| set_f32(p.threshold.get_or_insert(0.0), v), "Cost at and above which a cell is lethal (100). Absent: the model file's (costmap_train calibrates it on the training demonstrations), or 1 for `manual` (its obstacles; its unobserved cells, 0.5, are then graded 49)."), "0.5"),
    unset(tunable("free_level", Rule::Below("threshold"), |p, v| set_f32(p.free_level.get_or_insert(0.0), v), "Cost at and below which a cell is free (0); graded values 0..98 spread from here to the threshold. Absent: the model file's (the median cost of the training demonstrations' cells), or 0 for `manual`."), "0.1"),
    tunable("trinary", Rule::Any, |p, v| set_bool(&mut p.trinary, v), "Free cells as 0 instead of graded 0..98 (Nav2 with trinary_costmap: true)."),
    tunable("trust_radius", NON_NEGATIVE, |p, v| set_f32(&mut p.trust_radius, v), "Unobserved cells farther than this from the vehicle (m) are unknown (-1)."),
    tunable("footprint_radius", NON_NEGATIVE, |p, v| set_f32(&mut p.footprint_radius, v), "Cells within this of the vehicle (m) are never lethal (at most 98): the vehicle stands there (Nav2 clears a robot's footprint the same way), the lidar's blind ring is there, and every demonstration starts there, so a model's threshold is calibrated beyond it."),
    tunable("non_finite_cost", Rule::Any, |p, v| set_non_finite(&mut p.non_finite_cost, v), "What a cell whose cost is not a finite number (a poisoned model, an overflow) is published as: lethal or unknown, never free."),
    tunable("publish_raw", Rule::Any, |p, v| set_bool(&mut p.publish_raw, v), "Also publish nav2_msgs/Costmap (0..252 graded, 254 lethal, 255 unknown) on ~/costmap_raw."),
    param("use_sim_time", Rule::Any, "Stamp logs and diagnostics with /clock (rosgraph_msgs/Clock) instead of the wall clock. Cost maps always carry their input's stamp."),
    param("output.frame", Rule::Any, "The frame the maps are published in: base_link, the vehicle frame (x ahead, centred on the vehicle; input.base_frame, or the GridMap's frame), or odom, the odometry frame (the /odom messages' frame): axis-aligned, the origin on a multiple of the resolution, centred on the vehicle's cell, cells outside the vehicle's grid unknown, as a mapper publishes; for input.kind point_cloud. Nav2's StaticLayer in a rolling local costmap whose global_frame is odom then needs no transform at all (docs/node.md, Beside Nav2)."),
    param("lifecycle", Rule::Any, "A managed node, as Nav2's lifecycle manager drives them: unconfigured at start; configure loads the model and opens the topics, activate starts publishing, deactivate stops, cleanup and shutdown close them (lifecycle_msgs services under the node's name, ~/transition_event, and the bond heartbeat on `bond` while active). False: configured and publishing from the start."),
    param("diagnostics_period", POSITIVE, "Seconds between diagnostic_msgs/DiagnosticArray messages on /diagnostics."),
    param("prior.height_threshold", NON_NEGATIVE, "The hand-made prior (model: manual or expert): an obstacle is taller than this (m): range_z by the manual rule, the surface interval's thickness by the expert rules."),
    param("prior.inflation_radius", NON_NEGATIVE, "The hand-made prior: obstacles are inflated by this (m), the vehicle's half width."),
    param("prior.unknown_cost", Rule::Range(Range::Cost), "The hand-made prior: the cost of unobserved cells that no inflation reaches."),
    param("prior.rules", Rule::Any, "The rules of model: manual: manual (the paper's height range) or expert (the surface rules below; model: expert takes them whatever this says)."),
    param("prior.expert.step_min", NON_NEGATIVE, "The expert rules: the smallest step of the surface to a neighbour that is a riser (m)."),
    param("prior.expert.step_max", NON_NEGATIVE, "The expert rules: the tallest riser; a taller step is an obstacle itself (m)."),
    param("prior.expert.riser_cells", Rule::Any, "The expert rules: a cell with this many risers within riser_radius is on a flight of steps, an obstacle."),
    param("prior.expert.riser_radius", NON_NEGATIVE, "The expert rules: how far a flight's risers are looked for (m)."),
    param("prior.expert.vegetation_intensity", NON_NEGATIVE, "The expert rules: an observed cell of this mean intensity or more is vegetation, an obstacle (0: no such rule)."),
];

/// What the node serves of the model file it runs, read only: not settable, not in the params
/// file (their values are the file's, [`crate::pipeline::CostFunction::provenance`]).
pub const MODEL_INFO: [ParamSpec; 2] = [
    param(
        "model.trained_on",
        Rule::Any,
        "The drives the model file was trained on: how many, their samples and minutes, and their bags' names (for `manual`: nothing).",
    ),
    param(
        "model.built_by",
        Rule::Any,
        "The trainer that wrote the model file: its version and the project's commit, and its command line.",
    ),
];

/// The spec of `name`, if it is a parameter.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().chain(&MODEL_INFO).find(|p| p.name == name)
}

fn is_model_info(name: &str) -> bool {
    MODEL_INFO.iter().any(|p| p.name == name)
}

/// The parameters that may change while the node runs, and so what a change yields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tunables {
    pub output: OutputConfig,
    pub publish_raw: bool,
}

impl Tunables {
    /// The settings of `params`; an unset threshold or free level (never, once
    /// [`super::configure`] has filled them in) is [`OutputConfig`]'s default. No range
    /// offsets: they are the model's, not parameters (the node keeps its own).
    fn of(params: &NodeParams) -> Tunables {
        Tunables { output: params.output(OutputConfig::default()), publish_raw: params.publish_raw }
    }

    /// These settings on `mapper`, whose model's range offsets stay.
    pub fn apply(&self, mapper: &mut CostMapper) {
        mapper.output = OutputConfig { range_offsets: mapper.output.range_offsets, ..self.output };
        mapper.publish_raw = self.publish_raw;
    }
}

/// The node's parameters, flattened, and the output settings they give.
#[derive(Debug, Clone)]
pub struct ParameterTable {
    params: NodeParams,
    values: BTreeMap<String, ParameterValue>,
}

/// The values of [`MODEL_INFO`], in its order.
pub type ModelInfo = [String; MODEL_INFO.len()];

impl ParameterTable {
    /// The table of a node's parameters (see [`super::Configured::params`]), or the first
    /// one whose value breaks its rule, and why.
    pub fn new(params: NodeParams) -> Result<ParameterTable, (&'static str, String)> {
        let values = flattened(&params);
        for spec in &PARAMETERS {
            if let Some(value) = values.get(spec.name) {
                check(spec, value, &values).map_err(|why| (spec.name, why))?;
            }
        }
        Ok(ParameterTable { params, values })
    }

    /// This table with the model file's [`MODEL_INFO`] beside the parameters.
    pub fn with_model_info(mut self, info: ModelInfo) -> ParameterTable {
        for (spec, value) in MODEL_INFO.iter().zip(info) {
            self.values.insert(spec.name.into(), ParameterValue::String(value));
        }
        self
    }

    fn model_info(&self) -> ModelInfo {
        MODEL_INFO.map(|spec| match self.values.get(spec.name) {
            Some(ParameterValue::String(s)) => s.clone(),
            _ => String::new(),
        })
    }

    pub fn params(&self) -> &NodeParams {
        &self.params
    }

    pub fn tunables(&self) -> Tunables {
        Tunables::of(&self.params)
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.values.keys().map(String::as_str)
    }

    /// `rcl_interfaces/srv/ListParameters` as rclcpp answers it: the names under any of
    /// `prefixes` (all if none) at most `depth` levels down (0: any depth), and their prefixes.
    pub fn list(&self, prefixes: &[String], depth: u64) -> ListParametersResult {
        let shallow = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
        let mut result = ListParametersResult { names: Vec::new(), prefixes: Vec::new() };
        for name in self.values.keys() {
            let listed = match prefixes.is_empty() {
                true => shallow(name),
                false => prefixes
                    .iter()
                    .any(|p| name == p || name.strip_prefix(p.as_str()).and_then(|r| r.strip_prefix('.')).is_some_and(shallow)),
            };
            if listed {
                result.names.push(name.clone());
                if let Some((prefix, _)) = name.rsplit_once('.') {
                    if !result.prefixes.iter().any(|p| p == prefix) {
                        result.prefixes.push(prefix.into());
                    }
                }
            }
        }
        result
    }

    /// The values of `names`; none at all if one is not a parameter (as rclcpp answers).
    pub fn get(&self, names: &[String]) -> Vec<raw::ParameterValue> {
        self.each(names, |_, v| v.clone().into())
    }

    /// The `rcl_interfaces/ParameterType` of each of `names`; `NOT_SET` for one that is not a
    /// parameter.
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        names.iter().map(|n| self.values.get(n).map_or(raw::ParameterType::NOT_SET, ParameterValue::to_parameter_type_raw)).collect()
    }

    /// The descriptors of `names`; none at all if one is not a parameter (as rclcpp answers).
    pub fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        self.each(names, |name, value| {
            let spec = spec(name).expect("every leaf of NodeParams has its spec (a test checks)");
            raw::ParameterDescriptor {
                name: name.into(),
                r#type: ParameterValue::to_parameter_type_raw(value),
                description: spec.description.into(),
                additional_constraints: match (spec.tunable(), is_model_info(name)) {
                    (_, true) => "from the model file".into(),
                    (false, false) => "read at start: restart the node to change it".into(),
                    (true, false) => spec.rule.describe(),
                },
                read_only: !spec.tunable(),
                dynamic_typing: false,
                floating_point_range: match spec.rule {
                    Rule::Range(range) => range
                        .bounds()
                        .map(|(from_value, to_value)| raw::FloatingPointRange { from_value, to_value, step: 0.0 })
                        .into_iter()
                        .collect(),
                    _ => vec![],
                },
                integer_range: vec![],
            }
        })
    }

    fn each<T>(&self, names: &[String], f: impl Fn(&str, &ParameterValue) -> T) -> Vec<T> {
        names.iter().map(|n| self.values.get(n).map(|v| f(n, v))).collect::<Option<Vec<T>>>().unwrap_or_default()
    }

    /// Sets `changes` all together or not at all: each must name a parameter that may change
    /// while the node runs, with a value of its type, and every parameter must keep to its
    /// rule with them. Returns the settings they give, or why not.
    pub fn set(&mut self, changes: &[Parameter]) -> Result<Tunables, String> {
        let mut params = self.params.clone();
        for Parameter { name, value } in changes {
            let current = self.values.get(name).ok_or_else(|| format!("parameter `{name}` is not declared"))?;
            if is_model_info(name) {
                return Err(format!("parameter `{name}` is read only: it describes the model file"));
            }
            let setter = spec(name)
                .and_then(|s| s.setter)
                .ok_or_else(|| format!("parameter `{name}` is read only: it is read at start; restart the node to change it"))?;
            if !setter(&mut params, value) {
                return Err(format!(
                    "parameter `{name}` is of type {}, not {}",
                    type_name(ParameterValue::to_parameter_type_raw(current)),
                    type_name(ParameterValue::to_parameter_type_raw(value))
                ));
            }
        }
        *self = ParameterTable::new(params).map_err(|(name, why)| format!("parameter `{name}`: {why}"))?.with_model_info(self.model_info());
        Ok(self.tunables())
    }
}

/// Why `value` breaks `spec`'s rule, if it does; `values` holds the other parameters.
fn check(spec: &ParamSpec, value: &ParameterValue, values: &BTreeMap<String, ParameterValue>) -> Result<(), String> {
    let number = |v: &ParameterValue| match v {
        ParameterValue::Double(d) => Some(*d),
        ParameterValue::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match (spec.rule, number(value)) {
        (Rule::Any, _) | (_, None) => Ok(()),
        (Rule::Range(range), Some(v)) => range.check(v).map(drop),
        (Rule::Below(other), Some(v)) => match values.get(other).and_then(number) {
            Some(limit) if !(v >= 0.0 && v < limit) => Err(format!("{v}: must be in [0, {other} {limit})")),
            _ => Ok(()),
        },
    }
}

/// The leaves of `params` by dotted name; unset options are left out.
fn flattened(params: &NodeParams) -> BTreeMap<String, ParameterValue> {
    let mut values = BTreeMap::new();
    flatten("", &serde_yaml_ng::to_value(params).expect("NodeParams serialize"), &mut values);
    values
}

fn type_name(ptype: u8) -> &'static str {
    match ptype {
        raw::ParameterType::BOOL => "bool",
        raw::ParameterType::INTEGER => "integer",
        raw::ParameterType::DOUBLE => "double",
        raw::ParameterType::STRING => "string",
        raw::ParameterType::NOT_SET => "not set",
        _ => "array",
    }
}

/// A value as a params file and the docs write it: `0.1`, `10.0`, `200`, `true`, `grid_map`.
fn yaml_text(value: &ParameterValue) -> String {
    match value {
        ParameterValue::Double(d) if d.fract() == 0.0 => format!("{d:.1}"),
        ParameterValue::Double(d) => d.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::String(s) => s.clone(),
        ParameterValue::DoubleArray(values) => {
            format!("[{}]", values.iter().map(|&v| yaml_text(&ParameterValue::Double(v))).collect::<Vec<_>>().join(", "))
        }
        other => format!("{other:?}"),
    }
}

/// `params/costmap_node.yaml`: every parameter with its description as a comment and its
/// default (`model` set to `model`), the unset ones commented out with an example.
pub fn params_file(model: &str) -> String {
    let defaults = flattened(&NodeParams { model: model.into(), ..NodeParams::default() });
    let mut out = String::from(
        "# Parameters of costmap_node (node name irl_costmap), every one with its default; written by\n\
         # `costmap_node parameters --yaml` from the node's own table (docs/node.md has it too). Use with\n\
         #   costmap_node --ros-args --params-file params/costmap_node.yaml [-p name:=value ...]\n\
         # `-p` overrides win over this file; a `/**:` section applies to every node.\n\
         irl_costmap:\n  ros__parameters:\n",
    );
    let mut open: Vec<&str> = Vec::new();
    for spec in &PARAMETERS {
        let parts: Vec<&str> = spec.name.split('.').collect();
        let (groups, leaf) = parts.split_at(parts.len() - 1);
        let shared = open.iter().zip(groups).take_while(|(a, b)| a == b).count();
        open.truncate(shared);
        for group in &groups[shared..] {
            out += &format!("{}{group}:\n", "  ".repeat(2 + open.len()));
            open.push(group);
        }
        let indent = "  ".repeat(2 + open.len());
        for line in wrap(spec.description, 100 - indent.len() - 2) {
            out += &format!("{indent}# {line}\n");
        }
        out += &match (defaults.get(spec.name), spec.example) {
            (Some(value), _) => format!("{indent}{}: {}\n", leaf[0], yaml_text(value)),
            (None, Some(example)) => format!("{indent}# {}: {example}\n", leaf[0]),
            (None, None) => unreachable!("an unset parameter has an example (a test checks)"),
        };
    }
    out
}

/// The parameters as the Markdown table of docs/node.md.
pub fn markdown_table() -> String {
    let defaults = flattened(&NodeParams::default());
    let mut out = String::from("| parameter | default | values | changes | what it does |\n|---|---|---|---|---|\n");
    for spec in &PARAMETERS {
        let default = defaults.get(spec.name).map_or(spec.absent.into(), |v| format!("`{}`", yaml_text(v)));
        let changes = if spec.tunable() { "on the next map" } else { "read at start" };
        out +=
            &format!("| `{}` | {default} | {} | {changes} | {} |\n", spec.name, spec.rule.describe(), spec.description.replace('|', "\\|"));
    }
    out
}

/// `text` in lines of at most `width` characters, broken at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let line = lines.last_mut().expect("never empty");
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(word.into());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The leaves of `value` by dotted name; unset options are left out.
fn flatten(prefix: &str, value: &Value, out: &mut BTreeMap<String, ParameterValue>) {
    let leaf = match value {
        Value::Mapping(m) => {
            for (k, v) in m {
                let key = k.as_str().expect("NodeParams keys are field names");
                flatten(&if prefix.is_empty() { key.into() } else { format!("{prefix}.{key}") }, v, out);
            }
            return;
        }
        Value::Null => return,
        Value::Sequence(values) if values.iter().all(Value::is_number) => {
            ParameterValue::DoubleArray(values.iter().map(|v| shortest(v.as_f64().unwrap_or(f64::NAN))).collect())
        }
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::Number(n) => match n.as_i64() {
            Some(i) => ParameterValue::Integer(i),
            None => ParameterValue::Double(shortest(n.as_f64().unwrap_or(f64::NAN))),
        },
        other => ParameterValue::String(serde_yaml_ng::to_string(other).unwrap_or_default().trim().into()),
    };
    out.insert(prefix.into(), leaf);
}

/// A value that is exactly an `f32` (most of the node's are) as its shortest decimal, so that
/// `ros2 param get` shows 0.1, not 0.10000000149011612.
fn shortest(v: f64) -> f64 {
    let single = v as f32;
    match f64::from(single) == v {
        true => single.to_string().parse().unwrap_or(v),
        false => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> ParameterTable {
        let params = NodeParams { threshold: Some(0.4), free_level: Some(0.1), grid: Some(Default::default()), ..NodeParams::default() };
        ParameterTable::new(params).unwrap()
    }

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    fn param(name: &str, value: ParameterValue) -> Parameter {
        Parameter { name: name.into(), value }
    }

    #[test]
    fn the_model_files_record_is_served_read_only_and_kept_through_a_change() {
        let (trained_on, built_by) = ("2 drives, 40 samples, 1.0 min (a, b)", "costmap_train 0.1.0 (abc): train");
        let mut t = table().with_model_info([trained_on.into(), built_by.into()]);
        let info = names(&["model.trained_on", "model.built_by"]);
        let served = |t: &ParameterTable| t.get(&info).into_iter().map(ParameterValue::from).collect::<Vec<_>>();
        assert_eq!(served(&t), [ParameterValue::String(trained_on.into()), ParameterValue::String(built_by.into())]);
        let d = t.describe(&info);
        assert!(d.iter().all(|d| d.read_only && d.additional_constraints == "from the model file" && !d.description.is_empty()), "{d:?}");
        let refused = t.set(&[param("model.trained_on", ParameterValue::String("x".into()))]).unwrap_err();
        assert_eq!(refused, "parameter `model.trained_on` is read only: it describes the model file");
        t.set(&[param("trinary", ParameterValue::Boolean(true))]).unwrap();
        assert_eq!(served(&t)[0], ParameterValue::String(trained_on.into()), "kept through a change");
        // Not in the params file: nothing there could set them.
        assert!(!params_file("manual").contains("trained_on"));
    }

    #[test]
    fn every_parameter_is_listed_described_and_typed() {
        let t = table();
        let all: Vec<String> = t.names().map(String::from).collect();
        // Every parameter but the window and the sensor pose (unset in this table) has its spec,
        // and no spec is stale.
        let unset = |n: &&str| n.starts_with("input.accumulation") || *n == "input.sensor_pose";
        let mut expected: Vec<&str> = PARAMETERS.iter().map(|p| p.name).filter(|n| !unset(n)).collect();
        expected.sort();
        assert_eq!(all, expected);
        let d = t.describe(&all);
        assert_eq!(d.len(), all.len());
        assert!(d.iter().all(|d| !d.description.is_empty()));
        let tunable: Vec<&str> = d.iter().filter(|d| !d.read_only).map(|d| d.name.as_str()).collect();
        assert_eq!(tunable, ["footprint_radius", "free_level", "non_finite_cost", "publish_raw", "threshold", "trinary", "trust_radius"]);
        assert_eq!(
            t.types(&names(&["model", "grid.rows", "threshold", "trinary", "nope"])),
            [raw::ParameterType::STRING, raw::ParameterType::INTEGER, raw::ParameterType::DOUBLE, raw::ParameterType::BOOL, 0]
        );
    }

    #[test]
    fn values_are_the_running_ones_in_short_decimals() {
        let t = table();
        let got = t.get(&names(&["free_level", "diagnostics_period", "grid.rows", "input.kind", "prior.inflation_radius"]));
        let values: Vec<ParameterValue> = got.into_iter().map(ParameterValue::from).collect();
        assert_eq!(
            values,
            [
                ParameterValue::Double(0.1),
                ParameterValue::Double(1.0),
                ParameterValue::Integer(200),
                ParameterValue::String("grid_map".into()),
                ParameterValue::Double(0.6)
            ]
        );
        assert!(t.get(&names(&["free_level", "nope"])).is_empty(), "one unknown name: no values, as rclcpp answers");
    }

    #[test]
    fn listing_follows_rclcpp() {
        let t = table();
        let top = t.list(&[], 1);
        assert!(top.names.contains(&"model".to_string()) && !top.names.iter().any(|n| n.contains('.')), "{:?}", top.names);
        assert!(top.prefixes.is_empty());
        let grid = t.list(&names(&["grid"]), 0);
        assert_eq!(grid.names, ["grid.cols", "grid.resolution", "grid.rows"]);
        assert_eq!(grid.prefixes, ["grid"]);
        let all = t.list(&[], 0);
        assert_eq!(all.names.len(), t.names().count());
        // rclcpp's order: each name's prefix as the sorted names first show it.
        assert_eq!(all.prefixes, ["grid", "input", "input.layers", "output", "prior.expert", "prior"]);
    }

    #[test]
    fn output_parameters_change_and_the_rest_are_refused_with_a_reason() {
        let mut t = table();
        let changed = t.set(&[param("threshold", ParameterValue::Double(0.3)), param("publish_raw", ParameterValue::Boolean(true))]);
        let changed = changed.unwrap();
        assert_eq!((changed.output.threshold, changed.output.free_level, changed.publish_raw), (0.3, 0.1, true));
        assert_eq!(ParameterValue::from(t.get(&names(&["threshold"])).remove(0)), ParameterValue::Double(0.3));
        assert_eq!(t.tunables(), changed);
        // On the running mapper: the new settings, the model's range offsets kept.
        let mut offsets = crate::model::RangeOffsets::default();
        offsets.0[4][2] = 0.05;
        let output = OutputConfig { range_offsets: offsets, ..OutputConfig::default() };
        let mut mapper = CostMapper {
            cost: crate::pipeline::CostFunction::Manual(Default::default()),
            output,
            publish_raw: false,
            frame: Default::default(),
        };
        changed.apply(&mut mapper);
        assert_eq!(mapper.output, OutputConfig { range_offsets: offsets, ..changed.output });
        assert!(mapper.publish_raw);

        let refused = |t: &mut ParameterTable, p: Parameter| t.set(&[p]).unwrap_err();
        assert!(refused(&mut t, param("model", ParameterValue::String("x".into()))).contains("read only"));
        assert!(refused(&mut t, param("grid.rows", ParameterValue::Integer(100))).contains("read only"));
        assert!(refused(&mut t, param("nope", ParameterValue::Boolean(true))).contains("not declared"));
        assert_eq!(refused(&mut t, param("threshold", ParameterValue::Integer(1))), "parameter `threshold` is of type double, not integer");
        assert!(refused(&mut t, param("trinary", ParameterValue::Double(1.0))).contains("of type bool"));
        assert!(refused(&mut t, param("threshold", ParameterValue::Double(1.5))).contains("(0, 1]"));
        // Together or not at all: a free level above the new threshold refuses both.
        let both = [param("threshold", ParameterValue::Double(0.2)), param("free_level", ParameterValue::Double(0.25))];
        assert!(t.set(&both).unwrap_err().contains("free_level"));
        assert_eq!(t.tunables(), changed, "nothing changed by refused sets");
        assert!(refused(&mut t, param("trust_radius", ParameterValue::Double(f64::NAN))).contains("trust_radius"));
        let range = t.describe(&names(&["threshold", "free_level", "trust_radius"]));
        let shown: Vec<(&str, usize)> = range.iter().map(|d| (d.additional_constraints.as_str(), d.floating_point_range.len())).collect();
        assert_eq!(shown, [("in (0, 1]", 1), ("in [0, threshold)", 0), ("a non-negative number", 0)]);
    }

    #[test]
    fn every_leaf_of_the_parameters_has_one_spec_and_every_unset_one_an_example() {
        let all_set = NodeParams {
            grid: Some(Default::default()),
            threshold: Some(0.5),
            free_level: Some(0.1),
            input: super::super::InputParams { accumulation: Some(Default::default()), sensor_pose: Some([0.0; 6]), ..Default::default() },
            ..NodeParams::default()
        };
        let leaves: Vec<String> = flattened(&all_set).into_keys().collect();
        let mut specs: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
        specs.sort();
        assert_eq!(leaves, specs);
        let defaults = flattened(&NodeParams::default());
        for spec in &PARAMETERS {
            assert_eq!(defaults.contains_key(spec.name), spec.example.is_none(), "{}: an example exactly when unset", spec.name);
        }
        // Each example is a valid value: the file with them uncommented parses and keeps the rules.
        let uncommented =
            params_file("manual").replace("# rows:", "rows:").replace("# cols:", "cols:").replace("# resolution:", "resolution:");
        let doc: Value = serde_yaml_ng::from_str(
            &uncommented
                .replace("# window:", "window:")
                .replace("# max_scans:", "max_scans:")
                .replace("# threshold:", "threshold:")
                .replace("# free_level:", "free_level:"),
        )
        .unwrap();
        let parsed: NodeParams = serde_yaml_ng::from_value(doc["irl_costmap"]["ros__parameters"].clone()).unwrap();
        assert_eq!(parsed.grid, Some(Default::default()));
        assert!(ParameterTable::new(parsed).is_ok());
    }

    #[test]
    fn the_params_file_and_the_docs_table_are_written_from_the_specs() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let file = std::fs::read_to_string(root.join("params/costmap_node.yaml")).unwrap();
        let want = params_file("models/shipped.safetensors");
        assert!(file == want, "params/costmap_node.yaml differs: `costmap_node parameters --yaml > params/costmap_node.yaml`\n{want}");
        let docs = std::fs::read_to_string(root.join("docs/node.md")).unwrap();
        let table = markdown_table();
        assert!(docs.contains(&table), "docs/node.md lacks the table of `costmap_node parameters`:\n{table}");
    }

    #[test]
    fn a_value_out_of_its_range_is_refused_at_start_with_its_name() {
        let refused = |params: NodeParams| ParameterTable::new(params).unwrap_err();
        let base = NodeParams { threshold: Some(0.4), free_level: Some(0.1), ..NodeParams::default() };
        assert_eq!(
            refused(NodeParams { diagnostics_period: 0.0, ..base.clone() }),
            ("diagnostics_period", "0: must be a positive number".into())
        );
        assert_eq!(refused(NodeParams { threshold: Some(1.5), ..base.clone() }).0, "threshold");
        assert_eq!(
            refused(NodeParams { free_level: Some(0.4), ..base.clone() }),
            ("free_level", "0.4: must be in [0, threshold 0.4)".into())
        );
        let input = super::super::InputParams { odom_tolerance: -1.0, ..Default::default() };
        assert_eq!(refused(NodeParams { input, ..base.clone() }).0, "input.odom_tolerance");
        let prior = crate::prior::PriorConfig { unknown_cost: 2.0, ..Default::default() };
        assert_eq!(refused(NodeParams { prior, ..base }).0, "prior.unknown_cost");
    }
}
