//! Soft value iteration + policy + forward pass (the MEDIRL inner loop) for one 200x200
//! demonstration, against a vectorised numpy implementation of the same definitions, in one
//! run. Also: a batch of demonstrations in parallel (how training runs it).
//!
//!     cargo bench --bench mdp

#[path = "common/table.rs"]
mod table;

use irl_costmap::learn::mdp::{GridMdp, MdpConfig};
use rayon::prelude::*;
use std::process::Command;
use std::time::Instant;

const N: usize = 200;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // A smooth cost landscape and a 60-cell demonstration through it.
    let cost: Vec<f32> = (0..N * N)
        .map(|k| {
            let (r, c) = ((k / N) as f32, (k % N) as f32);
            0.5 + 0.5 * ((r * 0.07).sin() * (c * 0.05).cos())
        })
        .collect();
    let path: Vec<usize> = (0..60).map(|i| (100 + i / 2) * N + 100 + i).collect();
    let config = MdpConfig::default();
    let mdp = GridMdp::new(&cost, N, N, config).unwrap();

    let mut loss = mdp.demo_loss(&path).unwrap();
    let ours = median(
        (0..table::runs(7))
            .map(|_| {
                let start = Instant::now();
                loss = mdp.demo_loss(&path).unwrap();
                start.elapsed().as_secs_f64()
            })
            .collect(),
    );
    let time = |f: &mut dyn FnMut()| {
        median(
            (0..table::runs(5))
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        )
    };
    let goal = *path.last().unwrap();
    let values = mdp.soft_values(goal);
    let policy = mdp.policy(&values);
    let vi_ms = time(&mut || {
        std::hint::black_box(mdp.soft_values(goal));
    });
    let policy_ms = time(&mut || {
        std::hint::black_box(mdp.policy(&values));
    });
    let svf_ms = time(&mut || {
        std::hint::black_box(policy.visitation(path[0], 240, config.svf_tolerance));
    });
    let svf_steps = policy.visitation(path[0], 240, config.svf_tolerance).left.len();
    let batch = 16;
    let start = Instant::now();
    let _: Vec<_> = (0..batch).into_par_iter().map(|_| mdp.demo_loss(&path).unwrap().nll).collect();
    let per_demo_batched = start.elapsed().as_secs_f64() / batch as f64;

    let dir = tempfile::tempdir().unwrap();
    let (cost_file, path_file) = (dir.path().join("cost.f32"), dir.path().join("path.u32"));
    std::fs::write(&cost_file, bytemuck::cast_slice::<f32, u8>(&cost)).unwrap();
    let path32: Vec<u32> = path.iter().map(|&p| p as u32).collect();
    std::fs::write(&path_file, bytemuck::cast_slice::<u32, u8>(&path32)).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers/numpy_mdp.py");
    let n = N.to_string();
    let peer = Command::new("python3")
        .args([
            script,
            cost_file.to_str().unwrap(),
            &n,
            &n,
            path_file.to_str().unwrap(),
            &config.alpha.to_string(),
            &config.beta.to_string(),
            &table::runs(3).to_string(),
        ])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());

    println!("soft VI + policy + SVF, 200x200, one 60-cell demo (alpha {}, beta {}):", config.alpha, config.beta);
    println!(
        "  irl_costmap  {:>8.1} ms  ({} sweeps, NLL {:.4}); {:.1} ms a demo when 16 run in parallel",
        ours * 1e3,
        loss.sweeps,
        loss.nll,
        per_demo_batched * 1e3
    );
    println!("  of which: soft VI {vi_ms:.1} ms, policy {policy_ms:.1} ms, forward pass {svf_ms:.1} ms ({svf_steps} steps)");
    match peer {
        Some(line) => {
            let f: Vec<&str> = line.split_whitespace().collect();
            let secs: f64 = f[0].parse().unwrap();
            println!("  numpy        {:>8.1} ms  ({} sweeps, NLL {})  -> {:.1}x", secs * 1e3, f[2], f[1], secs / ours);
            table::timed("soft VI + policy + SVF, one 200x200 demo", table::secs(ours), Some(("numpy", table::secs(secs))));
        }
        None => {
            println!("  numpy        n/a (python3 with numpy not available)");
            table::timed("soft VI + policy + SVF, one 200x200 demo", table::secs(ours), None);
        }
    }
}
