//! Training speed, against PyTorch CPU on the same network in the same run:
//! - one training step of the MS-FCN (forward, loss = sum(c * g), backward, Adam with weight
//!   decay) at 200x200, at batch 1 and at the training batch: our CPU trainer (plain-Rust
//!   passes, burn's Adam) and, once, burn flex autodiff (the GPU path's code on the CPU);
//! - one whole MEDIRL training sample (forward, the MDP on the demonstration's window,
//!   backward, the optimiser's share) on the real samples of a shipped bag, amortised over a
//!   batch, as `costmap_train train` runs it.
//!
//! Ours and the peer alternate over several rounds; medians of each round, then the median
//! and the spread of the rounds (this shared machine is noisy).
//!
//!     cargo bench --bench train_step      (the peer runs when `import torch` works)

#[path = "common/table.rs"]
mod table;

use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Distribution, Tensor};
use irl_costmap::learn::dataset::{DatasetConfig, Sample};
use irl_costmap::learn::train::TrainConfig;
use irl_costmap::model::{CostModel, CpuNet, MsFcn, MsFcnConfig, NetGradients};
use irl_costmap::sim::SimConfig;
use std::process::Command;
use std::time::Instant;

const ROWS: usize = 200;
const COLS: usize = 200;
const ROUNDS: usize = 3;
const RUNS: usize = 7;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// "median (min-max)" of per-round medians, in ms.
fn spread(v: &[f64]) -> String {
    let (lo, hi) = v.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    format!("{:.1} ms ({:.1}-{:.1})", median(v.to_vec()) * 1e3, lo * 1e3, hi * 1e3)
}

/// PyTorch's (forward, train step) medians at `batch`, or `None` without torch.
fn pytorch(batch: usize, config: &MsFcnConfig) -> Option<(f64, f64)> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/torch_msfcn.py");
    let out = Command::new("python3")
        .args([script, "step"])
        .args([ROWS, COLS, config.width, config.in_channels, table::runs(RUNS), batch].map(|n| n.to_string()))
        .output()
        .ok()?;
    let v: Vec<f64> = String::from_utf8_lossy(&out.stdout).split_whitespace().filter_map(|v| v.parse().ok()).collect();
    (out.status.success() && v.len() == 2).then(|| (v[0], v[1]))
}

/// One step of the CPU trainer on `inputs` (normalised, one per sample) with fixed `g`.
fn plain_step(net: MsFcn, optim: &mut ModuleOptimizer, inputs: &[Vec<f32>], g: &[f32]) -> MsFcn {
    let cpu = CpuNet::new(&net);
    let mut grads = NetGradients::zeros(&cpu);
    for x in inputs {
        let pass = cpu.forward_pass(x, None, ROWS, COLS);
        cpu.backward(&pass, g, &mut grads);
    }
    let grads = net.gradients_params(&grads, 1.0 / inputs.len() as f32);
    optim.step(1e-3, net, grads)
}

fn main() {
    let config = MsFcnConfig::default();
    let batch = TrainConfig::default().batch_size;
    let device = irl_costmap::device().autodiff();
    device.seed(0);
    let adam = || AdamConfig::new().with_weight_decay(Some(WeightDecayConfig::new(1e-5))).init();
    let x = Tensor::<4>::random([batch, config.in_channels, ROWS, COLS], Distribution::Normal(0.0, 1.0), &device);
    let g = Tensor::<4>::random([1, 1, ROWS, COLS], Distribution::Normal(0.0, 1.0), &device);
    let inputs: Vec<Vec<f32>> = (0..batch).map(|b| x.clone().slice(b..b + 1).into_data().try_to_vec::<f32>().unwrap()).collect();
    let g_cells = g.clone().into_data().try_to_vec::<f32>().unwrap();

    let (mut net, mut optim) = (config.init(&device), adam());
    let (mut ours, mut peer) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
    for _ in 0..table::runs(ROUNDS) {
        for (k, b) in [1, batch].into_iter().enumerate() {
            ours[k].push(time(table::runs(RUNS), || net = plain_step(net.clone(), &mut optim, &inputs[..b], &g_cells)));
            if let Some((_, step)) = pytorch(b, &config) {
                peer[k].push(step);
            }
        }
    }
    // burn flex autodiff at batch 1, once (it is slow).
    let mut flex_net = config.init(&device);
    let mut flex_optim = adam();
    let x1 = x.clone().slice(0..1);
    let flex = time(table::runs(3), || {
        let loss = (flex_net.forward(x1.clone()) * g.clone()).sum();
        let grads = GradientsParams::from_grads(loss.backward(), &flex_net);
        flex_net = flex_optim.step(1e-3, flex_net.clone(), grads);
    });

    println!(
        "MS-FCN (width {}, {:?}), {ROWS}x{COLS}, train step = forward + backward + Adam; per-round medians of {RUNS}, {ROUNDS} rounds:",
        config.width, config.activation
    );
    for (k, b) in [1, batch].into_iter().enumerate() {
        let pt = if peer[k].is_empty() { "PyTorch not installed".to_string() } else { format!("PyTorch CPU {}", spread(&peer[k])) };
        println!("  batch {b:>2}: ours {}   {pt}", spread(&ours[k]));
        let what = format!("training step, 200x200, batch {b}");
        table::timed(
            &what,
            table::secs(median(ours[k].clone())),
            (!peer[k].is_empty()).then(|| ("PyTorch", table::secs(median(peer[k].clone())))),
        );
    }
    println!("  batch  1: burn flex autodiff {:.1} ms", flex * 1e3);
    table::timed(
        "training step, 200x200, batch 1, ours vs burn flex autodiff",
        table::secs(median(ours[0].clone())),
        Some(("burn flex", table::secs(flex))),
    );

    // A whole MEDIRL sample on real data: the shipped model on the samples of a simulated
    // 60 s city drive (seed 31, never trained on), read back from its bag.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    // Quick mode: the shortest drive with a 15 m demonstration ahead of some frames, one batch.
    let (duration, most_batches) = if table::quick() { (24.0, 1) } else { (60.0, usize::MAX) };
    let bags = SimConfig { seed: 31, duration, drivers: 1, ..Default::default() }.run(dir.path(), &|| {}).unwrap();
    let drive = DatasetConfig { sample_period: 0.5, ..Default::default() }.load_drive(&bags[0]).unwrap();
    let inference = irl_costmap::device().autodiff();
    let mut model = CostModel::load(&root.join("models/shipped.safetensors"), &inference).unwrap();
    let train = TrainConfig::default();
    let mut optim = adam();
    let samples: Vec<&Sample> = drive.samples.iter().collect();
    let batches: Vec<&[&Sample]> = samples.chunks(batch).filter(|b| b.len() == batch).take(most_batches).collect();
    assert!(!batches.is_empty(), "a drive of {duration} s gave {} samples", samples.len());
    let start = Instant::now();
    for b in &batches {
        let (net, _) = irl_costmap::learn::train::medirl_step(&model, &mut optim, b, &train, None).unwrap();
        model.net = net;
    }
    let per_sample = start.elapsed().as_secs_f64() / (batches.len() * batch) as f64;
    println!("  one whole MEDIRL sample (forward, MDP on its window, backward, Adam's share), batch {batch}, {} samples of a city drive: {:.1} ms", batches.len() * batch, per_sample * 1e3);
    table::figure(
        &format!("one whole MEDIRL training sample, batch {batch}, 2 cores"),
        &format!("{:.1} ms ({:.0} samples/s)", per_sample * 1e3, 1.0 / per_sample),
    );
}
