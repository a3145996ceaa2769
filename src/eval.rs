//! Evaluation metrics (DESIGN.md section 3): NLL of held-out demonstrations, the modified
//! Hausdorff distance of paths sampled from the policy, trajectory classification (held-out
//! demonstrations against synthetic collision trajectories, as a precision-recall curve), and,
//! where the simulator recorded ground truth, per-cell ROC AUC against the true lethal mask.

use crate::dataset::Sample;
use crate::grid::GridSpec;
use crate::mdp::{rasterize, DemoMdp, MdpConfig, MdpError};
use crate::model::ModelError;
use crate::pipeline::CostFunction;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalConfig {
    /// Paths sampled from the policy per demonstration for the MHD.
    pub mhd_samples: usize,
    /// Tries to find a collision trajectory per demonstration.
    pub collision_tries: usize,
    pub seed: u64,
    /// Radius around the vehicle (m) that counts as "inside" for the ground-truth AUC: the
    /// demonstration length.
    pub demo_radius: f32,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig { mhd_samples: 100, collision_tries: 200, seed: 0, demo_radius: 15.0 }
    }
}

/// A point of a precision-recall curve (positive class: traversable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrPoint {
    pub threshold: f32,
    pub precision: f32,
    pub recall: f32,
}

/// Every number of an evaluation, with its sample counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    pub model: String,
    pub nll_per_trajectory: f32,
    pub nll_per_step: f32,
    pub mhd_m: f32,
    pub pr_auc: f32,
    pub precision_at_90_recall: f32,
    pub gt_roc_auc_inside: Option<f32>,
    pub gt_roc_auc_outside: Option<f32>,
    pub n_demos: usize,
    pub n_collision_trajectories: usize,
    pub n_sampled_paths: usize,
    pub n_gt_cells_inside: usize,
    pub n_gt_cells_outside: usize,
    pub pr_curve: Vec<PrPoint>,
}

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Mdp(#[from] MdpError),
    #[error("no samples to evaluate")]
    Empty,
}

/// Modified Hausdorff distance (Dubuisson & Jain): the larger of the two mean closest-point
/// distances.
pub fn modified_hausdorff(a: &[(f32, f32)], b: &[(f32, f32)]) -> f32 {
    let mean_closest = |p: &[(f32, f32)], q: &[(f32, f32)]| {
        p.iter().map(|&(x, y)| q.iter().map(|&(u, v)| ((x - u).powi(2) + (y - v).powi(2)).sqrt()).fold(f32::INFINITY, f32::min)).sum::<f32>()
            / p.len().max(1) as f32
    };
    mean_closest(a, b).max(mean_closest(b, a))
}

/// The precision-recall curve of `positive` and `negative` scores (higher = more likely
/// positive), one point per distinct score.
pub fn pr_curve(positive: &[f32], negative: &[f32]) -> Vec<PrPoint> {
    let mut all: Vec<(f32, bool)> = positive.iter().map(|&s| (s, true)).chain(negative.iter().map(|&s| (s, false))).collect();
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut tp, mut fp) = (0usize, 0usize);
    let mut curve = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let threshold = all[i].0;
        while i < all.len() && all[i].0 == threshold {
            if all[i].1 { tp += 1 } else { fp += 1 }
            i += 1;
        }
        curve.push(PrPoint { threshold, precision: tp as f32 / (tp + fp) as f32, recall: tp as f32 / positive.len().max(1) as f32 });
    }
    curve
}

/// Area under the PR curve as average precision: sum over points of (recall step) x precision.
pub fn pr_auc(curve: &[PrPoint]) -> f32 {
    let mut prev = 0.0;
    curve.iter().map(|p| {
        let area = (p.recall - prev) * p.precision;
        prev = p.recall;
        area
    }).sum()
}

/// The best precision among the curve's points with recall of at least `recall`.
pub fn precision_at_recall(curve: &[PrPoint], recall: f32) -> f32 {
    curve.iter().filter(|p| p.recall >= recall - 1e-6).map(|p| p.precision).fold(0.0, f32::max)
}

/// ROC AUC of `scores` for `labels` (true = positive): the probability that a random positive
/// outscores a random negative, ties counting half. `None` without both classes.
pub fn roc_auc(scores: &[f32], labels: &[bool]) -> Option<f32> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let (mut rank_sum, mut i) = (0.0f64, 0);
    while i < order.len() {
        let mut j = i;
        while j < order.len() && scores[order[j]] == scores[order[i]] {
            j += 1;
        }
        let mid = (i + j + 1) as f64 / 2.0; // 1-based ranks i+1..=j share their mean
        rank_sum += order[i..j].iter().filter(|&&k| labels[k]).count() as f64 * mid;
        i = j;
    }
    let pos = labels.iter().filter(|&&l| l).count() as f64;
    let neg = labels.len() as f64 - pos;
    (pos > 0.0 && neg > 0.0).then(|| ((rank_sum - pos * (pos + 1.0) / 2.0) / (pos * neg)) as f32)
}

fn cell_center(spec: &GridSpec, k: usize) -> (f32, f32) {
    spec.cell_center(k / spec.cols, k % spec.cols)
}

/// A smooth trajectory of `length` metres from the vehicle that crosses a truly lethal cell:
/// arcs of random heading and curvature, the first that hits one. `None` if none does.
fn collision_trajectory(sample: &Sample, length: f32, tries: usize, rng: &mut impl Rng) -> Option<Vec<usize>> {
    let truth = sample.truth.as_ref()?;
    let spec = sample.features.spec;
    for _ in 0..tries {
        let (mut heading, curvature) = (rng.random_range(-1.6f32..1.6), rng.random_range(-0.15f32..0.15));
        let (mut x, mut y) = (0.0f32, 0.0f32);
        let step = spec.resolution * 0.5;
        let mut points = vec![(x, y)];
        let mut walked = 0.0;
        while walked < length {
            x += step * heading.cos();
            y += step * heading.sin();
            heading += curvature * step;
            walked += step;
            points.push((x, y));
        }
        let cells = rasterize(&points, &spec);
        if cells.len() > 1 && cells.iter().any(|&k| truth.data[k] == 100) {
            return Some(cells);
        }
    }
    None
}

/// Evaluates `source` on `samples` (which carry their ground truth when recorded).
pub fn evaluate(name: &str, source: &CostFunction, mdp: &MdpConfig, samples: &[&Sample], config: &EvalConfig) -> Result<EvalReport, EvalError> {
    if samples.is_empty() {
        return Err(EvalError::Empty);
    }
    struct PerDemo {
        nll: f32,
        steps: usize,
        mhd: f32,
        positive: f32,
        negative: Option<f32>,
        gt: Vec<(f32, bool, bool)>,
    }
    let per: Result<Vec<PerDemo>, EvalError> = samples
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let spec = s.features.spec;
            let cost = source.cost(&s.features)?;
            let window = DemoMdp::new(&cost, spec.rows, spec.cols, &s.demo, *mdp)?;
            let goal = *window.demo.last().expect("demos have two cells or more");
            let policy = window.mdp.policy(&window.mdp.soft_values(goal));
            let nll = policy.nll(&window.demo)?;
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ (i as u64).wrapping_mul(0x9e37_79b9));
            let demo_m: Vec<(f32, f32)> = s.demo.iter().map(|&k| cell_center(&spec, k)).collect();
            let max_steps = (mdp.svf_steps_per_demo_cell * s.demo.len() as f32).ceil() as usize;
            let mhd = (0..config.mhd_samples)
                .map(|_| {
                    let path: Vec<(f32, f32)> = policy.sample(window.demo[0], max_steps, &mut rng).iter().map(|&k| cell_center(&spec, window.window.global(k))).collect();
                    modified_hausdorff(&path, &demo_m)
                })
                .sum::<f32>()
                / config.mhd_samples.max(1) as f32;
            let max_cost = |cells: &[usize]| cells.iter().map(|&k| cost[k]).fold(0.0f32, f32::max);
            let length = demo_m.windows(2).map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt()).sum::<f32>();
            let negative = collision_trajectory(s, length, config.collision_tries, &mut rng).map(|t| 1.0 - max_cost(&t));
            let gt = match &s.truth {
                Some(truth) => (0..spec.cells())
                    .filter(|&k| truth.data[k] >= 0)
                    .map(|k| {
                        let (x, y) = cell_center(&spec, k);
                        (cost[k], truth.data[k] == 100, (x * x + y * y).sqrt() <= config.demo_radius)
                    })
                    .collect(),
                None => Vec::new(),
            };
            Ok(PerDemo { nll, steps: s.demo.len() - 1, mhd, positive: 1.0 - max_cost(&s.demo), negative, gt })
        })
        .collect();
    let per = per?;
    let n = per.len() as f32;
    let positives: Vec<f32> = per.iter().map(|p| p.positive).collect();
    let negatives: Vec<f32> = per.iter().filter_map(|p| p.negative).collect();
    let curve = pr_curve(&positives, &negatives);
    let auc_where = |inside: bool| {
        let (scores, labels): (Vec<f32>, Vec<bool>) = per.iter().flat_map(|p| p.gt.iter()).filter(|g| g.2 == inside).map(|g| (g.0, g.1)).unzip();
        (roc_auc(&scores, &labels), scores.len())
    };
    let ((auc_in, n_in), (auc_out, n_out)) = (auc_where(true), auc_where(false));
    Ok(EvalReport {
        model: name.to_string(),
        nll_per_trajectory: per.iter().map(|p| p.nll).sum::<f32>() / n,
        nll_per_step: per.iter().map(|p| p.nll).sum::<f32>() / per.iter().map(|p| p.steps).sum::<usize>() as f32,
        mhd_m: per.iter().map(|p| p.mhd).sum::<f32>() / n,
        pr_auc: pr_auc(&curve),
        precision_at_90_recall: precision_at_recall(&curve, 0.9),
        gt_roc_auc_inside: auc_in,
        gt_roc_auc_outside: auc_out,
        n_demos: per.len(),
        n_collision_trajectories: negatives.len(),
        n_sampled_paths: per.len() * config.mhd_samples,
        n_gt_cells_inside: n_in,
        n_gt_cells_outside: n_out,
        pr_curve: curve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mhd_of_a_path_with_itself_is_zero_and_symmetric() {
        let a = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.5)];
        let b = [(0.0, 1.0), (1.0, 1.0), (3.0, 1.0), (4.0, 2.0)];
        assert_eq!(modified_hausdorff(&a, &a), 0.0);
        assert_eq!(modified_hausdorff(&a, &b), modified_hausdorff(&b, &a));
        assert!(modified_hausdorff(&a, &b) > 0.5);
    }

    #[test]
    fn a_perfect_scorer_has_pr_auc_one() {
        let curve = pr_curve(&[0.9, 0.8, 0.95], &[0.1, 0.3]);
        assert_eq!(pr_auc(&curve), 1.0);
        assert_eq!(precision_at_recall(&curve, 0.9), 1.0);
        let worst = pr_curve(&[0.1, 0.2], &[0.8, 0.9]);
        assert!(pr_auc(&worst) < 0.5);
    }

    #[test]
    fn roc_auc_counts_ties_half() {
        assert_eq!(roc_auc(&[0.1, 0.9, 0.8, 0.2], &[false, true, true, false]), Some(1.0));
        assert_eq!(roc_auc(&[0.5, 0.5], &[true, false]), Some(0.5));
        assert_eq!(roc_auc(&[0.5], &[true]), None);
    }
}
