//! The node's parameters as the ROS 2 parameter services show them (`ros2 param list`, `get`,
//! `describe`, `set`): every leaf of [`NodeParams`] by its dotted name (`input.kind`), with the
//! value the node runs with, a description, and whether it may change while the node runs.
//!
//! The output parameters ([`Tunables`]) take effect on the next map; the others shape the model,
//! the input and the grid the node was built with, and are read only. Plain code: the DDS
//! services in [`super::dds`] only carry requests here and the answers back.

use super::NodeParams;
use crate::pipeline::{CostMapper, OutputConfig};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::ListParametersResult;
use ros2_client::{Parameter, ParameterValue};
use serde_yaml_ng::Value;
use std::collections::BTreeMap;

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

/// The names of [`Tunables`]' parameters (top-level keys of [`NodeParams`]).
const TUNABLE: [&str; 6] = ["threshold", "free_level", "trinary", "trust_radius", "footprint_radius", "publish_raw"];

/// One line per parameter, as `params/costmap_node.yaml` explains it.
const DESCRIPTIONS: [(&str, &str); 20] = [
    ("model", "A model file trained by costmap_train, or `manual` for the hand-made prior alone"),
    ("input.kind", "grid_map: grid_map_msgs/GridMap on /lidar/grid; point_cloud: sensor_msgs/PointCloud2 on /lidar/points with /odom"),
    ("input.ground_z", "Height of the ground plane in a point cloud's frame (m)"),
    ("input.accumulation.window", "Seconds of past lidar revolutions fused into each grid (the model's)"),
    ("input.accumulation.max_scans", "At most this many revolutions are kept"),
    ("input.odom_tolerance", "A point cloud without odometry within this many seconds of its stamp is dropped (s)"),
    ("grid.rows", "Cells along y of every frame (frames of another size are dropped)"),
    ("grid.cols", "Cells along x of every frame"),
    ("grid.resolution", "Metres per cell (the model's)"),
    ("threshold", "Cost at and above which a cell is lethal (100)"),
    ("free_level", "Cost at and below which a cell is free (0); graded 0..98 from here to the threshold"),
    ("trinary", "Free cells as 0 instead of graded 0..98 (Nav2 with trinary_costmap)"),
    ("trust_radius", "Unobserved cells farther than this from the vehicle are unknown, -1 (m)"),
    ("footprint_radius", "Cells within this of the vehicle are never lethal, at most 98 (m)"),
    ("publish_raw", "Also publish nav2_msgs/Costmap on ~/costmap_raw"),
    ("use_sim_time", "Stamp logs and diagnostics with /clock instead of the wall clock"),
    ("diagnostics_period", "Seconds between two /diagnostics messages"),
    ("prior.height_threshold", "The prior: range_z above this is an obstacle (m)"),
    ("prior.inflation_radius", "The prior: obstacles are inflated by this (m)"),
    ("prior.unknown_cost", "The prior: cost of unobserved cells no inflation reaches"),
];

/// The node's parameters, flattened, and the output settings they give.
#[derive(Debug, Clone)]
pub struct ParameterTable {
    params: NodeParams,
    values: BTreeMap<String, ParameterValue>,
}

impl ParameterTable {
    /// The table of a configured node's parameters (see [`super::Configured::params`]).
    pub fn new(params: NodeParams) -> ParameterTable {
        let mut values = BTreeMap::new();
        flatten("", &serde_yaml_ng::to_value(&params).expect("NodeParams serialize"), &mut values);
        ParameterTable { params, values }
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
            let read_only = !TUNABLE.contains(&name);
            let description = DESCRIPTIONS.iter().find(|(n, _)| *n == name).map_or("", |(_, d)| d);
            raw::ParameterDescriptor {
                name: name.into(),
                r#type: ParameterValue::to_parameter_type_raw(value),
                description: description.into(),
                additional_constraints: match read_only {
                    true => "read at start: restart the node to change it".into(),
                    false => constraint(name).into(),
                },
                read_only,
                dynamic_typing: false,
                floating_point_range: match name {
                    "threshold" | "free_level" => vec![raw::FloatingPointRange { from_value: 0.0, to_value: 1.0, step: 0.0 }],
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
    /// while the node runs, with a value of its type, and the settings they give together must
    /// be valid. Returns them, or why not.
    pub fn set(&mut self, changes: &[Parameter]) -> Result<Tunables, String> {
        let mut doc = serde_yaml_ng::to_value(&self.params).expect("NodeParams serialize");
        for Parameter { name, value } in changes {
            let current = self.values.get(name).ok_or_else(|| format!("parameter `{name}` is not declared"))?;
            if !TUNABLE.contains(&name.as_str()) {
                return Err(format!("parameter `{name}` is read only: it is read at start; restart the node to change it"));
            }
            let yaml = match (current, value) {
                (ParameterValue::Boolean(_), ParameterValue::Boolean(b)) => Value::Bool(*b),
                (ParameterValue::Double(_), ParameterValue::Double(d)) => Value::from(*d),
                _ => {
                    return Err(format!(
                        "parameter `{name}` is of type {}, not {}",
                        type_name(ParameterValue::to_parameter_type_raw(current)),
                        type_name(ParameterValue::to_parameter_type_raw(value))
                    ))
                }
            };
            doc[name.as_str()] = yaml;
        }
        let params: NodeParams = serde_yaml_ng::from_value(doc).map_err(|e| e.to_string())?;
        let tunables = Tunables::of(&params);
        tunables.output.validate().map_err(|(name, why)| format!("parameter `{name}`: {why}"))?;
        *self = ParameterTable::new(params);
        Ok(tunables)
    }
}

fn constraint(name: &str) -> &'static str {
    match name {
        "threshold" => "in (0, 1]; above free_level",
        "free_level" => "in [0, threshold)",
        "trust_radius" | "footprint_radius" => "not negative",
        _ => "",
    }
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
        ParameterTable::new(params)
    }

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    fn param(name: &str, value: ParameterValue) -> Parameter {
        Parameter { name: name.into(), value }
    }

    #[test]
    fn every_parameter_is_listed_described_and_typed() {
        let t = table();
        let all: Vec<String> = t.names().map(String::from).collect();
        let described: Vec<&str> = DESCRIPTIONS.iter().map(|(n, _)| *n).collect();
        // Every parameter but the window (unset in this table) has its line, and no line is stale.
        let mut expected: Vec<&str> = described.iter().copied().filter(|n| !n.starts_with("input.accumulation")).collect();
        expected.sort();
        assert_eq!(all, expected);
        let d = t.describe(&all);
        assert_eq!(d.len(), all.len());
        assert!(d.iter().all(|d| !d.description.is_empty()));
        let tunable: Vec<&str> = d.iter().filter(|d| !d.read_only).map(|d| d.name.as_str()).collect();
        assert_eq!(tunable, ["footprint_radius", "free_level", "publish_raw", "threshold", "trinary", "trust_radius"]);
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
        assert_eq!(all.prefixes, ["grid", "input", "prior"]);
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
        let mut mapper = CostMapper { cost: crate::pipeline::CostFunction::Manual(Default::default()), output, publish_raw: false };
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
    }
}
