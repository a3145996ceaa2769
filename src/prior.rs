//! The hand-made cost functions, the human prior (docs/design.md section 3).
//!
//! The manual rule is the paper's: a cell is an obstacle when its height range exceeds a
//! threshold; obstacles are inflated by the vehicle's half width; cost 1 for obstacles and
//! inflated cells, 0 elsewhere, `unknown_cost` where unobserved. It keeps the paper's failure
//! modes on purpose: slopes and underpasses look like obstacles, stairs and grass look free,
//! thin bollards are inflated shut.
//!
//! The expert rules ([`ExpertRules`], `rules: expert`) are what an engineer who reads the
//! surface channels would write instead (docs/design.md section 3, "What no demonstration
//! decides"): an obstacle is a thick surface interval, a step in the surface too tall to
//! climb, a flight of risers, or vegetation; a ceiling above the surface is headroom, not an
//! obstacle, and a continuous grade steps by less than a riser from cell to cell. The same
//! inflation and unknown cost follow.

use crate::grid::{channel, distance_transform, FeatureGrid};
use serde::{Deserialize, Serialize};

/// Which rules mark a cell as an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PriorRules {
    /// The paper's: `range_z` above `height_threshold`.
    Manual,
    /// [`ExpertRules`] on the surface channels.
    Expert,
}

impl PriorRules {
    /// The name a model list and the node's `model` parameter use for the prior with these
    /// rules.
    pub fn name(self) -> &'static str {
        match self {
            PriorRules::Manual => "manual",
            PriorRules::Expert => "expert",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PriorConfig {
    /// An obstacle is taller than this (m): the manual rule reads a cell's `range_z`, the
    /// expert rules its surface interval's `thickness`.
    pub height_threshold: f32,
    /// Obstacles are inflated by this much: the vehicle's half width (m).
    pub inflation_radius: f32,
    /// Cost of unobserved cells that no inflation reaches.
    pub unknown_cost: f32,
    pub rules: PriorRules,
    /// The expert rules' settings (read with `rules: expert` only).
    pub expert: ExpertRules,
}

impl Default for PriorConfig {
    fn default() -> Self {
        PriorConfig {
            height_threshold: 0.3,
            inflation_radius: 0.6,
            unknown_cost: 0.5,
            rules: PriorRules::Manual,
            expert: ExpertRules::default(),
        }
    }
}

/// The expert prior's obstacles. The *step* of an observed cell is the largest |`surface_z`|
/// difference to its observed 4-neighbours; the *graded* surface is every observed cell that
/// the ground level (|`surface_z`| below `step_min`) reaches through 4-neighbours whose
/// surfaces differ by less than `step_min`: ramps and their decks, underpass floors, the
/// ground; never a car's roof or a wall's top, which stand on a step.
/// - A surface interval thicker than `height_threshold` off the graded surface is a wall, a
///   car, a post (a ceiling is not part of the interval beneath it). On it, it is a grated
///   deck whose ground below the beams could not tell apart from it: a continuous grade.
/// - A step above `step_max` is an edge no wheel climbs: a wall's top seen by few beams, a
///   drop.
/// - A *riser* is a cell whose step is from `step_min` to `step_max` (a stair's step, a kerb);
///   a cell with at least `riser_cells` risers in the square of `riser_radius` around it is on
///   a flight of steps or a kerb, which this vehicle does not climb. A continuous
///   grade under the climb limit steps by less than `step_min` a cell (a 10 % ramp: 0.025 m at
///   0.25 m cells) and is drivable.
/// - A mean `intensity` at or above `vegetation_intensity` is vegetation (lawns reflect the
///   near infrared strongly; 0 turns the rule off).
///
/// Measured on the paper table's held-out corner drives (E112, three seeds): 68 % of the
/// stairs' cells and 100 % of the lawns barred, against the manual rule's 6 % and 0 %.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExpertRules {
    /// The smallest step that is a riser (m).
    pub step_min: f32,
    /// The tallest step that is a riser; taller ones are obstacles themselves (m).
    pub step_max: f32,
    /// Riser cells in the square of `riser_radius` around a cell that make it part of a flight.
    pub riser_cells: u32,
    /// How far a flight's risers are looked for (m).
    pub riser_radius: f32,
    /// Mean intensity at and above which an observed cell is vegetation; 0: no such rule.
    pub vegetation_intensity: f32,
}

impl Default for ExpertRules {
    fn default() -> Self {
        ExpertRules { step_min: 0.08, step_max: 0.35, riser_cells: 2, riser_radius: 0.5, vegetation_intensity: 62.0 }
    }
}

impl ExpertRules {
    /// The expert obstacles of `grid` (before inflation), `height_threshold` the thickness of
    /// an obstacle's interval.
    fn obstacles(&self, grid: &FeatureGrid, height_threshold: f32) -> Vec<bool> {
        let spec = grid.spec;
        let (rows, cols) = (spec.rows, spec.cols);
        let observed = grid.channel(channel::OBSERVED);
        let surface = grid.channel(channel::SURFACE_Z);
        let thickness = grid.channel(channel::THICKNESS);
        let intensity = grid.channel(channel::INTENSITY);
        let step: Vec<f32> = (0..rows * cols)
            .map(|k| {
                if observed[k] <= 0.0 {
                    return 0.0;
                }
                neighbours(k, rows, cols).filter(|&n| observed[n] > 0.0).map(|n| (surface[k] - surface[n]).abs()).fold(0.0, f32::max)
            })
            .collect();
        let graded = graded_surface(surface, observed, rows, cols, self.step_min);
        let riser: Vec<bool> = step.iter().map(|&s| s >= self.step_min && s <= self.step_max).collect();
        let risers_near = box_counts(&riser, rows, cols, (self.riser_radius / spec.resolution).round() as usize);
        (0..rows * cols)
            .map(|k| {
                observed[k] > 0.0
                    && (((thickness[k] > height_threshold || step[k] > self.step_max) && !graded[k])
                        || risers_near[k] >= self.riser_cells
                        || (self.vegetation_intensity > 0.0 && intensity[k] >= self.vegetation_intensity))
            })
            .collect()
    }
}

/// The 4-neighbours of cell `k` of a `rows` x `cols` grid, row-major.
fn neighbours(k: usize, rows: usize, cols: usize) -> impl Iterator<Item = usize> {
    let (i, j) = (k / cols, k % cols);
    [(i > 0).then(|| k - cols), (i + 1 < rows).then(|| k + cols), (j > 0).then(|| k - 1), (j + 1 < cols).then(|| k + 1)]
        .into_iter()
        .flatten()
}

/// The observed cells that the ground level (|`surface`| below `step`) reaches through
/// observed 4-neighbours whose surfaces differ by less than `step`.
fn graded_surface(surface: &[f32], observed: &[f32], rows: usize, cols: usize, step: f32) -> Vec<bool> {
    let mut reached: Vec<bool> = (0..rows * cols).map(|k| observed[k] > 0.0 && surface[k].abs() < step).collect();
    let mut frontier: Vec<usize> = (0..rows * cols).filter(|&k| reached[k]).collect();
    while let Some(k) = frontier.pop() {
        for n in neighbours(k, rows, cols) {
            if !reached[n] && observed[n] > 0.0 && (surface[n] - surface[k]).abs() < step {
                reached[n] = true;
                frontier.push(n);
            }
        }
    }
    reached
}

/// For each cell, how many `marked` cells lie in the square of `radius` cells around it
/// (clipped at the grid's edges): a summed-area table, so any radius costs the same.
fn box_counts(marked: &[bool], rows: usize, cols: usize, radius: usize) -> Vec<u32> {
    let mut sums = vec![0u32; (rows + 1) * (cols + 1)];
    for i in 0..rows {
        for j in 0..cols {
            sums[(i + 1) * (cols + 1) + j + 1] =
                marked[i * cols + j] as u32 + sums[i * (cols + 1) + j + 1] + sums[(i + 1) * (cols + 1) + j] - sums[i * (cols + 1) + j];
        }
    }
    (0..rows * cols)
        .map(|k| {
            let (i, j) = (k / cols, k % cols);
            let (i0, i1, j0, j1) =
                (i.saturating_sub(radius), (i + radius + 1).min(rows), j.saturating_sub(radius), (j + radius + 1).min(cols));
            sums[i1 * (cols + 1) + j1] + sums[i0 * (cols + 1) + j0] - sums[i0 * (cols + 1) + j1] - sums[i1 * (cols + 1) + j0]
        })
        .collect()
}

impl PriorConfig {
    /// The prior's cost of every cell of `grid`, row-major, in [0, 1].
    pub fn cost(&self, grid: &FeatureGrid) -> Vec<f32> {
        let spec = grid.spec;
        let observed = grid.channel(channel::OBSERVED);
        let dist = distance_transform(&self.obstacles(grid), spec.rows, spec.cols);
        let reach = self.inflation_radius / spec.resolution;
        (0..spec.cells())
            .map(|k| {
                if dist[k] <= reach {
                    1.0
                } else if observed[k] > 0.0 {
                    0.0
                } else {
                    self.unknown_cost
                }
            })
            .collect()
    }

    /// The prior's obstacles among the cells of `grid` (before inflation): by the manual rule,
    /// observed and taller than `height_threshold`; by the expert rules, [`ExpertRules`]'.
    pub fn obstacles(&self, grid: &FeatureGrid) -> Vec<bool> {
        match self.rules {
            PriorRules::Manual => {
                let range = grid.channel(channel::RANGE_Z);
                range.iter().zip(grid.channel(channel::OBSERVED)).map(|(&r, &o)| o > 0.0 && r > self.height_threshold).collect()
            }
            PriorRules::Expert => self.expert.obstacles(grid, self.height_threshold),
        }
    }

    /// The channels the rules read (indices of [`crate::grid::CHANNELS`]), `observed` aside.
    pub fn channels(&self) -> Vec<usize> {
        match self.rules {
            PriorRules::Manual => vec![channel::RANGE_Z],
            PriorRules::Expert => vec![channel::SURFACE_Z, channel::THICKNESS, channel::INTENSITY],
        }
    }

    /// Whether the settings are numbers the rules can use; else which is not.
    pub fn check(&self) -> Result<(), String> {
        let e = &self.expert;
        let lengths = [
            ("height_threshold", self.height_threshold),
            ("inflation_radius", self.inflation_radius),
            ("expert.step_min", e.step_min),
            ("expert.step_max", e.step_max),
            ("expert.riser_radius", e.riser_radius),
            ("expert.vegetation_intensity", e.vegetation_intensity),
        ];
        if let Some((name, v)) = lengths.iter().find(|(_, v)| !(*v >= 0.0 && v.is_finite())) {
            return Err(format!("prior.{name} {v} must be a finite number, 0 or more"));
        }
        if !(0.0..=1.0).contains(&self.unknown_cost) {
            return Err(format!("prior.unknown_cost {} must be in [0, 1]", self.unknown_cost));
        }
        if e.step_min > e.step_max {
            return Err(format!("prior.expert.step_min {} is above step_max {}", e.step_min, e.step_max));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::msgs::std_msgs::Header;

    #[test]
    fn obstacles_inflate_and_unobserved_cells_are_unknown() {
        let spec = GridSpec { rows: 9, cols: 9, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        for k in 0..spec.cols {
            grid.channel_mut(channel::OBSERVED)[4 * 9 + k] = 1.0; // the middle row is observed
        }
        grid.channel_mut(channel::RANGE_Z)[4 * 9 + 4] = 0.5; // one tall cell
        grid.channel_mut(channel::RANGE_Z)[4 * 9] = 0.3; // not above the threshold
        let cost = PriorConfig::default().cost(&grid);
        // 0.6 m is 2.4 cells: two cells each way are inflated, three are not.
        assert_eq!(&cost[4 * 9..5 * 9], &[0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]);
        assert_eq!(cost[2 * 9 + 4], 1.0, "inflation reaches unobserved cells too");
        assert_eq!(cost[0], 0.5);
    }

    /// A grid of `rows` x `cols` observed cells with flat ground and thin surfaces.
    fn flat(rows: usize, cols: usize) -> FeatureGrid {
        let spec = GridSpec { rows, cols, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        grid.channel_mut(channel::OBSERVED).fill(1.0);
        grid.channel_mut(channel::INTENSITY).fill(35.0);
        grid
    }

    fn expert() -> PriorConfig {
        PriorConfig { rules: PriorRules::Expert, ..PriorConfig::default() }
    }

    #[test]
    fn the_expert_rules_bar_a_flight_of_steps_that_the_manual_rule_leaves_free() {
        // 0.15 m steps every metre (four cells) along x: no cell's height range is above 0.3 m.
        let mut grid = flat(12, 24);
        let surface: Vec<f32> = (0..12 * 24).map(|k| 0.15 * ((k % 24) / 4) as f32).collect();
        grid.channel_mut(channel::SURFACE_Z).copy_from_slice(&surface);
        assert!(PriorConfig::default().obstacles(&grid).iter().all(|o| !o), "the paper's rule sees nothing");
        let obstacles = expert().obstacles(&grid);
        // The first and last columns' treads have a riser on one side only, beyond 0.5 m.
        assert!((0..12 * 24).filter(|k| (1..23).contains(&(k % 24))).all(|k| obstacles[k]), "every tread lies within 0.5 m of risers");
        assert!((0..12).all(|i| !obstacles[i * 24] && !obstacles[i * 24 + 23]));
    }

    #[test]
    fn the_expert_rules_leave_a_grade_and_a_floor_under_a_ceiling_free_and_bar_walls_and_lawns() {
        // A 10 % ramp along x (0.025 m a cell), seen with the ground under its grating and a
        // ceiling above: a height range far above the threshold, a thin surface interval.
        let mut grid = flat(12, 40);
        let n = 12 * 40;
        let surface: Vec<f32> = (0..n).map(|k| 0.025 * (k % 40) as f32).collect();
        grid.channel_mut(channel::SURFACE_Z).copy_from_slice(&surface);
        grid.channel_mut(channel::RANGE_Z).fill(2.6);
        grid.channel_mut(channel::THICKNESS).fill(0.05);
        assert!(PriorConfig::default().obstacles(&grid).iter().all(|&o| o), "the paper's rule bars it all");
        assert!(expert().obstacles(&grid).iter().all(|o| !o), "the expert rules bar none of it");

        // A wall 1.2 m tall (its surface is its top, one thick interval down to the ramp).
        let wall = 5 * 40 + 20;
        grid.channel_mut(channel::THICKNESS)[wall] = 1.2;
        grid.channel_mut(channel::SURFACE_Z)[wall] += 1.2;
        let lawn = 9 * 40 + 3;
        grid.channel_mut(channel::INTENSITY)[lawn] = 70.0;
        let edge = 2 * 40 + 30; // a 1 m drop to its neighbours: a wall's top seen by few beams
        grid.channel_mut(channel::SURFACE_Z)[edge] += 1.0;
        let obstacles = expert().obstacles(&grid);
        let marked: Vec<usize> = (0..n).filter(|&k| obstacles[k]).collect();
        // The ramp's cells at the foot of the drop step by 1 m too, but lie on the graded
        // surface: the ground beside a wall, not an edge.
        assert_eq!(marked, [edge, wall, lawn]);
        let off = PriorConfig { expert: ExpertRules { vegetation_intensity: 0.0, ..ExpertRules::default() }, ..expert() };
        assert!(!off.obstacles(&grid)[lawn], "0 turns the vegetation rule off");
    }

    #[test]
    fn the_expert_rules_ignore_unobserved_neighbours_and_settings_out_of_range_are_refused() {
        let mut grid = flat(5, 5);
        grid.channel_mut(channel::OBSERVED)[12] = 0.0;
        grid.channel_mut(channel::SURFACE_Z)[12] = 3.0; // an unobserved cell's value is no step
        assert!(expert().obstacles(&grid).iter().all(|o| !o));
        assert!(expert().check().is_ok());
        let bad = |expert: ExpertRules| PriorConfig { expert, ..PriorConfig::default() }.check().unwrap_err();
        assert!(bad(ExpertRules { step_min: 0.5, ..ExpertRules::default() }).contains("step_min"));
        assert!(bad(ExpertRules { riser_radius: f32::NAN, ..ExpertRules::default() }).contains("riser_radius"));
    }

    #[test]
    fn box_counts_count_the_marked_cells_of_each_square() {
        let marked = [true, false, false, false, false, false, false, false, true];
        assert_eq!(box_counts(&marked, 3, 3, 1), [1, 1, 0, 1, 2, 1, 0, 1, 1]);
        assert_eq!(box_counts(&marked, 3, 3, 0), marked.map(u32::from));
    }
}
