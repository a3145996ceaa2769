//! The cost-map pipeline, plain code with no DDS and no files (DESIGN.md section 2): lidar
//! features -> costs (a model, or the manual prior) -> `nav_msgs/OccupancyGrid` (and Nav2's
//! `nav2_msgs/Costmap`). The node and `replay` are thin adapters around it.

use crate::grid::{channel, FeatureGrid};
use crate::msgs::nav2_msgs::{Costmap, CostmapMetaData};
use crate::msgs::nav_msgs::{MapMetaData, OccupancyGrid};
use serde::{Deserialize, Serialize};

/// How costs become cell values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Cost at and above which a cell is lethal (100).
    pub threshold: f32,
    /// Publish free cells as 0 instead of graded 0..98.
    pub trinary: bool,
    /// Unobserved cells farther than this from the vehicle (m) are unknown (-1).
    pub trust_radius: f32,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig { threshold: 0.5, trinary: false, trust_radius: 10.0 }
    }
}

/// What each output cell is, before it is encoded for a message type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cell {
    Unknown,
    Lethal,
    /// Graded cost in [0, 1): cost / threshold.
    Free(f32),
}

impl OutputConfig {
    fn cells<'a>(&'a self, grid: &'a FeatureGrid, cost: &'a [f32]) -> impl Iterator<Item = Cell> + 'a {
        let spec = grid.spec;
        let observed = grid.channel(channel::OBSERVED);
        (0..spec.cells()).map(move |k| {
            let (x, y) = spec.cell_center(k / spec.cols, k % spec.cols);
            if observed[k] == 0.0 && x * x + y * y > self.trust_radius * self.trust_radius {
                Cell::Unknown
            } else if cost[k] >= self.threshold {
                Cell::Lethal
            } else if self.trinary {
                Cell::Free(0.0)
            } else {
                Cell::Free(cost[k] / self.threshold)
            }
        })
    }

    /// The OccupancyGrid of `cost` over `grid`: 100 lethal, `round(98 c / threshold)` graded
    /// (0 if trinary), -1 unknown; stamp and frame are the input's, never "now".
    pub fn occupancy_grid(&self, grid: &FeatureGrid, cost: &[f32]) -> OccupancyGrid {
        let data = self
            .cells(grid, cost)
            .map(|c| match c {
                Cell::Unknown => -1,
                Cell::Lethal => 100,
                Cell::Free(f) => (98.0 * f).round() as i8,
            })
            .collect();
        OccupancyGrid {
            header: grid.header.clone(),
            info: MapMetaData {
                map_load_time: grid.header.stamp,
                resolution: grid.spec.resolution,
                width: grid.spec.cols as u32,
                height: grid.spec.rows as u32,
                origin: grid.corner_pose(),
            },
            data,
        }
    }

    /// Nav2's raw costmap of `cost`: 0..252 graded, 254 lethal, 255 unknown.
    pub fn nav2_costmap(&self, grid: &FeatureGrid, cost: &[f32]) -> Costmap {
        let data = self
            .cells(grid, cost)
            .map(|c| match c {
                Cell::Unknown => 255,
                Cell::Lethal => 254,
                Cell::Free(f) => (252.0 * f).round() as u8,
            })
            .collect();
        Costmap {
            header: grid.header.clone(),
            metadata: CostmapMetaData {
                map_load_time: grid.header.stamp,
                update_time: grid.header.stamp,
                layer: "irl_costmap".into(),
                resolution: grid.spec.resolution,
                size_x: grid.spec.cols as u32,
                size_y: grid.spec.rows as u32,
                origin: grid.corner_pose(),
            },
            data,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::msgs::builtin_interfaces::Time;
    use crate::msgs::std_msgs::Header;

    fn grid() -> FeatureGrid {
        let header = Header { stamp: Time { sec: 42, nanosec: 7 }, frame_id: "base_link".into() };
        let mut g = FeatureGrid::empty(header, GridSpec { rows: 1, cols: 6, resolution: 1.0 });
        // Observed: the first four cells; the last two are unobserved, 1.5 m and 2.5 m out.
        g.channel_mut(channel::OBSERVED)[..4].fill(1.0);
        g
    }

    #[test]
    fn values_follow_the_design() {
        let cost = [0.0, 0.25, 0.5, 0.9, 0.1, 0.1];
        let g = grid();
        let near = OutputConfig { trust_radius: 3.0, ..Default::default() };
        assert_eq!(near.occupancy_grid(&g, &cost).data, [0, 49, 100, 100, 20, 20], "unobserved within the trust radius keep their cost");
        let far = OutputConfig { trust_radius: 1.0, ..Default::default() };
        let middle = OutputConfig { trust_radius: 2.0, ..Default::default() };
        assert_eq!(middle.occupancy_grid(&g, &cost).data, [0, 49, 100, 100, 20, -1]);
        let occ = far.occupancy_grid(&g, &cost);
        assert_eq!(occ.data, [0, 49, 100, 100, -1, -1]);
        assert_eq!((occ.header.stamp, occ.header.frame_id.as_str()), (Time { sec: 42, nanosec: 7 }, "base_link"), "the input's stamp and frame");
        assert_eq!((occ.info.width, occ.info.height, occ.info.origin.position.x), (6, 1, -3.0));
        let trinary = OutputConfig { trinary: true, ..far };
        assert_eq!(trinary.occupancy_grid(&g, &cost).data, [0, 0, 100, 100, -1, -1]);
        assert_eq!(far.nav2_costmap(&g, &cost).data, [0, 126, 254, 254, 255, 255]);
    }
}
