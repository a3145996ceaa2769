//! Parameter files in the ROS 2 layout (`<node>: ros__parameters: {...}`, or `/**:` for every
//! node), loaded into the typed config structs that are each parameter's one home.

use serde::de::DeserializeOwned;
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

/// Loads the parameters for `node` from a ROS 2 params file into `T`. Sections for `/**` and
/// for the node are merged (the node's win); keys missing from both keep `T`'s defaults, and
/// unknown keys are errors if `T` denies them.
pub fn load<T: DeserializeOwned>(path: &Path, node: &str) -> Result<T, ParamsError> {
    let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Io { path: path.into(), source })?;
    let yaml = |source| ParamsError::Yaml { path: path.into(), source };
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).map_err(yaml)?;
    let mut merged = serde_yaml_ng::Mapping::new();
    let mut found = false;
    for key in ["/**".to_string(), node.to_string(), format!("/{node}")] {
        if let Some(serde_yaml_ng::Value::Mapping(params)) = doc.get(&key).and_then(|s| s.get("ros__parameters")) {
            found = true;
            merge(&mut merged, params);
        }
    }
    if !found {
        return Err(ParamsError::NoSection { path: path.into(), node: node.into() });
    }
    serde_yaml_ng::from_value(serde_yaml_ng::Value::Mapping(merged)).map_err(yaml)
}

/// Deep-merges `from` into `into`: nested mappings merge, other values replace.
fn merge(into: &mut serde_yaml_ng::Mapping, from: &serde_yaml_ng::Mapping) {
    for (k, v) in from {
        match (into.get_mut(k), v) {
            (Some(serde_yaml_ng::Value::Mapping(a)), serde_yaml_ng::Value::Mapping(b)) => merge(a, b),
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
        let (_d, path) = write("/**:\n  ros__parameters:\n    name: all\n    inner: {a: 1.5, b: 2}\nme:\n  ros__parameters:\n    inner: {b: 7}\n");
        let p: Params = load(&path, "me").unwrap();
        assert_eq!(p, Params { name: "all".into(), inner: Inner { a: 1.5, b: 7 } });
    }

    #[test]
    fn unknown_keys_and_missing_sections_are_errors() {
        let (_d, path) = write("me:\n  ros__parameters:\n    nmae: typo\n");
        assert!(load::<Params>(&path, "me").unwrap_err().to_string().contains("unknown field `nmae`"));
        assert!(matches!(load::<Params>(&path, "other"), Err(ParamsError::NoSection { .. })));
    }
}
