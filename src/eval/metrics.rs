//! Evaluation metrics (docs/design.md section 3): NLL of held-out demonstrations, the modified
//! Hausdorff distance of paths sampled from the policy, trajectory classification (held-out
//! demonstrations against synthetic collision trajectories, as a precision-recall curve), and,
//! where the simulator recorded ground truth, per-cell ROC AUC against the true lethal mask.

use crate::eval::plan::{judge, DemoPlan, PlanSummary, PlanTruth};
use crate::grid::{distance_transform, range, GridSpec};
use crate::learn::dataset::Sample;
use crate::learn::demo::rasterize;
use crate::learn::mdp::{DemoMdp, MdpConfig, MdpError};
use crate::model::ModelError;
use crate::msgs::nav_msgs::occupancy::LETHAL;
use crate::pipeline::{CostFunction, OutputConfig};
use crate::topics::CornerCase;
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

/// The kinds of synthetic collision trajectory (the negatives of the trajectory
/// classification): each a smooth arc from the vehicle of the demonstration's length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NegativeKind {
    /// Crosses any truly lethal cell.
    Collision,
    /// Touches the truly lethal region with one or two cells only: an arc that grazes an
    /// obstacle, as a careless driver would.
    Graze,
    /// Crosses a cell of a lethal corner case (stairs, grass, bollard core).
    CornerCase,
}

impl NegativeKind {
    pub const ALL: [NegativeKind; 3] = [NegativeKind::Collision, NegativeKind::Graze, NegativeKind::CornerCase];

    pub fn name(self) -> &'static str {
        match self {
            NegativeKind::Collision => "collision",
            NegativeKind::Graze => "graze",
            NegativeKind::CornerCase => "corner case",
        }
    }
}

/// The trajectory classification against one kind of negative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    pub kind: NegativeKind,
    pub negatives: usize,
    pub pr_auc: f32,
    pub precision_at_90_recall: f32,
    pub pr_curve: Vec<PrPoint>,
}

/// The 5th and 95th percentiles of a model's costs on observed cells: how far its map spreads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub p5: f32,
    pub p95: f32,
}

/// What the node publishes with the model's threshold and free level on the observed cells
/// within `demo_radius` of the vehicle, against the ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Published {
    pub truly_lethal_cells: usize,
    pub truly_free_cells: usize,
    /// Share of the truly lethal cells published lethal (100).
    pub lethal_of_truly_lethal: f32,
    /// Share of the truly free cells published lethal.
    pub lethal_of_truly_free: f32,
    /// Median published value (0..100) of the truly free cells.
    pub median_of_truly_free: f32,
}

/// Where the truly free cells' clearance bands start (m to the nearest truly lethal cell); each
/// band runs to the next start, the last one without end.
pub const CLEARANCE_BANDS_M: [f32; 5] = [0.0, 0.5, 1.0, 2.0, 4.0];

/// Where the truly lethal cells' depth bands start (m to the nearest truly free cell); each
/// band runs to the next start, the last one without end. The truth inflates every obstacle by
/// 0.45 m, so the first band is mostly pavement to the lidar, the obstacle's own cells deeper.
pub const DEPTH_BANDS_M: [f32; 4] = [0.0, 0.5, 1.0, 2.0];

/// The clearance (m) from which a truly free cell counts for
/// [`EvalReport::gt_roc_auc_inside_clear`].
pub const CLEAR_OF_LETHAL_M: f32 = 1.0;

/// The observed cells within the demonstration radius of one kind whose distance to the other
/// kind lies in one band. Free cells by clearance (to the nearest truly lethal cell): the margins
/// drivers keep from obstacles are free in the truth but costly to a driver, so this shows where
/// a model's ranking against the truth and the drivers' preferences part. Lethal cells by depth
/// (to the nearest truly free cell): whether a model's lethal region is the truth's inflation
/// or only the obstacles the lidar sees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DistanceBand {
    /// The band's start (m); it ends at the next band's.
    pub from_m: f32,
    pub cells: usize,
    pub mean_cost: f32,
    /// Share of the band's cells published lethal.
    pub lethal_share: f32,
}

/// The truth cells within the demonstration radius of one kind (truly lethal or free) that the
/// lidar saw, or did not: how many, and their mean cost. An unobserved cell's input is empty, so
/// only its context can rank it; this shows how much of the ranking is left to context.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellGroup {
    pub lethal: bool,
    pub observed: bool,
    pub cells: usize,
    pub mean_cost: f32,
}

/// The groups of [`EvalReport::inside_by_observation`], (lethal, observed), in their order.
pub const OBSERVATION_GROUPS: [(bool, bool); 4] = [(true, true), (true, false), (false, true), (false, false)];

/// How often one corner case is stepped on, over the demonstrations whose MDP window holds some
/// of its cells: by the drivers, and by the paths sampled from the model's policy (the MHD's).
/// MEDIRL's gradient on a cell's cost is alpha (mu_D - E[mu]): where both shares are near 0 the
/// demonstrations no longer say what the case's cells cost, and they keep what the network's
/// generalisation gave them. Every path starts at the vehicle, so a case under it (an underpass
/// floor, a bollard's surroundings) counts for the drivers and the policy alike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseSteps {
    pub case: String,
    /// Demonstrations whose window holds a cell of the case.
    pub demos: usize,
    /// Share of them that step on one of its cells.
    pub demos_stepping: Option<f32>,
    /// Share of their policy's sampled paths that do.
    pub policy_stepping: Option<f32>,
    /// Share of them whose plan on the published map does (a plan not found steps on nothing;
    /// none in reports that predate plans).
    #[serde(default)]
    pub plans_stepping: Option<f32>,
}

/// Every number of an evaluation, with its sample counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    pub model: String,
    pub nll_per_trajectory: f32,
    pub nll_per_step: f32,
    pub mhd_m: f32,
    /// Against collision trajectories ([`NegativeKind::Collision`]).
    pub pr_auc: f32,
    pub precision_at_90_recall: f32,
    pub gt_roc_auc_inside: Option<f32>,
    pub gt_roc_auc_outside: Option<f32>,
    /// The ground-truth ROC AUC inside with the truly free cells closer than
    /// [`CLEAR_OF_LETHAL_M`] to a truly lethal one left out: the ranking beyond obstacles'
    /// margins.
    #[serde(default)]
    pub gt_roc_auc_inside_clear: Option<f32>,
    /// The ground-truth ROC AUC over the observed cells inside only: what the lidar saw.
    #[serde(default)]
    pub gt_roc_auc_inside_observed: Option<f32>,
    /// The ground-truth ROC AUC over the unobserved cells inside only: what context ranks.
    #[serde(default)]
    pub gt_roc_auc_inside_unobserved: Option<f32>,
    /// The truth cells inside, lethal and free, observed and not (in the order of
    /// [`OBSERVATION_GROUPS`]; groups without cells left out).
    #[serde(default)]
    pub inside_by_observation: Vec<CellGroup>,
    /// The truly free observed cells within the demonstration radius by clearance
    /// ([`CLEARANCE_BANDS_M`]; bands without cells left out).
    #[serde(default)]
    pub free_by_clearance: Vec<DistanceBand>,
    /// The truly lethal observed cells within the demonstration radius by depth
    /// ([`DEPTH_BANDS_M`]; bands without cells left out).
    #[serde(default)]
    pub lethal_by_depth: Vec<DistanceBand>,
    pub cost_spread: Option<Spread>,
    pub published: Option<Published>,
    pub n_demos: usize,
    /// How many demonstrations step on a cell the node would publish lethal: ways the drivers
    /// took that a planner given this map would refuse (none in reports that predate it).
    #[serde(default)]
    pub n_demos_crossing_lethal: Option<usize>,
    /// How many demonstrations step on a truly lethal cell themselves (the drivers brush the
    /// lethal region's rim, the obstacles inflated by the vehicle's half width): a planner
    /// would refuse those on a perfect map too (none without ground truth).
    #[serde(default)]
    pub n_demos_on_truly_lethal: Option<usize>,
    /// Per corner case, how often the drivers and the policy step on it ([`CornerCase::ALL`]'s
    /// order; none without corner-case labels or in reports that predate it).
    #[serde(default)]
    pub case_steps: Vec<CaseSteps>,
    pub n_collision_trajectories: usize,
    pub n_sampled_paths: usize,
    pub n_gt_cells_inside: usize,
    pub n_gt_cells_outside: usize,
    pub pr_curve: Vec<PrPoint>,
    /// The classification per kind of negative.
    pub classification: Vec<Classification>,
    /// Per demonstration, in sample order: the NLL and the MHD (paired comparisons).
    pub demo_nll: Vec<f32>,
    pub demo_mhd: Vec<f32>,
    /// Per demonstration, in sample order: the plan on the published map (none in reports that
    /// predate plans).
    #[serde(default)]
    pub demo_plans: Vec<DemoPlan>,
}

/// A mean and its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    pub mean: f32,
    pub lo: f32,
    pub hi: f32,
}

impl Interval {
    pub fn excludes_zero(&self) -> bool {
        self.lo > 0.0 || self.hi < 0.0
    }
}

/// The mean of the paired differences `a[i] - b[i]` with its 95 % percentile-bootstrap
/// interval: `resamples` resamplings of the pairs with replacement.
pub fn paired_bootstrap(a: &[f32], b: &[f32], resamples: usize, seed: u64) -> Interval {
    assert_eq!(a.len(), b.len(), "paired samples");
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (*x - *y) as f64).collect();
    let n = d.len();
    let mean = d.iter().sum::<f64>() / n.max(1) as f64;
    if n == 0 {
        return Interval { mean: f32::NAN, lo: f32::NAN, hi: f32::NAN };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples.max(1)).map(|_| (0..n).map(|_| d[rng.random_range(0..n)]).sum::<f64>() / n as f64).collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (means.len() - 1) as f64).round() as usize).min(means.len() - 1)] as f32;
    Interval { mean: mean as f32, lo: at(0.025), hi: at(0.975) }
}

impl EvalReport {
    /// The headline numbers in one line, as `costmap_train eval` prints them.
    pub fn summary(&self) -> String {
        let opt = |v: Option<f32>| v.map_or("n/a".to_string(), |v| format!("{v:.3}"));
        let count = |n: Option<usize>| n.map_or("n/a".to_string(), |n| n.to_string());
        format!(
            "{}: {} demos; NLL {:.2} per trajectory ({:.3} per step), MHD {:.2} m, PR AUC {:.3}, precision@90%recall {:.3} ({} collision trajectories), GT ROC AUC inside {} ({} with the free cells under {CLEAR_OF_LETHAL_M} m from lethal left out) / outside {}; {} of the demos step on a cell published lethal ({} on a truly lethal one)",
            self.model,
            self.n_demos,
            self.nll_per_trajectory,
            self.nll_per_step,
            self.mhd_m,
            self.pr_auc,
            self.precision_at_90_recall,
            self.n_collision_trajectories,
            opt(self.gt_roc_auc_inside),
            opt(self.gt_roc_auc_inside_clear),
            opt(self.gt_roc_auc_outside),
            count(self.n_demos_crossing_lethal),
            count(self.n_demos_on_truly_lethal),
        ) + &self.plans().map_or(String::new(), |p| format!("; plans on the published map: {}", p.describe()))
    }

    /// The plans on the published maps, as shares (none in reports that predate them).
    pub fn plans(&self) -> Option<PlanSummary> {
        (!self.demo_plans.is_empty()).then(|| PlanSummary::of(&self.demo_plans))
    }

    /// The share of the demonstrations that step on a cell published lethal.
    pub fn crossing_share(&self) -> Option<f32> {
        self.n_demos_crossing_lethal.map(|n| n as f32 / self.n_demos as f32)
    }

    /// The group of [`EvalReport::inside_by_observation`] of truly `lethal` (or free) cells the
    /// lidar `observed` (or did not); none without such cells.
    pub fn inside_group(&self, lethal: bool, observed: bool) -> Option<CellGroup> {
        self.inside_by_observation.iter().find(|g| (g.lethal, g.observed) == (lethal, observed)).copied()
    }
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
        p.iter()
            .map(|&(x, y)| q.iter().map(|&(u, v)| ((x - u).powi(2) + (y - v).powi(2)).sqrt()).fold(f32::INFINITY, f32::min))
            .sum::<f32>()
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
            if all[i].1 {
                tp += 1
            } else {
                fp += 1
            }
            i += 1;
        }
        curve.push(PrPoint { threshold, precision: tp as f32 / (tp + fp) as f32, recall: tp as f32 / positive.len().max(1) as f32 });
    }
    curve
}

/// Area under the PR curve as average precision: sum over points of (recall step) x precision.
pub fn pr_auc(curve: &[PrPoint]) -> f32 {
    let mut prev = 0.0;
    curve
        .iter()
        .map(|p| {
            let area = (p.recall - prev) * p.precision;
            prev = p.recall;
            area
        })
        .sum()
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

/// A smooth trajectory of `length` metres from the vehicle of the given kind. `None` if none
/// qualifies (or the sample lacks the ground truth the kind needs).
fn negative_trajectory(sample: &Sample, kind: NegativeKind, length: f32, tries: usize, rng: &mut impl Rng) -> Option<Vec<usize>> {
    let truth = sample.truth.as_ref()?;
    let corner_cases = sample.corner_cases.as_ref();
    if kind == NegativeKind::CornerCase && corner_cases.is_none() {
        return None;
    }
    arc_from_vehicle(sample.features.spec, length, tries, rng, |cells| {
        let lethal = cells.iter().filter(|&&k| truth.data[k] == LETHAL).count();
        match kind {
            NegativeKind::Collision => lethal > 0,
            NegativeKind::Graze => (1..=2).contains(&lethal),
            NegativeKind::CornerCase => {
                let labels = &corner_cases.expect("checked above").data;
                cells.iter().any(|&k| CornerCase::from_code(labels[k]).lethal())
            }
        }
    })
}

/// How far the sample's demonstration goes (m), cell centre to cell centre: the length of its
/// negatives.
pub(crate) fn demo_length(sample: &Sample) -> f32 {
    let spec = sample.features.spec;
    let points: Vec<(f32, f32)> = sample.demo.iter().map(|&k| spec.center_of(k)).collect();
    points.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum()
}

/// The cells of a smooth arc of `length` metres from the vehicle (random heading and
/// curvature), the first of `tries` whose cells satisfy `qualifies`.
pub(crate) fn arc_from_vehicle(
    spec: GridSpec,
    length: f32,
    tries: usize,
    rng: &mut impl Rng,
    qualifies: impl Fn(&[usize]) -> bool,
) -> Option<Vec<usize>> {
    let step = spec.resolution * 0.5;
    for _ in 0..tries {
        let (mut heading, curvature) = (rng.random_range(-1.6f32..1.6), rng.random_range(-0.15f32..0.15));
        let (mut x, mut y) = (0.0f32, 0.0f32);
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
        if cells.len() > 1 && qualifies(&cells) {
            return Some(cells);
        }
    }
    None
}

/// A cell with ground truth: its cost, whether it is truly lethal, where it lies, whether it
/// was observed.
#[derive(Debug, Clone, Copy)]
struct TruthCell {
    cost: f32,
    lethal: bool,
    /// Where it lies in the vehicle's frame (m).
    position: (f32, f32),
    observed: bool,
    /// Distance (m) to the nearest truly lethal cell (0 for a lethal one).
    clearance: f32,
    /// Distance (m) to the nearest truly free cell (0 for a free one).
    depth: f32,
}

impl TruthCell {
    /// Its distance from the vehicle (m).
    fn distance(&self) -> f32 {
        range(self.position.0, self.position.1)
    }
}

/// The median of `values` (the upper one of an even count), if any.
pub fn median(mut values: Vec<f32>) -> Option<f32> {
    let mid = values.len() / 2;
    (!values.is_empty()).then(|| *values.select_nth_unstable_by(mid, f32::total_cmp).1)
}

/// The `q` quantile of sorted `values`.
fn quantile(sorted: &[f32], q: f32) -> f32 {
    sorted[((q * (sorted.len() - 1) as f32).round() as usize).min(sorted.len() - 1)]
}

/// The share of `cells` the node would publish lethal.
fn lethal_share(cells: &[&TruthCell], output: &OutputConfig) -> f32 {
    cells.iter().filter(|c| output.observed_value(c.cost, c.position) == LETHAL).count() as f32 / cells.len() as f32
}

/// The observed truth cells within `demo_radius`, truly lethal and truly free: the cells what
/// the node publishes is judged on.
fn near_observed<'a>(cells: impl Iterator<Item = &'a TruthCell>, demo_radius: f32) -> (Vec<&'a TruthCell>, Vec<&'a TruthCell>) {
    cells.filter(|c| c.distance() <= demo_radius && c.observed).partition(|c| c.lethal)
}

/// The cells within `demo_radius` by truth and observation ([`EvalReport::inside_by_observation`]).
fn by_observation<'a, I: Iterator<Item = &'a TruthCell>>(cells: impl Fn() -> I, demo_radius: f32) -> Vec<CellGroup> {
    OBSERVATION_GROUPS
        .into_iter()
        .filter_map(|(lethal, observed)| {
            let costs = cells().filter(|c| c.distance() <= demo_radius && c.lethal == lethal && c.observed == observed);
            let (n, sum) = costs.fold((0usize, 0.0f64), |(n, sum), c| (n + 1, sum + c.cost as f64));
            (n > 0).then(|| CellGroup { lethal, observed, cells: n, mean_cost: (sum / n as f64) as f32 })
        })
        .collect()
}

/// What the node would publish on the truly `lethal` and truly `free` cells.
fn published(lethal: &[&TruthCell], free: &[&TruthCell], output: &OutputConfig) -> Option<Published> {
    if lethal.is_empty() || free.is_empty() {
        return None;
    }
    let share = |cells: &[&TruthCell]| lethal_share(cells, output);
    Some(Published {
        truly_lethal_cells: lethal.len(),
        truly_free_cells: free.len(),
        lethal_of_truly_lethal: share(lethal),
        lethal_of_truly_free: share(free),
        median_of_truly_free: median(free.iter().map(|c| output.observed_value(c.cost, c.position) as f32).collect()).unwrap_or(f32::NAN),
    })
}

/// Where the band of `bands` starting at `from_m` ends: the next band's start (none for the
/// last).
pub fn band_end(bands: &[f32], from_m: f32) -> Option<f32> {
    bands.iter().copied().find(|&start| start > from_m)
}

/// `cells` by the bands of `bands` that their `distance` falls in.
fn by_distance(cells: &[&TruthCell], bands: &[f32], distance: fn(&TruthCell) -> f32, output: &OutputConfig) -> Vec<DistanceBand> {
    bands
        .iter()
        .filter_map(|&from_m| {
            let to = band_end(bands, from_m);
            let band: Vec<&TruthCell> =
                cells.iter().copied().filter(|&c| distance(c) >= from_m && to.is_none_or(|to| distance(c) < to)).collect();
            (!band.is_empty()).then(|| DistanceBand {
                from_m,
                cells: band.len(),
                mean_cost: band.iter().map(|c| c.cost).sum::<f32>() / band.len() as f32,
                lethal_share: lethal_share(&band, output),
            })
        })
        .collect()
}

/// One demonstration's numbers.
struct DemoEvaluation {
    nll: f32,
    steps: usize,
    mhd: f32,
    /// The demonstration's classification score (1 - its costliest cell).
    positive: f32,
    negatives: Vec<(NegativeKind, f32)>,
    truth: Vec<TruthCell>,
    observed_costs: Vec<f32>,
    crosses_lethal: bool,
    /// Whether it steps on a truly lethal cell (none without ground truth).
    on_truly_lethal: Option<bool>,
    /// With corner-case labels: the cases its window holds and the demonstration steps on.
    cases: Option<DemoCases>,
    /// The plan a planner makes on the published map, judged against the truth.
    plan: DemoPlan,
}

/// The corner cases of one demonstration, as sets of [`CornerCase`] codes (bit `1 << code`).
#[derive(Debug, Clone, Copy)]
struct DemoCases {
    in_window: u8,
    stepped: u8,
    /// Per code, how many of the policy's sampled paths step on the case.
    policy_paths: [u32; 8],
    /// The cases the plan on the published map steps on (none if it found no way).
    planned: u8,
}

/// The set of corner cases (bit `1 << code`) that `cells` step on.
fn cases_of(cells: impl Iterator<Item = usize>, labels: &[i8]) -> u8 {
    cells.fold(0, |set, k| set | 1 << (CornerCase::from_code(labels[k]) as u8)) & !1
}

/// Evaluates `source` on demonstration `index` of the set, `sample`.
fn evaluate_demo(
    index: usize,
    sample: &Sample,
    source: &CostFunction,
    mdp: &MdpConfig,
    config: &EvalConfig,
) -> Result<DemoEvaluation, EvalError> {
    let spec = sample.features.spec;
    let cost = source.cost(&sample.features)?;
    let window = DemoMdp::new(&cost, spec.rows, spec.cols, &sample.demo, *mdp)?;
    let goal = *window.demo.last().expect("demos have two cells or more");
    let values = window.mdp.soft_values(goal);
    let nll = window.mdp.nll(&values, &window.demo)?;
    let policy = window.mdp.policy(&values);
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ (index as u64).wrapping_mul(0x9e37_79b9));
    let demo_m: Vec<(f32, f32)> = sample.demo.iter().map(|&k| spec.center_of(k)).collect();
    let labels = sample.corner_cases.as_ref().map(|c| c.data.as_slice());
    let mut cases = labels.map(|labels| DemoCases {
        in_window: cases_of((0..window.window.rows * window.window.cols).map(|k| window.window.global(k)), labels),
        stepped: cases_of(sample.demo.iter().copied(), labels),
        policy_paths: [0; 8],
        planned: 0,
    });
    // MHD: the mean over paths sampled from the policy, from the start to the goal.
    let max_steps = (mdp.svf_steps_per_demo_cell * sample.demo.len() as f32).ceil() as usize;
    let mhd = (0..config.mhd_samples)
        .map(|_| {
            let cells: Vec<usize> = policy.sample(window.demo[0], max_steps, &mut rng).iter().map(|&k| window.window.global(k)).collect();
            if let (Some(cases), Some(labels)) = (cases.as_mut(), labels) {
                let stepped = cases_of(cells.iter().copied(), labels);
                (0..8).filter(|code| stepped & 1 << code != 0).for_each(|code| cases.policy_paths[code] += 1);
            }
            let path: Vec<(f32, f32)> = cells.iter().map(|&k| spec.center_of(k)).collect();
            modified_hausdorff(&path, &demo_m)
        })
        .sum::<f32>()
        / config.mhd_samples.max(1) as f32;
    let max_cost = |cells: &[usize]| cells.iter().map(|&k| cost[k]).fold(0.0f32, f32::max);
    let length = demo_length(sample);
    let negatives = NegativeKind::ALL
        .iter()
        .filter_map(|&kind| negative_trajectory(sample, kind, length, config.collision_tries, &mut rng).map(|t| (kind, 1.0 - max_cost(&t))))
        .collect();
    let observed = sample.features.channel(crate::grid::channel::OBSERVED);
    let observed_costs = (0..spec.cells()).filter(|&k| observed[k] > 0.0).map(|k| cost[k]).collect();
    let output = source.output();
    let truth = TruthMaps::of(sample);
    let plan_truth = sample.truth.as_ref().zip(truth.as_ref()).map(|(values, maps)| PlanTruth {
        values: &values.data,
        lethal: &maps.lethal,
        depth_m: &maps.depth_m,
    });
    let (plan, planned) = judge(&output.occupancy_grid(&sample.features, &cost).data, spec, &sample.demo, plan_truth.as_ref());
    if let (Some(cases), Some(labels), Some(planned)) = (cases.as_mut(), labels, planned) {
        cases.planned = cases_of(planned.cells.into_iter(), labels);
    }
    Ok(DemoEvaluation {
        nll,
        steps: sample.demo.len() - 1,
        mhd,
        positive: 1.0 - max_cost(&sample.demo),
        negatives,
        truth: truth_cells(sample, truth.as_ref(), &cost),
        observed_costs,
        crosses_lethal: sample.demo.iter().any(|&k| output.published_value(&sample.features, &cost, k) == LETHAL),
        on_truly_lethal: sample.truth.as_ref().map(|truth| sample.demo.iter().any(|&k| truth.data[k] == LETHAL)),
        cases,
        plan,
    })
}

/// Per corner case, the shares of [`CaseSteps`] over the demonstrations that carry labels.
fn case_steps(demos: &[DemoEvaluation], paths_per_demo: usize) -> Vec<CaseSteps> {
    let labelled: Vec<DemoCases> = demos.iter().filter_map(|d| d.cases).collect();
    if labelled.is_empty() {
        return Vec::new();
    }
    CornerCase::ALL
        .iter()
        .map(|&case| {
            let bit = 1u8 << case as u8;
            let near: Vec<&DemoCases> = labelled.iter().filter(|d| d.in_window & bit != 0).collect();
            let n = near.len();
            let share = |count: f32, of: usize| (of > 0).then(|| count / of as f32);
            CaseSteps {
                case: case.name().to_string(),
                demos: n,
                demos_stepping: share(near.iter().filter(|d| d.stepped & bit != 0).count() as f32, n),
                policy_stepping: share(near.iter().map(|d| d.policy_paths[case as usize] as f32).sum(), n * paths_per_demo),
                plans_stepping: share(near.iter().filter(|d| d.planned & bit != 0).count() as f32, n),
            }
        })
        .collect()
}

/// A sample's ground truth as the metrics read it: which cells are truly lethal, and per cell
/// the distance (m) to the nearest truly lethal cell (clearance) and truly free one (depth).
struct TruthMaps {
    lethal: Vec<bool>,
    clearance_m: Vec<f32>,
    depth_m: Vec<f32>,
}

impl TruthMaps {
    fn of(sample: &Sample) -> Option<TruthMaps> {
        let truth = sample.truth.as_ref()?;
        let spec = sample.features.spec;
        let lethal: Vec<bool> = truth.data.iter().map(|&t| t == LETHAL).collect();
        let free: Vec<bool> = truth.data.iter().map(|&t| t == 0).collect();
        let metres = |cells: Vec<f32>| cells.into_iter().map(|d| d * spec.resolution).collect();
        let (clearance_m, depth_m) =
            (metres(distance_transform(&lethal, spec.rows, spec.cols)), metres(distance_transform(&free, spec.rows, spec.cols)));
        Some(TruthMaps { lethal, clearance_m, depth_m })
    }
}

/// The cells of `sample` with ground truth (none without), with their `cost`.
fn truth_cells(sample: &Sample, maps: Option<&TruthMaps>, cost: &[f32]) -> Vec<TruthCell> {
    let (Some(truth), Some(maps)) = (&sample.truth, maps) else { return Vec::new() };
    let spec = sample.features.spec;
    let observed = sample.features.channel(crate::grid::channel::OBSERVED);
    (0..spec.cells())
        .filter(|&k| truth.data[k] >= 0)
        .map(|k| TruthCell {
            cost: cost[k],
            lethal: maps.lethal[k],
            position: spec.center_of(k),
            observed: observed[k] > 0.0,
            clearance: maps.clearance_m[k],
            depth: maps.depth_m[k],
        })
        .collect()
}

/// The demonstrations against each kind of negative trajectory.
fn classifications(demos: &[DemoEvaluation]) -> Vec<Classification> {
    let positives: Vec<f32> = demos.iter().map(|d| d.positive).collect();
    NegativeKind::ALL
        .iter()
        .map(|&kind| {
            let negatives: Vec<f32> =
                demos.iter().flat_map(|d| d.negatives.iter()).filter(|(k, _)| *k == kind).map(|(_, score)| *score).collect();
            let curve = pr_curve(&positives, &negatives);
            Classification {
                kind,
                negatives: negatives.len(),
                pr_auc: pr_auc(&curve),
                precision_at_90_recall: precision_at_recall(&curve, 0.9),
                pr_curve: curve,
            }
        })
        .collect()
}

/// The MDP `source` is evaluated under: a model's own (the one it was trained with), the
/// configured `manual` one for the prior.
pub fn mdp_of(source: &CostFunction, manual: MdpConfig) -> MdpConfig {
    match source {
        CostFunction::Manual(_) => manual,
        CostFunction::Model(model) => model.header.mdp,
    }
}

/// Evaluates `source` on `samples` (which carry their ground truth when recorded).
pub fn evaluate(
    name: &str,
    source: &CostFunction,
    mdp: &MdpConfig,
    samples: &[&Sample],
    config: &EvalConfig,
) -> Result<EvalReport, EvalError> {
    let mut demos = Demos::default();
    demos.add(source, mdp, samples, config)?;
    demos.report(name, source, config)
}

/// The per-demonstration evaluations of samples given a batch at a time (a drive's, say, so
/// that only one drive's samples need be in memory); [`Demos::report`] sums them up as
/// [`evaluate`] of all the samples at once would, number for number.
#[derive(Default)]
pub struct Demos {
    demos: Vec<DemoEvaluation>,
}

impl Demos {
    /// Evaluates `source` on the next `samples`, numbered after those before them (a sample's
    /// number seeds its sampled paths).
    pub fn add(&mut self, source: &CostFunction, mdp: &MdpConfig, samples: &[&Sample], config: &EvalConfig) -> Result<(), EvalError> {
        let first = self.demos.len();
        let demos = samples
            .par_iter()
            .enumerate()
            .map(|(i, s)| evaluate_demo(first + i, s, source, mdp, config))
            .collect::<Result<Vec<DemoEvaluation>, EvalError>>()?;
        self.demos.extend(demos);
        Ok(())
    }

    /// The report of every demonstration added.
    pub fn report(&self, name: &str, source: &CostFunction, config: &EvalConfig) -> Result<EvalReport, EvalError> {
        let demos = &self.demos;
        if demos.is_empty() {
            return Err(EvalError::Empty);
        }
        let n = demos.len() as f32;
        let classification = classifications(demos);
        // Every demonstration's cells, read where they are: a copy of them all would double the
        // memory an evaluation of many drives takes.
        let truth = || demos.iter().flat_map(|d| d.truth.iter());
        let auc_where = |keep: &dyn Fn(&TruthCell) -> bool| {
            let (scores, labels): (Vec<f32>, Vec<bool>) = truth().filter(|c| keep(c)).map(|c| (c.cost, c.lethal)).unzip();
            (roc_auc(&scores, &labels), scores.len())
        };
        let inside = |c: &TruthCell| c.distance() <= config.demo_radius;
        let ((auc_in, n_in), (auc_out, n_out)) = (auc_where(&inside), auc_where(&|c| !inside(c)));
        let (auc_in_clear, _) = auc_where(&|c| inside(c) && (c.lethal || c.clearance >= CLEAR_OF_LETHAL_M));
        let (auc_in_observed, _) = auc_where(&|c| inside(c) && c.observed);
        let (auc_in_unobserved, _) = auc_where(&|c| inside(c) && !c.observed);
        let output = source.output();
        let (near_lethal, near_free) = near_observed(truth(), config.demo_radius);
        let mut observed_costs: Vec<f32> = demos.iter().flat_map(|d| d.observed_costs.iter().copied()).collect();
        observed_costs.sort_by(f32::total_cmp);
        let cost_spread =
            (!observed_costs.is_empty()).then(|| Spread { p5: quantile(&observed_costs, 0.05), p95: quantile(&observed_costs, 0.95) });
        let collision = &classification[0];
        Ok(EvalReport {
            model: name.to_string(),
            nll_per_trajectory: demos.iter().map(|d| d.nll).sum::<f32>() / n,
            nll_per_step: demos.iter().map(|d| d.nll).sum::<f32>() / demos.iter().map(|d| d.steps).sum::<usize>() as f32,
            mhd_m: demos.iter().map(|d| d.mhd).sum::<f32>() / n,
            pr_auc: collision.pr_auc,
            precision_at_90_recall: collision.precision_at_90_recall,
            gt_roc_auc_inside: auc_in,
            gt_roc_auc_outside: auc_out,
            gt_roc_auc_inside_clear: auc_in_clear,
            gt_roc_auc_inside_observed: auc_in_observed,
            gt_roc_auc_inside_unobserved: auc_in_unobserved,
            inside_by_observation: by_observation(truth, config.demo_radius),
            free_by_clearance: by_distance(&near_free, &CLEARANCE_BANDS_M, |c| c.clearance, &output),
            lethal_by_depth: by_distance(&near_lethal, &DEPTH_BANDS_M, |c| c.depth, &output),
            cost_spread,
            published: published(&near_lethal, &near_free, &output),
            n_demos: demos.len(),
            n_demos_crossing_lethal: Some(demos.iter().filter(|d| d.crosses_lethal).count()),
            n_demos_on_truly_lethal: demos.iter().map(|d| d.on_truly_lethal.map(usize::from)).sum(),
            case_steps: case_steps(demos, config.mhd_samples),
            n_collision_trajectories: collision.negatives,
            n_sampled_paths: demos.len() * config.mhd_samples,
            n_gt_cells_inside: n_in,
            n_gt_cells_outside: n_out,
            pr_curve: collision.pr_curve.clone(),
            demo_nll: demos.iter().map(|d| d.nll).collect(),
            demo_mhd: demos.iter().map(|d| d.mhd).collect(),
            demo_plans: demos.iter().map(|d| d.plan).collect(),
            classification,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 41 x 41 grid of 0.25 m: a truly lethal wall 2 to 2.5 m ahead across y in [-1, 1] m,
    /// and a lethal corner case (a patch of grass) 2 to 3 m to the left.
    fn walled_sample() -> Sample {
        use crate::msgs::nav_msgs::OccupancyGrid;
        let spec = GridSpec { rows: 41, cols: 41, resolution: 0.25 };
        let features = crate::grid::FeatureGrid::empty(Default::default(), spec);
        let mut truth = OccupancyGrid { data: vec![0; spec.cells()], ..Default::default() };
        let mut corners = truth.clone();
        for k in 0..spec.cells() {
            let (x, y) = spec.center_of(k);
            if (2.0..2.5).contains(&x) && y.abs() < 1.0 {
                truth.data[k] = LETHAL;
            }
            if (2.0..3.0).contains(&y) && x.abs() < 1.0 {
                corners.data[k] = CornerCase::Grass as i8;
            }
        }
        Sample { features, demo: vec![], demo_path: vec![], truth: Some(truth), corner_cases: Some(corners) }
    }

    #[test]
    fn each_kind_of_negative_is_what_its_definition_says() {
        let sample = walled_sample();
        let spec = sample.features.spec;
        let truth = &sample.truth.as_ref().unwrap().data;
        let corners = &sample.corner_cases.as_ref().unwrap().data;
        let vehicle = spec.rows / 2 * spec.cols + spec.cols / 2;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for kind in NegativeKind::ALL {
            let mut found = 0;
            for _ in 0..40 {
                let Some(arc) = negative_trajectory(&sample, kind, 4.0, 50, &mut rng) else { continue };
                found += 1;
                assert_eq!(arc[0], vehicle, "{kind:?}: from the vehicle");
                let lethal = arc.iter().filter(|&&k| truth[k] == LETHAL).count();
                let corner = arc.iter().any(|&k| CornerCase::from_code(corners[k]).lethal());
                match kind {
                    NegativeKind::Collision => assert!(lethal > 0, "a collision crosses the lethal region"),
                    NegativeKind::Graze => assert!((1..=2).contains(&lethal), "a graze touches it with 1 or 2 cells, not {lethal}"),
                    NegativeKind::CornerCase => assert!(corner, "crosses the grass"),
                }
                // A smooth arc of 4 m: 8-connected cells, as far out as its length.
                assert!(arc.windows(2).all(|w| {
                    let ((r0, c0), (r1, c1)) = ((w[0] / spec.cols, w[0] % spec.cols), (w[1] / spec.cols, w[1] % spec.cols));
                    r0.abs_diff(r1) <= 1 && c0.abs_diff(c1) <= 1 && w[0] != w[1]
                }));
                let (x, y) = spec.center_of(*arc.last().unwrap());
                assert!((3.5..=4.2).contains(&x.hypot(y)), "{kind:?} ends {} m out", x.hypot(y));
            }
            assert!(found >= 30, "{kind:?}: {found} of 40 found");
        }
        // No ground truth, no negatives; no corner-case labels, no corner-case negatives.
        let blind = Sample { truth: None, ..walled_sample() };
        assert!(negative_trajectory(&blind, NegativeKind::Collision, 4.0, 50, &mut rng).is_none());
        let unlabelled = Sample { corner_cases: None, ..walled_sample() };
        assert!(negative_trajectory(&unlabelled, NegativeKind::CornerCase, 4.0, 50, &mut rng).is_none());
        assert!(negative_trajectory(&unlabelled, NegativeKind::Graze, 4.0, 50, &mut rng).is_some());
    }

    #[test]
    fn mhd_matches_a_hand_computed_case() {
        let a = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.5)];
        let b = [(0.0, 1.0), (1.0, 1.0), (3.0, 1.0), (4.0, 2.0)];
        assert_eq!(modified_hausdorff(&a, &a), 0.0);
        // a -> b: 1, 1, |(2, 0.5) - (1, 1)| = sqrt(1.25): mean 1.0393. b -> a: 1, 1,
        // |(3, 1) - (2, 0.5)| = sqrt(1.25), |(4, 2) - (2, 0.5)| = 2.5: mean 1.4045, the larger.
        let want = (1.0 + 1.0 + 1.25f32.sqrt() + 2.5) / 4.0;
        assert!((modified_hausdorff(&a, &b) - want).abs() < 1e-6, "{} != {want}", modified_hausdorff(&a, &b));
    }

    #[test]
    fn the_bootstrap_interval_matches_the_normal_approximation() {
        // Differences of mean 0.3 and unit spread: the 95 % interval of their mean is about
        // 0.3 +- 1.96 s / sqrt(n).
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 400;
        let b: Vec<f32> = (0..n).map(|_| rng.random_range(0.0..10.0)).collect();
        let d: Vec<f32> = (0..n).map(|_| 0.3 + rng.sample::<f32, _>(rand_distr::StandardNormal)).collect();
        let a: Vec<f32> = b.iter().zip(&d).map(|(b, d)| b + d).collect();
        let diffs: Vec<f32> = a.iter().zip(&b).map(|(a, b)| a - b).collect();
        let mean = diffs.iter().sum::<f32>() / n as f32;
        let sd = (diffs.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / (n - 1) as f32).sqrt();
        let half = 1.96 * sd / (n as f32).sqrt();
        let interval = paired_bootstrap(&a, &b, 4000, 1);
        assert!((interval.mean - mean).abs() < 1e-4);
        assert!(((interval.hi - interval.lo) / 2.0 - half).abs() < 0.15 * half, "{interval:?} vs +-{half}");
        assert!(interval.excludes_zero());
        let same = paired_bootstrap(&b, &b, 100, 1);
        assert_eq!((same.mean, same.lo, same.hi), (0.0, 0.0, 0.0));
    }

    #[test]
    fn published_shares_count_what_the_node_publishes() {
        let cell =
            |cost, lethal, distance| TruthCell { cost, lethal, position: (distance, 0.0), observed: true, clearance: 3.0, depth: 0.0 };
        let cells = [
            cell(0.9, true, 5.0),
            cell(0.2, true, 5.0),
            cell(0.05, false, 5.0),
            cell(0.3, false, 5.0),
            cell(0.6, false, 5.0),
            cell(0.9, false, 20.0),
            // Next to the vehicle: published 98, not lethal.
            cell(0.9, true, 1.0),
        ];
        let output = OutputConfig { threshold: 0.5, free_level: 0.1, ..Default::default() };
        let (lethal, free) = near_observed(cells.iter(), 15.0);
        let p = published(&lethal, &free, &output).unwrap();
        assert_eq!((p.truly_lethal_cells, p.truly_free_cells), (3, 3), "the cell beyond the radius is left out");
        assert_eq!((p.lethal_of_truly_lethal, p.lethal_of_truly_free), (1.0 / 3.0, 1.0 / 3.0));
        // Free cells publish 0, round(98 * 0.2 / 0.4) = 49 and 100: the median is 49.
        assert_eq!(p.median_of_truly_free, 49.0);
    }

    #[test]
    fn free_cells_are_banded_by_their_clearance_and_lethal_ones_by_their_depth() {
        let cell = |cost, lethal, distance_to_other, distance| {
            let (clearance, depth) = if lethal { (0.0, distance_to_other) } else { (distance_to_other, 0.0) };
            TruthCell { cost, lethal, position: (distance, 0.0), observed: true, clearance, depth }
        };
        let cells = [
            cell(0.9, true, 0.25, 5.0),
            cell(0.3, true, 0.35, 5.0),
            cell(0.7, true, 1.25, 5.0),
            cell(0.8, false, 0.25, 5.0),
            cell(0.4, false, 0.35, 5.0),
            cell(0.2, false, 1.5, 5.0),
            cell(0.1, false, f32::INFINITY, 5.0),
            // Beyond the radius, and unobserved: left out.
            cell(0.9, false, 0.25, 20.0),
            TruthCell { observed: false, ..cell(0.9, false, 0.25, 5.0) },
        ];
        let output = OutputConfig { threshold: 0.5, free_level: 0.1, ..Default::default() };
        let (lethal, free) = near_observed(cells.iter(), 15.0);
        let bands = by_distance(&free, &CLEARANCE_BANDS_M, |c| c.clearance, &output);
        let got: Vec<(f32, usize)> = bands.iter().map(|b| (b.from_m, b.cells)).collect();
        assert_eq!(got, [(0.0, 2), (1.0, 1), (4.0, 1)], "empty bands are left out, no lethal cell counts");
        assert!((bands[0].mean_cost - 0.6).abs() < 1e-6);
        assert_eq!((bands[0].lethal_share, bands[1].lethal_share), (0.5, 0.0));
        let bands = by_distance(&lethal, &DEPTH_BANDS_M, |c| c.depth, &output);
        let got: Vec<(f32, usize, f32)> = bands.iter().map(|b| (b.from_m, b.cells, b.lethal_share)).collect();
        assert_eq!(got, [(0.0, 2, 0.5), (1.0, 1, 1.0)]);
        assert!((bands[0].mean_cost - 0.6).abs() < 1e-6);
    }

    #[test]
    fn cells_inside_are_grouped_by_truth_and_observation() {
        let cell =
            |cost, lethal, observed, distance| TruthCell { cost, lethal, position: (distance, 0.0), observed, clearance: 0.0, depth: 0.0 };
        let cells = [
            cell(0.9, true, true, 5.0),
            cell(0.7, true, true, 5.0),
            cell(0.2, true, false, 5.0),
            cell(0.1, false, false, 5.0),
            cell(0.3, false, false, 5.0),
            // Beyond the radius: left out.
            cell(0.0, true, false, 20.0),
        ];
        let got: Vec<(bool, bool, usize)> = by_observation(|| cells.iter(), 15.0).iter().map(|g| (g.lethal, g.observed, g.cells)).collect();
        assert_eq!(got, [(true, true, 2), (true, false, 1), (false, false, 2)], "no free observed cell: that group is left out");
        let mean: Vec<f32> = by_observation(|| cells.iter(), 15.0).iter().map(|g| g.mean_cost).collect();
        assert!(mean.iter().zip([0.8, 0.2, 0.2]).all(|(m, want)| (m - want).abs() < 1e-6), "{mean:?}");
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
    fn every_path_across_a_full_line_of_stairs_steps_on_it() {
        // 40 x 40 cells, no observations (the prior's one unknown cost everywhere); the
        // demonstration runs along row 20 from column 5 to 35, stairs fill column 20 (every
        // 8-connected path from the start to the goal crosses it), grass the two top rows.
        use crate::grid::{FeatureGrid, GridSpec};
        use crate::msgs::nav_msgs::OccupancyGrid;
        use crate::msgs::std_msgs::Header;
        let spec = GridSpec { rows: 40, cols: 40, resolution: 0.25 };
        let labels: Vec<i8> = (0..spec.cells())
            .map(|k| match (k / 40, k % 40) {
                (_, 20) => CornerCase::Stairs as i8,
                (0..=1, _) => CornerCase::Grass as i8,
                _ => 0,
            })
            .collect();
        let demo: Vec<usize> = (5..=35).map(|col| 20 * 40 + col).collect();
        let corner_cases = Some(OccupancyGrid { data: labels, ..Default::default() });
        let sample =
            Sample { features: FeatureGrid::empty(Header::default(), spec), demo, demo_path: Vec::new(), truth: None, corner_cases };
        let config = EvalConfig { mhd_samples: 20, ..Default::default() };
        let source = CostFunction::Manual(crate::prior::PriorConfig::default());
        let report = evaluate("manual", &source, &MdpConfig::default(), &[&sample, &sample], &config).unwrap();
        let steps = |case: CornerCase| report.case_steps.iter().find(|s| s.case == case.name()).unwrap().clone();
        let stairs = steps(CornerCase::Stairs);
        assert_eq!((stairs.demos, stairs.demos_stepping, stairs.policy_stepping), (2, Some(1.0), Some(1.0)));
        let grass = steps(CornerCase::Grass);
        assert_eq!((grass.demos, grass.demos_stepping), (2, Some(0.0)), "in the window, off the demonstration");
        assert!(grass.policy_stepping.unwrap() < 0.1, "18 rows off the straight way: {grass:?}");
        let core = steps(CornerCase::BollardCore);
        assert_eq!((core.demos, core.demos_stepping, core.policy_stepping), (0, None, None), "no bollards");
        assert_eq!(report.case_steps.len(), CornerCase::ALL.len());
        let unlabelled = Sample { corner_cases: None, ..sample.clone() };
        assert!(evaluate("manual", &source, &MdpConfig::default(), &[&unlabelled], &config).unwrap().case_steps.is_empty());
    }

    #[test]
    fn roc_auc_counts_ties_half() {
        assert_eq!(roc_auc(&[0.1, 0.9, 0.8, 0.2], &[false, true, true, false]), Some(1.0));
        assert_eq!(roc_auc(&[0.5, 0.5], &[true, false]), Some(0.5));
        assert_eq!(roc_auc(&[0.5], &[true]), None);
    }

    #[test]
    fn auc_of_hand_worked_cases_with_ties() {
        // ROC: positives 0.9 and 0.7 against negatives 0.7, 0.3, 0.7. 0.9 beats all three; 0.7
        // beats 0.3 and ties twice (half each): (3 + 2) / 6.
        let auc = roc_auc(&[0.9, 0.7, 0.7, 0.3, 0.7], &[true, true, false, false, false]).unwrap();
        assert!((auc - 5.0 / 6.0).abs() < 1e-6, "{auc}");
        // PR: positives 0.9, 0.6, 0.6 against negatives 0.6, 0.2. One point per distinct score:
        // at 0.9 precision 1 at recall 1/3; at 0.6 the three tied cells enter together, 3 of 4
        // (recall 1); at 0.2 3 of 5. Average precision 1/3 x 1 + 2/3 x 3/4 + 0 x 3/5.
        let curve = pr_curve(&[0.9, 0.6, 0.6], &[0.6, 0.2]);
        let points: Vec<(f32, f32, f32)> = curve.iter().map(|p| (p.threshold, p.precision, p.recall)).collect();
        assert_eq!(points, [(0.9, 1.0, 1.0 / 3.0), (0.6, 0.75, 1.0), (0.2, 0.6, 1.0)]);
        assert!((pr_auc(&curve) - 5.0 / 6.0).abs() < 1e-6);
        assert_eq!(precision_at_recall(&curve, 0.9), 0.75, "the best precision at full recall");
    }
}
