//! Parameter files in the ROS 2 layout (`<node>: ros__parameters: {...}`, or `/**:` for every
//! node), loaded into the typed config structs that are each parameter's one home.

use serde::de::DeserializeOwned;
use serde_yaml_ng::{Mapping, Value};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: {source}")]
    Yaml { path: PathBuf, source: serde_yaml_ng::Error },
    #[error("{path}: no `{node}:` or `/**:` section with `ros__parameters`")]
    NoSection { path: PathBuf, node: String },
}

/// The values a number parameter may take: each rule written once, for the checks at start,
/// on a change while the node runs, in model files and training configs, and for the range
/// the parameter services and the docs show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// 0 or more, finite: radii, tolerances, windows.
    NonNegative,
    /// More than 0, finite: periods, counts, resolutions.
    Positive,
    /// In (0, 1]: a lethal threshold (costs are sigmoids), a recall.
    UnitInterval,
    /// In [0, 1]: a cost.
    Cost,
}

impl Range {
    /// `value` if it lies in the range, else why not ("1.5: must be in (0, 1]").
    pub fn check(self, value: f64) -> Result<f64, String> {
        let ok = match self {
            Range::NonNegative => value >= 0.0 && value.is_finite(),
            Range::Positive => value > 0.0 && value.is_finite(),
            Range::UnitInterval => value > 0.0 && value <= 1.0,
            Range::Cost => (0.0..=1.0).contains(&value),
        };
        match ok {
            true => Ok(value),
            false => Err(format!("{value}: must be {}", self.describe())),
        }
    }

    /// The rule in words, as an error and the parameter services say it.
    pub fn describe(self) -> &'static str {
        match self {
            Range::NonNegative => "a non-negative number",
            Range::Positive => "a positive number",
            Range::UnitInterval => "in (0, 1]",
            Range::Cost => "in [0, 1]",
        }
    }

    /// The interval, for `rcl_interfaces/FloatingPointRange` (bounds included; an open bound
    /// is shown closed, as ROS cannot say otherwise). None where it is unbounded.
    pub fn bounds(self) -> Option<(f64, f64)> {
        match self {
            Range::NonNegative | Range::Positive => None,
            Range::UnitInterval | Range::Cost => Some((0.0, 1.0)),
        }
    }
}

/// Sets `value` to a command-line flag's when the flag was given: flags beat the params file.
pub fn set_from_flag<T>(value: &mut T, flag: Option<T>) {
    if let Some(flag) = flag {
        *value = flag;
    }
}

/// Loads the parameters for `node` from a ROS 2 params file into `T`. Sections for `/**` and
/// for the node are merged (the node's win); keys missing from both keep `T`'s defaults, and
/// unknown keys are errors if `T` denies them.
pub fn load<T: DeserializeOwned>(path: &Path, node: &str) -> Result<T, ParamsError> {
    load_layers(&[path], node)
}

/// Loads `node`'s parameters from several params files in order, as repeated
/// `--params-file`s do: later files win, nested mappings merge, so a small file can change one
/// parameter of a complete one. Every file must have a section for the node.
pub fn load_layers<T: DeserializeOwned>(paths: &[impl AsRef<Path>], node: &str) -> Result<T, ParamsError> {
    let mut params = Params::default();
    for path in paths {
        if !params.add_file(path.as_ref(), node)? {
            return Err(ParamsError::NoSection { path: path.as_ref().into(), node: node.into() });
        }
    }
    params.parse().map_err(|source| ParamsError::Yaml { path: describe(paths).into(), source })
}

/// Names the files of a layered load: `a.yaml`, or `a.yaml + b.yaml`.
pub fn describe(paths: &[impl AsRef<Path>]) -> String {
    paths.iter().map(|p| p.as_ref().display().to_string()).collect::<Vec<_>>().join(" + ")
}

/// Parameters gathered from files and overrides, in the order ROS applies them: later layers
/// win, nested mappings merge. `a.b: 1` and `a: {b: 1}` are the same parameter.
#[derive(Debug, Clone, Default)]
pub struct Params {
    merged: Mapping,
}

impl Params {
    /// Adds the `/**` and node sections of a params file (`node` plain or fully qualified).
    /// Returns whether the file has a section for this node.
    pub fn add_file(&mut self, path: &Path, node: &str) -> Result<bool, ParamsError> {
        let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Io { path: path.into(), source })?;
        let doc: Value = serde_yaml_ng::from_str(&text).map_err(|source| ParamsError::Yaml { path: path.into(), source })?;
        let base = node.rsplit('/').next().unwrap_or(node);
        let mut found = false;
        for key in ["/**".to_string(), base.to_string(), format!("/{base}"), node.to_string()] {
            if let Some(Value::Mapping(params)) = doc.get(&key).and_then(|s| s.get("ros__parameters")) {
                found = true;
                merge(&mut self.merged, &expand_dotted(params));
            }
        }
        Ok(found)
    }

    /// Sets one parameter by its dotted name (`input.kind`), as `-p input.kind:=value` does.
    pub fn set(&mut self, name: &str, value: Value) {
        let mut layer = Mapping::new();
        layer.insert(Value::String(name.into()), value);
        merge(&mut self.merged, &expand_dotted(&layer));
    }

    /// Removes every parameter that is neither one of `known` (dotted names) nor a mapping
    /// above one, as rclcpp ignores the overrides of parameters a node never declares (a
    /// shared `/**` section holds other nodes' keys); returns the removed names.
    pub fn remove_unknown(&mut self, known: &[&str]) -> Vec<String> {
        let mut removed = Vec::new();
        prune(&mut self.merged, "", known, &mut removed);
        removed
    }

    /// The parameters as `T` (missing keys keep `T`'s defaults).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, serde_yaml_ng::Error> {
        serde_yaml_ng::from_value(Value::Mapping(self.merged.clone()))
    }
}

/// `{a.b: 1}` -> `{a: {b: 1}}`, at every level.
fn expand_dotted(params: &Mapping) -> Mapping {
    let mut out = Mapping::new();
    for (k, v) in params {
        let v = match v {
            Value::Mapping(m) => Value::Mapping(expand_dotted(m)),
            other => other.clone(),
        };
        let nested = match k.as_str().and_then(|k| k.split_once('.')) {
            Some((head, rest)) => {
                let mut inner = Mapping::new();
                inner.insert(Value::String(rest.into()), v);
                (Value::String(head.into()), Value::Mapping(expand_dotted(&inner)))
            }
            None => (k.clone(), v),
        };
        let mut single = Mapping::new();
        single.insert(nested.0, nested.1);
        merge(&mut out, &single);
    }
    out
}

/// [`Params::remove_unknown`] under `prefix` (`""` or `a.b.`); a mapping left empty goes too,
/// so that an optional group (`grid`) is not set by its unknown keys alone.
fn prune(map: &mut Mapping, prefix: &str, known: &[&str], removed: &mut Vec<String>) {
    map.retain(|key, value| {
        let name = format!("{prefix}{}", key.as_str().unwrap_or("?"));
        if known.contains(&name.as_str()) {
            return true;
        }
        let below = format!("{name}.");
        let group = known.iter().any(|k| k.starts_with(&below));
        match value {
            Value::Mapping(inner) if group => {
                prune(inner, &below, known, removed);
                !inner.is_empty()
            }
            // A group written with nothing under it (`accumulation:` with its keys commented out).
            Value::Null if group => true,
            _ => {
                removed.push(name);
                false
            }
        }
    });
}

/// Deep-merges `from` into `into`: nested mappings merge, other values replace.
fn merge(into: &mut Mapping, from: &Mapping) {
    for (k, v) in from {
        match (into.get_mut(k), v) {
            (Some(Value::Mapping(a)), Value::Mapping(b)) => merge(a, b),
            _ => {
                into.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq, Default)]
    #[serde(deny_unknown_fields, default)]
    struct Inner {
        a: f32,
        b: u32,
    }

    #[derive(Debug, Deserialize, PartialEq, Default)]
    #[serde(deny_unknown_fields, default)]
    struct Params {
        name: String,
        inner: Inner,
    }

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.yaml");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn node_section_overrides_the_wildcard_and_defaults_fill_the_rest() {
        let (_d, path) =
            write("/**:\n  ros__parameters:\n    name: all\n    inner: {a: 1.5, b: 2}\nme:\n  ros__parameters:\n    inner: {b: 7}\n");
        let p: Params = load(&path, "me").unwrap();
        assert_eq!(p, Params { name: "all".into(), inner: Inner { a: 1.5, b: 7 } });
    }

    #[test]
    fn unknown_parameters_are_removed_by_name_and_known_ones_kept() {
        let mut params = super::Params::default();
        params.set("input.kind", Value::String("grid_map".into()));
        params.set("input.kind_of", Value::Bool(true));
        params.set("grid.rowz", Value::Number(3.into()));
        params.set("controller_frequency", Value::Number(20.into()));
        params.set("model", Value::Number(1.into()));
        let mut removed = params.remove_unknown(&["model", "input.kind", "grid.rows"]);
        removed.sort();
        assert_eq!(removed, ["controller_frequency", "grid.rowz", "input.kind_of"]);
        // `grid` held only an unknown key: gone whole, not left as an empty group.
        let left: serde_yaml_ng::Value = params.parse().unwrap();
        assert_eq!(serde_yaml_ng::to_string(&left).unwrap(), "input:\n  kind: grid_map\nmodel: 1\n");
    }

    #[test]
    fn unknown_keys_and_missing_sections_are_errors() {
        let (_d, path) = write("me:\n  ros__parameters:\n    nmae: typo\n");
        assert!(load::<Params>(&path, "me").unwrap_err().to_string().contains("unknown field `nmae`"));
        assert!(matches!(load::<Params>(&path, "other"), Err(ParamsError::NoSection { .. })));
    }

    #[test]
    fn later_files_override_earlier_ones_and_each_needs_the_section() {
        let (_d, base) = write("me:\n  ros__parameters:\n    name: base\n    inner: {a: 1.5, b: 2}\n");
        let (_d2, layer) = write("me:\n  ros__parameters:\n    inner.b: 7\n");
        let p: Params = load_layers(&[&base, &layer], "me").unwrap();
        assert_eq!(p, Params { name: "base".into(), inner: Inner { a: 1.5, b: 7 } });
        let (_d3, elsewhere) = write("other:\n  ros__parameters:\n    inner.b: 7\n");
        match load_layers::<Params>(&[&base, &elsewhere], "me") {
            Err(ParamsError::NoSection { path, .. }) => assert_eq!(path, elsewhere),
            other => panic!("{other:?}"),
        }
        let (_d4, typo) = write("me:\n  ros__parameters:\n    inner.c: 7\n");
        let said = load_layers::<Params>(&[&base, &typo], "me").unwrap_err().to_string();
        assert!(said.contains("unknown field `c`") && said.contains(" + "), "names both files: {said}");
    }

    #[test]
    fn dotted_names_and_overrides_layer_in_order() {
        let (_d, path) =
            write("/**:\n  ros__parameters:\n    inner.a: 1.5\n/ns/me:\n  ros__parameters:\n    inner: {b: 2}\n    name: file\n");
        let mut layers = super::Params::default();
        assert!(layers.add_file(&path, "/ns/me").unwrap());
        layers.set("inner.b", Value::from(9));
        assert_eq!(layers.parse::<Params>().unwrap(), Params { name: "file".into(), inner: Inner { a: 1.5, b: 9 } });
        assert!(super::Params::default().add_file(&path, "/other").unwrap(), "`/**` is for every node");
        let (_d2, only_me) = write("/ns/me:\n  ros__parameters:\n    name: x\n");
        assert!(!super::Params::default().add_file(&only_me, "/other").unwrap());
    }
}
