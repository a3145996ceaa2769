//! The shape of the surface around each cell (docs/design.md section 2, "Terrain"): `step`,
//! `grade` and `roughness`, derived from `surface_z` and `observed` alone. Every grid gets them
//! from this code, whether gridded from returns, read from a GridMap or from the sample cache,
//! so they never depend on who sent the surface.

use super::{channel, FeatureGrid};

/// The neighbourhood whose highest and lowest surface make a cell's `step` (m): the 3 x 3
/// cells at 0.25 m, so a kerb is a step in the cells on both sides of its edge.
pub const STEP_RADIUS: f32 = 0.25;
/// The neighbourhood the surface's plane is fitted on (m): the 5 x 5 cells at 0.25 m, as wide
/// as the simulator's 1 m stair treads, so it always holds a riser: a flight is rough where a
/// ramp is not.
pub const PLANE_RADIUS: f32 = 0.5;

/// Fills the terrain channels of `grid` from its `surface_z` and `observed`: for each observed
/// cell, over the observed cells of its square neighbourhood (unobserved ones are not ground at
/// 0 m, so they are left out, not averaged in),
/// - `step`: the highest surface minus the lowest within [`STEP_RADIUS`];
/// - `grade`: the rise per metre of the least-squares plane through the surfaces within
///   [`PLANE_RADIUS`];
/// - `roughness`: the root-mean-square height of those surfaces off that plane (m).
///
/// Unobserved cells are 0 in every terrain channel, as in every other; so are `grade` and
/// `roughness` where fewer than three cells, or cells on one line, leave the plane undefined. A
/// grid without surfaces (a GridMap of the height channels alone: `surface_z` NaN) gets NaN,
/// so that nothing can read them as values.
pub fn derive_terrain(grid: &mut FeatureGrid) {
    let spec = grid.spec;
    let n = spec.cells();
    if grid.channel(channel::SURFACE_Z).iter().chain(grid.channel(channel::OBSERVED)).any(|v| v.is_nan()) {
        for c in channel::TERRAIN {
            grid.channel_mut(c).fill(f32::NAN);
        }
        return;
    }
    let step_r = cells_within(STEP_RADIUS, spec.resolution);
    let plane_r = cells_within(PLANE_RADIUS, spec.resolution);
    let mut terrain = vec![[0.0f32; 3]; n];
    {
        let z = grid.channel(channel::SURFACE_Z);
        let observed = grid.channel(channel::OBSERVED);
        let seen = |row: usize, col: usize| observed[row * spec.cols + col] > 0.0;
        for row in 0..spec.rows {
            for col in (0..spec.cols).filter(|&col| seen(row, col)) {
                let z0 = z[row * spec.cols + col];
                let (mut high, mut low) = (z0, z0);
                let mut fit = PlaneFit::default();
                for r in row.saturating_sub(plane_r)..=(row + plane_r).min(spec.rows - 1) {
                    for c in col.saturating_sub(plane_r)..=(col + plane_r).min(spec.cols - 1) {
                        if !seen(r, c) {
                            continue;
                        }
                        let (dy, dx) = (r as isize - row as isize, c as isize - col as isize);
                        let zk = z[r * spec.cols + c];
                        if dy.unsigned_abs() <= step_r && dx.unsigned_abs() <= step_r {
                            (high, low) = (high.max(zk), low.min(zk));
                        }
                        // Heights relative to the cell's own: the sums stay small in f32.
                        fit.add(dx as f32 * spec.resolution, dy as f32 * spec.resolution, zk - z0);
                    }
                }
                let (grade, roughness) = fit.solve().unwrap_or((0.0, 0.0));
                terrain[row * spec.cols + col] = [high - low, grade, roughness];
            }
        }
    }
    for (i, c) in channel::TERRAIN.into_iter().enumerate() {
        let plane = grid.channel_mut(c);
        for (v, t) in plane.iter_mut().zip(&terrain) {
            *v = t[i];
        }
    }
}

/// Cells from the centre to the edge of a neighbourhood of `radius` metres: at least one.
fn cells_within(radius: f32, resolution: f32) -> usize {
    ((radius / resolution).round() as usize).max(1)
}

/// The sums of a least-squares plane `z = a + b x + c y`.
#[derive(Default)]
struct PlaneFit {
    n: f32,
    x: f32,
    y: f32,
    z: f32,
    xx: f32,
    xy: f32,
    yy: f32,
    xz: f32,
    yz: f32,
    zz: f32,
}

impl PlaneFit {
    fn add(&mut self, x: f32, y: f32, z: f32) {
        self.n += 1.0;
        (self.x, self.y, self.z) = (self.x + x, self.y + y, self.z + z);
        (self.xx, self.xy, self.yy) = (self.xx + x * x, self.xy + x * y, self.yy + y * y);
        (self.xz, self.yz, self.zz) = (self.xz + x * z, self.yz + y * z, self.zz + z * z);
    }

    /// The plane's grade `hypot(b, c)` and the RMS residual off it; `None` where the points
    /// do not span a plane.
    fn solve(&self) -> Option<(f32, f32)> {
        if self.n < 3.0 {
            return None;
        }
        let (mx, my, mz) = (self.x / self.n, self.y / self.n, self.z / self.n);
        // Centred sums (scatter).
        let sxx = self.xx - self.n * mx * mx;
        let sxy = self.xy - self.n * mx * my;
        let syy = self.yy - self.n * my * my;
        let sxz = self.xz - self.n * mx * mz;
        let syz = self.yz - self.n * my * mz;
        let szz = self.zz - self.n * mz * mz;
        let det = sxx * syy - sxy * sxy;
        // Collinear points (a det of 0 up to rounding, relative to the spread's square).
        if det <= 1e-4 * (sxx + syy) * (sxx + syy) {
            return None;
        }
        let b = (syy * sxz - sxy * syz) / det;
        let c = (sxx * syz - sxy * sxz) / det;
        let residual = (szz - b * sxz - c * syz).max(0.0);
        Some((b.hypot(c), (residual / self.n).sqrt()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;
    use crate::msgs::std_msgs::Header;

    /// A grid whose surface is `z(x, y)` at the cells `observed(row, col)` says are seen.
    fn surface_grid(z: impl Fn(f32, f32) -> f32, observed: impl Fn(usize, usize) -> bool) -> FeatureGrid {
        let spec = GridSpec { rows: 20, cols: 24, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        for k in 0..spec.cells() {
            if observed(k / spec.cols, k % spec.cols) {
                let (x, y) = spec.center_of(k);
                grid.channel_mut(channel::SURFACE_Z)[k] = z(x, y);
                grid.channel_mut(channel::OBSERVED)[k] = 1.0;
            }
        }
        derive_terrain(&mut grid);
        grid
    }

    fn at(grid: &FeatureGrid, c: usize, row: usize, col: usize) -> f32 {
        grid.channel(c)[row * grid.spec.cols + col]
    }

    #[test]
    fn a_ramp_has_its_grade_and_no_roughness_even_with_cells_unseen() {
        // 10 % up along x, rising 0.025 m a cell; every third cell unseen (the lidar's rings).
        let grid = surface_grid(|x, _| 0.1 * x, |row, col| (row + 2 * col) % 3 != 0);
        for (row, col) in [(5, 5), (10, 12), (14, 18)] {
            if at(&grid, channel::OBSERVED, row, col) == 0.0 {
                continue;
            }
            assert!((at(&grid, channel::GRADE, row, col) - 0.1).abs() < 1e-4, "{}", at(&grid, channel::GRADE, row, col));
            assert!(at(&grid, channel::ROUGHNESS, row, col) < 1e-4);
            assert!((at(&grid, channel::STEP, row, col) - 0.05).abs() < 1e-4, "two cells' rise");
        }
        // Unseen cells stay 0: not a surface at 0 m that would make the ramp a wall.
        assert_eq!((at(&grid, channel::STEP, 10, 13), at(&grid, channel::GRADE, 10, 13)), (0.0, 0.0));
    }

    #[test]
    fn stairs_are_rough_where_a_ramp_of_their_grade_is_smooth() {
        // The simulator's flights: 0.15 m risers every 1 m, 15 % on average but in steps.
        let stairs = surface_grid(|x, _| 0.15 * (x + 3.0).floor(), |_, _| true);
        let ramp = surface_grid(|x, _| 0.15 * x, |_, _| true);
        let (row, col) = (10, 12);
        assert!(at(&stairs, channel::ROUGHNESS, row, col) > 0.02, "{}", at(&stairs, channel::ROUGHNESS, row, col));
        assert!(at(&ramp, channel::ROUGHNESS, row, col) < 1e-4);
        assert!((at(&ramp, channel::GRADE, row, col) - 0.15).abs() < 1e-3);
    }

    #[test]
    fn a_block_is_a_step_at_its_edges_and_flat_on_top() {
        // A 0.5 m block over the cells of columns 8..16.
        let grid = surface_grid(|_, _| 0.0, |_, _| true);
        let mut block = grid.clone();
        for k in 0..block.spec.cells() {
            let col = k % block.spec.cols;
            block.channel_mut(channel::SURFACE_Z)[k] = if (8..16).contains(&col) { 0.5 } else { 0.0 };
        }
        derive_terrain(&mut block);
        assert_eq!(at(&block, channel::STEP, 10, 7), 0.5, "beside the edge");
        assert_eq!(at(&block, channel::STEP, 10, 8), 0.5, "on the edge");
        assert_eq!(at(&block, channel::STEP, 10, 12), 0.0, "on top");
        assert_eq!(at(&block, channel::GRADE, 10, 12), 0.0);
        assert!(at(&block, channel::GRADE, 10, 8) > 0.5);
        assert_eq!(at(&grid, channel::STEP, 10, 8), 0.0, "flat ground");
    }

    #[test]
    fn too_few_cells_leave_the_plane_undefined_and_no_surfaces_give_nan() {
        // Two cells in a row only: a step, but no plane.
        let grid = surface_grid(|x, _| x, |row, col| row == 10 && (11..13).contains(&col));
        assert!((at(&grid, channel::STEP, 10, 11) - 0.25).abs() < 1e-6);
        assert_eq!((at(&grid, channel::GRADE, 10, 11), at(&grid, channel::ROUGHNESS, 10, 11)), (0.0, 0.0));
        let mut heights_only = grid.clone();
        heights_only.channel_mut(channel::SURFACE_Z).fill(f32::NAN);
        derive_terrain(&mut heights_only);
        assert!(channel::TERRAIN.iter().all(|&c| heights_only.channel(c).iter().all(|v| v.is_nan())));
    }
}
