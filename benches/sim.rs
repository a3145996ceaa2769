//! Simulation speed: grid frames per second for the default city with 13 drivers (goal:
//! 25,000 frames in under 10 minutes on 2 cores), and where a frame's time goes.
//!
//!     cargo bench --bench sim

#[path = "common/table.rs"]
mod table;

use irl_costmap::grid::ScanHistory;
use irl_costmap::msgs::std_msgs::Header;
use irl_costmap::pose::Pose2;
use irl_costmap::sim::{Scene, SimConfig, SimWorld};
use std::time::Instant;

fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut v: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let (duration, drivers) = if table::quick() { (2.0, 2) } else { (20.0, 13) };
    let config = SimConfig { scene: Scene::City, seed: 7, duration, drivers, ..Default::default() };
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    let world = SimWorld::new(&config);
    let world_s = start.elapsed().as_secs_f64();

    let pose = Pose2 { x: 50.0, y: 30.0, yaw: 0.7 };
    let scan_ms = median_ms(table::runs(20), || {
        std::hint::black_box(config.lidar.scan(&world.world, &world.blocks, pose, 1));
    });
    // One revolution added to a full accumulation window, gridded.
    let mut history = ScanHistory::new(config.accumulation);
    let frame_ms = median_ms(table::runs(20), || {
        std::hint::black_box(config.frame(&world, &mut history, pose, Header::default(), 1));
    });
    let truth_ms = median_ms(table::runs(20), || {
        std::hint::black_box(world.truth_grid(config.grid, pose, &Header::default()));
    });

    let start = Instant::now();
    let bags = config.run(dir.path(), &|| {}).unwrap();
    let secs = start.elapsed().as_secs_f64();
    let frames = config.frames_per_driver() * bags.len() as u64;
    let rate = frames as f64 / secs;
    println!("city world built in {world_s:.2} s; per frame (one core busy): lidar scan {scan_ms:.1} ms, scan + gridding {frame_ms:.1} ms, ground truth {truth_ms:.1} ms");
    println!(
        "simulated {frames} frames ({} drivers x {} s) in {secs:.1} s: {rate:.0} frames/s, 25,000 frames in {:.1} min",
        bags.len(),
        config.duration,
        25_000.0 / rate / 60.0
    );
    table::figure(
        &format!("simulation, city, {} drivers x {} s", bags.len(), config.duration),
        &format!("{rate:.0} frames/s (25,000 in {:.1} min)", 25_000.0 / rate / 60.0),
    );
}
