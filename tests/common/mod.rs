//! Helpers shared by the integration tests.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::Path;
use std::process::Command;

/// Runs `tests/peers/rosbags_peer.py COMMAND BAG JSON` (the real rosbags library).
pub fn rosbags_peer(command: &str, bag: &Path, json: &Path) {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/rosbags_peer.py");
    let out = Command::new("python3")
        .args([script, command])
        .arg(bag)
        .arg(json)
        .output()
        .expect("python3 runs (CI installs it with `pip install rosbags`)");
    assert!(out.status.success(), "rosbags_peer.py {command} failed:\n{}", String::from_utf8_lossy(&out.stderr));
}

/// Runs a rosbags_peer command that writes JSON, and parses it.
pub fn rosbags_json(command: &str, bag: &Path) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("out.json");
    rosbags_peer(command, bag, &json);
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

/// A process's memory from `/proc/PID/status`, MiB: `field` `VmRSS` (resident now) or `VmHWM`
/// (its peak); NaN once it is gone.
pub fn memory_mib(pid: u32, field: &str) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field)?.strip_prefix(':'))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// A private network namespace with only `lo` up, deleted on drop: DDS participants started
/// in it cannot send a packet off the machine (docs/design.md section 5).
pub struct NetNs {
    name: String,
}

impl NetNs {
    pub fn new(tag: &str) -> NetNs {
        let name = format!("irlc_{tag}_{}", std::process::id());
        let ip = |args: &[&str]| {
            let out = Command::new("ip").args(args).output().expect("iproute2's `ip` (run as root)");
            assert!(out.status.success(), "ip {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr));
        };
        ip(&["netns", "add", &name]);
        let ns = NetNs { name };
        ip(&["netns", "exec", &ns.name, "ip", "link", "set", "lo", "up"]);
        ns
    }

    /// A command that runs `program` inside the namespace (`ip netns exec` execs it, so the
    /// child's PID is the program's own).
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &self.name]).arg(program);
        c
    }
}

impl Drop for NetNs {
    fn drop(&mut self) {
        let _ = Command::new("ip").args(["netns", "del", &self.name]).status();
    }
}

/// A child process we started, stopped with SIGINT (as `ros2 launch` does) and, failing that,
/// killed on drop — by its own PID only.
pub struct Running {
    child: Option<std::process::Child>,
}

impl Running {
    /// Starts `command` with stdout and stderr going to `log`.
    pub fn spawn(command: &mut Command, log: &Path) -> Running {
        let file = std::fs::File::create(log).unwrap();
        let child = command.stdout(file.try_clone().unwrap()).stderr(file).spawn().expect("the process starts");
        Running { child: Some(child) }
    }

    pub fn pid(&self) -> u32 {
        self.child.as_ref().unwrap().id()
    }

    /// Its exit status, if it exits within `timeout` by itself.
    pub fn exits_within(&mut self, timeout: std::time::Duration) -> Option<std::process::ExitStatus> {
        let end = std::time::Instant::now() + timeout;
        let child = self.child.as_mut().unwrap();
        while std::time::Instant::now() < end {
            if let Some(status) = child.try_wait().unwrap() {
                return Some(status);
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        None
    }

    /// SIGINT, then waits up to 10 s for the exit status.
    pub fn stop(mut self) -> std::process::ExitStatus {
        let mut child = self.child.take().unwrap();
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        for _ in 0..100 {
            if let Some(status) = child.try_wait().unwrap() {
                return status;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        let _ = child.kill();
        panic!("pid {} did not exit within 10 s of SIGINT", child.id());
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(child) = self.child.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
