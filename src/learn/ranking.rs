//! The prior's obstacles ranked above the driven cells: a squared hinge beside MEDIRL's NLL
//! (docs/decisions/0015-the-prior-s-obstacles-as-a-ranking.md).
//!
//! MEDIRL alone ranks the lethal cells well in its first epochs and then loses the order while
//! it fits the drivers' margins (E56-E66). Where the prior is confident, an observed cell taller
//! than its height threshold, the hinge asks only that the cell cost `margin` more than the mean
//! cell the demonstration drove over: an order, not the prior's values, so the level and the
//! margins stay MEDIRL's. Obstacle cells within `demo_clearance` of the demonstration are left
//! out: there the driver shows that the prior is wrong. With `shadow_depth` the unobserved cells
//! just behind an obstacle, seen from the vehicle, are ranked with it: the far sides of cars and
//! the buildings behind walls, which no policy enters and MEDIRL leaves at any cost.

use crate::grid::{channel, distance_transform, shadowed, FeatureGrid};
use crate::prior::PriorConfig;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RankingConfig {
    /// Weight of the hinge in each demonstration's loss; 0: MEDIRL alone (the paper).
    pub weight: f32,
    /// How much costlier than the mean driven cell an obstacle cell must be.
    pub margin: f32,
    /// Obstacle cells nearer than this to the demonstration are left out (m).
    pub demo_clearance: f32,
    /// Unobserved cells up to this far behind an obstacle cell, seen from the vehicle, are
    /// ranked with the obstacles (m); 0: the observed obstacle cells only.
    pub shadow_depth: f32,
}

impl Default for RankingConfig {
    fn default() -> Self {
        RankingConfig { weight: 0.0, margin: 0.3, demo_clearance: 0.6, shadow_depth: 0.0 }
    }
}

impl RankingConfig {
    /// Which of `cells` (indices into `grid`) the hinge ranks above the driven ones: the prior's
    /// obstacles and, within `shadow_depth`, the unobserved cells in their shadow.
    pub fn ranked_cells(&self, prior: &PriorConfig, grid: &FeatureGrid, cells: &[usize]) -> Vec<bool> {
        let obstacle = prior.obstacles(grid);
        if self.shadow_depth <= 0.0 {
            return cells.iter().map(|&k| obstacle[k]).collect();
        }
        let observed: Vec<bool> = grid.channel(channel::OBSERVED).iter().map(|&o| o > 0.0).collect();
        let shadow = shadowed(grid.spec, &observed, &obstacle, self.shadow_depth, cells);
        cells.iter().zip(shadow).map(|(&k, s)| obstacle[k] || s).collect()
    }

    /// The hinge and its gradient over a `rows` x `cols` window of costs (row-major):
    /// `weight` times the mean over the constrained obstacle cells of
    /// max(0, margin + mean demo cost - cost)^2. `obstacle` marks the prior's obstacle cells,
    /// `demo` is the demonstration's cell path, `resolution` the cell size (m). No constrained
    /// cell, or no demonstration: zero.
    pub fn loss(&self, cost: &[f32], rows: usize, cols: usize, obstacle: &[bool], demo: &[usize], resolution: f32) -> (f32, Vec<f32>) {
        let mut grad = vec![0.0; cost.len()];
        if self.weight == 0.0 {
            return (0.0, grad);
        }
        let mut driven = vec![false; cost.len()];
        for &k in demo {
            driven[k] = true;
        }
        let driven_cells: Vec<usize> = (0..cost.len()).filter(|&k| driven[k]).collect();
        let clearance = distance_transform(&driven, rows, cols);
        let constrained: Vec<usize> =
            (0..cost.len()).filter(|&k| obstacle[k] && clearance[k] * resolution >= self.demo_clearance).collect();
        if constrained.is_empty() || driven_cells.is_empty() {
            return (0.0, grad);
        }
        let level = driven_cells.iter().map(|&k| cost[k]).sum::<f32>() / driven_cells.len() as f32;
        let scale = self.weight / constrained.len() as f32;
        let (mut loss, mut pull) = (0.0, 0.0);
        for &k in &constrained {
            let shortfall = (self.margin + level - cost[k]).max(0.0);
            loss += scale * shortfall * shortfall;
            grad[k] -= 2.0 * scale * shortfall;
            pull += 2.0 * scale * shortfall;
        }
        // The level is the mean driven cost: each driven cell gets its share of the pull.
        for &k in &driven_cells {
            grad[k] += pull / driven_cells.len() as f32;
        }
        (loss, grad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const ROWS: usize = 6;
    const COLS: usize = 7;

    /// A straight demonstration along row 1 and a wall along row 4.
    fn scene() -> (Vec<bool>, Vec<usize>) {
        let obstacle = (0..ROWS * COLS).map(|k| k / COLS == 4).collect();
        let demo = (0..COLS).map(|c| COLS + c).collect();
        (obstacle, demo)
    }

    fn config() -> RankingConfig {
        RankingConfig { weight: 10.0, margin: 0.3, demo_clearance: 0.6, shadow_depth: 0.0 }
    }

    #[test]
    fn obstacles_costlier_than_the_driven_cells_by_the_margin_cost_nothing() {
        let (obstacle, demo) = scene();
        let cost: Vec<f32> = (0..ROWS * COLS).map(|k| if obstacle[k] { 0.75 } else { 0.4 }).collect();
        let (loss, grad) = config().loss(&cost, ROWS, COLS, &obstacle, &demo, 0.25);
        assert_eq!(loss, 0.0);
        assert!(grad.iter().all(|&g| g == 0.0));
    }

    #[test]
    fn the_gradient_matches_finite_differences() {
        let (obstacle, demo) = scene();
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let cost: Vec<f32> = (0..ROWS * COLS).map(|_| rng.random_range(0.1..0.9)).collect();
        let (loss, grad) = config().loss(&cost, ROWS, COLS, &obstacle, &demo, 0.25);
        assert!(loss > 0.0, "some obstacle cells fall short of the margin");
        let h = 1e-3;
        for k in 0..cost.len() {
            let moved = |d: f32| {
                let mut c = cost.clone();
                c[k] += d;
                config().loss(&c, ROWS, COLS, &obstacle, &demo, 0.25).0
            };
            let numeric = (moved(h) - moved(-h)) / (2.0 * h);
            assert!((numeric - grad[k]).abs() < 2e-3, "cell {k}: finite difference {numeric}, gradient {}", grad[k]);
        }
        let driven: f32 = demo.iter().map(|&k| grad[k]).sum();
        let obstacles: f32 = (0..cost.len()).filter(|&k| obstacle[k]).map(|k| grad[k]).sum();
        assert!(driven > 0.0 && obstacles < 0.0, "driven cells pushed down, obstacles up");
        assert!((driven + obstacles).abs() < 1e-4, "the pull on the level balances the push on the obstacles");
    }

    #[test]
    fn obstacles_the_driver_passes_close_to_are_left_out() {
        let (_, demo) = scene();
        // Obstacle cells on the driven row and the next (0.25 m away): the driver went there.
        let near: Vec<bool> = (0..ROWS * COLS).map(|k| k / COLS == 1 || k / COLS == 2).collect();
        let cost = vec![0.2; ROWS * COLS];
        assert_eq!(config().loss(&cost, ROWS, COLS, &near, &demo, 0.25), (0.0, vec![0.0; ROWS * COLS]));
        // Three rows away (0.75 m) they count.
        let (far, _) = scene();
        assert!(config().loss(&cost, ROWS, COLS, &far, &demo, 0.25).0 > 0.0);
    }

    #[test]
    fn weight_zero_is_medirl_alone() {
        let (obstacle, demo) = scene();
        let cost = vec![0.2; ROWS * COLS];
        let off = RankingConfig { weight: 0.0, ..config() };
        assert_eq!(off.loss(&cost, ROWS, COLS, &obstacle, &demo, 0.25), (0.0, vec![0.0; ROWS * COLS]));
    }

    #[test]
    fn the_shadow_behind_an_observed_obstacle_is_ranked_with_it() {
        use crate::grid::GridSpec;
        use crate::msgs::std_msgs::Header;
        // 21 x 21 cells of 0.25 m, the vehicle in the middle; observed up to a tall wall in
        // column 15 (1.25 m ahead), nothing beyond it.
        let spec = GridSpec { rows: 21, cols: 21, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        for k in (0..spec.cells()).filter(|k| k % 21 <= 15) {
            grid.channel_mut(channel::OBSERVED)[k] = 1.0;
            grid.channel_mut(channel::RANGE_Z)[k] = if k % 21 == 15 { 2.0 } else { 0.0 };
        }
        let prior = PriorConfig::default();
        let (wall, behind, far_behind) = (10 * 21 + 15, 10 * 21 + 17, 10 * 21 + 20);
        let all: Vec<usize> = (0..spec.cells()).collect();
        let alone = config().ranked_cells(&prior, &grid, &all);
        assert!(alone[wall] && !alone[behind], "without a shadow depth: the observed obstacles only");
        assert_eq!(alone, prior.obstacles(&grid));
        let with_shadow = RankingConfig { shadow_depth: 1.0, ..config() }.ranked_cells(&prior, &grid, &all);
        assert!(with_shadow[wall] && with_shadow[behind], "the wall and the 0.5 m behind it");
        assert!(!with_shadow[far_behind], "1.25 m behind it is beyond the shadow depth");
        assert!(!with_shadow[10 * 21 + 12], "observed free ground in front of the wall");
    }
}
