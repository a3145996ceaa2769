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
