//! Pictures: feature channels, cost maps (obstacles blue, traversable yellow, as in the paper's
//! figures), ground truth, paths and the vehicle, as top-down images with +x to the right
//! and +y up.

use crate::grid::{FeatureGrid, GridSpec};
use crate::msgs::nav_msgs::OccupancyGrid;
use image::{Rgb, RgbImage};

/// Pixels per grid cell.
pub const SCALE: u32 = 2;
const UNKNOWN: Rgb<u8> = Rgb([90, 90, 90]);
const GAP: u32 = 6;

/// Traversable yellow (cost 0) to obstacle blue (cost 1).
pub fn cost_color(cost: f32) -> Rgb<u8> {
    let t = cost.clamp(0.0, 1.0);
    let (a, b) = ([250.0, 215.0, 30.0], [25.0, 45.0, 190.0]);
    Rgb(std::array::from_fn(|i| (a[i] + t * (b[i] - a[i])) as u8))
}

/// A dark-to-bright ramp (close to viridis) for feature values in [lo, hi].
pub fn heat_color(value: f32, lo: f32, hi: f32) -> Rgb<u8> {
    const STOPS: [[f32; 3]; 5] = [[68.0, 1.0, 84.0], [59.0, 82.0, 139.0], [33.0, 145.0, 140.0], [94.0, 201.0, 98.0], [253.0, 231.0, 37.0]];
    let t = ((value - lo) / (hi - lo)).clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    Rgb(std::array::from_fn(|c| (STOPS[i][c] + f * (STOPS[i + 1][c] - STOPS[i][c])) as u8))
}

/// An image of a grid, one colour per cell (row-major cells, cell (0,0) at the bottom left).
pub fn grid_image(spec: GridSpec, color: impl Fn(usize) -> Rgb<u8>) -> RgbImage {
    let (w, h) = (spec.cols as u32 * SCALE, spec.rows as u32 * SCALE);
    RgbImage::from_fn(w, h, |px, py| {
        let (col, row) = ((px / SCALE) as usize, spec.rows - 1 - (py / SCALE) as usize);
        color(row * spec.cols + col)
    })
}

/// One feature channel; unobserved cells grey.
pub fn feature_image(grid: &FeatureGrid, channel: usize, lo: f32, hi: f32) -> RgbImage {
    let plane = grid.channel(channel);
    let observed = grid.channel(crate::grid::channel::OBSERVED);
    grid_image(grid.spec, |k| if observed[k] > 0.0 { heat_color(plane[k], lo, hi) } else { UNKNOWN })
}

/// A cost map with costs in [0, 1]; NaN is unknown.
pub fn cost_image(spec: GridSpec, costs: &[f32]) -> RgbImage {
    grid_image(spec, |k| if costs[k].is_nan() { UNKNOWN } else { cost_color(costs[k]) })
}

/// What the node publishes for `cost` over `grid` with `output` (its threshold and free
/// level): free yellow, graded toward blue, lethal blue, unknown grey.
pub fn published_image(grid: &FeatureGrid, cost: &[f32], output: &crate::pipeline::OutputConfig) -> RgbImage {
    occupancy_image(&output.occupancy_grid(grid, cost))
}

/// An OccupancyGrid (0..100, -1 unknown).
pub fn occupancy_image(grid: &OccupancyGrid) -> RgbImage {
    let spec = GridSpec { rows: grid.info.height as usize, cols: grid.info.width as usize, resolution: grid.info.resolution };
    grid_image(spec, |k| match grid.data[k] {
        v if v < 0 => UNKNOWN,
        v => cost_color(v as f32 / 100.0),
    })
}

fn to_pixel(spec: GridSpec, x: f32, y: f32) -> (f32, f32) {
    let (x0, y0) = spec.origin();
    let px = (x - x0) / spec.resolution * SCALE as f32;
    let py = (spec.rows as f32 - (y - y0) / spec.resolution) * SCALE as f32;
    (px, py)
}

fn put(img: &mut RgbImage, x: f32, y: f32, color: Rgb<u8>) {
    if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, color);
    }
}

/// Draws a path given in the grid frame (metres), two pixels wide.
pub fn draw_path(img: &mut RgbImage, spec: GridSpec, path: &[(f32, f32)], color: Rgb<u8>) {
    for pair in path.windows(2) {
        let (a, b) = (to_pixel(spec, pair[0].0, pair[0].1), to_pixel(spec, pair[1].0, pair[1].1));
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for s in 0..=steps {
            let t = s as f32 / steps as f32;
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
                put(img, x + dx - 0.5, y + dy - 0.5, color);
            }
        }
    }
}

/// Draws the vehicle at the grid centre as a triangle pointing along +x.
pub fn draw_vehicle(img: &mut RgbImage, spec: GridSpec) {
    let (cx, cy) = to_pixel(spec, 0.0, 0.0);
    let size = 1.2 / spec.resolution * SCALE as f32;
    for i in 0..=(size as i32) {
        let half = (size - i as f32) * 0.45;
        for j in -(half as i32)..=(half as i32) {
            put(img, cx - size * 0.4 + i as f32, cy + j as f32, Rgb([255, 255, 255]));
        }
    }
}

/// Panels side by side on a dark background.
pub fn side_by_side(panels: &[RgbImage]) -> RgbImage {
    arranged(panels, true)
}

/// Panels one above the other on a dark background.
pub fn stacked(panels: &[RgbImage]) -> RgbImage {
    arranged(panels, false)
}

/// Panels in a row (`across`) or a column, `GAP` apart.
fn arranged(panels: &[RgbImage], across: bool) -> RgbImage {
    let along = |p: &RgbImage| if across { p.width() } else { p.height() };
    let beside = |p: &RgbImage| if across { p.height() } else { p.width() };
    let length = panels.iter().map(along).sum::<u32>() + GAP * panels.len().saturating_sub(1) as u32;
    let breadth = panels.iter().map(beside).max().unwrap_or(0);
    let (w, h) = if across { (length, breadth) } else { (breadth, length) };
    let mut out = RgbImage::from_pixel(w, h, Rgb([20, 20, 20]));
    let mut at = 0i64;
    for p in panels {
        let (x, y) = if across { (at, 0) } else { (0, at) };
        image::imageops::overlay(&mut out, p, x, y);
        at += i64::from(along(p) + GAP);
    }
    out
}

/// The picture of a bag's frame: max_z, range_z and intensity, its ground truth (grey where
/// not recorded), then `cost_panels` (cost maps of the frame, e.g. [`cost_image`] or
/// [`published_image`]); the truth and cost panels with the path driven next (red), every
/// panel with the vehicle.
pub fn frame_picture(frame: &crate::learn::dataset::BagFrame, cost_panels: Vec<RgbImage>) -> RgbImage {
    use crate::grid::channel;
    let (features, spec) = (&frame.features, frame.features.spec);
    let mut panels = vec![
        feature_image(features, channel::MAX_Z, 0.0, 3.0),
        feature_image(features, channel::RANGE_Z, 0.0, 1.0),
        feature_image(features, channel::INTENSITY, 0.0, 80.0),
    ];
    let truth = frame
        .truth
        .as_ref()
        .map_or_else(|| RgbImage::from_pixel(spec.cols as u32 * SCALE, spec.rows as u32 * SCALE, UNKNOWN), occupancy_image);
    let mut costs = vec![truth];
    costs.extend(cost_panels);
    for p in &mut costs {
        if let Some(path) = &frame.path {
            draw_path(p, spec, path, Rgb([230, 30, 30]));
        }
    }
    panels.extend(costs);
    for p in &mut panels {
        draw_vehicle(p, spec);
    }
    side_by_side(&panels)
}

/// A sample's picture: max_z, the ground truth (if recorded) and what the node publishes for
/// `cost` with `output`, with the demonstration in red and the vehicle.
pub fn sample_picture(sample: &crate::learn::dataset::Sample, cost: &[f32], output: &crate::pipeline::OutputConfig) -> RgbImage {
    let spec = sample.features.spec;
    let mut panels = vec![feature_image(&sample.features, crate::grid::channel::MAX_Z, 0.0, 3.0)];
    if let Some(truth) = &sample.truth {
        panels.push(occupancy_image(truth));
    }
    panels.push(published_image(&sample.features, cost, output));
    for p in &mut panels[1..] {
        draw_path(p, spec, &sample.demo_path, Rgb([230, 30, 30]));
    }
    for p in &mut panels {
        draw_vehicle(p, spec);
    }
    side_by_side(&panels)
}

/// A frame of a bag as `costmap_train bags frame` draws it: its features and ground truth
/// ([`frame_picture`]), the manual prior's cost map and, given a model, what the node would
/// publish with it.
pub fn frame_with_costs(
    frame: &crate::learn::dataset::BagFrame,
    prior: &crate::prior::PriorConfig,
    model: Option<&crate::pipeline::CostFunction>,
) -> Result<RgbImage, crate::model::ModelError> {
    let features = &frame.features;
    let mut panels = vec![cost_image(features.spec, &prior.cost(features))];
    if let Some(model) = model {
        panels.push(published_image(features, &model.cost(features)?, &model.output()));
    }
    Ok(frame_picture(frame, panels))
}

/// [`sample_picture`]s of `samples` with `source`'s costs, as `dir/frame_NN.png`.
pub fn save_sample_pictures(
    dir: &std::path::Path,
    samples: &[&crate::learn::dataset::Sample],
    source: &crate::pipeline::CostFunction,
) -> Result<(), PictureError> {
    std::fs::create_dir_all(dir).map_err(|e| PictureError { path: dir.into(), why: e.to_string() })?;
    for (i, s) in samples.iter().enumerate() {
        let png = dir.join(format!("frame_{i:02}.png"));
        let cost = source.cost(&s.features).map_err(|e| PictureError { path: png.clone(), why: e.to_string() })?;
        sample_picture(s, &cost, &source.output()).save(&png).map_err(|e| PictureError { path: png.clone(), why: e.to_string() })?;
    }
    Ok(())
}

/// A picture that could not be made or written, and why.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {why}")]
pub struct PictureError {
    pub path: std::path::PathBuf,
    pub why: String,
}
