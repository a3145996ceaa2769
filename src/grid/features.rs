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

/// The feature grid of the returns that `returns()` yields, on `spec`'s cells; the surfaces
/// need `vehicle_height` free above them. The returns are walked three times: for the per-cell
/// statistics, then twice for the vertical intervals of the cells whose returns span more
/// than [`MIN_GAP`] (counted, then placed): a cell within it is one interval, its surface its
/// top, so most cells' returns need neither storing nor sorting. Returns outside the grid or
/// with a non-finite height or intensity are skipped.
pub fn grid_returns<I: Iterator<Item = Return>>(
    spec: GridSpec,
    vehicle_height: f32,
    header: Header,
    returns: impl Fn() -> I,
) -> FeatureGrid {
    let mut stats = CellStats::new(spec);
    returns().for_each(|r| stats.add(r));
    let mut tall = Intervals::new(&stats);
    returns().for_each(|r| tall.count(&stats, r));
    tall.allocate();
    returns().for_each(|r| tall.add(&stats, r));
    let mut grid = FeatureGrid::empty(header, spec);
    stats.finish(&mut tall, vehicle_height, &mut grid);
    grid
}

/// Running per-cell statistics: the first pass of [`grid_returns`].
struct CellStats {
    spec: GridSpec,
    max_z: Vec<f32>,
    min_z: Vec<f32>,
    sum_z: Vec<f32>,
    sum_intensity: Vec<f32>,
    count: Vec<u32>,
    /// Seconds since the newest point of each cell was measured.
    age: Vec<f32>,
}

impl CellStats {
    fn new(spec: GridSpec) -> CellStats {
        let n = spec.cells();
        CellStats {
            spec,
            max_z: vec![f32::NEG_INFINITY; n],
            min_z: vec![f32::INFINITY; n],
            sum_z: vec![0.0; n],
            sum_intensity: vec![0.0; n],
            count: vec![0; n],
            age: vec![f32::INFINITY; n],
        }
    }

    /// The cell of `r`, if it is in the grid and its values are finite.
    #[inline]
    fn cell(&self, r: &Return) -> Option<usize> {
        if !(r.z.is_finite() && r.intensity.is_finite()) {
            return None;
        }
        self.spec.cell_of(r.x, r.y).map(|(row, col)| row * self.spec.cols + col)
    }

    #[inline]
    fn add(&mut self, r: Return) {
        let Some(k) = self.cell(&r) else { return };
        self.max_z[k] = self.max_z[k].max(r.z);
        self.min_z[k] = self.min_z[k].min(r.z);
        self.sum_z[k] += r.z;
        self.sum_intensity[k] += r.intensity;
        self.count[k] += 1;
        self.age[k] = self.age[k].min(r.age);
    }

    /// Whether cell `k`'s returns may hold more than one interval.
    #[inline]
    fn tall(&self, k: usize) -> bool {
        self.max_z[k] - self.min_z[k] > MIN_GAP
    }

    /// The feature channels; empty cells are 0 in every channel, `observed` 0.
    fn finish(self, tall: &mut Intervals, vehicle_height: f32, grid: &mut FeatureGrid) {
        let n = self.spec.cells();
        let mut planes: Vec<&mut [f32]> = grid.data.chunks_mut(n).collect();
        debug_assert_eq!(planes.len(), CHANNELS.len());
        for k in 0..n {
            let count = self.count[k];
            let values = if count == 0 {
                [0.0; CHANNELS.len()]
            } else {
                let (max_z, min_z) = (self.max_z[k], self.min_z[k]);
                let [surface_z, thickness, headroom, gap_below] = match self.tall(k) {
                    true => surface(tall.sorted(k), vehicle_height),
                    false => [max_z, max_z - min_z, MAX_HEADROOM, 0.0],
                };
                let inv = 1.0 / count as f32;
                let mut v = [0.0; CHANNELS.len()];
                v[channel::MAX_Z] = max_z;
                v[channel::MIN_Z] = min_z;
                v[channel::MEAN_Z] = self.sum_z[k] * inv;
                v[channel::RANGE_Z] = max_z - min_z;
                v[channel::COUNT] = (count as f32).ln_1p();
                v[channel::INTENSITY] = self.sum_intensity[k] * inv;
                v[channel::OBSERVED] = 1.0;
                v[channel::RECENCY] = 1.0 / (1.0 + self.age[k]);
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

/// The returns of the tall cells, each cell's together (a counting sort by cell): the later
/// passes of [`grid_returns`].
struct Intervals {
    /// Where each cell's returns start in `returns` (its count until [`Intervals::allocate`]).
    start: Vec<usize>,
    /// Where the next return of each cell goes.
    next: Vec<usize>,
    returns: Vec<(f32, f32)>,
}

impl Intervals {
    fn new(stats: &CellStats) -> Intervals {
        Intervals { start: vec![0; stats.spec.cells() + 1], next: Vec::new(), returns: Vec::new() }
    }

    #[inline]
    fn count(&mut self, stats: &CellStats, r: Return) {
        if let Some(k) = stats.cell(&r).filter(|&k| stats.tall(k)) {
            self.start[k + 1] += 1;
        }
    }

    fn allocate(&mut self) {
        for k in 1..self.start.len() {
            self.start[k] += self.start[k - 1];
        }
        self.next = self.start.clone();
        self.returns = vec![(0.0, 0.0); self.start[self.start.len() - 1]];
    }

    #[inline]
    fn add(&mut self, stats: &CellStats, r: Return) {
        if let Some(k) = stats.cell(&r).filter(|&k| stats.tall(k)) {
            self.returns[self.next[k]] = (r.z, r.range);
            self.next[k] += 1;
        }
    }

    /// Cell `k`'s returns as `(height, range)`, sorted by height.
    fn sorted(&mut self, k: usize) -> &[(f32, f32)] {
        let cell = &mut self.returns[self.start[k]..self.start[k + 1]];
        cell.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        cell
    }
}

/// Grids one PointCloud2 alone (no accumulation) given in the vehicle frame: the grid is centred on the frame's origin
/// (the lidar's place, for the ranges) and `ground_z` is the height of the ground plane in that frame (heights are stored relative
/// to it). Stamp and frame come from the cloud.
pub fn grid_points(cloud: &PointCloud2, spec: GridSpec, ground_z: f32, vehicle_height: f32) -> Result<FeatureGrid, GridError> {
    let points = CloudPoints::new(cloud)?;
    Ok(grid_returns(spec, vehicle_height, cloud.header.clone(), || {
        points.iter().map(|[x, y, z, intensity]| Return { x, y, z: z - ground_z, intensity, age: 0.0, range: super::range(x, y) })
    }))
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
        grid_returns(spec, 2.0, Header::default(), || {
            points.iter().map(|&(x, z)| Return { x, y: 0.0, z, intensity: 10.0, age: 0.0, range })
        })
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
