//! What the node publishes, calibrated on the training demonstrations (docs/design.md
//! section 2, "Output"): the range offsets (the cost a model puts on cells by where they lie
//! around the vehicle), the lethal threshold and the free level, written into the model file.
//! Training calls [`calibrate`] once on its best model; `costmap_train calibrate` again for a
//! trained model with another recall or other demonstrations.

use super::dataset::SampleSet;
use super::mdp::MdpConfig;
use super::train::{TrainConfig, TrainError};
use crate::eval::metrics::median;
use crate::grid::{channel, distance_transform, range, FeatureGrid, Window};
use crate::model::{CostModel, ModelError, RangeOffsets, RANGE_BAND, RANGE_BANDS, RANGE_SECTORS};
use crate::pipeline::OutputConfig;
use crate::prior::PriorConfig;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Training demonstrations the lethal threshold is calibrated on, at most: every n-th of a
/// larger set (a forward pass each, at every new best epoch).
const THRESHOLD_SAMPLES: usize = 2000;

/// The free level is at most this share of the threshold, so that the graded band between
/// them never vanishes.
const FREE_LEVEL_CAP: f32 = 0.9;

/// Training grids the range offsets are calibrated on, at most: every n-th of a larger set
/// (a forward pass over 32 x 32 m around the vehicle each, at every new best epoch).
const OFFSET_SAMPLES: usize = 250;

/// A [`RangeOffsets`] band and sector is calibrated from at least this many observed cells;
/// one with fewer takes its whole band's median, and a band with fewer its inner neighbour's.
const MIN_OFFSET_CELLS: usize = 200;

/// How the lethal threshold is drawn from the training demonstrations (docs/design.md
/// section 3, "Calibration").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ThresholdRule {
    /// Just above the costliest cell of the `threshold_recall` share of the demonstrations
    /// whose costliest cells are cheapest.
    Recall,
    /// Where the demonstrated cells and the prior's obstacles that no demonstration comes near
    /// are told apart best ([`separation_threshold`]): what the drivers cross against what a
    /// human rule is sure of, not one percentile of the drivers' cells alone.
    Separation,
}

/// Obstacle cells nearer than this to the demonstration are left out of
/// [`separation_threshold`] (m): a driver passing a kerb's end or a post's edge does not make
/// it less of an obstacle, and the prior's edges are a cell or two off.
const SEPARATION_CLEARANCE: f32 = 0.6;

/// The costs a model's published values are scaled by, calibrated on the demonstrations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoLevels {
    /// Just above the costliest cell, its range offset taken off, of the `recall` share of the
    /// demonstrations whose costliest cells are cheapest (the score of eval's trajectory
    /// classification), so at least that share of the demonstrations is all below it.
    pub threshold: f32,
    /// The median cost, its range offset taken off, of the cells the demonstrations drive
    /// over: ground as free as the drivers chose, published as 0.
    pub free_level: f32,
}

/// Sets a model's range offsets (with `config.range_offsets`, unless they would leave no
/// graded band), lethal threshold (or `config.threshold`) and free level from the training grids and demonstrations of `samples`,
/// calibrated beyond the footprint the node leaves out by default; records the recall.
/// Training does so at every best epoch; `costmap_train calibrate` does it for a trained model
/// with another recall or other demonstrations.
pub fn calibrate(model: &mut CostModel, samples: &dyn SampleSet, config: &TrainConfig) -> Result<(), TrainError> {
    let cost = |grid: &FeatureGrid, window: &Window| model.cost_in(grid, window);
    let footprint = OutputConfig::default().footprint_radius;
    let (offsets, mut levels) = calibration(cost, samples, config.threshold_recall, footprint, config.range_offsets)?;
    let separating = config.threshold.is_none() && config.threshold_rule == ThresholdRule::Separation;
    if separating {
        levels.threshold = separation_threshold(cost, samples, &config.prior, &config.mdp, footprint, &offsets)?;
    }
    model.header.range_offsets = offsets;
    let published = PublishedLevels::of(levels, config);
    model.header.threshold = published.threshold;
    model.header.free_level = published.free_level;
    model.header.training.threshold_recall = published.recall.filter(|_| !separating);
    model.header.training.threshold_separation = separating.then_some(config.prior);
    Ok(())
}

/// The lethal threshold of [`ThresholdRule::Separation`]: the cost t at which the share of
/// `prior`'s obstacles at or above t, less the share of the demonstrated cells at or above t,
/// is largest (Youden's J, blind to how many cells each side has), over the demonstrations'
/// MDP windows of `samples`, beyond `footprint_radius`, `offsets` taken off. The obstacles are
/// the prior's rule before inflation, observed, at least [`SEPARATION_CLEARANCE`] from the
/// demonstration; 1 (nothing lethal) if no window holds one.
pub fn separation_threshold(
    cost: impl Fn(&FeatureGrid, &Window) -> Result<Vec<f32>, ModelError> + Sync,
    samples: &dyn SampleSet,
    prior: &PriorConfig,
    mdp: &MdpConfig,
    footprint_radius: f32,
    offsets: &RangeOffsets,
) -> Result<f32, TrainError> {
    let every = samples.len().div_ceil(THRESHOLD_SAMPLES).max(1);
    // Per sample, (cost less its offset, is an obstacle) of its window's cells on either side.
    let per_sample = (0..samples.len())
        .into_par_iter()
        .step_by(every)
        .map(|i| {
            let s = samples.get(i)?;
            let spec = s.features.spec;
            let window = mdp.window(&s.demo, spec.rows, spec.cols);
            let cost = cost(&s.features, &window)?;
            let obstacle = prior.obstacles(&s.features);
            let mut driven = vec![false; spec.cells()];
            s.demo.iter().for_each(|&k| driven[k] = true);
            let clearance = distance_transform(&driven, spec.rows, spec.cols);
            Ok((0..cost.len())
                .filter_map(|local| {
                    let k = window.global(local);
                    let (x, y) = spec.center_of(k);
                    let distance = range(x, y);
                    let side = if driven[k] {
                        false
                    } else if obstacle[k] && clearance[k] * spec.resolution >= SEPARATION_CLEARANCE {
                        true
                    } else {
                        return None;
                    };
                    (distance >= footprint_radius).then(|| (cost[local] - offsets.at(x, y, distance), side))
                })
                .collect())
        })
        .collect::<Result<Vec<Vec<(f32, bool)>>, TrainError>>()?;
    let mut cells: Vec<(f32, bool)> = per_sample.into_iter().flatten().collect();
    let obstacles = cells.iter().filter(|(_, o)| *o).count();
    let driven = cells.len() - obstacles;
    if obstacles == 0 || driven == 0 {
        return Ok(1.0);
    }
    // From the costliest cell down: at each distinct cost, the shares at or above it.
    cells.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut above_obstacles, mut above_driven, mut best) = (0usize, 0usize, (f32::MIN, 1.0f32));
    for (i, &(c, is_obstacle)) in cells.iter().enumerate() {
        if is_obstacle {
            above_obstacles += 1;
        } else {
            above_driven += 1;
        }
        if cells.get(i + 1).is_some_and(|next| next.0 == c) {
            continue;
        }
        let j = above_obstacles as f32 / obstacles as f32 - above_driven as f32 / driven as f32;
        if j > best.0 {
            best = (j, c);
        }
    }
    // Above 0, so that a free level stays below it.
    Ok(best.1.clamp(1e-3, 1.0))
}

/// The levels a model file records from a calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PublishedLevels {
    threshold: f32,
    free_level: f32,
    /// The recall the threshold was calibrated at; `None` for a fixed threshold.
    recall: Option<f32>,
}

impl PublishedLevels {
    /// A fixed threshold (`config.threshold`) wins over the calibrated one; the free level stays
    /// at most [`FREE_LEVEL_CAP`] of the threshold, so that a graded band remains between them.
    fn of(levels: DemoLevels, config: &TrainConfig) -> PublishedLevels {
        let threshold = config.threshold.unwrap_or(levels.threshold);
        PublishedLevels {
            threshold,
            free_level: levels.free_level.min(FREE_LEVEL_CAP * threshold),
            recall: Some(config.threshold_recall).filter(|_| config.threshold.is_none()),
        }
    }
}

/// The range offsets of a model's `cost` (with `with_offsets`) and the levels taken on them,
/// beyond `footprint_radius`: [`range_offsets`], then [`demo_levels`]. Offsets that leave no
/// graded band (the free level above [`FREE_LEVEL_CAP`] of the threshold) are dropped: the
/// costs do not set the drivers' costliest cells apart from the ground they drive over by
/// enough to correct them (the main job's model: with them its free cells published at a
/// median of 34, not 1, and it refused more routes; E41).
pub fn calibration(
    cost: impl Fn(&FeatureGrid, &Window) -> Result<Vec<f32>, ModelError> + Copy + Sync,
    samples: &dyn SampleSet,
    recall: f32,
    footprint_radius: f32,
    with_offsets: bool,
) -> Result<(RangeOffsets, DemoLevels), TrainError> {
    if with_offsets {
        let offsets = range_offsets(cost, samples, footprint_radius)?;
        let levels = demo_levels(cost, samples, recall, footprint_radius, &offsets)?;
        if offsets.is_zero() || levels.free_level <= FREE_LEVEL_CAP * levels.threshold {
            return Ok((offsets, levels));
        }
    }
    let none = RangeOffsets::default();
    Ok((none, demo_levels(cost, samples, recall, footprint_radius, &none)?))
}

/// The range offsets of a model's `cost` on the observed cells of the grids of `samples`
/// beyond `footprint_radius` and within 16 m of the vehicle: per band and sector their median
/// less the median of them all; none if no band holds enough of them. `cost(grid, window)`
/// gives the costs of a window of the grid (row-major): the square around the vehicle.
pub fn range_offsets(
    cost: impl Fn(&FeatureGrid, &Window) -> Result<Vec<f32>, ModelError> + Sync,
    samples: &dyn SampleSet,
    footprint_radius: f32,
) -> Result<RangeOffsets, TrainError> {
    // Per grid, its observed cells' (band, sector, cost); the grids in parallel.
    let per_grid = (0..samples.len())
        .into_par_iter()
        .step_by(samples.len().div_ceil(OFFSET_SAMPLES).max(1))
        .map(|i| {
            let s = samples.get(i)?;
            let spec = s.features.spec;
            let reach = (RANGE_BANDS as f32 * RANGE_BAND / spec.resolution).ceil() as usize;
            let window = Window::around(&[spec.rows / 2 * spec.cols + spec.cols / 2], spec.rows, spec.cols, reach);
            let cost = cost(&s.features, &window)?;
            let observed = s.features.channel(channel::OBSERVED);
            Ok(cost
                .iter()
                .enumerate()
                .filter_map(|(local, &c)| {
                    let k = window.global(local);
                    let (x, y) = spec.center_of(k);
                    let distance = range(x, y);
                    (observed[k] > 0.0 && distance >= footprint_radius && distance < RANGE_BANDS as f32 * RANGE_BAND)
                        .then(|| (RangeOffsets::bucket(x, y, distance), c))
                })
                .collect())
        })
        .collect::<Result<Vec<Vec<_>>, TrainError>>()?;
    let mut buckets: Vec<[Vec<f32>; RANGE_SECTORS]> = vec![Default::default(); RANGE_BANDS];
    for ((band, sector), c) in per_grid.into_iter().flatten() {
        buckets[band][sector].push(c);
    }
    // Unset only where no cell was observed, and then no band is calibrated.
    let everywhere = median(buckets.iter().flatten().flatten().copied().collect()).unwrap_or(0.0);
    let mut levels: Vec<Option<[f32; RANGE_SECTORS]>> = Vec::with_capacity(RANGE_BANDS);
    for band in buckets {
        let whole =
            median(band.iter().flatten().copied().collect()).filter(|_| band.iter().map(Vec::len).sum::<usize>() >= MIN_OFFSET_CELLS);
        levels.push(whole.map(|whole| {
            band.map(|cells| if cells.len() >= MIN_OFFSET_CELLS { median(cells).unwrap_or(whole) } else { whole } - everywhere)
        }));
    }
    let mut offsets = RangeOffsets::default();
    if let Some(first) = levels.iter().flatten().next().copied() {
        let mut row = first;
        for (offset, band) in offsets.0.iter_mut().zip(&levels) {
            row = band.unwrap_or(row);
            *offset = row;
        }
    }
    Ok(offsets)
}

/// The lethal threshold and the free level of a model's `cost`, `offsets` taken off, on the
/// demonstrations of `samples`, over their cells beyond `footprint_radius` of the vehicle (the
/// node never publishes the cells within it lethal; see [`OutputConfig::footprint_radius`]).
/// `cost(grid, window)` gives the costs of a window of the grid (row-major): each
/// demonstration's bounding box, all that is read, so that the network need not run on the
/// whole grid.
pub fn demo_levels(
    cost: impl Fn(&FeatureGrid, &Window) -> Result<Vec<f32>, ModelError> + Sync,
    samples: &dyn SampleSet,
    recall: f32,
    footprint_radius: f32,
    offsets: &RangeOffsets,
) -> Result<DemoLevels, TrainError> {
    let every = samples.len().div_ceil(THRESHOLD_SAMPLES).max(1);
    // Each demonstration's cells beyond the footprint, their offsets taken off.
    let demo_costs = (0..samples.len())
        .into_par_iter()
        .step_by(every)
        .map(|i| {
            let s = samples.get(i)?;
            let spec = s.features.spec;
            let window = Window::around(&s.demo, spec.rows, spec.cols, 0);
            let cost = cost(&s.features, &window)?;
            Ok(s.demo
                .iter()
                .filter_map(|&k| {
                    let (x, y) = spec.center_of(k);
                    let distance = range(x, y);
                    (distance >= footprint_radius).then(|| cost[window.local(k)] - offsets.at(x, y, distance))
                })
                .collect())
        })
        .filter(|costs: &Result<Vec<f32>, TrainError>| costs.as_ref().map_or(true, |c| !c.is_empty()))
        .collect::<Result<Vec<Vec<f32>>, TrainError>>()?;
    let mut scores: Vec<f32> = demo_costs.iter().map(|c| c.iter().copied().fold(f32::MIN, f32::max)).collect();
    let free_level = median(demo_costs.into_iter().flatten().collect()).ok_or(TrainError::Empty("training"))?;
    scores.sort_by(f32::total_cmp);
    let keep = ((scores.len() as f32 * recall).ceil() as usize).clamp(1, scores.len());
    Ok(DemoLevels { threshold: scores[keep - 1].next_up().min(1.0), free_level })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::learn::dataset::{Drive, Sample};
    use crate::msgs::std_msgs::Header;

    #[test]
    fn levels_are_calibrated_on_the_demonstration_cells_beyond_the_footprint() {
        let spec = GridSpec { rows: 9, cols: 9, resolution: 1.0 };
        // From the vehicle's cell (0 m) along +x: 1, 2, 3 and 4 m out.
        let demo: Vec<usize> = (4..9).map(|c| 4 * 9 + c).collect();
        let sample = Sample {
            features: FeatureGrid::empty(Header::default(), spec),
            demo: demo.clone(),
            demo_path: Vec::new(),
            truth: None,
            corner_cases: None,
        };
        let drives = vec![Drive { bag: "b".into(), samples: vec![sample], skipped_short: 0, frames: 1 }];
        let cost = |_: &FeatureGrid, window: &Window| {
            let mut c = vec![0.0; spec.cells()];
            for (k, v) in demo.iter().zip([0.9, 0.8, 0.2, 0.25, 0.3]) {
                c[*k] = v;
            }
            Ok(window.crop(&c))
        };
        // Within 1.5 m (the first two cells) the costs are left out.
        let none = RangeOffsets::default();
        let levels = demo_levels(cost, &drives, 1.0, 1.5, &none).unwrap();
        assert_eq!(levels, DemoLevels { threshold: 0.3f32.next_up(), free_level: 0.25 });
        let all = demo_levels(cost, &drives, 1.0, 0.0, &none).unwrap();
        assert_eq!(all.threshold, 0.9f32.next_up());
    }

    /// The separation threshold lies between the drivers' cells and the prior's obstacles
    /// away from them, where one percentile of the drivers' cells alone would follow their
    /// costliest cell (a kerb the prior bars and the drivers cross).
    #[test]
    fn the_separation_threshold_tells_the_driven_cells_from_the_prior_s_obstacles() {
        let spec = GridSpec { rows: 40, cols: 40, resolution: 0.25 };
        let mut features = FeatureGrid::empty(Header::default(), spec);
        features.channel_mut(channel::OBSERVED).fill(1.0);
        // Driven from the vehicle 4 m ahead along +x (row 20); obstacles on rows 26-27, 1.5 m
        // to the left, and a kerb the drive crosses 3 m out (on the demonstration: never an
        // obstacle cell of the separation, but the costliest driven cell).
        let demo: Vec<usize> = (20..37).map(|c| 20 * spec.cols + c).collect();
        let wall: Vec<usize> = (26..28).flat_map(|r| (22..36).map(move |c| r * spec.cols + c)).collect();
        for &k in &wall {
            features.channel_mut(channel::RANGE_Z)[k] = 1.0;
        }
        let kerb = 20 * spec.cols + 32;
        features.channel_mut(channel::RANGE_Z)[kerb] = 1.0;
        let sample = Sample { features, demo: demo.clone(), demo_path: Vec::new(), truth: None, corner_cases: None };
        let drives = vec![Drive { bag: "b".into(), samples: vec![sample], skipped_short: 0, frames: 1 }];
        // Driven cells 0.2, the kerb 0.95; the wall 0.6, but for one cell at 0.1; the rest 0.3.
        let cost = |_: &FeatureGrid, window: &Window| {
            let mut c = vec![0.3; spec.cells()];
            demo.iter().for_each(|&k| c[k] = 0.2);
            wall.iter().for_each(|&k| c[k] = 0.6);
            c[wall[3]] = 0.1;
            c[kerb] = 0.95;
            Ok(window.crop(&c))
        };
        let (prior, mdp, none) = (PriorConfig::default(), MdpConfig::default(), RangeOffsets::default());
        let t = separation_threshold(cost, &drives, &prior, &mdp, 1.0, &none).unwrap();
        assert_eq!(t, 0.6, "every obstacle cell but one at or above, one driven cell of 13 (the kerb)");
        assert_eq!(demo_levels(cost, &drives, 0.85, 1.0, &none).unwrap().threshold, 0.95f32.next_up());
        // Obstacles nearer the drive than the clearance are not counted: the wall moved next to it.
        let near = |_: &FeatureGrid, window: &Window| Ok(window.crop(&vec![0.5; spec.cells()]));
        let mut touching = drives.clone();
        touching[0].samples[0].features.channel_mut(channel::RANGE_Z).fill(0.0);
        touching[0].samples[0].features.channel_mut(channel::RANGE_Z)[21 * spec.cols + 30] = 1.0;
        assert_eq!(separation_threshold(near, &touching, &prior, &mdp, 1.0, &none).unwrap(), 1.0, "no obstacle: nothing lethal");
    }

    #[test]
    fn range_offsets_are_the_observed_costs_by_place_around_the_vehicle() {
        // 20 grids of 25 x 25 m: 0.2 behind the vehicle within 3 m, 0.1 elsewhere, 0.9 on an
        // unobserved patch 4-6 m ahead.
        let spec = GridSpec { rows: 100, cols: 100, resolution: 0.25 };
        let unobserved = |x: f32, y: f32| (4.0..6.0).contains(&x) && y.abs() < 3.0;
        let mut features = FeatureGrid::empty(Header::default(), spec);
        for k in 0..spec.cells() {
            let (x, y) = spec.center_of(k);
            features.channel_mut(channel::OBSERVED)[k] = if unobserved(x, y) { 0.0 } else { 1.0 };
        }
        let sample = Sample { features, demo: vec![0, 1], demo_path: Vec::new(), truth: None, corner_cases: None };
        let drives = vec![Drive { bag: "b".into(), samples: vec![sample; 20], skipped_short: 0, frames: 20 }];
        let cost = |_: &FeatureGrid, window: &Window| {
            let c: Vec<f32> = (0..spec.cells())
                .map(|k| match spec.center_of(k) {
                    (x, y) if unobserved(x, y) => 0.9,
                    (x, y) if x < 0.0 && range(x, y) < 3.0 => 0.2,
                    _ => 0.1,
                })
                .collect();
            Ok(window.crop(&c))
        };
        let offsets = range_offsets(cost, &drives, 2.0).unwrap();
        let near = |a: f32, b: f32| (a - b).abs() < 1e-6;
        let at = |x: f32, y: f32| offsets.at(x, y, range(x, y));
        assert!(near(at(-2.2, 0.0), 0.1) && near(at(-2.0, 1.0), 0.1), "behind, within 3 m: {offsets:?}");
        assert_eq!((at(2.2, 0.0), at(-3.5, 0.0)), (0.0, 0.0), "ahead, and behind beyond 3 m");
        assert_eq!(at(-1.0, 0.0), at(-2.2, 0.0), "within the footprint: the first calibrated band's");
        assert_eq!(at(5.0, 0.0), 0.0, "unobserved cells do not count");
        assert_eq!(at(-30.0, 0.0), 0.0, "beyond 16 m: the last band's");
        // Nothing observed: no offsets.
        let mut blind = drives.clone();
        blind[0].samples.iter_mut().for_each(|s| s.features.channel_mut(channel::OBSERVED).fill(0.0));
        assert!(range_offsets(cost, &blind, 2.0).unwrap().is_zero());
    }

    #[test]
    fn the_threshold_and_the_free_level_take_the_offsets_off() {
        // 150 demonstrations along +x from the vehicle, 0-5 m out in 0.25 m cells: 0.2 within
        // 3 m, 0.1 beyond, but for one cell 4 m out that costs 0.1 + 0.001 i in the i-th; the
        // offsets take 0.1 off within 3 m.
        let spec = GridSpec { rows: 1, cols: 41, resolution: 0.25 };
        let demo: Vec<usize> = (20..41).collect();
        let samples: Vec<Sample> = (0..150)
            .map(|i| {
                let mut features = FeatureGrid::empty(Header::default(), spec);
                features.channel_mut(0)[0] = i as f32;
                Sample { features, demo: demo.clone(), demo_path: Vec::new(), truth: None, corner_cases: None }
            })
            .collect();
        let drives = vec![Drive { bag: "b".into(), samples, skipped_short: 0, frames: 150 }];
        let cost = |grid: &FeatureGrid, window: &Window| {
            let i = grid.channel(0)[0];
            let c: Vec<f32> = (0..spec.cells())
                .map(|k| match spec.distance_from_vehicle(k) {
                    d if d < 3.0 => 0.2,
                    4.0 => 0.1 + 0.001 * i,
                    _ => 0.1,
                })
                .collect();
            Ok(window.crop(&c))
        };
        let mut offsets = RangeOffsets::default();
        offsets.0[..6].iter_mut().for_each(|band| band.fill(0.1));
        let levels = demo_levels(cost, &drives, 0.85, 2.0, &offsets).unwrap();
        assert!((levels.free_level - 0.1).abs() < 1e-6, "{}", levels.free_level);
        // The threshold lies above the 128th demonstration's cell 4 m out, not at the near 0.2.
        assert!((levels.threshold - 0.227).abs() < 1e-6, "{}", levels.threshold);
        // At recall 0.5, the 75th's; without offsets (the design's formula) the near cells set it.
        let half = demo_levels(cost, &drives, 0.5, 2.0, &offsets).unwrap();
        assert!((half.threshold - 0.174).abs() < 1e-6, "{}", half.threshold);
        let plain = demo_levels(cost, &drives, 0.5, 2.0, &RangeOffsets::default()).unwrap();
        assert_eq!(plain.threshold, 0.2f32.next_up());
    }

    #[test]
    fn a_fixed_threshold_wins_and_the_free_level_stays_below_it() {
        let levels = DemoLevels { threshold: 0.6, free_level: 0.4 };
        let calibrated = TrainConfig { threshold: None, threshold_recall: 0.9, ..Default::default() };
        assert_eq!(PublishedLevels::of(levels, &calibrated), PublishedLevels { threshold: 0.6, free_level: 0.4, recall: Some(0.9) });
        // A fixed threshold below the drivers' median cost: the free level is capped under it.
        let fixed = TrainConfig { threshold: Some(0.3), ..calibrated.clone() };
        let published = PublishedLevels::of(levels, &fixed);
        assert_eq!((published.threshold, published.recall), (0.3, None));
        assert!((published.free_level - FREE_LEVEL_CAP * 0.3).abs() < 1e-7, "{published:?}");
        // A calibrated free level near its threshold is capped too.
        let close = PublishedLevels::of(DemoLevels { threshold: 0.5, free_level: 0.49 }, &calibrated);
        assert!((close.free_level - 0.45).abs() < 1e-7, "{close:?}");
    }

    #[test]
    fn offsets_that_leave_no_graded_band_are_dropped() {
        // Every cell costs 0.2 within 3 m of the vehicle and 0.1 beyond, the demonstrations'
        // too: taking the near 0.1 off leaves them all at the free level.
        let spec = GridSpec { rows: 41, cols: 41, resolution: 0.25 };
        let mut features = FeatureGrid::empty(Header::default(), spec);
        features.channel_mut(channel::OBSERVED).fill(1.0);
        let demo: Vec<usize> = (20..41).map(|c| 20 * 41 + c).collect();
        let sample = Sample { features, demo, demo_path: Vec::new(), truth: None, corner_cases: None };
        let drives = vec![Drive { bag: "b".into(), samples: vec![sample; 200], skipped_short: 0, frames: 200 }];
        let cost = |_: &FeatureGrid, window: &Window| {
            let c: Vec<f32> = (0..spec.cells()).map(|k| if spec.distance_from_vehicle(k) < 3.0 { 0.2 } else { 0.1 }).collect();
            Ok(window.crop(&c))
        };
        assert!(!range_offsets(cost, &drives, 2.0).unwrap().is_zero());
        let (offsets, levels) = calibration(cost, &drives, 0.85, 2.0, true).unwrap();
        assert!(offsets.is_zero());
        assert_eq!(levels, DemoLevels { threshold: 0.2f32.next_up(), free_level: 0.1 });
    }
}
