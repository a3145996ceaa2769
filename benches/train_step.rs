//! The network's forward pass and one MEDIRL training step (forward, loss = sum(c * g),
//! backward, Adam with weight decay; batch 1, 200x200) in burn `flex`, against PyTorch CPU on
//! the same architecture, in one run.
//!
//!     cargo bench --bench train_step      (the peer runs when `import torch` works)

#[path = "common/table.rs"]
mod table;

use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Distribution, Tensor};
use irl_costmap::model::MsFcnConfig;
use std::process::Command;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let (rows, cols, runs) = (200, 200, 9);
    let config = MsFcnConfig::default();
    let device = irl_costmap::device().autodiff();
    device.seed(0);
    let mut net = config.init(&device);
    let mut optim = AdamConfig::new().with_weight_decay(Some(WeightDecayConfig::new(1e-5))).init();
    let x = Tensor::<4>::random([1, config.in_channels, rows, cols], Distribution::Normal(0.0, 1.0), &device);
    let g = Tensor::<4>::random([1, 1, rows, cols], Distribution::Normal(0.0, 1.0), &device);

    let inference = irl_costmap::device();
    let eval_net = config.init(&inference);
    let x_eval = Tensor::<4>::random([1, config.in_channels, rows, cols], Distribution::Normal(0.0, 1.0), &inference);
    let mut fwd = Vec::new();
    let mut step = Vec::new();
    for _ in 0..runs {
        let t = Instant::now();
        std::hint::black_box(eval_net.forward(x_eval.clone()).into_data());
        fwd.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let loss = (net.forward(x.clone()) * g.clone()).sum();
        let grads = GradientsParams::from_grads(loss.backward(), &net);
        net = optim.step(1e-3, net, grads);
        std::hint::black_box(&net);
        step.push(t.elapsed().as_secs_f64());
    }
    let (ours_fwd, ours_step) = (median(fwd), median(step));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/torch_msfcn.py");
    let peer = Command::new("python3")
        .args([script, "step", &rows.to_string(), &cols.to_string(), &config.width.to_string(), &runs.to_string()])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).split_whitespace().map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>());
    println!("MS-FCN (width {}, {:?}), batch 1, {rows}x{cols}, medians of {runs}:", config.width, config.activation);
    match peer {
        Some(p) => {
            println!("  forward      burn flex {:>7.1} ms   PyTorch CPU {:>7.1} ms   burn/PyTorch {:.2}", ours_fwd * 1e3, p[0] * 1e3, ours_fwd / p[0]);
            println!("  train step   burn flex {:>7.1} ms   PyTorch CPU {:>7.1} ms   burn/PyTorch {:.2}", ours_step * 1e3, p[1] * 1e3, ours_step / p[1]);
            table::timed("training step (burn flex), 200x200, batch 1", table::secs(ours_step), Some(("PyTorch", table::secs(p[1]))));
        }
        None => {
            println!("  forward      burn flex {:>7.1} ms   (PyTorch not installed)", ours_fwd * 1e3);
            println!("  train step   burn flex {:>7.1} ms", ours_step * 1e3);
            table::timed("training step (burn flex), 200x200, batch 1", table::secs(ours_step), None);
        }
    }
}
