//! Simulation speed: lidar revolutions per second for the default city with 13 drivers, with
//! grids recorded at the lidar's 10 Hz and at training's one a second, the bag bytes a
//! training sample costs at each, and where a revolution's and a grid's time goes.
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

/// Bytes of the files under `dir`.
fn disk_bytes(dir: &std::path::Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                disk_bytes(&e.path())
            } else {
                e.metadata().unwrap().len()
            }
        })
        .sum()
}

fn main() {
    let (duration, drivers) = if table::quick() { (2.0, 2) } else { (20.0, 13) };
    let config = SimConfig { scene: Scene::City, seed: 7, duration, drivers, ..Default::default() };
    let start = Instant::now();
    let world = SimWorld::new(&config);
    let world_s = start.elapsed().as_secs_f64();

    let pose = Pose2 { x: 50.0, y: 30.0, yaw: 0.7 };
    let scan_ms = median_ms(table::runs(20), || {
        std::hint::black_box(config.lidar.scan(&world.world, &world.blocks, pose, 1));
    });
    // A full accumulation window, gridded.
    let mut history = ScanHistory::new(config.accumulation);
    for (i, stamp) in (0..config.accumulation.max_scans as u64).map(|i| (i, i * 100_000_000)) {
        config.revolution(&world, &mut history, pose, stamp, i);
    }
    let grid_ms = median_ms(table::runs(20), || {
        std::hint::black_box(history.grid(Header::default(), config.grid));
    });
    let truth_ms = median_ms(table::runs(20), || {
        std::hint::black_box(world.truth_grid(config.grid, pose, &Header::default()));
    });
    println!("city world built in {world_s:.2} s; per revolution (one core busy): lidar scan {scan_ms:.1} ms; per grid: gridding the window {grid_ms:.1} ms, ground truth {truth_ms:.1} ms");

    // Grids at the lidar's rate (the sample bags, `replay`), and at the one a second that
    // training takes: disk per training sample is the bags' bytes over the grids a second.
    for grid_rate in [config.frame_rate, 1] {
        let config = SimConfig { grid_rate, ..config.clone() };
        let dir = tempfile::tempdir().unwrap();
        let start = Instant::now();
        let bags = config.run(dir.path(), &|| {}).unwrap();
        let secs = start.elapsed().as_secs_f64();
        let revolutions = config.revolutions_per_driver() * bags.len() as u64;
        let rate = revolutions as f64 / secs;
        let samples = (config.duration as f64 * bags.len() as f64).round();
        let mb_per_sample = disk_bytes(dir.path()) as f64 / samples / 1e6;
        println!(
            "grids at {grid_rate} Hz: {revolutions} revolutions ({} drivers x {} s) in {secs:.1} s: {rate:.0} revolutions/s, {mb_per_sample:.2} MB of bag a training sample",
            bags.len(),
            config.duration,
        );
        table::figure(
            &format!("simulation, city, {} drivers x {} s, grids at {grid_rate} Hz", bags.len(), config.duration),
            &format!("{rate:.0} revolutions/s, {mb_per_sample:.2} MB of bag a sample"),
        );
    }
}
