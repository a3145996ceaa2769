//! Points -> per-cell lidar features (docs/design.md section 2): the one gridding used by the
//! simulator, the trainer and the node.

use super::{channel, CloudPoints, FeatureGrid, GridError, GridSpec, CHANNELS};
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::std_msgs::Header;

/// Two returns of a cell next to each other in height belong to different vertical intervals
/// when they lie more than `max(MIN_GAP, GAP_PER_METRE * range)` apart, `range` the farther
/// one's horizontal distance from the lidar when it was measured. The simulator's lidar (an
/// HDL-32E) has its beams 1.33 degrees apart, so at range r they hit a vertical face 0.023 r
/// apart: twice that tolerates one missing beam on a wall at any range in the grid (a wall 25 m
/// away is hit every 0.58 m and stays one interval), while an underpass's 2.6 m headroom or a
/// ramp's deck 0.8 m above the ground beneath it split up to 56 m and 17 m out. Below 6.5 m the
/// 0.3 m of the prior's obstacle height keeps a noisy surface in one piece.
pub const MIN_GAP: f32 = 0.3;
/// See [`MIN_GAP`].
pub const GAP_PER_METRE: f32 = 0.0465;
/// The `headroom` of a surface with no return above it (m).
pub const MAX_HEADROOM: f32 = 4.0;

/// The surface channels of one cell (docs/design.md section 2), from its returns as
/// `(height, range)` sorted by height: the lowest interval with at least `vehicle_height`
/// free above it is the surface (the ground, an underpass's floor, a ramp's deck, a wall's
/// top); `[surface_z, thickness, headroom, gap_below]` are its top, its height span, the free
/// height above it to the next return (at most [`MAX_HEADROOM`]) and the free height below it
/// to the next return beneath (0 if none).
pub fn surface(returns: &[(f32, f32)], vehicle_height: f32) -> [f32; 4] {
    let Some(&(first, _)) = returns.first() else { return [0.0; 4] };
    // The interval being walked, and the top of the one below it.
    let (mut bottom, mut below) = (first, None::<f32>);
    for pair in returns.windows(2) {
        let ((a, range_a), (b, range_b)) = (pair[0], pair[1]);
        let gap = b - a;
        if gap >= vehicle_height {
            return [a, a - bottom, gap.min(MAX_HEADROOM), below.map_or(0.0, |t| bottom - t)];
        }
        if gap > MIN_GAP.max(GAP_PER_METRE * range_a.max(range_b)) {
            (bottom, below) = (b, Some(a));
        }
    }
    let top = returns[returns.len() - 1].0;
    [top, top - bottom, MAX_HEADROOM, below.map_or(0.0, |t| bottom - t)]
}

/// One lidar return as the gridding takes it: in the grid frame, `z` relative to the ground
/// plane, measured `age` seconds before the grid's time from `range` metres away
/// (horizontally).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Return {
    pub x: f32,
    pub y: f32,
    pub z: f32,
    pub intensity: f32,
    pub age: f32,
    pub range: f32,
}

/// The feature grid of `returns` on `spec`'s cells; the surfaces need `vehicle_height` free
/// above them. The returns are read once, for the per-cell statistics, keeping each one's cell,
/// height and range; the vertical intervals are then made from those of the cells whose returns
/// span more than [`MIN_GAP`]: a cell within it is one interval, its surface its top, so most
/// cells' returns need no sorting. Returns outside the grid or with a non-finite height or
/// intensity are skipped.
pub fn grid_returns(spec: GridSpec, vehicle_height: f32, header: Header, returns: impl Iterator<Item = Return>) -> FeatureGrid {
    let mut stats = CellStats::new(spec);
    let mut kept = Vec::with_capacity(returns.size_hint().0);
    for r in returns {
        if let Some(k) = stats.add(&r) {
            kept.push(Kept { cell: k as u32, z: r.z, range: r.range });
        }
    }
    let mut tall = Intervals::new(&stats, &kept);
    let mut grid = FeatureGrid::empty(header, spec);
    stats.finish(&mut tall, vehicle_height, &mut grid);
    grid
}

/// What the intervals need of a return the statistics took.
#[derive(Debug, Clone, Copy)]
struct Kept {
    cell: u32,
    z: f32,
    range: f32,
}

/// Running per-cell statistics, each cell's together: a return touches one cache line, not six
/// (the returns of a scan come in azimuth order, scattered over the grid).
struct CellStats {
    spec: GridSpec,
    cells: Vec<Cell>,
}

#[derive(Debug, Clone, Copy)]
struct Cell {
    max_z: f32,
    min_z: f32,
    sum_z: f32,
    sum_intensity: f32,
    count: u32,
    /// Seconds since the newest return of the cell was measured.
    age: f32,
}

impl CellStats {
    fn new(spec: GridSpec) -> CellStats {
        let empty = Cell { max_z: f32::NEG_INFINITY, min_z: f32::INFINITY, sum_z: 0.0, sum_intensity: 0.0, count: 0, age: f32::INFINITY };
        CellStats { spec, cells: vec![empty; spec.cells()] }
    }

    /// The cell of `r`, if it is in the grid and its values are finite.
    #[inline]
    fn cell(&self, r: &Return) -> Option<usize> {
        if !(r.z.is_finite() && r.intensity.is_finite()) {
            return None;
        }
        self.spec.cell_of(r.x, r.y).map(|(row, col)| row * self.spec.cols + col)
    }

    /// Takes `r` into its cell's statistics; the cell, if it is in the grid.
    #[inline]
    fn add(&mut self, r: &Return) -> Option<usize> {
        let k = self.cell(r)?;
        let c = &mut self.cells[k];
        c.max_z = c.max_z.max(r.z);
        c.min_z = c.min_z.min(r.z);
        c.sum_z += r.z;
        c.sum_intensity += r.intensity;
        c.count += 1;
        c.age = c.age.min(r.age);
        Some(k)
    }

    /// Whether cell `k`'s returns may hold more than one interval.
    #[inline]
    fn tall(&self, k: usize) -> bool {
        self.cells[k].max_z - self.cells[k].min_z > MIN_GAP
    }

    /// The feature channels; empty cells are 0 in every channel, `observed` 0.
    fn finish(self, tall: &mut Intervals, vehicle_height: f32, grid: &mut FeatureGrid) {
        let n = self.spec.cells();
        let mut planes: Vec<&mut [f32]> = grid.data.chunks_mut(n).collect();
        debug_assert_eq!(planes.len(), CHANNELS.len());
        for k in 0..n {
            let cell = self.cells[k];
            let count = cell.count;
            let values = if count == 0 {
                [0.0; CHANNELS.len()]
            } else {
                let (max_z, min_z) = (cell.max_z, cell.min_z);
                let [surface_z, thickness, headroom, gap_below] = match self.tall(k) {
                    true => surface(tall.sorted(k), vehicle_height),
                    false => [max_z, max_z - min_z, MAX_HEADROOM, 0.0],
                };
                let inv = 1.0 / count as f32;
                let mut v = [0.0; CHANNELS.len()];
                v[channel::MAX_Z] = max_z;
                v[channel::MIN_Z] = min_z;
                v[channel::MEAN_Z] = cell.sum_z * inv;
                v[channel::RANGE_Z] = max_z - min_z;
                v[channel::COUNT] = (count as f32).ln_1p();
                v[channel::INTENSITY] = cell.sum_intensity * inv;
                v[channel::OBSERVED] = 1.0;
                v[channel::RECENCY] = 1.0 / (1.0 + cell.age);
                v[channel::SURFACE_Z] = surface_z;
                v[channel::THICKNESS] = thickness;
                v[channel::HEADROOM] = headroom;
                v[channel::GAP_BELOW] = gap_below;
                v
            };
            for (plane, value) in planes.iter_mut().zip(values) {
                plane[k] = value;
            }
        }
    }
}

/// The returns of the tall cells, each cell's together (a counting sort by cell).
struct Intervals {
    /// Where each cell's returns start in `returns`.
    start: Vec<u32>,
    returns: Vec<(f32, f32)>,
}

impl Intervals {
    fn new(stats: &CellStats, kept: &[Kept]) -> Intervals {
        // A byte a cell: small enough to stay in cache while the returns are walked twice.
        let tall: Vec<bool> = (0..stats.cells.len()).map(|k| stats.tall(k)).collect();
        let of_tall = |r: &&Kept| tall[r.cell as usize];
        let mut start = vec![0u32; tall.len() + 1];
        kept.iter().filter(of_tall).for_each(|r| start[r.cell as usize + 1] += 1);
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut next = start.clone();
        let mut returns = vec![(0.0, 0.0); start[start.len() - 1] as usize];
        for r in kept.iter().filter(of_tall) {
            let at = &mut next[r.cell as usize];
            returns[*at as usize] = (r.z, r.range);
            *at += 1;
        }
        Intervals { start, returns }
    }

    /// Cell `k`'s returns as `(height, range)`, sorted by height.
    fn sorted(&mut self, k: usize) -> &[(f32, f32)] {
        let cell = &mut self.returns[self.start[k] as usize..self.start[k + 1] as usize];
        cell.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        cell
    }
}

/// Grids one PointCloud2 alone (no accumulation) given in the vehicle frame: the grid is centred on the frame's origin
/// (the lidar's place, for the ranges) and `ground_z` is the height of the ground plane in that frame (heights are stored relative
/// to it). Stamp and frame come from the cloud.
pub fn grid_points(cloud: &PointCloud2, spec: GridSpec, ground_z: f32, vehicle_height: f32) -> Result<FeatureGrid, GridError> {
    let points = CloudPoints::new(cloud)?;
    let returns =
        points.iter().map(|[x, y, z, intensity]| Return { x, y, z: z - ground_z, intensity, age: 0.0, range: super::range(x, y) });
    Ok(grid_returns(spec, vehicle_height, cloud.header.clone(), returns))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The returns of a vertical face from the ground to `top`, `range` metres out, from the
    /// simulator's lidar (1.8 m up, 32 beams from -30.67 to +10.67 degrees), one revolution:
    /// the heights where its beams hit.
    fn face(range: f32, top: f32) -> Vec<(f32, f32)> {
        let beams: Vec<f32> = (0..32).map(|b| (-30.67 + b as f32 * (41.34 / 31.0)).to_radians()).collect();
        let mut hits: Vec<(f32, f32)> =
            beams.iter().map(|e| (1.8 + range * e.tan(), range)).filter(|(z, _)| (0.0..=top).contains(z)).collect();
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        hits
    }

    #[test]
    fn a_wall_stays_one_interval_at_5_15_and_25_m() {
        for range in [5.0, 15.0, 25.0] {
            let hits = face(range, 3.0);
            assert!(hits.len() >= 3, "{range} m: {} hits", hits.len());
            let spacing = hits.windows(2).map(|w| w[1].0 - w[0].0).fold(0.0, f32::max);
            let [surface_z, thickness, headroom, gap_below] = surface(&hits, 2.0);
            let (low, high) = (hits[0].0, hits[hits.len() - 1].0);
            assert_eq!((surface_z, thickness, headroom, gap_below), (high, high - low, MAX_HEADROOM, 0.0), "{range} m");
            // At 15 and 25 m the beams hit the face more than the prior's 0.3 m apart: a fixed
            // gap would cut the wall into thin slices there.
            assert_eq!(spacing > MIN_GAP, range > 10.0, "{range} m: beams {spacing} m apart");
        }
    }

    #[test]
    fn an_underpass_floor_is_a_thin_surface_with_the_deck_above_it() {
        let returns = [(0.0, 8.0), (0.02, 8.0), (0.05, 9.0), (2.6, 8.0), (2.7, 9.0), (2.8, 8.0)];
        let [surface_z, thickness, headroom, gap_below] = surface(&returns, 2.0);
        assert_eq!((surface_z, thickness, gap_below), (0.05, 0.05, 0.0));
        assert!((headroom - 2.55).abs() < 1e-6, "{headroom}");
        // A vehicle 3 m tall does not fit under it: its surface is the deck's top.
        assert_eq!(surface(&returns, 3.0)[0], 2.8);
    }

    #[test]
    fn a_grated_deck_is_the_surface_with_the_gap_below_it() {
        // The ground seen through the grating and the deck 0.8 m above it, 10 m out.
        let returns = [(0.0, 10.0), (0.03, 10.0), (0.8, 10.0), (0.84, 10.0)];
        let [surface_z, thickness, headroom, gap_below] = surface(&returns, 2.0);
        assert_eq!((surface_z, headroom), (0.84, MAX_HEADROOM));
        assert!((thickness - 0.04).abs() < 1e-6 && (gap_below - 0.77).abs() < 1e-6, "{thickness} {gap_below}");
        // 20 m out the beams are too far apart to tell the gap from a missing beam: one
        // interval, as thick as the deck is high (context must tell it).
        let far: Vec<(f32, f32)> = returns.iter().map(|&(z, _)| (z, 20.0)).collect();
        assert_eq!(surface(&far, 2.0)[1], 0.84);
    }

    #[test]
    fn a_cell_with_one_return_or_none() {
        assert_eq!(surface(&[(0.4, 3.0)], 2.0), [0.4, 0.0, MAX_HEADROOM, 0.0]);
        assert_eq!(surface(&[], 2.0), [0.0; 4]);
    }

    fn gridded(spec: GridSpec, points: &[(f32, f32)], range: f32) -> FeatureGrid {
        grid_returns(spec, 2.0, Header::default(), points.iter().map(|&(x, z)| Return { x, y: 0.0, z, intensity: 10.0, age: 0.0, range }))
    }

    #[test]
    fn the_grid_describes_each_cell_by_its_surface() {
        let spec = GridSpec { rows: 1, cols: 3, resolution: 1.0 };
        // Cell 0 (x in [-1.5, -0.5)): a floor under a deck; cell 1: a wall 1.5 m high, 5 m out,
        // hit every 0.1 m, top first; cell 2: flat ground, its returns within 0.3 m.
        let points: Vec<(f32, f32)> = [(-1.0, 0.0), (-1.0, 2.7), (-0.9, 0.05)]
            .into_iter()
            .chain((0..16).rev().map(|i| (0.0, i as f32 * 0.1)))
            .chain([(1.0, 0.02), (1.0, 0.1), (1.2, 0.0)])
            .collect();
        let grid = gridded(spec, &points, 5.0);
        let at = |c: usize| grid.channel(c).to_vec();
        assert_eq!(at(channel::SURFACE_Z), [0.05, 1.5, 0.1]);
        assert_eq!(at(channel::THICKNESS), [0.05, 1.5, 0.1]);
        assert_eq!((at(channel::HEADROOM)[1], at(channel::HEADROOM)[2]), (MAX_HEADROOM, MAX_HEADROOM));
        assert!((at(channel::HEADROOM)[0] - 2.65).abs() < 1e-6);
        assert_eq!(at(channel::GAP_BELOW), [0.0, 0.0, 0.0]);
        assert_eq!(at(channel::RANGE_Z), [2.7, 1.5, 0.1], "the height range sees both as obstacles");
        // A cell within MIN_GAP gets what `surface` would give it.
        let mut flat: [(f32, f32); 3] = [(0.02, 5.0), (0.1, 5.0), (0.0, 5.0)];
        flat.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(surface(&flat, 2.0), [0.1, 0.1, MAX_HEADROOM, 0.0]);
        // Sparser returns split the wall: 0.75 m apart at 5 m is more than a missing beam.
        let split = gridded(spec, &[(0.0, 1.5), (0.0, 0.0), (0.0, 0.75)], 5.0);
        assert_eq!((split.channel(channel::THICKNESS)[1], split.channel(channel::GAP_BELOW)[1]), (0.0, 0.75));
    }
}
