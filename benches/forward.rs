//! The shipped network's forward pass at 128, 200 and 400 cells a side: the plain-Rust
//! inference path (what the node runs), burn flex, and PyTorch CPU on the same weights and the
//! same input, in one run; then the rest of a sample-bag frame, its costs made into the
//! OccupancyGrid and Nav2's raw costmap, with and without range offsets, against numpy. The
//! outputs are compared too.
//!
//!     cargo bench --bench forward      (the peer runs when `import torch` works)

#[path = "common/table.rs"]
mod table;

use burn::tensor::{Tensor, TensorData};
use irl_costmap::bag::BagReader;
use irl_costmap::grid::{channel, FeatureGrid};
use irl_costmap::model::{CostModel, CpuNet, RangeOffsets};
use irl_costmap::msgs::grid_map_msgs::GridMap;
use irl_costmap::pipeline::OutputConfig;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const RUNS: usize = 15;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_ms(mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..table::runs(RUNS))
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

fn main() {
    let model_file = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models/shipped.safetensors"));
    let device = irl_costmap::device();
    let model = CostModel::load(model_file, &device).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/torch_msfcn.py");
    println!(
        "MS-FCN forward, the shipped model ({:?}, width {}), batch 1, medians of {RUNS}:",
        model.header.net.activation, model.header.net.width
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for n in [128, 200, 400] {
        let input: Vec<f32> = (0..model.header.net.in_channels * n * n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut ours = Vec::new();
        let plain = time_ms(|| ours = CpuNet::new(&model.net).forward(&input, None, n, n));
        let x = Tensor::<4>::from_data(TensorData::new(input.clone(), [1, model.header.net.in_channels, n, n]), &device);
        let burn = time_ms(|| {
            std::hint::black_box(model.net.forward(x.clone()).into_data());
        });
        table::timed(
            &format!("model forward {n}x{n}, vs burn flex"),
            table::secs(plain / 1e3),
            Some(("burn flex", table::secs(burn / 1e3))),
        );
        let (input_file, output_file) = (dir.path().join("x.f32"), dir.path().join("y.f32"));
        std::fs::write(&input_file, bytemuck::cast_slice::<f32, u8>(&input)).unwrap();
        let peer = Command::new("python3")
            .arg(script)
            .arg("forward")
            .arg(model_file)
            .arg(&input_file)
            .args([n.to_string(), n.to_string(), table::runs(RUNS).to_string()])
            .arg(&output_file)
            .output()
            .ok()
            .filter(|o| o.status.success());
        match peer {
            Some(out) => {
                let torch_ms = String::from_utf8_lossy(&out.stdout).trim().parse::<f64>().unwrap() * 1e3;
                let theirs: Vec<f32> = bytemuck::pod_collect_to_vec(&std::fs::read(&output_file).unwrap());
                let diff = ours.iter().zip(&theirs).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
                println!("  {n}x{n}: plain Rust {plain:.1} ms, burn flex {burn:.1} ms, PyTorch {torch_ms:.1} ms: ours/PyTorch {:.2}, max |difference| {diff:.1e}", plain / torch_ms);
                table::timed(
                    &format!("model forward {n}x{n} (max diff {diff:.0e})"),
                    table::secs(plain / 1e3),
                    Some(("PyTorch", table::secs(torch_ms / 1e3))),
                );
            }
            None => {
                println!("  {n}x{n}: plain Rust {plain:.1} ms, burn flex {burn:.1} ms (PyTorch not installed)");
                table::timed(&format!("model forward {n}x{n}"), table::secs(plain / 1e3), None);
            }
        }
    }
    publishing(&model, &mut rng, dir.path());
}

/// A frame of the sample bag's -> its OccupancyGrid and raw costmap, with the shipped model's
/// costs and levels, without range offsets and with a table of them (random ones, so that
/// every band and sector differs).
fn publishing(model: &CostModel, rng: &mut impl Rng, dir: &Path) {
    let bag = BagReader::open(concat!(env!("CARGO_MANIFEST_DIR"), "/bags/city_s7_d00")).unwrap();
    let message = bag.messages(&["/lidar/grid"]).nth(15).unwrap().unwrap();
    let grid = FeatureGrid::from_grid_map(&message.decode::<GridMap>().unwrap(), &irl_costmap::grid::channel::ALL).unwrap();
    let cost = model.cost(&grid).unwrap();
    let (spec, threshold, free) = (grid.spec, model.header.threshold, model.header.free_level);
    let mut offsets = RangeOffsets::default();
    offsets.0.iter_mut().flatten().for_each(|o| *o = rng.random_range(-0.03..0.03));
    let none = OutputConfig { threshold, free_level: free, range_offsets: RangeOffsets::default(), ..OutputConfig::default() };
    for (what, output) in [("without range offsets", none), ("with range offsets", OutputConfig { range_offsets: offsets, ..none })] {
        let mut ours = (Vec::new(), Vec::new());
        let time = time_ms(|| ours = (output.occupancy_grid(&grid, &cost).data, output.nav2_costmap(&grid, &cost).data));
        let file = |name: &str, values: &[f32]| {
            let path = dir.join(name);
            std::fs::write(&path, bytemuck::cast_slice::<f32, u8>(values)).unwrap();
            path
        };
        let inputs = [
            file("cost.f32", &cost),
            file("observed.f32", grid.channel(channel::OBSERVED)),
            file("offsets.f32", output.range_offsets.0.as_flattened()),
        ];
        let out = dir.join("published.i8");
        let peer = Command::new("python3")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/numpy_publish.py"))
            .args(&inputs)
            .args([spec.rows, spec.cols].map(|n| n.to_string()))
            .args([spec.resolution, threshold, free, output.trust_radius, output.footprint_radius].map(|v| v.to_string()))
            .arg(table::runs(RUNS).to_string())
            .arg(&out)
            .output()
            .ok()
            .filter(|o| o.status.success());
        let label = format!("publish {}x{} {what}", spec.rows, spec.cols);
        match peer {
            Some(run) => {
                let numpy_ms = String::from_utf8_lossy(&run.stdout).trim().parse::<f64>().unwrap() * 1e3;
                let theirs = std::fs::read(&out).unwrap();
                let (occupancy, raw) = theirs.split_at(spec.cells());
                let differ = ours.0.iter().zip(occupancy).filter(|(a, b)| **a as u8 != **b).count()
                    + ours.1.iter().zip(raw).filter(|(a, b)| a != b).count();
                println!("  {label}: ours {time:.2} ms, numpy {numpy_ms:.2} ms, {differ} of {} values differ", 2 * spec.cells());
                table::timed(
                    &format!("{label} ({differ} values differ)"),
                    table::secs(time / 1e3),
                    Some(("numpy", table::secs(numpy_ms / 1e3))),
                );
            }
            None => table::timed(&label, table::secs(time / 1e3), None),
        }
    }
}
