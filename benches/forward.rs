//! The shipped network's forward pass at 128, 200 and 400 cells a side: the plain-Rust
//! inference path (what the node runs), burn flex, and PyTorch CPU on the same weights and the
//! same input, in one run; the outputs are compared too.
//!
//!     cargo bench --bench forward      (the peer runs when `import torch` works)

#[path = "common/table.rs"]
mod table;

use burn::tensor::{Tensor, TensorData};
use irl_costmap::model::{CostModel, CpuNet};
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
        (0..RUNS)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

fn main() {
    let model_file = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/models/city_pretrained.safetensors"));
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
        let input: Vec<f32> = (0..7 * n * n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut ours = Vec::new();
        let plain = time_ms(|| ours = CpuNet::new(&model.net).forward(&input, n, n));
        let x = Tensor::<4>::from_data(TensorData::new(input.clone(), [1, 7, n, n]), &device);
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
            .args([n.to_string(), n.to_string(), RUNS.to_string()])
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
}
