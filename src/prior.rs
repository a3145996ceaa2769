//! The manual cost function, the human prior (docs/design.md section 3): a cell is an obstacle when
//! its height range exceeds a threshold; obstacles are inflated by the vehicle's half width;
//! cost 1 for obstacles and inflated cells, 0 elsewhere, `unknown_cost` where unobserved.
//!
//! It is deliberately the paper's rule, with the paper's failure modes: slopes and
//! underpasses look like obstacles, stairs and grass look free, thin bollards are inflated
//! shut.

use crate::grid::{channel, distance_transform, FeatureGrid};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PriorConfig {
    /// A cell whose `range_z` exceeds this is an obstacle (m).
    pub height_threshold: f32,
    /// Obstacles are inflated by this much: the vehicle's half width (m).
    pub inflation_radius: f32,
    /// Cost of unobserved cells that no inflation reaches.
    pub unknown_cost: f32,
}

impl Default for PriorConfig {
    fn default() -> Self {
        PriorConfig { height_threshold: 0.3, inflation_radius: 0.6, unknown_cost: 0.5 }
    }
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

    /// The prior's obstacles among the cells of `grid`: observed and taller than
    /// `height_threshold` (before inflation).
    pub fn obstacles(&self, grid: &FeatureGrid) -> Vec<bool> {
        let range = grid.channel(channel::RANGE_Z);
        range.iter().zip(grid.channel(channel::OBSERVED)).map(|(&r, &o)| o > 0.0 && r > self.height_threshold).collect()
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
}
