//! The paper's comparison: every model (the manual prior among them) evaluated on the same
//! held-out samples, as a Markdown table and JSON with paired bootstrap intervals on the
//! differences, the PR curves on one plot, and the corner cases: a picture per case and model
//! (what the node publishes) beside the ground truth, and per case the mean cost, the share
//! published lethal, the mean published value and the share of arcs across it the map bars.

use crate::eval::metrics::{
    arc_from_vehicle, band_end, demo_length, evaluate, paired_bootstrap, CaseSteps, CellGroup, DistanceBand, EvalConfig, EvalError,
    EvalReport, Interval, Published, Spread, CLEARANCE_BANDS_M, CLEAR_OF_LETHAL_M, DEPTH_BANDS_M, OBSERVATION_GROUPS,
};
use crate::eval::plan::{self, DemoPlan};
use crate::eval::plot;
use crate::eval::viz;
use crate::learn::dataset::{Drive, Sample, Split};
use crate::learn::mdp::MdpConfig;
use crate::msgs::nav_msgs::occupancy::LETHAL;
use crate::pipeline::{CostFunction, OutputConfig};
use crate::topics::CornerCase;
use plotters::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// One model to compare.
pub struct Entry {
    pub name: String,
    pub source: CostFunction,
    pub mdp: MdpConfig,
}

/// One model on one kind of corner-case cell (the observed ones): its mean cost, and what the
/// node publishes there with the model's threshold and free level.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CornerCost {
    pub case: String,
    /// Whether the truth calls these cells lethal (a good model's cost is high).
    pub lethal: bool,
    pub mean_cost: Option<f32>,
    /// Share of the cells published lethal (100).
    pub lethal_share: Option<f32>,
    /// Mean published value (0..100).
    pub mean_published: Option<f32>,
    pub cells: usize,
    /// Share published lethal of those within the demonstration radius, where the lidar sees
    /// them densely (far cells are seen by a ring or two; none in reports that predate it).
    #[serde(default)]
    pub lethal_share_inside: Option<f32>,
    #[serde(default)]
    pub cells_inside: usize,
    /// Arcs of a demonstration's length from the vehicle across the case's observed cells (one
    /// per sample that has them, the same arcs for every model): how many, and the share the
    /// node's map bars, publishing one of the arc's cells of the case lethal. What a planner
    /// meets: a flight of stairs is barred by one lethal line across it.
    #[serde(default)]
    pub arcs: usize,
    #[serde(default)]
    pub arcs_barred: Option<f32>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelReport {
    pub metrics: EvalReport,
    pub corner_cases: Vec<CornerCost>,
}

/// Bootstrap resamplings of the paired differences.
const RESAMPLES: usize = 2000;

/// Model `a` minus model `b` on the same demonstrations: paired bootstrap 95 % intervals of
/// the mean differences (negative: `a` is better).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Difference {
    pub a: String,
    pub b: String,
    pub nll: Interval,
    pub mhd_m: Interval,
    /// The plans' (none where a report predates them).
    #[serde(default)]
    pub plans: Option<PlanDifference>,
}

/// Model `a`'s plans minus model `b`'s on the same demonstrations, each share paired over the
/// demonstrations where both have it (none without any): no way where the truth has one (over
/// the demonstrations whose truth has a way), touching and deeper than [`plan::DEEP_M`] into
/// the truly lethal region (over those where both found a plan), the length over the truth's
/// shortest and the MHD to the demonstration (likewise).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanDifference {
    pub no_way: Option<Interval>,
    pub touching: Option<Interval>,
    pub deep: Option<Interval>,
    pub length_ratio: Option<Interval>,
    pub mhd_m: Option<Interval>,
}

impl Difference {
    pub fn between(a: &EvalReport, b: &EvalReport, seed: u64) -> Difference {
        let plans = (!a.demo_plans.is_empty() && a.demo_plans.len() == b.demo_plans.len()).then(|| {
            let interval = |of: &dyn Fn(&DemoPlan) -> Option<f32>| {
                let (x, y) = plan::paired(&a.demo_plans, &b.demo_plans, of);
                (!x.is_empty()).then(|| paired_bootstrap(&x, &y, RESAMPLES, seed))
            };
            let flag = |yes: bool| if yes { 1.0 } else { 0.0 };
            PlanDifference {
                no_way: interval(&|p| (p.truth_found == Some(true)).then(|| flag(!p.found))),
                touching: interval(&|p| p.contact.map(|c| flag(c.touches()))),
                deep: interval(&|p| p.contact.map(|c| flag(c.deep()))),
                length_ratio: interval(&|p| p.length_ratio),
                mhd_m: interval(&|p| p.mhd_m),
            }
        });
        Difference {
            a: a.model.clone(),
            b: b.model.clone(),
            nll: paired_bootstrap(&a.demo_nll, &b.demo_nll, RESAMPLES, seed),
            mhd_m: paired_bootstrap(&a.demo_mhd, &b.demo_mhd, RESAMPLES, seed),
            plans,
        }
    }
}

/// Every pair of `models`, later minus earlier.
fn differences(models: &[EvalReport], seed: u64) -> Vec<Difference> {
    (0..models.len()).flat_map(|j| (0..j).map(move |i| (i, j))).map(|(i, j)| Difference::between(&models[j], &models[i], seed)).collect()
}

/// One drive's demonstrations: its bag's name and how many, in sample order (the models'
/// per-demonstration numbers follow the drives in this order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveDemos {
    pub drive: String,
    pub demos: usize,
}

/// Everything `report` writes to `report.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    pub models: Vec<ModelReport>,
    /// Every pair of models, later minus earlier in the order given.
    pub differences: Vec<Difference>,
    /// The drives the demonstrations came from (none in reports that predate them).
    #[serde(default)]
    pub drives: Vec<DriveDemos>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Eval(#[from] EvalError),
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error("{path}: {why}")]
    Write { path: std::path::PathBuf, why: String },
}

/// The error of writing `path`.
fn write_error(path: &Path, why: impl std::fmt::Display) -> ReportError {
    ReportError::Write { path: path.to_path_buf(), why: why.to_string() }
}

/// Evaluates every entry on the samples of `drives` and writes `report.md`, `report.json`,
/// `pr_curves.png` and `corner_<case>.png` into `out`.
pub fn report(entries: &[Entry], drives: &[Drive], eval: &EvalConfig, out: &Path) -> Result<Report, ReportError> {
    std::fs::create_dir_all(out).map_err(|e| write_error(out, e))?;
    let samples: &[&Sample] = &Split::samples(drives).collect::<Vec<_>>();
    let drive_demos = drives
        .iter()
        .filter(|d| !d.samples.is_empty())
        .map(|d| DriveDemos {
            drive: d.bag.file_name().map_or(d.bag.display().to_string(), |n| n.to_string_lossy().into_owned()),
            demos: d.samples.len(),
        })
        .collect();
    // The arcs across each corner case, drawn once: every model meets the same ones.
    let arcs: Vec<Vec<Option<Vec<usize>>>> = CornerCase::ALL.iter().map(|&case| case_arcs(case, samples, eval)).collect();
    let mut reports = Vec::new();
    let mut costs: Vec<(Vec<Vec<f32>>, OutputConfig)> = Vec::new();
    for entry in entries {
        let metrics = evaluate(&entry.name, &entry.source, &entry.mdp, samples, eval)?;
        let maps: Result<Vec<Vec<f32>>, _> = samples.iter().map(|s| entry.source.cost(&s.features)).collect();
        let maps = maps?;
        let output = entry.source.output();
        let corner_cases = CornerCase::ALL
            .iter()
            .zip(&arcs)
            .map(|(&case, arcs)| corner_cost(case, samples, &maps, &output, arcs, eval.demo_radius))
            .collect();
        reports.push(ModelReport { metrics, corner_cases });
        costs.push((maps, output));
    }
    let metrics: Vec<EvalReport> = reports.iter().map(|r| r.metrics.clone()).collect();
    let report = Report { models: reports, differences: differences(&metrics, eval.seed), drives: drive_demos };
    let reports = &report.models;
    let json = out.join("report.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report).expect("reports serialise")).map_err(|e| write_error(&json, e))?;
    let md = out.join("report.md");
    std::fs::write(&md, markdown(&report, samples.len())).map_err(|e| write_error(&md, e))?;
    let plot = out.join("pr_curves.png");
    pr_plot(reports, &plot).map_err(|e| write_error(&plot, e))?;
    for case in CornerCase::ALL {
        let pictured = pictured_samples(samples, case);
        if pictured.is_empty() {
            continue;
        }
        let rows: Vec<image::RgbImage> = pictured.iter().map(|&i| corner_row(samples[i], i, &costs)).collect();
        let png = out.join(format!("corner_{}.png", case.name().replace(' ', "_")));
        viz::stacked(&rows).save(&png).map_err(|e| write_error(&png, e))?;
    }
    Ok(report)
}

/// How many samples a corner-case picture shows, one row each.
const PICTURED_SAMPLES: usize = 3;

/// The samples a corner case's picture shows: those with most observed cells of the case, at
/// least 5 samples apart (5 s of a drive at the default sample period) so that the rows differ;
/// a held-out corner drive of 20 s has about 10.
fn pictured_samples(samples: &[&Sample], case: CornerCase) -> Vec<usize> {
    let mut by_cells: Vec<(usize, usize)> =
        (0..samples.len()).map(|i| (case_cells(samples[i], case).count(), i)).filter(|&(cells, _)| cells > 0).collect();
    by_cells.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut chosen: Vec<usize> = Vec::new();
    for (_, i) in by_cells {
        if chosen.len() < PICTURED_SAMPLES && chosen.iter().all(|&j| i.abs_diff(j) >= 5) {
            chosen.push(i);
        }
    }
    chosen
}

/// One row of a corner-case picture: the truth with its shortest plan, then what each model
/// publishes with the plan a planner makes on it (magenta); the demonstration red on every
/// panel.
fn corner_row(s: &Sample, index: usize, costs: &[(Vec<Vec<f32>>, OutputConfig)]) -> image::RgbImage {
    let spec = s.features.spec;
    let mut panels: Vec<(image::RgbImage, Option<plan::Plan>)> = Vec::new();
    if let Some(truth) = &s.truth {
        panels.push((viz::occupancy_image(truth), plan::plan_demo(&plan::PlanningGrid::truth(&truth.data, spec), spec, &s.demo)));
    }
    for (maps, output) in costs {
        let published = output.occupancy_grid(&s.features, &maps[index]);
        let planned = plan::plan_demo(&plan::PlanningGrid::published(&published.data, spec), spec, &s.demo);
        panels.push((viz::occupancy_image(&published), planned));
    }
    let panels: Vec<image::RgbImage> = panels
        .into_iter()
        .map(|(mut panel, planned)| {
            viz::draw_path(&mut panel, spec, &s.demo_path, image::Rgb([230, 30, 30]));
            if let Some(p) = planned {
                let points: Vec<(f32, f32)> = p.cells.iter().map(|&k| spec.center_of(k)).collect();
                viz::draw_path(&mut panel, spec, &points, image::Rgb([230, 0, 230]));
            }
            viz::draw_vehicle(&mut panel, spec);
            panel
        })
        .collect();
    viz::side_by_side(&panels)
}

/// The observed cells of a sample labelled `case`.
fn case_cells(sample: &Sample, case: CornerCase) -> impl Iterator<Item = usize> + '_ {
    let observed = sample.features.channel(crate::grid::channel::OBSERVED);
    let labels = sample.corner_cases.as_ref().map(|c| c.data.as_slice()).unwrap_or(&[]);
    labels.iter().enumerate().filter(move |&(k, &l)| CornerCase::from_code(l) == case && observed[k] > 0.0).map(|(k, _)| k)
}

/// One model's numbers on `case`, with `arcs[i]` the arc across it of sample `i` ([`case_arcs`]).
fn corner_cost(
    case: CornerCase,
    samples: &[&Sample],
    maps: &[Vec<f32>],
    output: &OutputConfig,
    arcs: &[Option<Vec<usize>>],
    demo_radius: f32,
) -> CornerCost {
    let (mut cost, mut published, mut lethal, mut cells) = (0.0f64, 0.0f64, 0usize, 0usize);
    let (mut lethal_inside, mut cells_inside, mut barred) = (0usize, 0usize, 0usize);
    for ((s, map), arc) in samples.iter().zip(maps).zip(arcs) {
        let spec = s.features.spec;
        let value_at = |k: usize| output.observed_value(map[k], spec.center_of(k));
        for k in case_cells(s, case) {
            let value = value_at(k);
            cost += map[k] as f64;
            published += value as f64;
            lethal += (value == LETHAL) as usize;
            cells += 1;
            if spec.distance_from_vehicle(k) <= demo_radius {
                lethal_inside += (value == LETHAL) as usize;
                cells_inside += 1;
            }
        }
        barred += arc.as_ref().is_some_and(|arc| arc.iter().any(|&k| value_at(k) == LETHAL)) as usize;
    }
    let arcs = arcs.iter().flatten().count();
    let mean = |sum: f64| (cells > 0).then(|| (sum / cells as f64) as f32);
    CornerCost {
        case: case.name().into(),
        lethal: case.lethal(),
        mean_cost: mean(cost),
        lethal_share: mean(lethal as f64),
        mean_published: mean(published),
        cells,
        lethal_share_inside: (cells_inside > 0).then(|| lethal_inside as f32 / cells_inside as f32),
        cells_inside,
        arcs,
        arcs_barred: (arcs > 0).then(|| barred as f32 / arcs as f32),
    }
}

/// Per sample, the observed cells of `case` on an arc of the demonstration's length from the
/// vehicle that crosses some; `None` where the sample has none or no arc finds them.
fn case_arcs(case: CornerCase, samples: &[&Sample], eval: &EvalConfig) -> Vec<Option<Vec<usize>>> {
    samples.iter().enumerate().map(|(i, s)| case_arc(s, case, i, eval)).collect()
}

/// The arc of [`case_arcs`] for sample `index`, drawn from a generator seeded by it.
fn case_arc(sample: &Sample, case: CornerCase, index: usize, eval: &EvalConfig) -> Option<Vec<usize>> {
    let labels = &sample.corner_cases.as_ref()?.data;
    let observed = sample.features.channel(crate::grid::channel::OBSERVED);
    let on_case = |k: usize| CornerCase::from_code(labels[k]) == case && observed[k] > 0.0;
    let spec = sample.features.spec;
    let mut rng = ChaCha8Rng::seed_from_u64(eval.seed ^ (index as u64).wrapping_mul(0x9e37_79b9) ^ ((case as u64) << 56));
    let arc = arc_from_vehicle(spec, demo_length(sample), eval.collision_tries, &mut rng, |cells| cells.iter().any(|&k| on_case(k)))?;
    Some(arc.into_iter().filter(|&k| on_case(k)).collect())
}

fn markdown(report: &Report, samples: usize) -> String {
    let reports = &report.models;
    let mut md = String::new();
    let _ = writeln!(md, "| model | NLL / trajectory | NLL / step | MHD (m) | PR AUC (collision / graze / corner case) | precision @ 90 % recall | GT ROC AUC inside | GT ROC AUC outside | cost p5-p95 |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for r in reports {
        let m = &r.metrics;
        let aucs: Vec<String> =
            m.classification.iter().map(|c| if c.negatives > 0 { format!("{:.3}", c.pr_auc) } else { "n/a".into() }).collect();
        let spread = m.cost_spread.map_or("n/a".into(), |s| format!("{:.2}-{:.2}", s.p5, s.p95));
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.2} | {} | {:.3} | {} | {} | {spread} |",
            m.model,
            m.nll_per_trajectory,
            m.nll_per_step,
            m.mhd_m,
            aucs.join(" / "),
            m.precision_at_90_recall,
            three_places(m.gt_roc_auc_inside),
            three_places(m.gt_roc_auc_outside)
        );
    }
    if let Some(m) = reports.first().map(|r| &r.metrics) {
        let negatives: Vec<String> = m.classification.iter().map(|c| format!("{} {}", c.negatives, c.kind.name())).collect();
        let _ = writeln!(
            md,
            "\n{samples} held-out demonstrations; negatives: {}; {} sampled paths per model.\n",
            negatives.join(", "),
            m.n_sampled_paths
        );
    }
    if !report.differences.is_empty() {
        let _ = writeln!(md, "| difference (paired, 95 % bootstrap interval) | NLL / trajectory | MHD (m) |\n|---|---|---|");
        for d in &report.differences {
            let _ = writeln!(md, "| {} - {} | {} | {} |", d.a, d.b, show_interval(&d.nll, 2), show_interval(&d.mhd_m, 2));
        }
        md.push('\n');
    }
    plan_table(&mut md, report);
    let published: Vec<&ModelReport> = reports.iter().filter(|r| r.metrics.published.is_some()).collect();
    if !published.is_empty() {
        let _ = writeln!(md, "| what the node publishes, observed cells within the demonstration radius | truly lethal published lethal | truly free published lethal | truly free: median value | demonstrations stepping on a cell published lethal |\n|---|---|---|---|---|");
        for r in &published {
            let p = r.metrics.published.expect("filtered");
            let _ = writeln!(
                md,
                "| {} ({} lethal, {} free cells) | {:.0} % | {:.0} % | {:.0} | {} |",
                r.metrics.model,
                p.truly_lethal_cells,
                p.truly_free_cells,
                100.0 * p.lethal_of_truly_lethal,
                100.0 * p.lethal_of_truly_free,
                p.median_of_truly_free,
                r.metrics.crossing_share().map_or("n/a".into(), |share| format!("{:.0} %", 100.0 * share))
            );
        }
        let m = &published[0].metrics;
        if let Some(n) = m.n_demos_on_truly_lethal {
            let _ = writeln!(
                md,
                "\n{n} of the {} demonstrations ({:.0} %) step on a truly lethal cell themselves, brushing an obstacle's inflated rim: a planner would refuse those on the true map too.",
                m.n_demos,
                100.0 * n as f32 / m.n_demos as f32
            );
        }
        md.push('\n');
    }
    clearance_table(&mut md, reports);
    depth_table(&mut md, reports);
    observation_table(&mut md, reports);
    let _ = write!(md, "| corner case (observed cells) | truth |");
    for r in reports {
        let _ = write!(md, " {}: mean cost, lethal (within the radius), mean value, arcs barred |", r.metrics.model);
    }
    let _ = write!(md, "\n|---|---|");
    for _ in reports {
        let _ = write!(md, "---|");
    }
    md.push('\n');
    for (i, case) in CornerCase::ALL.iter().enumerate() {
        let (cells, arcs) = reports.first().map_or((0, 0), |r| (r.corner_cases[i].cells, r.corner_cases[i].arcs));
        let _ = write!(md, "| {} ({cells}, {arcs} arcs) | {} |", case.name(), if case.lethal() { "lethal (high)" } else { "free (low)" });
        for r in reports {
            let c = &r.corner_cases[i];
            let percent = |s: Option<f32>| s.map_or("n/a".into(), |s| format!("{:.0} %", 100.0 * s));
            let share = format!("{} ({})", percent(c.lethal_share), percent(c.lethal_share_inside));
            let value = c.mean_published.map_or("n/a".into(), |v| format!("{v:.0}"));
            let _ = write!(md, " {}, {share}, {value}, {} |", three_places(c.mean_cost), percent(c.arcs_barred));
        }
        md.push('\n');
    }
    case_steps_table(&mut md, reports);
    drive_table(&mut md, report);
    md
}

/// An interval as the tables show it, marked where it includes 0.
pub(crate) fn show_interval(i: &Interval, places: usize) -> String {
    let open = if i.excludes_zero() { "" } else { " (includes 0)" };
    format!("{:+.places$} [{:+.places$}, {:+.places$}]{open}", i.mean, i.lo, i.hi)
}

/// The plans on each model's published map, the drivers' own contact with the truly lethal
/// region, and the paired differences of the plans.
fn plan_table(md: &mut String, report: &Report) {
    let with: Vec<(&str, plan::PlanSummary)> =
        report.models.iter().filter_map(|r| r.metrics.plans().map(|p| (r.metrics.model.as_str(), p))).collect();
    let Some((_, first)) = with.first() else { return };
    let percent = |v: Option<f32>| v.map_or("n/a".into(), |v| format!("{:.1} %", 100.0 * v));
    let number = |v: Option<f32>| v.map_or("n/a".into(), |v| format!("{v:.2}"));
    let _ = writeln!(
        md,
        "| plans on the published map (NavFn's reading, 8-connected, goal tolerance {} m) | no way though the truth has one | touch a truly lethal cell | deeper than {} m | truly lethal cells of a touching plan | length / truth's shortest | MHD plan-demonstration (m) |\n|---|---|---|---|---|---|---|",
        plan::GOAL_TOLERANCE_M,
        plan::DEEP_M
    );
    for (model, p) in &with {
        let _ = writeln!(
            md,
            "| {model} | {} | {} | {} | {} | {} | {} |",
            percent(p.no_way),
            percent(p.touching),
            percent(p.deep),
            number(p.lethal_cells_when_touching),
            number(p.mean_length_ratio),
            number(p.mean_mhd_m)
        );
    }
    let _ = writeln!(
        md,
        "| the drivers' own paths | | {} | {} | | | |\n\n{} demonstrations, {} whose truth has a way to the goal; touching and depth over the plans found.\n",
        percent(first.driven_touching),
        percent(first.driven_deep),
        first.demos,
        first.truth_ways
    );
    let differences: Vec<(&Difference, &PlanDifference)> =
        report.differences.iter().filter_map(|d| d.plans.as_ref().map(|p| (d, p))).collect();
    if differences.is_empty() {
        return;
    }
    let _ = writeln!(md, "| difference of plans (paired, 95 % bootstrap interval) | no way | touching | deeper than {} m | length / shortest | MHD (m) |\n|---|---|---|---|---|---|", plan::DEEP_M);
    let show = |i: &Option<Interval>, places: usize| i.as_ref().map_or("n/a".into(), |i| show_interval(i, places));
    for (d, p) in differences {
        let _ = writeln!(
            md,
            "| {} - {} | {} | {} | {} | {} | {} |",
            d.a,
            d.b,
            show(&p.no_way, 3),
            show(&p.touching, 3),
            show(&p.deep, 3),
            show(&p.length_ratio, 3),
            show(&p.mhd_m, 2)
        );
    }
    md.push('\n');
}

/// Per corner case, how often the drivers and each model's policy step on it: where both are
/// rare, the demonstrations no longer decide the case's cost ([`CaseSteps`]).
fn case_steps_table(md: &mut String, reports: &[ModelReport]) {
    let Some(first) = reports.first().filter(|r| !r.metrics.case_steps.is_empty()) else { return };
    let _ = write!(md, "\n| corner case (demonstrations whose window holds it) | the drivers step on it |");
    for r in reports {
        let _ = write!(md, " {}: the policy's paths / plans |", r.metrics.model);
    }
    let _ = writeln!(md, "\n|---|---|{}", "---|".repeat(reports.len()));
    let percent = |s: Option<f32>| s.map_or("n/a".into(), |s| format!("{:.1} %", 100.0 * s));
    for (i, steps) in first.metrics.case_steps.iter().enumerate() {
        let _ = write!(md, "| {} ({}) | {} |", steps.case, steps.demos, percent(steps.demos_stepping));
        for r in reports {
            let steps = r.metrics.case_steps.get(i);
            let (policy, plans) = (steps.and_then(|s| s.policy_stepping), steps.and_then(|s| s.plans_stepping));
            let _ = write!(md, " {} / {} |", percent(policy), percent(plans));
        }
        md.push('\n');
    }
}

/// Each drive's mean NLL per trajectory per model: where a model wins or loses.
fn drive_table(md: &mut String, report: &Report) {
    let demos: usize = report.drives.iter().map(|d| d.demos).sum();
    if report.drives.is_empty() || report.models.iter().any(|m| m.metrics.demo_nll.len() != demos) {
        return;
    }
    let _ = write!(md, "\n| drive (demonstrations): NLL / trajectory |");
    for m in &report.models {
        let _ = write!(md, " {} |", m.metrics.model);
    }
    let _ = writeln!(md, "\n|---|{}", "---|".repeat(report.models.len()));
    let mut first = 0;
    for d in &report.drives {
        let _ = write!(md, "| {} ({}) |", d.drive, d.demos);
        for m in &report.models {
            let _ = write!(md, " {:.2} |", mean_of(&m.metrics.demo_nll[first..first + d.demos]));
        }
        md.push('\n');
        first += d.demos;
    }
}

/// One row per model of its bands of `bands` (`of` picks them): mean cost and share published
/// lethal per band, then `last` (a column headed `last_heading`).
fn band_table(
    md: &mut String,
    reports: &[ModelReport],
    (heading, bands): (&str, &[f32]),
    of: fn(&EvalReport) -> &[DistanceBand],
    (last_heading, last): (&str, fn(&EvalReport) -> String),
) {
    let with: Vec<&EvalReport> = reports.iter().map(|r| &r.metrics).filter(|m| !of(m).is_empty()).collect();
    let Some(first) = with.first() else { return };
    let _ = write!(md, "| {heading}: mean cost, published lethal |");
    for b in of(first) {
        let to = band_end(bands, b.from_m).map_or("+".into(), |to| format!("-{to}"));
        let _ = write!(md, " {}{to} m ({} cells) |", b.from_m, b.cells);
    }
    let _ = writeln!(md, " {last_heading} |");
    let _ = writeln!(md, "|---|{}---|", "---|".repeat(of(first).len()));
    for m in with {
        let _ = write!(md, "| {} |", m.model);
        for b in of(m) {
            let _ = write!(md, " {:.3}, {:.0} % |", b.mean_cost, 100.0 * b.lethal_share);
        }
        let _ = writeln!(md, " {} |", last(m));
    }
    md.push('\n');
}

/// A number (an AUC, a mean cost) to three places, or n/a where there was none to compute.
fn three_places(v: Option<f32>) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.3}"))
}

/// The truly free cells by clearance, per model, and the ground-truth ROC AUC beyond the
/// margins.
fn clearance_table(md: &mut String, reports: &[ModelReport]) {
    band_table(
        md,
        reports,
        ("truly free cells by clearance to a truly lethal one", &CLEARANCE_BANDS_M),
        |m| &m.free_by_clearance,
        (&format!("GT ROC AUC inside: free cells {CLEAR_OF_LETHAL_M} m or more clear / observed cells"), |m| {
            format!("{} / {}", three_places(m.gt_roc_auc_inside_clear), three_places(m.gt_roc_auc_inside_observed))
        }),
    );
}

/// The truly lethal cells by depth, per model: whether the lethal region a model publishes is
/// the truth's, inflation included.
fn depth_table(md: &mut String, reports: &[ModelReport]) {
    band_table(
        md,
        reports,
        ("truly lethal cells by depth to a truly free one (the first band is the truth's inflation)", &DEPTH_BANDS_M),
        |m| &m.lethal_by_depth,
        ("published lethal of all", |m| m.published.map_or("n/a".into(), |p| format!("{:.0} %", 100.0 * p.lethal_of_truly_lethal))),
    );
}

/// The truth cells inside by whether the lidar saw them, per model: the mean cost of each group
/// and the ground-truth ROC AUC over the unobserved cells (what context alone ranks).
fn observation_table(md: &mut String, reports: &[ModelReport]) {
    let with: Vec<&EvalReport> = reports.iter().map(|r| &r.metrics).filter(|m| !m.inside_by_observation.is_empty()).collect();
    let Some(first) = with.first() else { return };
    let _ = write!(md, "| truth cells inside the demonstration radius: mean cost |");
    for (lethal, observed) in OBSERVATION_GROUPS {
        let of_kind: usize = first.inside_by_observation.iter().filter(|g| g.lethal == lethal).map(|g| g.cells).sum();
        let cells = first.inside_group(lethal, observed).map_or(0, |g| g.cells);
        let share = 100.0 * cells as f32 / of_kind.max(1) as f32;
        let (truth, seen) = (if lethal { "lethal" } else { "free" }, if observed { "observed" } else { "unobserved" });
        let _ = write!(md, " {truth}, {seen} ({cells} cells, {share:.0} % of {truth}) |");
    }
    let _ = writeln!(md, " GT ROC AUC inside, unobserved cells |\n|---|---|---|---|---|---|");
    for m in with {
        let _ = write!(md, "| {} |", m.model);
        for (lethal, observed) in OBSERVATION_GROUPS {
            let _ = write!(md, " {} |", m.inside_group(lethal, observed).map_or("n/a".into(), |g| format!("{:.3}", g.mean_cost)));
        }
        let _ = writeln!(md, " {} |", three_places(m.gt_roc_auc_inside_unobserved));
    }
    md.push('\n');
}

/// Why reports cannot be pooled.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error("{path}: {why}")]
    Read { path: std::path::PathBuf, why: String },
    #[error("{path} compares {found:?}, the first report {expected:?}: pool reports of the same models")]
    Models { path: std::path::PathBuf, found: Vec<String>, expected: Vec<String> },
}

/// Reads the `report.json` of each directory (one per simulator seed, the same models in the
/// same order, named alike) and pools them: each model's demonstrations of every seed
/// concatenated (so the paired differences and their intervals cover all seeds, resampled
/// within the union), the classification and ground-truth numbers averaged over the seeds,
/// the corner-case cells summed. Writes `pooled.md` and `pooled.json` into `out`.
pub fn pool(dirs: &[std::path::PathBuf], out: &Path) -> Result<Report, PoolError> {
    let reports = read_reports(dirs)?;
    let n_models = reports.first().map_or(0, |(_, r)| r.models.len());
    let models: Vec<ModelReport> = (0..n_models)
        .map(|m| {
            let all: Vec<&ModelReport> = reports.iter().map(|(_, r)| &r.models[m]).collect();
            ModelReport { metrics: pool_metrics(&all), corner_cases: pool_corner_cases(&all) }
        })
        .collect();
    let metrics: Vec<EvalReport> = models.iter().map(|r| r.metrics.clone()).collect();
    // Every seed's drives, as the demonstrations were concatenated (none if a report has none).
    let drives = match reports.iter().all(|(_, r)| !r.drives.is_empty()) {
        true => reports.iter().flat_map(|(_, r)| r.drives.iter().cloned()).collect(),
        false => Vec::new(),
    };
    let pooled = Report { differences: differences(&metrics, 0), models, drives };
    write_pooled(&pooled, &reports, out)?;
    Ok(pooled)
}

/// The `report.json` of each folder, checked to compare the same models in the same order.
fn read_reports(dirs: &[std::path::PathBuf]) -> Result<Vec<(std::path::PathBuf, Report)>, PoolError> {
    let mut reports = Vec::new();
    for dir in dirs {
        let path = dir.join("report.json");
        let read = |why: String| PoolError::Read { path: path.clone(), why };
        let text = std::fs::read_to_string(&path).map_err(|e| read(e.to_string()))?;
        reports.push((path.clone(), serde_json::from_str::<Report>(&text).map_err(|e| read(e.to_string()))?));
    }
    let names = |r: &Report| r.models.iter().map(|m| m.metrics.model.clone()).collect::<Vec<_>>();
    let expected = reports.first().map(|(_, r)| names(r)).unwrap_or_default();
    if let Some((path, r)) = reports.iter().find(|(_, r)| names(r) != expected) {
        return Err(PoolError::Models { path: path.clone(), found: names(r), expected });
    }
    Ok(reports)
}

/// One model's metrics over the seeds: per-demonstration numbers concatenated (their means
/// recomputed), classification, ground-truth and published numbers averaged over the seeds.
fn pool_metrics(all: &[&ModelReport]) -> EvalReport {
    let mean = |values: Vec<f32>| mean_of(&values);
    let mean_opt = |values: Vec<Option<f32>>| values.iter().copied().collect::<Option<Vec<f32>>>().map(&mean);
    let mut metrics = all[0].metrics.clone();
    metrics.demo_nll = all.iter().flat_map(|r| r.metrics.demo_nll.iter().copied()).collect();
    metrics.demo_mhd = all.iter().flat_map(|r| r.metrics.demo_mhd.iter().copied()).collect();
    // Plans count where every seed has them, as the differences pair them.
    metrics.demo_plans = match all.iter().all(|r| !r.metrics.demo_plans.is_empty()) {
        true => all.iter().flat_map(|r| r.metrics.demo_plans.iter().copied()).collect(),
        false => Vec::new(),
    };
    let steps: f32 = all.iter().map(|r| r.metrics.nll_per_trajectory * r.metrics.n_demos as f32 / r.metrics.nll_per_step).sum();
    metrics.n_demos = metrics.demo_nll.len();
    metrics.n_demos_crossing_lethal = all.iter().map(|r| r.metrics.n_demos_crossing_lethal).sum();
    metrics.n_demos_on_truly_lethal = all.iter().map(|r| r.metrics.n_demos_on_truly_lethal).sum();
    metrics.nll_per_trajectory = mean_of(&metrics.demo_nll);
    metrics.nll_per_step = metrics.demo_nll.iter().sum::<f32>() / steps;
    metrics.mhd_m = mean_of(&metrics.demo_mhd);
    metrics.pr_auc = mean(all.iter().map(|r| r.metrics.pr_auc).collect());
    metrics.precision_at_90_recall = mean(all.iter().map(|r| r.metrics.precision_at_90_recall).collect());
    metrics.gt_roc_auc_inside = mean_opt(all.iter().map(|r| r.metrics.gt_roc_auc_inside).collect());
    metrics.gt_roc_auc_outside = mean_opt(all.iter().map(|r| r.metrics.gt_roc_auc_outside).collect());
    metrics.gt_roc_auc_inside_clear = mean_opt(all.iter().map(|r| r.metrics.gt_roc_auc_inside_clear).collect());
    metrics.gt_roc_auc_inside_observed = mean_opt(all.iter().map(|r| r.metrics.gt_roc_auc_inside_observed).collect());
    metrics.gt_roc_auc_inside_unobserved = mean_opt(all.iter().map(|r| r.metrics.gt_roc_auc_inside_unobserved).collect());
    metrics.free_by_clearance = pool_bands(all, &CLEARANCE_BANDS_M, |m| &m.free_by_clearance);
    metrics.lethal_by_depth = pool_bands(all, &DEPTH_BANDS_M, |m| &m.lethal_by_depth);
    metrics.inside_by_observation = pool_observation(all);
    metrics.case_steps = pool_case_steps(all);
    for (k, c) in metrics.classification.iter_mut().enumerate() {
        c.pr_auc = mean(all.iter().map(|r| r.metrics.classification[k].pr_auc).collect());
        c.precision_at_90_recall = mean(all.iter().map(|r| r.metrics.classification[k].precision_at_90_recall).collect());
        c.negatives = all.iter().map(|r| r.metrics.classification[k].negatives).sum();
    }
    metrics.n_collision_trajectories = metrics.classification.first().map_or(0, |c| c.negatives);
    metrics.n_sampled_paths = all.iter().map(|r| r.metrics.n_sampled_paths).sum();
    metrics.cost_spread = all
        .iter()
        .map(|r| r.metrics.cost_spread)
        .collect::<Option<Vec<_>>>()
        .map(|s| Spread { p5: mean(s.iter().map(|s| s.p5).collect()), p95: mean(s.iter().map(|s| s.p95).collect()) });
    metrics.published = all.iter().map(|r| r.metrics.published).collect::<Option<Vec<_>>>().map(|p| Published {
        truly_lethal_cells: p.iter().map(|p| p.truly_lethal_cells).sum(),
        truly_free_cells: p.iter().map(|p| p.truly_free_cells).sum(),
        lethal_of_truly_lethal: mean(p.iter().map(|p| p.lethal_of_truly_lethal).collect()),
        lethal_of_truly_free: mean(p.iter().map(|p| p.lethal_of_truly_free).collect()),
        median_of_truly_free: mean(p.iter().map(|p| p.median_of_truly_free).collect()),
    });
    metrics
}

/// One model's bands of `bands` (`of` picks them) over the seeds, each number weighted by the
/// seed's cells (a band counts where every seed has it; none when a report predates them).
fn pool_bands(all: &[&ModelReport], bands: &[f32], of: fn(&EvalReport) -> &[DistanceBand]) -> Vec<DistanceBand> {
    bands
        .iter()
        .filter_map(|&from_m| {
            let parts: Vec<DistanceBand> =
                all.iter().map(|r| of(&r.metrics).iter().find(|b| b.from_m == from_m).copied()).collect::<Option<_>>()?;
            Some(DistanceBand {
                from_m,
                cells: parts.iter().map(|b| b.cells).sum(),
                mean_cost: cell_weighted(&parts, |b| b.cells, |b| b.mean_cost),
                lethal_share: cell_weighted(&parts, |b| b.cells, |b| b.lethal_share),
            })
        })
        .collect()
}

/// One model's cells inside by truth and observation over the seeds, the mean costs weighted
/// by the seed's cells (a group counts where every seed has it).
fn pool_observation(all: &[&ModelReport]) -> Vec<CellGroup> {
    all[0]
        .metrics
        .inside_by_observation
        .iter()
        .filter_map(|first| {
            let parts: Vec<CellGroup> = all.iter().map(|r| r.metrics.inside_group(first.lethal, first.observed)).collect::<Option<_>>()?;
            Some(CellGroup {
                cells: parts.iter().map(|g| g.cells).sum(),
                mean_cost: cell_weighted(&parts, |g| g.cells, |g| g.mean_cost),
                ..*first
            })
        })
        .collect()
}

/// One model's corner-case steps over the seeds, the shares weighted by the seed's
/// demonstrations (none when a report lacks them).
fn pool_case_steps(all: &[&ModelReport]) -> Vec<CaseSteps> {
    if all.iter().any(|r| r.metrics.case_steps.len() != all[0].metrics.case_steps.len()) {
        return Vec::new();
    }
    (0..all[0].metrics.case_steps.len())
        .map(|k| {
            let parts: Vec<&CaseSteps> = all.iter().map(|r| &r.metrics.case_steps[k]).collect();
            let share = |of: fn(&CaseSteps) -> Option<f32>| count_weighted(&parts, |p| p.demos, |p| of(p));
            CaseSteps {
                case: parts[0].case.clone(),
                demos: parts.iter().map(|p| p.demos).sum(),
                demos_stepping: share(|p| p.demos_stepping),
                policy_stepping: share(|p| p.policy_stepping),
                plans_stepping: share(|p| p.plans_stepping),
            }
        })
        .collect()
}

/// The mean of `value` over `parts`, each weighted by its `cells` (NaN where none has any).
fn cell_weighted<T>(parts: &[T], cells: impl Fn(&T) -> usize, value: impl Fn(&T) -> f32) -> f32 {
    count_weighted(parts, cells, |p| Some(value(p))).unwrap_or(f32::NAN)
}

/// The seeds' `mean`s, each weighted by the seed's `count` of what it is a mean over; none where
/// no seed counts any.
fn count_weighted<T>(parts: &[T], count: impl Fn(&T) -> usize, mean: impl Fn(&T) -> Option<f32>) -> Option<f32> {
    let n: usize = parts.iter().map(&count).sum();
    (n > 0).then(|| parts.iter().filter_map(|p| mean(p).map(|v| v * count(p) as f32)).sum::<f32>() / n as f32)
}

/// One model's corner cases over the seeds, each number weighted by the seed's cells.
fn pool_corner_cases(all: &[&ModelReport]) -> Vec<CornerCost> {
    (0..all[0].corner_cases.len())
        .map(|k| {
            let parts: Vec<&CornerCost> = all.iter().map(|r| &r.corner_cases[k]).collect();
            let total = |count: fn(&CornerCost) -> usize| parts.iter().map(|c| count(c)).sum::<usize>();
            let weighted =
                |count: fn(&CornerCost) -> usize, mean: fn(&CornerCost) -> Option<f32>| count_weighted(&parts, |c| count(c), |c| mean(c));
            let cells = |c: &CornerCost| c.cells;
            CornerCost {
                case: parts[0].case.clone(),
                lethal: parts[0].lethal,
                mean_cost: weighted(cells, |c| c.mean_cost),
                lethal_share: weighted(cells, |c| c.lethal_share),
                mean_published: weighted(cells, |c| c.mean_published),
                cells: total(cells),
                lethal_share_inside: weighted(|c| c.cells_inside, |c| c.lethal_share_inside),
                cells_inside: total(|c| c.cells_inside),
                arcs: total(|c| c.arcs),
                arcs_barred: weighted(|c| c.arcs, |c| c.arcs_barred),
            }
        })
        .collect()
}

/// pooled.json and pooled.md (with each seed's NLL) in `out`.
fn write_pooled(pooled: &Report, reports: &[(std::path::PathBuf, Report)], out: &Path) -> Result<(), PoolError> {
    std::fs::create_dir_all(out).map_err(|e| PoolError::Read { path: out.into(), why: e.to_string() })?;
    let write =
        |path: &Path, text: String| std::fs::write(path, text).map_err(|e| PoolError::Read { path: path.into(), why: e.to_string() });
    write(&out.join("pooled.json"), serde_json::to_string_pretty(pooled).expect("reports serialise"))?;
    let per_seed: Vec<String> = reports
        .iter()
        .map(|(path, r)| {
            format!(
                "{}: {}",
                path.display(),
                r.models.iter().map(|m| format!("{} {:.2}", m.metrics.model, m.metrics.nll_per_trajectory)).collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    let n = pooled.models.first().map_or(0, |m| m.metrics.n_demos);
    let text = format!(
        "{} seeds pooled; classification, ground-truth and published numbers are means over the seeds.\nNLL per trajectory per seed:\n- {}\n\n{}",
        reports.len(),
        per_seed.join("\n- "),
        markdown(pooled, n)
    );
    write(&out.join("pooled.md"), text)
}

fn mean_of(values: &[f32]) -> f32 {
    values.iter().sum::<f32>() / values.len().max(1) as f32
}

fn pr_plot(reports: &[ModelReport], path: &Path) -> Result<(), String> {
    plot::save_png(path, (720, 540), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Trajectory classification (positive: traversable)", ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(54)
            .build_cartesian_2d(0f32..1.02f32, 0f32..1.02f32)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("recall").y_desc("precision").label_style(("sans-serif", 15)).draw().map_err(|e| e.to_string())?;
        for (i, r) in reports.iter().enumerate() {
            let mut points: Vec<(f32, f32)> = vec![(0.0, r.metrics.pr_curve.first().map_or(1.0, |p| p.precision))];
            points.extend(r.metrics.pr_curve.iter().map(|p| (p.recall, p.precision)));
            let label = format!("{} (AUC {:.3})", r.metrics.model, r.metrics.pr_auc);
            plot::labelled_line(&mut chart, i, label, points.clone(), &points[1..])?;
        }
        plot::legend(&mut chart, SeriesLabelPosition::LowerLeft, 15)
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::grid::{channel, FeatureGrid, GridSpec};
    use crate::msgs::nav_msgs::OccupancyGrid;
    use crate::msgs::std_msgs::Header;

    /// A report of `plans` alone, the other numbers empty.
    pub(crate) fn report_of(model: &str, plans: Vec<DemoPlan>) -> EvalReport {
        let n = plans.len();
        serde_json::from_value(serde_json::json!({
            "model": model, "nll_per_trajectory": 0.0, "nll_per_step": 0.0, "mhd_m": 0.0, "pr_auc": 0.0,
            "precision_at_90_recall": 0.0, "gt_roc_auc_inside": null, "gt_roc_auc_outside": null, "cost_spread": null,
            "published": null, "n_demos": n, "n_collision_trajectories": 0, "n_sampled_paths": 0, "n_gt_cells_inside": 0,
            "n_gt_cells_outside": 0, "pr_curve": [], "classification": [], "demo_nll": vec![0.0; n], "demo_mhd": vec![0.0; n],
            "demo_plans": plans,
        }))
        .expect("a report")
    }

    #[test]
    fn pooling_weights_each_seed_by_its_demonstrations_and_cells_and_pairs_the_union() {
        // Two seeds of two models: 2 and 3 demonstrations, 10 and 30 steps; model b costs every
        // demonstration exactly 1 nat more than a. Corner cells 100 and 300.
        let seed = |nll: Vec<f32>, per_step: f32, lethal_share: f32, cells: usize| {
            let mut m = report_of("a", Vec::new());
            m.nll_per_trajectory = nll.iter().sum::<f32>() / nll.len() as f32;
            m.nll_per_step = per_step;
            m.n_demos = nll.len();
            m.demo_mhd = vec![0.5; nll.len()];
            m.demo_nll = nll;
            let corner = CornerCost {
                case: "grass".into(),
                lethal: true,
                mean_cost: Some(lethal_share),
                lethal_share: Some(lethal_share),
                mean_published: Some(100.0 * lethal_share),
                cells,
                lethal_share_inside: None,
                cells_inside: 0,
                arcs: cells / 10,
                arcs_barred: Some(lethal_share),
            };
            // Every case, as a report has them, with the same numbers.
            let corner_cases = CornerCase::ALL.iter().map(|c| CornerCost { case: c.name().into(), ..corner.clone() }).collect();
            ModelReport { metrics: m, corner_cases }
        };
        let plus_one = |r: &ModelReport| {
            let mut b = r.clone();
            b.metrics.model = "b".into();
            b.metrics.demo_nll.iter_mut().for_each(|v| *v += 1.0);
            b
        };
        let dir = tempfile::tempdir().unwrap();
        let seeds = [seed(vec![1.0, 2.0], 0.3, 0.2, 100), seed(vec![4.0, 5.0, 6.0], 0.5, 0.6, 300)];
        let dirs: Vec<std::path::PathBuf> = seeds
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let d = dir.path().join(format!("s{i}"));
                std::fs::create_dir_all(&d).unwrap();
                let report = Report { models: vec![a.clone(), plus_one(a)], differences: Vec::new(), drives: Vec::new() };
                std::fs::write(d.join("report.json"), serde_json::to_string(&report).unwrap()).unwrap();
                d
            })
            .collect();
        let pooled = pool(&dirs, &dir.path().join("pooled")).unwrap();
        let a = &pooled.models[0];
        assert_eq!(a.metrics.n_demos, 5);
        assert!((a.metrics.nll_per_trajectory - 18.0 / 5.0).abs() < 1e-6, "by demonstration, not the seeds' mean 3.25");
        assert!((a.metrics.nll_per_step - 18.0 / 40.0).abs() < 1e-6, "over all 40 steps");
        let grass = a.corner_cases.iter().find(|c| c.case == "grass").unwrap();
        assert_eq!((grass.cells, grass.arcs), (400, 40));
        assert!((grass.lethal_share.unwrap() - 0.5).abs() < 1e-6, "(0.2 x 100 + 0.6 x 300) / 400");
        assert!((grass.arcs_barred.unwrap() - 0.5).abs() < 1e-6, "weighted by arcs");
        // b - a is exactly 1 on every demonstration of both seeds: the interval is [1, 1].
        let d = &pooled.differences[0];
        assert_eq!((d.a.as_str(), d.b.as_str()), ("b", "a"));
        assert_eq!((d.nll.mean, d.nll.lo, d.nll.hi), (1.0, 1.0, 1.0));
        assert_eq!((d.mhd_m.mean, d.mhd_m.lo, d.mhd_m.hi), (0.0, 0.0, 0.0));
    }

    #[test]
    fn plan_differences_pair_each_share_over_the_demonstrations_where_both_models_have_it() {
        use crate::eval::plan::Contact;
        let plan = |found: bool, touching: u32, depth_m: f32, ratio: Option<f32>| DemoPlan {
            found,
            truth_found: Some(true),
            contact: found.then_some(Contact { cells: touching, depth_m }),
            driven: Some(Contact { cells: 0, depth_m: 0.0 }),
            length_ratio: ratio,
            mhd_m: found.then_some(1.0),
        };
        // Model a: two of its four plans touch (one deep), the fifth finds no way; b: none
        // touches, every way found.
        let a = report_of(
            "a",
            vec![
                plan(true, 3, 1.0, Some(1.2)),
                plan(true, 1, 0.25, Some(1.0)),
                plan(true, 0, 0.0, Some(1.0)),
                plan(true, 0, 0.0, Some(1.0)),
                plan(false, 0, 0.0, None),
            ],
        );
        let b = report_of("b", (0..5).map(|_| plan(true, 0, 0.0, Some(1.0))).collect());
        let d = Difference::between(&a, &b, 1).plans.expect("both have plans");
        let mean = |i: Option<Interval>| i.expect("pairs").mean;
        assert_eq!(mean(d.no_way), 0.2, "one of five ways lost");
        assert_eq!(mean(d.touching), 0.5, "paired over the four plans both found");
        assert_eq!(mean(d.deep), 0.25);
        assert!((mean(d.length_ratio) - 0.05).abs() < 1e-6);
        assert_eq!(mean(d.mhd_m), 0.0);
        let interval = d.touching.unwrap();
        assert!(interval.lo >= 0.0 && interval.lo < 0.5 && interval.hi > 0.5 && interval.hi <= 1.0, "{interval:?}");
        // The summary counts the same way.
        let summary = a.plans().unwrap();
        assert_eq!((summary.no_way, summary.touching, summary.deep, summary.plans_judged), (Some(0.2), Some(0.5), Some(0.25), 4));
        assert_eq!(summary.lethal_cells_when_touching, Some(2.0));
        // A report that predates plans pairs none.
        let old = EvalReport { demo_plans: Vec::new(), ..b.clone() };
        assert!(Difference::between(&a, &old, 1).plans.is_none());
    }

    #[test]
    fn one_lethal_line_across_a_corner_case_bars_every_arc_that_crosses_it() {
        // 80 x 80 cells of 0.25 m around the vehicle; stairs 4-6 m ahead of it, across the whole
        // grid, published lethal only along their first column of cells (4.0-4.25 m).
        let spec = GridSpec { rows: 80, cols: 80, resolution: 0.25 };
        let mut features = FeatureGrid::empty(Header::default(), spec);
        features.channel_mut(channel::OBSERVED).fill(1.0);
        let (mut labels, mut edge) = (vec![0i8; spec.cells()], vec![0.0f32; spec.cells()]);
        for k in 0..spec.cells() {
            let (x, _) = spec.center_of(k);
            if (4.0..6.0).contains(&x) {
                labels[k] = CornerCase::Stairs as i8;
            }
            if (4.0..4.25).contains(&x) {
                edge[k] = 1.0;
            }
        }
        let demo: Vec<usize> = (40..72).map(|col| 40 * 80 + col).collect(); // 8 m ahead
        let corner_cases = Some(OccupancyGrid { data: labels, ..Default::default() });
        let sample = Sample { features, demo, demo_path: Vec::new(), truth: None, corner_cases };
        let samples = vec![&sample; 50]; // 50 demonstrations: 50 different arcs
        let output = OutputConfig { footprint_radius: 0.0, ..Default::default() };
        let eval = EvalConfig::default();
        let corner = |case: CornerCase, cost: &[f32]| {
            corner_cost(case, &samples, &vec![cost.to_vec(); 50], &output, &case_arcs(case, &samples, &eval), eval.demo_radius)
        };
        let stairs = |cost: &[f32]| corner(CornerCase::Stairs, cost);

        let striped = stairs(&edge);
        assert_eq!(striped.lethal_share, Some(0.125), "one column of the flight's eight");
        assert_eq!((striped.arcs, striped.arcs_barred), (50, Some(1.0)), "the line bars every arc");
        let free = stairs(&vec![0.0; spec.cells()]);
        assert_eq!((free.arcs, free.arcs_barred, free.lethal_share), (50, Some(0.0), Some(0.0)));
        // Nothing of the case in view, no arcs.
        let none = corner(CornerCase::Grass, &edge);
        assert_eq!((none.arcs, none.arcs_barred, none.cells), (0, None, 0));
    }
}
