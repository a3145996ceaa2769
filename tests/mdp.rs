//! The MDP's invariants and its gradient, checked against the definitions of docs/design.md
//! section 3.

use irl_costmap::learn::demo::rasterize;
use irl_costmap::learn::mdp::{demo_visitation, GridMdp, MdpConfig, MdpError, ACTIONS};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

fn random_cost(rows: usize, cols: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..rows * cols).map(|_| rng.random::<f32>()).collect()
}

fn precise() -> MdpConfig {
    MdpConfig { vi_tolerance: 1e-6, vi_max_iters: 5000, svf_tolerance: 1e-7, svf_steps_per_demo_cell: 60.0, ..Default::default() }
}

/// A wandering 8-connected path from `start`, `steps` long, inside the grid.
fn wander(rows: usize, cols: usize, start: usize, steps: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut path = vec![start];
    while path.len() <= steps {
        let s = *path.last().unwrap();
        let (dr, dc, _) = ACTIONS[rng.random_range(0..8)];
        let (r, c) = ((s / cols) as i32 + dr, (s % cols) as i32 + dc);
        if r >= 0 && c >= 0 && r < rows as i32 && c < cols as i32 {
            let next = r as usize * cols + c as usize;
            if next != start {
                path.push(next);
            }
        }
    }
    // The goal is absorbing: end at the first visit of the last cell.
    let first = path.iter().position(|c| Some(c) == path.last()).unwrap();
    path.truncate(first + 1);
    path
}

#[test]
fn every_policy_row_sums_to_one() {
    let (rows, cols) = (30, 40);
    let mdp = GridMdp::new(&random_cost(rows, cols, 1), rows, cols, MdpConfig::default()).unwrap();
    let values = mdp.soft_values(17 * cols + 5);
    assert!(values.converged, "{} sweeps", values.sweeps);
    let policy = mdp.policy(&values);
    for s in 0..rows * cols {
        let sum: f32 = (0..8).map(|a| policy.probs[a][s]).sum();
        if s == values.goal {
            assert_eq!(sum, 0.0, "the goal absorbs");
        } else {
            assert!((sum - 1.0).abs() < 1e-5, "row {s} sums to {sum}");
        }
    }
    // No action leaves the grid: corner (0,0) can only go right, down-right or down.
    assert_eq!((policy.probs[0][0], policy.probs[1][0], policy.probs[3][0]), (0.0, 0.0, 0.0));
}

#[test]
fn nll_step_by_step_equals_v_start_minus_demo_reward() {
    let (rows, cols) = (25, 25);
    let mdp = GridMdp::new(&random_cost(rows, cols, 2), rows, cols, precise()).unwrap();
    for seed in 0..5 {
        let path = wander(rows, cols, 12 * cols + 12, 40, seed);
        let values = mdp.soft_values(*path.last().unwrap());
        let step_by_step = mdp.nll(&values, &path).unwrap();
        let telescoped = values.values[path[0]] - mdp.path_reward(&path);
        assert!((step_by_step - telescoped).abs() < 1e-3 * telescoped.abs().max(1.0), "{step_by_step} vs {telescoped}");
        assert!(step_by_step > 0.0);
    }
}

#[test]
fn a_demonstration_the_policy_all_but_rules_out_has_a_finite_nll() {
    // At alpha 50 a diagonal step deep inside a block of cost 1 has ln pi near -125 (below f32's
    // smallest probability, e^-103.3): its f32 probability is 0, and the NLL must still be
    // V(start) - R(demo), not infinite.
    let (rows, cols) = (41, 41);
    let mut cost = vec![0.0f32; rows * cols];
    for r in 12..29 {
        cost[r * cols + 12..r * cols + 29].fill(1.0);
    }
    let config = MdpConfig { alpha: 50.0, ..precise() };
    let mdp = GridMdp::new(&cost, rows, cols, config).unwrap();
    let path: Vec<usize> = (5..36).map(|i| i * cols + i).collect();
    let values = mdp.soft_values(*path.last().unwrap());
    let policy = mdp.policy(&values);
    let ruled_out = path.windows(2).filter(|w| policy.probs[policy.action(w[0], w[1]).unwrap()][w[0]] == 0.0).count();
    assert!(ruled_out > 0, "the case needs a step whose f32 probability is 0");
    let nll = mdp.nll(&values, &path).unwrap();
    let telescoped = values.values[path[0]] - mdp.path_reward(&path);
    assert!(nll.is_finite() && (nll - telescoped).abs() < 1e-3 * telescoped.abs(), "{nll} vs {telescoped}");
}

#[test]
fn on_a_uniform_cost_the_most_likely_path_is_a_shortest_path() {
    let (rows, cols) = (20, 30);
    let mdp = GridMdp::new(&vec![0.3; rows * cols], rows, cols, MdpConfig::default()).unwrap();
    let (start, goal) = (3 * cols + 2, 15 * cols + 27);
    let policy = mdp.policy(&mdp.soft_values(goal));
    let (mut s, mut length) = (start, 0.0f32);
    while s != goal {
        let a = (0..8).max_by(|&a, &b| policy.probs[a][s].total_cmp(&policy.probs[b][s])).unwrap();
        let (dr, dc, len) = ACTIONS[a];
        s = ((s / cols) as i32 + dr) as usize * cols + ((s % cols) as i32 + dc) as usize;
        length += len;
        assert!(length < 100.0, "the greedy path must reach the goal");
    }
    // Octile distance from (3, 2) to (15, 27): 12 diagonal + 13 straight steps.
    let octile = 12.0 * std::f32::consts::SQRT_2 + 13.0;
    assert!((length - octile).abs() < 1e-4, "greedy length {length}, shortest {octile}");
}

#[test]
fn visitation_mass_adds_up_every_step() {
    let (rows, cols) = (30, 30);
    let mdp = GridMdp::new(&random_cost(rows, cols, 3), rows, cols, MdpConfig::default()).unwrap();
    let policy = mdp.policy(&mdp.soft_values(25 * cols + 20));
    let visits = policy.visitation(4 * cols + 3, 400, 0.0);
    for (step, (a, l)) in visits.absorbed.iter().zip(&visits.left).enumerate() {
        assert!((a + l - 1.0).abs() < 1e-4, "step {step}: absorbed {a} + left {l}");
    }
    assert!(*visits.absorbed.last().unwrap() > 0.999, "the goal absorbs nearly everything");
    assert!(visits.absorbed.windows(2).all(|w| w[1] >= w[0]));
}

#[test]
fn a_demonstration_through_its_goal_is_an_error_not_an_infinite_nll() {
    let mdp = GridMdp::new(&[0.5; 16], 4, 4, MdpConfig::default()).unwrap();
    let err = mdp.demo_nll(&[0, 5, 6, 5]).unwrap_err();
    assert_eq!(err, MdpError::GoalRevisited(5));
}

#[test]
fn a_jump_after_a_step_the_goal_is_unreachable_from_is_still_an_error() {
    // One downward sweep toward the bottom row reaches only the two rows next to the goal, so
    // the first step from row 0 has no reachable successor: its NLL is infinite, and the jump
    // after it must still be reported.
    let config = MdpConfig { vi_max_iters: 1, ..Default::default() };
    let mdp = GridMdp::new(&[0.5; 100], 10, 10, config).unwrap();
    let values = mdp.soft_values(95);
    assert_eq!(values.values[1], f32::NEG_INFINITY, "the case needs an unreached state");
    let down_then_along: Vec<usize> = (0..10).map(|r| r * 10).chain(91..=95).collect();
    assert_eq!(mdp.nll(&values, &down_then_along).unwrap(), f32::INFINITY);
    assert_eq!(mdp.nll(&values, &[0, 1, 3, 95]).unwrap_err(), MdpError::NotAdjacent { from: 1, to: 3 });
}

#[test]
fn a_beta_that_breaks_convergence_is_rejected() {
    let config = MdpConfig { beta: 1.5, ..Default::default() };
    let err = GridMdp::new(&[0.0; 4], 2, 2, config).unwrap_err();
    assert!(matches!(err, MdpError::Divergent { .. }), "{err}");
    assert!(err.to_string().contains("beta > 1.78"));
    assert!(MdpConfig { beta: 1.8, ..Default::default() }.validate().is_ok());
    assert!(GridMdp::new(&[0.0, f32::NAN, 0.0, 0.0], 2, 2, MdpConfig::default()).is_err());
}

#[test]
fn irl_gradient_matches_finite_differences_of_the_nll() {
    let (rows, cols) = (8, 9);
    let cost = random_cost(rows, cols, 4);
    let config = MdpConfig { alpha: 2.0, ..precise() };
    let path = wander(rows, cols, 2 * cols + 1, 9, 7);
    let loss = GridMdp::new(&cost, rows, cols, config).unwrap().demo_loss(&path).unwrap();
    let nll = |c: &[f32]| GridMdp::new(c, rows, cols, config).unwrap().demo_loss(&path).unwrap().nll as f64;
    let h = 1e-2f32;
    for s in [0, 5, 2 * cols + 2, 3 * cols + 4, path[4], *path.last().unwrap(), rows * cols - 1] {
        let (mut up, mut down) = (cost.clone(), cost.clone());
        up[s] += h;
        down[s] -= h;
        let fd = (nll(&up) - nll(&down)) / (2.0 * h as f64);
        let g = loss.grad[s] as f64;
        assert!((fd - g).abs() < 2e-2 * g.abs().max(0.05), "cell {s}: analytic {g}, finite difference {fd}");
    }
}

#[test]
fn a_hidden_cost_is_recovered_from_demonstrations_sampled_under_it() {
    let (rows, cols) = (16, 16);
    // Two expensive blobs on a cheap floor.
    let hidden: Vec<f32> = (0..rows * cols)
        .map(|k| {
            let (r, c) = ((k / cols) as f32, (k % cols) as f32);
            let blob = |cr: f32, cc: f32, s: f32| (-((r - cr).powi(2) + (c - cc).powi(2)) / (2.0 * s * s)).exp();
            (0.1 + 0.85 * (blob(5.0, 5.0, 2.5) + blob(11.0, 10.0, 2.0))).min(1.0)
        })
        .collect();
    let config = MdpConfig { alpha: 4.0, ..Default::default() };
    let truth = GridMdp::new(&hidden, rows, cols, config).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut demos = Vec::new();
    while demos.len() < 800 {
        let (start, goal) = (rng.random_range(0..rows * cols), rng.random_range(0..rows * cols));
        if start == goal {
            continue;
        }
        let policy = truth.policy(&truth.soft_values(goal));
        demos.push(policy.sample(start, 400, &mut rng));
    }
    // Learn one logit per cell, c = sigmoid(theta), by gradient descent on the mean NLL.
    let mut theta = vec![0.0f32; rows * cols];
    for _ in 0..40 {
        let cost: Vec<f32> = theta.iter().map(|t| 1.0 / (1.0 + (-t).exp())).collect();
        let mdp = GridMdp::new(&cost, rows, cols, config).unwrap();
        let grad = demos
            .par_iter()
            .map(|demo| mdp.demo_loss(demo).unwrap().grad)
            .reduce(|| vec![0.0f32; rows * cols], |a, b| a.iter().zip(&b).map(|(x, y)| x + y).collect());
        for ((t, g), c) in theta.iter_mut().zip(&grad).zip(&cost) {
            *t -= 4.0 * g / demos.len() as f32 * c * (1.0 - c);
        }
    }
    let learned: Vec<f32> = theta.iter().map(|t| 1.0 / (1.0 + (-t).exp())).collect();
    let corr = pearson(&learned, &hidden);
    assert!(corr > 0.9, "correlation of learned and hidden cost {corr}");
}

fn pearson(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len() as f32;
    let (ma, mb) = (a.iter().sum::<f32>() / n, b.iter().sum::<f32>() / n);
    let cov: f32 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let (va, vb): (f32, f32) = (a.iter().map(|x| (x - ma).powi(2)).sum(), b.iter().map(|y| (y - mb).powi(2)).sum());
    cov / (va * vb).sqrt()
}

#[test]
fn sampled_paths_reach_the_goal_and_demos_rasterise_8_connected() {
    let (rows, cols) = (20, 20);
    let mdp = GridMdp::new(&random_cost(rows, cols, 5), rows, cols, MdpConfig::default()).unwrap();
    let policy = mdp.policy(&mdp.soft_values(15 * cols + 15));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..20 {
        let path = policy.sample(2 * cols + 3, 1000, &mut rng);
        assert_eq!(*path.last().unwrap(), 15 * cols + 15);
        assert!(path.windows(2).all(|w| policy.action(w[0], w[1]).is_some()));
    }
    let spec = irl_costmap::grid::GridSpec { rows: 20, cols: 20, resolution: 0.5 };
    let cells = rasterize(&[(0.1, 0.1), (3.0, 1.2), (3.1, 1.3), (-2.0, 4.0), (40.0, 0.0)], &spec);
    assert_eq!(cells[0], 10 * 20 + 10);
    assert!(cells.windows(2).all(|w| policy.action(w[0], w[1]).is_some()), "8-connected: {cells:?}");
    let mu = demo_visitation(&cells, 20, 20);
    assert_eq!(mu[cells[0]], 0.0, "the start is not entered");
    let length: f32 = cells.windows(2).map(|w| ACTIONS[policy.action(w[0], w[1]).unwrap()].2).sum();
    assert!((mu.iter().sum::<f32>() - length).abs() < 1e-5, "mu_D adds up the step lengths");
}

/// The MDP solved on each demonstration's window (the default margin) against the whole grid,
/// on real samples (simulated city, stairs and bollard drives, read back from their bags) under
/// the manual prior's costs and the shipped model's: the NLL and the gradient inside the
/// window agree to 1e-3, and the whole grid's gradient outside the window is below 1e-3 too.
#[test]
fn the_demonstration_window_solves_real_samples_as_the_whole_grid() {
    use irl_costmap::learn::dataset::DatasetConfig;
    use irl_costmap::learn::mdp::DemoMdp;
    use irl_costmap::sim::{Scene, SimConfig};
    let dir = tempfile::tempdir().unwrap();
    let config = DatasetConfig { sample_period: 2.5, ..Default::default() };
    let samples: Vec<_> = [Scene::City, Scene::Stairs, Scene::Bollards]
        .into_iter()
        .flat_map(|scene| SimConfig { scene, seed: 21, duration: 30.0, drivers: 1, ..Default::default() }.run(dir.path(), &|| {}).unwrap())
        .flat_map(|bag| config.load_drive(&bag).unwrap().samples)
        .collect();
    assert!(samples.len() >= 6, "{} samples", samples.len());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = irl_costmap::model::CostModel::load(&root.join("models/shipped.safetensors"), &irl_costmap::device()).unwrap();
    let prior = irl_costmap::prior::PriorConfig::default();
    let windowed = MdpConfig::default();
    let whole = MdpConfig { window_margin_cells: None, ..windowed };
    let worst = samples
        .par_iter()
        .flat_map(|s| [prior.cost(&s.features), model.cost(&s.features).unwrap()].map(|cost| (s, cost)))
        .map(|(s, cost)| {
            let spec = s.features.spec;
            let part = DemoMdp::new(&cost, spec.rows, spec.cols, &s.demo, windowed).unwrap();
            assert!(part.window.rows * part.window.cols < spec.cells(), "the window is smaller than the grid");
            let (a, b) = (part.loss().unwrap(), DemoMdp::new(&cost, spec.rows, spec.cols, &s.demo, whole).unwrap().loss().unwrap());
            let inside = |k: usize| part.window.contains(k);
            let grad_in = (0..spec.cells()).filter(|&k| inside(k)).map(|k| (a.grad[k] - b.grad[k]).abs()).fold(0.0f32, f32::max);
            let grad_out = (0..spec.cells()).filter(|&k| !inside(k)).map(|k| b.grad[k].abs()).fold(0.0f32, f32::max);
            ((a.nll - b.nll).abs(), grad_in, grad_out)
        })
        .reduce(|| (0.0, 0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1), x.2.max(y.2)));
    eprintln!(
        "{} samples: NLL differs by at most {:e}, gradient inside by {:e}, outside the whole grid's is at most {:e}",
        samples.len(),
        worst.0,
        worst.1,
        worst.2
    );
    assert!(worst.0 < 1e-3 && worst.1 < 1e-3 && worst.2 < 1e-3, "{worst:?}");
}
