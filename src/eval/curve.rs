//! The learning curve (docs/evaluation.md, "The learning curve"): the reports of the same
//! models trained on more and more samples, as one table (with the paired intervals of every
//! difference at each size) and one picture of NLL, MHD, ground-truth ROC AUC and the plans'
//! contact with the truly lethal region against the training samples.

use crate::eval::metrics::EvalReport;
use crate::eval::plot;
use crate::eval::report::{show_interval, Report};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One training-set size and the report (pooled over training seeds) of the models trained on
/// it.
pub struct CurvePoint {
    pub samples: usize,
    pub report: Report,
}

#[derive(Debug, thiserror::Error)]
pub enum CurveError {
    #[error("{path}: {why}")]
    Read { path: std::path::PathBuf, why: String },
    #[error("the report for {samples} samples compares {found:?}, the first {expected:?}: a curve needs the same models at every size")]
    Models { samples: usize, found: Vec<String>, expected: Vec<String> },
    #[error("{path}: {why}")]
    Write { path: std::path::PathBuf, why: String },
}

impl CurvePoint {
    /// The point of `samples` training samples from a `report.json` or `pooled.json`.
    pub fn read(samples: usize, path: &Path) -> Result<CurvePoint, CurveError> {
        let read = |why: String| CurveError::Read { path: path.into(), why };
        let text = std::fs::read_to_string(path).map_err(|e| read(e.to_string()))?;
        Ok(CurvePoint { samples, report: serde_json::from_str(&text).map_err(|e| read(e.to_string()))? })
    }
}

/// A number the curve follows: its name and how a report gives it.
type Metric = (&'static str, fn(&EvalReport) -> Option<f32>);

/// The numbers the curve follows.
const METRICS: [Metric; 5] = [
    ("NLL / trajectory", |m| Some(m.nll_per_trajectory)),
    ("MHD (m)", |m| Some(m.mhd_m)),
    ("GT ROC AUC inside", |m| m.gt_roc_auc_inside),
    ("plans touching truly lethal", |m| m.plans().and_then(|p| p.touching)),
    ("plans: no way though the truth has one", |m| m.plans().and_then(|p| p.no_way)),
];

/// Writes `curve.md` and `curve.png` into `out` from `points` (sorted here by size).
pub fn write_curve(points: &mut [CurvePoint], out: &Path) -> Result<(), CurveError> {
    points.sort_by_key(|p| p.samples);
    let names = |r: &Report| r.models.iter().map(|m| m.metrics.model.clone()).collect::<Vec<_>>();
    let expected = points.first().map(|p| names(&p.report)).unwrap_or_default();
    if let Some(p) = points.iter().find(|p| names(&p.report) != expected) {
        return Err(CurveError::Models { samples: p.samples, found: names(&p.report), expected });
    }
    let write = |path: &Path, why: String| CurveError::Write { path: path.into(), why };
    std::fs::create_dir_all(out).map_err(|e| write(out, e.to_string()))?;
    let md = out.join("curve.md");
    std::fs::write(&md, markdown(points)).map_err(|e| write(&md, e.to_string()))?;
    let png = out.join("curve.png");
    draw_curve(points, &png).map_err(|e| write(&png, e))
}

fn markdown(points: &[CurvePoint]) -> String {
    let mut md = String::new();
    let number = |v: Option<f32>| v.map_or("n/a".into(), |v| format!("{v:.3}"));
    let _ = writeln!(md, "| training samples | model | {} |", METRICS.map(|(name, _)| name).join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(METRICS.len()));
    for p in points {
        for m in &p.report.models {
            let values: Vec<String> = METRICS.iter().map(|(_, of)| number(of(&m.metrics))).collect();
            let _ = writeln!(md, "| {} | {} | {} |", p.samples, m.metrics.model, values.join(" | "));
        }
    }
    let _ = writeln!(
        md,
        "\n| training samples | difference (paired, 95 % bootstrap interval) | NLL / trajectory | MHD (m) | plans touching | plans: no way |\n|---|---|---|---|---|---|"
    );
    let show = |i: Option<&crate::eval::metrics::Interval>, places: usize| i.map_or("n/a".into(), |i| show_interval(i, places));
    for p in points {
        for d in &p.report.differences {
            let plans = d.plans.as_ref();
            let _ = writeln!(
                md,
                "| {} | {} - {} | {} | {} | {} | {} |",
                p.samples,
                d.a,
                d.b,
                show_interval(&d.nll, 2),
                show_interval(&d.mhd_m, 2),
                show(plans.and_then(|p| p.touching.as_ref()), 3),
                show(plans.and_then(|p| p.no_way.as_ref()), 3)
            );
        }
    }
    md
}

/// Four panels (NLL, MHD, ROC AUC, plans touching) against the training samples on a log
/// axis, a line per model.
fn draw_curve(points: &[CurvePoint], path: &Path) -> Result<(), String> {
    let models: Vec<String> = points.first().map_or(Vec::new(), |p| p.report.models.iter().map(|m| m.metrics.model.clone()).collect());
    let (lo, hi) = (points.first().map_or(1, |p| p.samples) as f32, points.last().map_or(10, |p| p.samples) as f32);
    plot::save_png(path, (1000, 760), |root| {
        for (panel, (name, of)) in root.split_evenly((2, 2)).iter().zip(METRICS) {
            let series: Vec<Vec<(f32, f32)>> = (0..models.len())
                .map(|k| points.iter().filter_map(|p| of(&p.report.models[k].metrics).map(|v| (p.samples as f32, v))).collect())
                .collect();
            let values: Vec<f32> = series.iter().flatten().map(|&(_, v)| v).collect();
            // An empty panel (a metric no model has) spans 0..1; a flat one 1 around its value.
            let (y0, y1) = match values.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v))) {
                _ if values.is_empty() => (0.0, 1.0),
                (y0, y1) if y1 <= y0 => (y0 - 0.5, y0 + 0.5),
                range => range,
            };
            let pad = 0.08 * (y1 - y0);
            let mut chart = ChartBuilder::on(panel)
                .caption(name, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d((lo * 0.8..hi * 1.25).log_scale(), y0 - pad..y1 + pad)
                .map_err(|e| e.to_string())?;
            // A log axis gets keys at every 1-2-5 step: labelled only at the curve's sizes, and
            // without their vertical lines, which crowd into a grey band near each decade.
            let sizes: Vec<f32> = points.iter().map(|p| p.samples as f32).collect();
            let at_a_size = |x: &f32| sizes.iter().any(|s| (x / s - 1.0).abs() < 0.01);
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_desc("training samples")
                .x_label_formatter(&|x| if at_a_size(x) { format!("{x:.0}") } else { String::new() })
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
            for (k, line) in series.into_iter().enumerate() {
                plot::labelled_line(&mut chart, k, models[k].clone(), line.clone(), &line)?;
            }
            plot::legend(&mut chart, SeriesLabelPosition::UpperRight, 12)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::report::tests::report_of;
    use crate::eval::report::{Difference, ModelReport};

    fn point(samples: usize, nll: [f32; 2]) -> CurvePoint {
        let models: Vec<EvalReport> = ["scratch", "pretrained"]
            .iter()
            .zip(nll)
            .map(|(name, nll)| {
                let mut m = report_of(name, Vec::new());
                m.nll_per_trajectory = nll;
                m.demo_nll = vec![nll; 4];
                m.demo_mhd = vec![1.0; 4];
                m
            })
            .collect();
        let differences = vec![Difference::between(&models[1], &models[0], 0)];
        let models = models.into_iter().map(|metrics| ModelReport { metrics, corner_cases: Vec::new() }).collect();
        CurvePoint { samples, report: Report { models, differences, drives: Vec::new() } }
    }

    #[test]
    fn the_curve_lists_each_size_in_order_with_its_differences_and_draws_them() {
        let dir = tempfile::tempdir().unwrap();
        let mut points = [point(1000, [76.0, 75.5]), point(100, [90.0, 84.0])];
        write_curve(&mut points, dir.path()).unwrap();
        let md = std::fs::read_to_string(dir.path().join("curve.md")).unwrap();
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| 100 ") || l.starts_with("| 1000 ")).collect();
        assert!(rows[0].starts_with("| 100 | scratch | 90.000 |") && rows[1].starts_with("| 100 | pretrained | 84.000 |"), "{md}");
        assert!(rows[2].starts_with("| 1000 | scratch | 76.000 |"), "sorted by size: {md}");
        assert!(md.contains("| 100 | pretrained - scratch | -6.00 [-6.00, -6.00] |"), "{md}");
        assert!(image::open(dir.path().join("curve.png")).unwrap().width() > 0);
        // Other models at one size: refused, naming it.
        let mut other = point(300, [80.0, 79.0]);
        other.report.models[1].metrics.model = "oracle".into();
        let mut mixed = [point(100, [90.0, 84.0]), other];
        let err = write_curve(&mut mixed, dir.path()).unwrap_err().to_string();
        assert!(err.contains("300 samples") && err.contains("oracle"), "{err}");
    }
}
