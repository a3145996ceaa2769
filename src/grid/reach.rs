//! Which surfaces the vehicle could drive onto from where it stands (docs/design.md section 2,
//! "Reach"): the `reachable` channel, a region grown from the ground around the vehicle over
//! observed surfaces that no step breaks, as lidar ground segmentation grows the ground from
//! the sensor's footprint. It derives from `surface_z` and `observed` alone, so every grid
//! (gridded from returns, read from a GridMap or from the sample cache) gets it from this code.

use super::{channel, FeatureGrid};

/// The steepest grade the region grows over: two neighbouring surfaces join when their heights
/// differ by at most this share of the distance between the cells' centres (3.75 cm across a
/// side of a 0.25 m cell). A 10 % ramp joins; a 0.12 m kerb or a 0.15 m stair riser, even
/// spread over two cells by the returns its face leaves in the cell before it, does not.
pub const MAX_GRADE: f32 = 0.15;
/// The region starts from the observed cells this near the vehicle (m) whose surface lies
/// within [`SEED_HEIGHT`] of its ground plane: the vehicle's own cell is in the lidar's blind
/// disc (3 m across its centre for the simulator's, mounted 1.8 m up), so the ground nearest
/// it that the lidar sees stands for it.
pub const SEED_RADIUS: f32 = 4.0;
/// See [`SEED_RADIUS`] (m).
pub const SEED_HEIGHT: f32 = 0.1;

/// Fills the `reachable` channel of `grid`: 1 on the observed cells that an 8-connected path
/// over observed cells joins to the ground around the vehicle, no two cells along it differing
/// in `surface_z` by more than [`MAX_GRADE`] of the distance between them; 0 elsewhere
/// (unobserved cells, what a step, a wall or unseen ground cuts off). A grid without surfaces (a
/// GridMap of the height channels alone: `surface_z` NaN) gets NaN, so that nothing can read it
/// as a value.
pub fn derive_reach(grid: &mut FeatureGrid) {
    let spec = grid.spec;
    let (rows, cols) = (spec.rows, spec.cols);
    let z = grid.channel(channel::SURFACE_Z);
    let observed = grid.channel(channel::OBSERVED);
    if z.iter().chain(observed).any(|v| v.is_nan()) {
        grid.channel_mut(channel::REACHABLE).fill(f32::NAN);
        return;
    }
    let seen = |k: usize| observed[k] > 0.0;
    let mut reached = vec![false; spec.cells()];
    let mut frontier: Vec<usize> =
        (0..spec.cells()).filter(|&k| seen(k) && spec.distance_from_vehicle(k) <= SEED_RADIUS && z[k].abs() <= SEED_HEIGHT).collect();
    frontier.iter().for_each(|&k| reached[k] = true);
    let (side, diagonal) = (MAX_GRADE * spec.resolution, MAX_GRADE * spec.resolution * std::f32::consts::SQRT_2);
    while let Some(k) = frontier.pop() {
        let (row, col) = (k / cols, k % cols);
        for r in row.saturating_sub(1)..=(row + 1).min(rows - 1) {
            for c in col.saturating_sub(1)..=(col + 1).min(cols - 1) {
                let n = r * cols + c;
                let rise = if r != row && c != col { diagonal } else { side };
                if !reached[n] && seen(n) && (z[n] - z[k]).abs() <= rise {
                    reached[n] = true;
                    frontier.push(n);
                }
            }
        }
    }
    let plane = grid.channel_mut(channel::REACHABLE);
    for (v, r) in plane.iter_mut().zip(reached) {
        *v = if r { 1.0 } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::msgs::std_msgs::Header;

    /// A 12 m x 12 m grid whose surface is `z(x, y)` where `observed(x, y)`, the vehicle at
    /// its centre, with its reach derived.
    fn reach(z: impl Fn(f32, f32) -> f32, observed: impl Fn(f32, f32) -> bool) -> FeatureGrid {
        let spec = GridSpec { rows: 48, cols: 48, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        for k in 0..spec.cells() {
            let (x, y) = spec.center_of(k);
            if observed(x, y) {
                grid.channel_mut(channel::SURFACE_Z)[k] = z(x, y);
                grid.channel_mut(channel::OBSERVED)[k] = 1.0;
            }
        }
        derive_reach(&mut grid);
        grid
    }

    fn at(grid: &FeatureGrid, x: f32, y: f32) -> f32 {
        let (row, col) = grid.spec.cell_of(x, y).expect("in the grid");
        grid.channel(channel::REACHABLE)[row * grid.spec.cols + col]
    }

    /// Everything but the lidar's blind disc is seen.
    fn beyond_blind_disc(x: f32, y: f32) -> bool {
        x.hypot(y) > 3.0
    }

    #[test]
    fn a_ramp_is_reachable_and_so_is_its_top() {
        // Flat to x = 4 m, then 10 % up to 1 m at x = 14 m (past the grid's edge at 6 m the
        // top is not in the grid; the platform is the ramp's last metre): x 4..6 is the ramp.
        let grid = reach(|x, _| (0.1 * (x - 4.0)).clamp(0.0, 1.0), beyond_blind_disc);
        assert_eq!(at(&grid, -5.0, 0.0), 1.0, "the ground behind");
        assert_eq!(at(&grid, 5.9, 0.0), 1.0, "up the ramp");
        assert_eq!(at(&grid, 0.0, 0.0), 0.0, "unseen, under the vehicle");
    }

    #[test]
    fn a_kerb_or_a_stair_riser_cuts_the_region_even_spread_over_two_cells() {
        // A 0.15 m riser at x = 4 m, its face's returns lifting the cell before it halfway.
        let riser = |x: f32, _: f32| {
            if x >= 4.0 {
                0.15
            } else if x >= 3.75 {
                0.075
            } else {
                0.0
            }
        };
        let grid = reach(riser, beyond_blind_disc);
        assert_eq!(at(&grid, 3.5, 0.0), 1.0);
        assert_eq!(at(&grid, 4.5, 0.0), 0.0, "above the riser");
        // A 0.12 m kerb around a lawn.
        let kerb = reach(|x, y| if x.abs() >= 4.0 || y.abs() >= 4.0 { 0.12 } else { 0.0 }, beyond_blind_disc);
        assert_eq!((at(&kerb, 3.5, 0.0), at(&kerb, 5.0, 5.0)), (1.0, 0.0));
    }

    #[test]
    fn unseen_ground_and_walls_cut_it_and_without_seeds_nothing_is_reached() {
        // A wall ring 1 m high between 4.5 and 5 m, and a ring of unseen ground beyond it.
        let wall = |x: f32, y: f32| if (4.5..5.0).contains(&x.hypot(y)) { 1.0 } else { 0.0 };
        let walled = reach(wall, |x, y| beyond_blind_disc(x, y) && !(5.0..5.5).contains(&x.hypot(y)));
        assert_eq!((at(&walled, 4.0, 0.0), at(&walled, 4.7, 0.0), at(&walled, 5.7, 0.0)), (1.0, 0.0, 0.0));
        // A vehicle on a 0.5 m platform's edge sees ground 0.5 m below its plane: no seed.
        let below = reach(|_, _| -0.5, beyond_blind_disc);
        assert!(below.channel(channel::REACHABLE).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn a_grid_without_surfaces_has_no_reach() {
        let mut grid = reach(|_, _| 0.0, beyond_blind_disc);
        grid.channel_mut(channel::SURFACE_Z).fill(f32::NAN);
        derive_reach(&mut grid);
        assert!(grid.channel(channel::REACHABLE).iter().all(|v| v.is_nan()));
    }
}
