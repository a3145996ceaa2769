//! costmap_node over DDS with the shipped model, measured from a Cyclone DDS peer (in a private
//! network namespace): latency from the peer's publish to the peer's receive at 10 Hz on
//! 200x200, the node's memory through a 60 s flood at 100 Hz (10x), and replay throughput.
//!
//!     cargo bench --bench node          (as root: it creates a network namespace)
//!     FLOOD_SECONDS=10 cargo bench --bench node

#[path = "../tests/common/mod.rs"]
mod common;

#[path = "common/table.rs"]
mod table;

use common::{NetNs, Running};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const NODE: &str = env!("CARGO_BIN_EXE_costmap_node");
const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/shipped.safetensors");
const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/cyclone_peer.py");

fn bag() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("bags/city_s7_d00")
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted.get(((sorted.len() as f64 - 1.0) * p).round() as usize).copied().unwrap_or(f64::NAN)
}

/// Runs the peer's `bench` for `seconds` at `rate` Hz; calls `tick` about once a second.
fn peer_bench(ns: &NetNs, rate: f64, seconds: f64, mut tick: impl FnMut(f64)) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench.json");
    let mut child = ns
        .command("python3")
        .args([PEER, "bench", "--rate", &rate.to_string(), "--seconds", &seconds.to_string(), "--bag"])
        .arg(bag())
        .arg("--out")
        .arg(&out)
        .spawn()
        .expect("python3 with cyclonedds");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "the peer failed");
            break;
        }
        tick(start.elapsed().as_secs_f64());
        std::thread::sleep(Duration::from_secs(1));
    }
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

fn main() {
    let flood_seconds: f64 =
        std::env::var("FLOOD_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(if table::quick() { 3.0 } else { 60.0 });
    let dir = tempfile::tempdir().unwrap();

    // Replay throughput: the same pipeline without DDS, as fast as the model runs.
    let out = dir.path().join("replayed");
    let start = Instant::now();
    let run = Command::new(NODE)
        .args(["replay", "--bag", bag().to_str().unwrap(), "--out", out.to_str().unwrap(), "--ros-args", "-p", &format!("model:={MODEL}")])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let replay_s = start.elapsed().as_secs_f64();
    let frames = 30.0;

    let ns = NetNs::new("bench");
    let log = dir.path().join("node.log");
    let node = Running::spawn(ns.command(NODE).args(["--ros-args", "-p", &format!("model:={MODEL}")]), &log);
    let pid = node.pid();

    let at10 = peer_bench(&ns, 10.0, if table::quick() { 3.0 } else { 20.0 }, |_| {});
    let mut lat: Vec<f64> = at10["latencies_ms"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    lat.sort_by(f64::total_cmp);

    let rss_before = common::memory_mib(pid, "VmRSS");
    let mut rss = Vec::new();
    let flood = peer_bench(&ns, 100.0, flood_seconds, |t| rss.push((t, common::memory_mib(pid, "VmRSS"))));
    let rss_after = common::memory_mib(pid, "VmRSS");
    let status = node.stop();
    assert!(status.success(), "{}", std::fs::read_to_string(&log).unwrap());

    println!("costmap_node, shipped model, 200x200 at 0.25 m");
    table::figure(&format!("`replay`, {frames} frames, shipped model"), &format!("{:.1} frames/s", frames / replay_s));
    table::figure(
        &format!("node over DDS at 10 Hz, Cyclone publish -> receive ({} of {} frames)", at10["received"], at10["sent"]),
        &format!("p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms", percentile(&lat, 0.5), percentile(&lat, 0.99), percentile(&lat, 1.0)),
    );
    let median_of = |values: &serde_json::Value| {
        let mut v: Vec<f64> = values.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        v.sort_by(f64::total_cmp);
        percentile(&v, 0.5)
    };
    table::figure(
        "node at 10 Hz: frame arrival -> map published (its /diagnostics), median of per-second p50s",
        &format!("{:.1} ms", median_of(&at10["node_latency_ms_p50"])),
    );
    let stages: Vec<String> = ["decode", "features", "forward", "values", "publish"]
        .iter()
        .map(|stage| format!("{stage} {:.1}", median_of(&at10["node_stage_ms_p50"][stage])))
        .collect();
    table::figure("... of which, by stage (ms, medians of per-second p50s; the rest waits for the inference thread)", &stages.join(", "));
    let sent = flood["sent"].as_f64().unwrap();
    let peak = rss.iter().map(|r| r.1).fold(rss_before, f64::max);
    table::figure(
        &format!("node memory, {flood_seconds} s flood at {:.0} Hz ({} maps out)", sent / flood_seconds, flood["received"]),
        &format!("RSS {rss_before:.1} MiB before, peak {peak:.1}, {rss_after:.1} after"),
    );
    let series: Vec<String> = rss.iter().step_by(10).map(|(t, m)| format!("{t:.0}s {m:.1}")).collect();
    println!("RSS during the flood (MiB): {}", series.join(", "));
}
