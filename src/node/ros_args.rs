//! The ROS 2 command line that ros2-client does not parse (docs/design.md section 5): everything
//! between `--ros-args` and `--` (or the end) is ROS's, the rest is the program's own.
//!
//! Supported, as rcl reads them: `-p/--param name:=value` (the value is YAML),
//! `--params-file FILE`, `-r/--remap [node:]from:=to` including `__node:=` / `__name:=` and
//! `__ns:=`, and `--log-level LEVEL`. Anything else is an error, not silently ignored.

use crate::params::{Params, ParamsError};
use std::ffi::OsString;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RosArgsError {
    #[error("`{0}` needs a value after it")]
    MissingValue(String),
    #[error("`{flag} {value}`: expected `name:=value`")]
    NotAssignment { flag: String, value: String },
    #[error("unknown ROS argument `{0}` (read: -p, --params-file, -r, --log-level; accepted and ignored: rcl's others)")]
    Unsupported(String),
    #[error("`{0}` is not a valid ROS name")]
    BadName(String),
    #[error("log level `{0}`: expected debug, info, warn, error or fatal")]
    LogLevel(String),
    #[error("argument {0:?} is not UTF-8")]
    NotUtf8(OsString),
}

/// Severity of a log line, as rcl's levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    Debug,
    Info,
    Warn,
    Error,
    Fatal,
}

/// A topic remap, optionally for one node only (`node:from:=to`).
#[derive(Debug, Clone, PartialEq)]
pub struct Remap {
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// The ROS part of a command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-p name:=value`, in order; they win over every params file.
    pub params: Vec<(String, serde_yaml_ng::Value)>,
    pub params_files: Vec<PathBuf>,
    pub remaps: Vec<Remap>,
    pub log_level: Option<LogLevel>,
    /// rcl's arguments this node has no use for (`--enclave /x`, `--disable-stdout-logs`), as
    /// typed: accepted as rcl accepts them, and warned about at start.
    pub ignored: Vec<String>,
}

/// rcl's ROS arguments that take a value and that this node accepts and ignores.
const IGNORED_WITH_VALUE: [&str; 4] = ["-e", "--enclave", "--log-config-file", "--log-file-name"];
/// rcl's ROS flags that this node accepts and ignores (it logs to stderr and `/rosout` always).
const IGNORED_FLAGS: [&str; 6] = [
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
];

/// Splits a command line into the program's arguments (the program name first) and the ROS
/// arguments.
pub fn split(args: impl IntoIterator<Item = OsString>) -> Result<(Vec<OsString>, RosArgs), RosArgsError> {
    let mut own = Vec::new();
    let mut ros = RosArgs::default();
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        if arg != "--ros-args" {
            own.push(arg);
            continue;
        }
        while let Some(arg) = args.next() {
            let arg = arg.into_string().map_err(RosArgsError::NotUtf8)?;
            let mut value = |flag: &str| -> Result<String, RosArgsError> {
                args.next().ok_or_else(|| RosArgsError::MissingValue(flag.into()))?.into_string().map_err(RosArgsError::NotUtf8)
            };
            match arg.as_str() {
                "--" => break,
                "--ros-args" => {}
                "-p" | "--param" => {
                    let v = value(&arg)?;
                    let (name, text) = assignment(&arg, &v)?;
                    // rcl reads the value as YAML: `true` is a bool, `0.5` a double, `a` a string.
                    let yaml = serde_yaml_ng::from_str(text).unwrap_or_else(|_| serde_yaml_ng::Value::String(text.into()));
                    ros.params.push((name.to_string(), yaml));
                }
                "--params-file" => ros.params_files.push(value(&arg)?.into()),
                "-r" | "--remap" => {
                    let v = value(&arg)?;
                    let (lhs, to) = assignment(&arg, &v)?;
                    let (node, from) = match lhs.split_once(':') {
                        Some((node, from)) => (Some(node.to_string()), from),
                        None => (None, lhs),
                    };
                    ros.remaps.push(Remap { node, from: from.into(), to: to.into() });
                }
                "--log-level" => {
                    let v = value(&arg)?;
                    // `--log-level name:=level` sets one logger's level; ours is the node's.
                    let level = v.rsplit_once(":=").map_or(v.as_str(), |(_, l)| l);
                    ros.log_level = Some(match level.to_ascii_lowercase().as_str() {
                        "debug" => LogLevel::Debug,
                        "info" => LogLevel::Info,
                        "warn" => LogLevel::Warn,
                        "error" => LogLevel::Error,
                        "fatal" => LogLevel::Fatal,
                        _ => return Err(RosArgsError::LogLevel(level.into())),
                    });
                }
                flag if IGNORED_WITH_VALUE.contains(&flag) => ros.ignored.push(format!("{flag} {}", value(flag)?)),
                flag if IGNORED_FLAGS.contains(&flag) => ros.ignored.push(flag.into()),
                other => return Err(RosArgsError::Unsupported(other.into())),
            }
        }
    }
    Ok((own, ros))
}

fn assignment<'a>(flag: &str, value: &'a str) -> Result<(&'a str, &'a str), RosArgsError> {
    value
        .split_once(":=")
        .filter(|(name, _)| !name.is_empty())
        .ok_or_else(|| RosArgsError::NotAssignment { flag: flag.into(), value: value.into() })
}

impl RosArgs {
    /// The node's parameters: each params file's `/**` and node sections in order, then the
    /// `-p` overrides. `node` is the fully qualified node name.
    pub fn params(&self, node: &str) -> Result<(Params, Vec<PathBuf>), ParamsError> {
        let mut params = Params::default();
        let mut without_section = Vec::new();
        for file in &self.params_files {
            if !params.add_file(file, node)? {
                without_section.push(file.clone());
            }
        }
        for (name, value) in &self.params {
            params.set(name, value.clone());
        }
        Ok((params, without_section))
    }

    /// The node's namespace and name after `__ns:=` / `__node:=` remaps.
    pub fn node_name(&self, default_name: &str) -> Result<NodeNames, RosArgsError> {
        let mut names = NodeNames { namespace: "/".into(), name: default_name.into(), remaps: Vec::new() };
        for r in self.remaps.iter().filter(|r| r.node.is_none()) {
            match r.from.as_str() {
                "__node" | "__name" => names.name = r.to.clone(),
                "__ns" => names.namespace = if r.to.starts_with('/') { r.to.clone() } else { format!("/{}", r.to) },
                _ => {}
            }
        }
        if names.namespace.len() > 1 {
            names.namespace = names.namespace.trim_end_matches('/').to_string();
        }
        check_name(&names.name, false)?;
        check_name(&names.namespace, true)?;
        names.remaps = self
            .remaps
            .iter()
            .filter(|r| !r.from.starts_with("__") && r.node.as_deref().is_none_or(|n| n == names.name))
            .cloned()
            .collect();
        Ok(names)
    }
}

/// ROS name rules: tokens of letters, digits and `_`, not starting with a digit, no `__`.
fn check_name(name: &str, path: bool) -> Result<(), RosArgsError> {
    let bad = || RosArgsError::BadName(name.into());
    let body = if path { name.strip_prefix('/').ok_or_else(bad)? } else { name };
    if path && body.is_empty() {
        return Ok(());
    }
    let token_ok = |t: &str| {
        !t.is_empty()
            && !t.starts_with(|c: char| c.is_ascii_digit())
            && !t.contains("__")
            && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if (path && body.split('/').all(token_ok)) || (!path && token_ok(body)) {
        Ok(())
    } else {
        Err(bad())
    }
}

/// The node's name and namespace, and the topic remaps that apply to it.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeNames {
    pub namespace: String,
    pub name: String,
    remaps: Vec<Remap>,
}

impl NodeNames {
    /// `/ns/name`.
    pub fn fully_qualified(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// A name made absolute without remapping: `~/x` is under the node, `x` under the
    /// namespace, `/x` stays.
    fn expand(&self, name: &str) -> Result<String, RosArgsError> {
        let absolute = if let Some(rest) = name.strip_prefix("~/") {
            format!("{}/{rest}", self.fully_qualified())
        } else if name.starts_with('/') {
            name.to_string()
        } else if self.namespace == "/" {
            format!("/{name}")
        } else {
            format!("{}/{name}", self.namespace)
        };
        check_name(&absolute, true)?;
        Ok(absolute)
    }

    /// The absolute topic name after remapping; the first remap that matches wins, as in rcl.
    pub fn resolve(&self, name: &str) -> Result<String, RosArgsError> {
        let expanded = self.expand(name)?;
        for r in &self.remaps {
            if self.expand(&r.from)? == expanded {
                return self.expand(&r.to);
            }
        }
        Ok(expanded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: &str) -> Vec<OsString> {
        line.split_whitespace().map(OsString::from).collect()
    }

    #[test]
    fn splits_and_reads_every_supported_flag() {
        let (own, ros) = split(args("node replay --bag b --ros-args -p use_sim_time:=true -p input.kind:=point_cloud -p threshold:=0.7 --params-file p.yaml -r /lidar/grid:=/sensors/grid -r __node:=costs -r __ns:=/robot1 -r other:/x:=/y --log-level warn -- --out o")).unwrap();
        assert_eq!(own, args("node replay --bag b --out o"));
        assert_eq!(ros.params[0], ("use_sim_time".into(), serde_yaml_ng::Value::Bool(true)));
        assert_eq!(ros.params[1].1, serde_yaml_ng::Value::String("point_cloud".into()));
        assert_eq!(ros.params[2].1.as_f64(), Some(0.7));
        assert_eq!(ros.params_files, [PathBuf::from("p.yaml")]);
        assert_eq!(ros.log_level, Some(LogLevel::Warn));
        let names = ros.node_name("irl_costmap").unwrap();
        assert_eq!(names.fully_qualified(), "/robot1/costs");
        assert_eq!(names.resolve("~/costmap").unwrap(), "/robot1/costs/costmap");
        assert_eq!(names.resolve("/lidar/grid").unwrap(), "/sensors/grid");
        assert_eq!(names.resolve("odom").unwrap(), "/robot1/odom");
        assert_eq!(names.resolve("/x").unwrap(), "/x", "a remap for another node does not apply");
    }

    #[test]
    fn relative_remaps_resolve_in_the_namespace() {
        let (_, ros) = split(args("n --ros-args -r __ns:=/r -r costmap:=map -r ~/costmap:=/global")).unwrap();
        let names = ros.node_name("irl_costmap").unwrap();
        assert_eq!(names.resolve("costmap").unwrap(), "/r/map");
        assert_eq!(names.resolve("~/costmap").unwrap(), "/global");
    }

    #[test]
    fn bad_command_lines_are_errors() {
        assert_eq!(split(args("n --ros-args -p")).unwrap_err(), RosArgsError::MissingValue("-p".into()));
        assert!(matches!(split(args("n --ros-args -p threshold=1")), Err(RosArgsError::NotAssignment { .. })));
        assert_eq!(split(args("n --ros-args --encalve x")).unwrap_err(), RosArgsError::Unsupported("--encalve".into()));
        // rcl's arguments the node has no use for: accepted (their values too) and kept for the warning.
        let (own, ros) = split(args("n --ros-args --enclave /x -e /y --disable-stdout-logs --log-file-name f -p a:=1 -- --out o")).unwrap();
        assert_eq!((own, ros.params.len()), (args("n --out o"), 1));
        assert_eq!(ros.ignored, ["--enclave /x", "-e /y", "--disable-stdout-logs", "--log-file-name f"]);
        assert_eq!(split(args("n --ros-args --enclave")).unwrap_err(), RosArgsError::MissingValue("--enclave".into()));
        assert!(matches!(split(args("n --ros-args --log-level loud")), Err(RosArgsError::LogLevel(_))));
        let (_, ros) = split(args("n --ros-args -r __node:=9lives")).unwrap();
        assert_eq!(ros.node_name("irl_costmap").unwrap_err(), RosArgsError::BadName("9lives".into()));
        let (_, ros) = split(args("n --ros-args -r /a:=b//c")).unwrap();
        assert!(ros.node_name("n").unwrap().resolve("/a").is_err());
    }
}
