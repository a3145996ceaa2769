//! Bag read + decode of 1,000 200x200 GridMaps against `rosbags` on the same file, and the
//! gridding of a 100k-point cloud against numpy, side by side in one run.
//!
//!     cargo bench --bench bags
//!
//! Needs `python3 -m pip install rosbags numpy` for the peers; without them only our figures
//! are printed.

#[path = "common/table.rs"]
mod table;

use irl_costmap::bag::{BagReader, BagWriter, Qos};
use irl_costmap::grid::{grid_points, point_cloud, FeatureGrid, GridSpec};
use irl_costmap::msgs::grid_map_msgs::GridMap;
use irl_costmap::msgs::std_msgs::Header;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const FRAMES: usize = 1_000;

/// The grids in the bag: [`FRAMES`], or 20 in quick mode.
fn frames() -> usize {
    if table::quick() {
        20
    } else {
        FRAMES
    }
}
const POINTS: usize = 100_000;

/// A deterministic stand-in for a 32-beam scan: ground rings that thin out with range, and
/// a few boxes and walls, shifted by `offset` metres so frames differ.
fn scan(offset: f32) -> Vec<[f32; 4]> {
    let mut state = 0x9e3779b97f4a7c15u64 ^ offset.to_bits() as u64;
    let mut rand = move || {
        state = state.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..POINTS)
        .map(|k| {
            let beam = (k % 32) as f32;
            let azimuth = rand() * std::f32::consts::TAU;
            let range = 2.0 + beam * beam * 0.03 + rand() * 0.05;
            let (x, y) = (range * azimuth.cos(), range * azimuth.sin());
            let obstacle = ((x + offset) * 0.5).sin() > 0.7 && y.abs() > 4.0;
            let z = if obstacle { rand() * 2.0 } else { rand() * 0.03 };
            [x, y, z, if obstacle { 40.0 } else { 12.0 } + rand()]
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn python(script: &str, args: &[&str]) -> Option<String> {
    let path = format!("{}/benches/peers/{script}", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("python3").arg(path).args(args).output().ok()?;
    if !out.status.success() {
        eprintln!("peer {script} failed: {}", String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or(""));
        return None;
    }
    Some(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn write_bag(bag: &Path) -> f64 {
    let start = Instant::now();
    let mut writer = BagWriter::create(bag).unwrap();
    let topic = writer.add_topic::<GridMap>("/lidar/grid", &[Qos::sensor_data(5)]).unwrap();
    for k in 0..frames() {
        let cloud = point_cloud(Header::default(), &scan(k as f32 * 0.2));
        let grid = grid_points(&cloud, GridSpec::default(), 0.0, 2.0).unwrap();
        writer.write(topic, k as u64 * 100_000_000, &grid.to_grid_map()).unwrap();
    }
    writer.finish().unwrap();
    start.elapsed().as_secs_f64()
}

/// Seconds to read and decode every grid; with `features`, also into a [`FeatureGrid`].
fn read_bag(bag: &Path, features: bool) -> f64 {
    let start = Instant::now();
    let reader = BagReader::open(bag).unwrap();
    let mut frames = 0;
    for msg in reader.messages(&["/lidar/grid"]) {
        let grid_map: GridMap = msg.unwrap().decode().unwrap();
        if features {
            std::hint::black_box(FeatureGrid::from_grid_map(&grid_map, &irl_costmap::grid::channel::ALL).unwrap());
        }
        std::hint::black_box(&grid_map);
        frames += 1;
    }
    assert_eq!(frames, self::frames());
    start.elapsed().as_secs_f64()
}

fn row(what: &str, ours: f64, peer: Option<f64>, peer_name: &str, unit: &str) {
    let scale = if unit == "s" { 1.0 } else { 1e-3 };
    table::timed(what, table::secs(ours * scale), peer.map(|p| (peer_name, table::secs(p * scale))));
    match peer {
        Some(p) => println!("{what:<44} {ours:>10.3} {unit:<3} {peer_name:>9} {p:>10.3} {unit:<3} {:>7.1}x", p / ours),
        None => println!("{what:<44} {ours:>10.3} {unit:<3} {peer_name:>9} {:>14} {:>8}", "n/a", ""),
    }
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("grids");
    eprintln!("writing {} 200x200 GridMaps ...", frames());
    let write_s = write_bag(&bag);
    let bytes: u64 = BagReader::open(&bag).unwrap().files().iter().map(|f| f.metadata().unwrap().len()).sum();

    let runs = table::runs(3);
    let ours = median((0..runs).map(|_| read_bag(&bag, false)).collect());
    let ours_features = median((0..runs).map(|_| read_bag(&bag, true)).collect());
    let rosbags = python("rosbags_read.py", &[bag.to_str().unwrap(), "/lidar/grid", &runs.to_string()])
        .map(|out| median(out.lines().map(|l| l.split_whitespace().next().unwrap().parse().unwrap()).collect()));

    let spec = GridSpec::default();
    let points = scan(0.0);
    let cloud = point_cloud(Header::default(), &points);
    let grid_ms = median(
        (0..table::runs(50))
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(grid_points(&cloud, spec, 0.0, 2.0).unwrap());
                start.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    );
    let points_file = dir.path().join("points.f32");
    std::fs::write(&points_file, bytemuck::cast_slice::<[f32; 4], u8>(&points)).unwrap();
    let numpy_file = dir.path().join("numpy_grid.f32");
    let args = [points_file.to_str().unwrap(), "200", "200", "0.25", "2.0", &table::runs(20).to_string(), numpy_file.to_str().unwrap()];
    let numpy_ms = python("numpy_grid.py", &args).map(|out| out.trim().parse::<f64>().unwrap() * 1e3);
    if numpy_ms.is_some() {
        // The same work: numpy's twelve channels against ours, cell for cell.
        let theirs: Vec<f32> = bytemuck::pod_collect_to_vec(&std::fs::read(&numpy_file).unwrap());
        let ours = grid_points(&cloud, spec, 0.0, 2.0).unwrap();
        let differ = ours.data.iter().zip(&theirs).filter(|(a, b)| (*a - *b).abs() > 1e-4).count();
        let max_diff = ours.data.iter().zip(&theirs).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        println!("gridding: numpy's {} values against ours: {differ} differ by more than 1e-4 (max {max_diff:.2e})", theirs.len());
    }

    println!(
        "bag: {} GridMaps of 200x200x{}, {:.0} MiB on disk, written in {write_s:.2} s",
        frames(),
        irl_costmap::grid::CHANNELS.len(),
        bytes as f64 / 1048576.0
    );
    println!("{:<44} {:>14} {:>9} {:>14} {:>8}", "benchmark (median)", "irl_costmap", "peer", "", "speedup");
    row("bag read + decode, 1,000 grids", ours, rosbags, "rosbags", "s");
    row("bag read + decode + FeatureGrid (peer: decode only)", ours_features, rosbags, "rosbags", "s");
    row("gridding, 100k-point cloud -> 200x200", grid_ms, numpy_ms, "numpy", "ms");
}
