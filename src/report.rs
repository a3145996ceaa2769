//! The paper's comparison: every model (the manual prior among them) evaluated on the same
//! held-out samples, as a Markdown table and JSON, the PR curves on one plot, and the corner
//! cases: a picture per case and model beside the ground truth, and the mean cost on the
//! corner-case cells.

use crate::dataset::Sample;
use crate::eval::{evaluate, EvalConfig, EvalError, EvalReport};
use crate::pipeline::CostFunction;
use crate::mdp::MdpConfig;
use crate::sim::CornerCase;
use crate::viz;
use plotters::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One model to compare.
pub struct Entry {
    pub name: String,
    pub source: CostFunction,
    pub mdp: MdpConfig,
}

/// Mean cost of one model on one kind of corner-case cell.
#[derive(Debug, Clone, Serialize)]
pub struct CornerCost {
    pub case: &'static str,
    /// Whether the truth calls these cells lethal (a good model's cost is high).
    pub lethal: bool,
    pub mean_cost: Option<f32>,
    pub cells: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct ModelReport {
    pub metrics: EvalReport,
    pub corner_cases: Vec<CornerCost>,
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

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn write_err(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |why| ReportError::Write { path: path.to_path_buf(), why }
}

/// Evaluates every entry on `samples` and writes `report.md`, `report.json`, `pr_curves.png`
/// and `corner_<case>.png` into `out`.
pub fn report(entries: &[Entry], samples: &[&Sample], eval: &EvalConfig, out: &Path) -> Result<Vec<ModelReport>, ReportError> {
    std::fs::create_dir_all(out).map_err(|e| write_err(out)(e.to_string()))?;
    let mut reports = Vec::new();
    let mut costs: Vec<Vec<Vec<f32>>> = Vec::new();
    for entry in entries {
        let metrics = evaluate(&entry.name, &entry.source, &entry.mdp, samples, eval)?;
        let maps: Result<Vec<Vec<f32>>, _> = samples.iter().map(|s| entry.source.cost(&s.features)).collect();
        let maps = maps?;
        let corner_cases = CornerCase::ALL.iter().map(|&case| corner_cost(case, samples, &maps)).collect();
        reports.push(ModelReport { metrics, corner_cases });
        costs.push(maps);
    }
    let json = out.join("report.json");
    std::fs::write(&json, serde_json::to_string_pretty(&reports).expect("reports serialise")).map_err(|e| write_err(&json)(e.to_string()))?;
    let md = out.join("report.md");
    std::fs::write(&md, markdown(&reports, samples.len())).map_err(|e| write_err(&md)(e.to_string()))?;
    let plot = out.join("pr_curves.png");
    pr_plot(&reports, &plot).map_err(write_err(&plot))?;
    for case in CornerCase::ALL {
        let Some(best) = (0..samples.len()).max_by_key(|&i| case_cells(samples[i], case).count()) else { continue };
        if case_cells(samples[best], case).count() == 0 {
            continue;
        }
        let s = samples[best];
        let mut panels = Vec::new();
        if let Some(truth) = &s.truth {
            panels.push(viz::occupancy_image(truth));
        }
        panels.extend(costs.iter().map(|maps| viz::cost_image(s.features.spec, &maps[best])));
        for p in &mut panels {
            viz::draw_path(p, s.features.spec, &s.demo_path, image::Rgb([230, 30, 30]));
            viz::draw_vehicle(p, s.features.spec);
        }
        let png = out.join(format!("corner_{}.png", case.name().replace(' ', "_")));
        viz::side_by_side(&panels).save(&png).map_err(|e| write_err(&png)(e.to_string()))?;
    }
    Ok(reports)
}

/// The observed cells of a sample labelled `case`.
fn case_cells(sample: &Sample, case: CornerCase) -> impl Iterator<Item = usize> + '_ {
    let observed = sample.features.channel(crate::grid::channel::OBSERVED);
    let labels = sample.corner_cases.as_ref().map(|c| c.data.as_slice()).unwrap_or(&[]);
    labels.iter().enumerate().filter(move |&(k, &l)| CornerCase::from_code(l) == case && observed[k] > 0.0).map(|(k, _)| k)
}

fn corner_cost(case: CornerCase, samples: &[&Sample], maps: &[Vec<f32>]) -> CornerCost {
    let (mut sum, mut cells) = (0.0f64, 0usize);
    for (s, map) in samples.iter().zip(maps) {
        for k in case_cells(s, case) {
            sum += map[k] as f64;
            cells += 1;
        }
    }
    CornerCost { case: case.name(), lethal: case.lethal(), mean_cost: (cells > 0).then(|| (sum / cells as f64) as f32), cells }
}

fn markdown(reports: &[ModelReport], samples: usize) -> String {
    let opt = |v: Option<f32>| v.map_or("n/a".to_string(), |v| format!("{v:.3}"));
    let mut md = String::new();
    let _ = writeln!(md, "| model | NLL / trajectory | NLL / step | MHD (m) | PR AUC | precision @ 90 % recall | GT ROC AUC inside | GT ROC AUC outside |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for r in reports {
        let m = &r.metrics;
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.2} | {:.3} | {:.3} | {} | {} |",
            m.model, m.nll_per_trajectory, m.nll_per_step, m.mhd_m, m.pr_auc, m.precision_at_90_recall, opt(m.gt_roc_auc_inside), opt(m.gt_roc_auc_outside)
        );
    }
    if let Some(m) = reports.first().map(|r| &r.metrics) {
        let _ = writeln!(md, "\n{samples} held-out demonstrations, {} collision trajectories, {} sampled paths per model.\n", m.n_collision_trajectories, m.n_sampled_paths);
    }
    let _ = write!(md, "| corner case (observed cells) | truth |");
    for r in reports {
        let _ = write!(md, " {} |", r.metrics.model);
    }
    let _ = write!(md, "\n|---|---|");
    for _ in reports {
        let _ = write!(md, "---|");
    }
    md.push('\n');
    for (i, case) in CornerCase::ALL.iter().enumerate() {
        let cells = reports.first().map_or(0, |r| r.corner_cases[i].cells);
        let _ = write!(md, "| {} ({cells}) | {} |", case.name(), if case.lethal() { "lethal (high)" } else { "free (low)" });
        for r in reports {
            let _ = write!(md, " {} |", opt(r.corner_cases[i].mean_cost));
        }
        md.push('\n');
    }
    md
}

fn pr_plot(reports: &[ModelReport], path: &Path) -> Result<(), String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let (w, h) = (720u32, 540u32);
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
    let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Trajectory classification (positive: traversable)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(54)
        .build_cartesian_2d(0f32..1.02f32, 0f32..1.02f32)
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc("recall").y_desc("precision").label_style(("sans-serif", 15)).draw().map_err(|e| e.to_string())?;
    for (i, r) in reports.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let mut points: Vec<(f32, f32)> = vec![(0.0, r.metrics.pr_curve.first().map_or(1.0, |p| p.precision))];
        points.extend(r.metrics.pr_curve.iter().map(|p| (p.recall, p.precision)));
        let label = format!("{} (AUC {:.3})", r.metrics.model, r.metrics.pr_auc);
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        chart.draw_series(points.iter().skip(1).map(|&p| Circle::new(p, 3, color.filled()))).map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(w, h, pixels).expect("buffer of w x h x 3").save(path).map_err(|e| e.to_string())
}
