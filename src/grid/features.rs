//! Points -> per-cell lidar features (docs/design.md section 2): the one gridding used by the
//! simulator, the trainer and the node.

use super::{channel, CloudPoints, FeatureGrid, GridError, GridSpec, CHANNELS};
use crate::msgs::sensor_msgs::PointCloud2;

/// Running per-cell statistics; [`Accumulator::finish`] turns them into the feature channels.
#[derive(Debug, Clone)]
pub struct Accumulator {
    spec: GridSpec,
    max_z: Vec<f32>,
    min_z: Vec<f32>,
    sum_z: Vec<f32>,
    sum_intensity: Vec<f32>,
    count: Vec<u32>,
    /// Seconds since the newest point of each cell was measured.
    age: Vec<f32>,
}

impl Accumulator {
    pub fn new(spec: GridSpec) -> Accumulator {
        let n = spec.cells();
        Accumulator {
            spec,
            max_z: vec![f32::NEG_INFINITY; n],
            min_z: vec![f32::INFINITY; n],
            sum_z: vec![0.0; n],
            sum_intensity: vec![0.0; n],
            count: vec![0; n],
            age: vec![f32::INFINITY; n],
        }
    }

    /// Adds one point given in the grid frame, `z` already relative to the ground plane,
    /// measured `age` seconds before the grid's time. Points outside the grid or with a
    /// non-finite coordinate or intensity are skipped.
    #[inline]
    pub fn add(&mut self, x: f32, y: f32, z: f32, intensity: f32, age: f32) {
        if !(z.is_finite() && intensity.is_finite()) {
            return;
        }
        let Some((row, col)) = self.spec.cell_of(x, y) else { return };
        let k = row * self.spec.cols + col;
        self.max_z[k] = self.max_z[k].max(z);
        self.min_z[k] = self.min_z[k].min(z);
        self.sum_z[k] += z;
        self.sum_intensity[k] += intensity;
        self.count[k] += 1;
        self.age[k] = self.age[k].min(age);
    }

    /// The feature channels; empty cells are 0 in every channel, `observed` 0.
    pub fn finish(self, grid: &mut FeatureGrid) {
        assert_eq!(grid.spec, self.spec, "accumulator and grid must share a spec");
        let n = self.spec.cells();
        let mut planes: Vec<&mut [f32]> = grid.data.chunks_mut(n).collect();
        debug_assert_eq!(planes.len(), CHANNELS.len());
        for k in 0..n {
            let count = self.count[k];
            let values = if count == 0 {
                [0.0; CHANNELS.len()]
            } else {
                let inv = 1.0 / count as f32;
                let mut v = [0.0; CHANNELS.len()];
                v[channel::MAX_Z] = self.max_z[k];
                v[channel::MIN_Z] = self.min_z[k];
                v[channel::MEAN_Z] = self.sum_z[k] * inv;
                v[channel::RANGE_Z] = self.max_z[k] - self.min_z[k];
                v[channel::COUNT] = (count as f32).ln_1p();
                v[channel::INTENSITY] = self.sum_intensity[k] * inv;
                v[channel::OBSERVED] = 1.0;
                v[channel::RECENCY] = 1.0 / (1.0 + self.age[k]);
                v
            };
            for (plane, value) in planes.iter_mut().zip(values) {
                plane[k] = value;
            }
        }
    }
}

/// Grids one PointCloud2 alone (no accumulation) given in the vehicle frame: the grid is centred on the frame's origin
/// and `ground_z` is the height of the ground plane in that frame (heights are stored relative
/// to it). Stamp and frame come from the cloud.
pub fn grid_points(cloud: &PointCloud2, spec: GridSpec, ground_z: f32) -> Result<FeatureGrid, GridError> {
    let points = CloudPoints::new(cloud)?;
    let mut acc = Accumulator::new(spec);
    for [x, y, z, intensity] in points.iter() {
        acc.add(x, y, z - ground_z, intensity, 0.0);
    }
    let mut grid = FeatureGrid::empty(cloud.header.clone(), spec);
    acc.finish(&mut grid);
    Ok(grid)
}
