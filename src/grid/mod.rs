//! The egocentric lidar grid: per-cell feature channels computed from a point cloud, and
//! their exchange as a `grid_map_msgs/GridMap`.
//!
//! Frame (docs/design.md section 2): `rows` x `cols` cells of `resolution` metres, the vehicle at
//! the centre driving toward +x. Cell (i, j) is row i (along y) and column j (along x),
//! stored row-major with cell (0, 0) at the grid's min-x/min-y corner, exactly as
//! `nav_msgs/OccupancyGrid` lays out its data.

mod accumulate;
mod distance;
mod features;
mod grid_map;
mod point_cloud;
mod shadow;
mod window;

pub use accumulate::{
    AccumulationConfig, AccumulationError, CloudAccumulator, GroundPose, OutOfOrder, ScanHistory, DEFAULT_MAX_AHEAD, TIME_JUMP_BACK_NS,
};
pub use distance::distance_transform;
pub use features::{grid_points, grid_returns, surface, Return, GAP_PER_METRE, MAX_HEADROOM, MIN_GAP};
pub use grid_map::{MAX_FEATURE_VALUE, MAX_GRID_CELLS};
pub use point_cloud::{point_cloud, CloudPoints};
pub use shadow::shadowed;
pub use window::Window;

use crate::msgs::geometry_msgs::{Point, Pose, Quaternion};
use crate::msgs::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// The feature channels of every grid, in this order (docs/design.md section 2). `recency` is
/// 1 / (1 + the seconds since the cell was last seen) in an accumulated grid, 0 where it never
/// was. The last four describe the cell's returns as vertical intervals (see
/// [`surface`]): the surface a vehicle could stand on, its thickness, the headroom above
/// it and the gap below it. A model reads the channels its file names, in its own order.
pub const CHANNELS: [&str; 12] =
    ["max_z", "min_z", "mean_z", "range_z", "count", "intensity", "observed", "recency", "surface_z", "thickness", "headroom", "gap_below"];

/// The channels before the surface ones: what models trained before them read.
pub const HEIGHT_CHANNELS: [&str; 8] = ["max_z", "min_z", "mean_z", "range_z", "count", "intensity", "observed", "recency"];

/// Index of each channel in [`CHANNELS`].
pub mod channel {
    pub const MAX_Z: usize = 0;
    pub const MIN_Z: usize = 1;
    pub const MEAN_Z: usize = 2;
    pub const RANGE_Z: usize = 3;
    pub const COUNT: usize = 4;
    pub const INTENSITY: usize = 5;
    pub const OBSERVED: usize = 6;
    pub const RECENCY: usize = 7;
    pub const SURFACE_Z: usize = 8;
    pub const THICKNESS: usize = 9;
    pub const HEADROOM: usize = 10;
    pub const GAP_BELOW: usize = 11;
    /// Every channel, for a GridMap that must carry them all.
    pub const ALL: [usize; 12] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11];

    /// The index of the channel named `name`, if it is one.
    pub fn index(name: &str) -> Option<usize> {
        super::CHANNELS.iter().position(|c| *c == name)
    }
}

/// The grid's geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridSpec {
    /// Cells along y.
    pub rows: usize,
    /// Cells along x.
    pub cols: usize,
    /// Metres per cell.
    pub resolution: f32,
}

impl std::fmt::Display for GridSpec {
    /// `200x200 cells at 0.25 m`, as errors and logs name a grid.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{} cells at {} m", self.rows, self.cols, self.resolution)
    }
}

impl Default for GridSpec {
    /// 200 x 200 cells at 0.25 m: the 50 m x 50 m of the MS-FCN work.
    fn default() -> Self {
        GridSpec { rows: 200, cols: 200, resolution: 0.25 }
    }
}

impl GridSpec {
    pub fn cells(&self) -> usize {
        self.rows * self.cols
    }

    /// (x, y) of the min corner of cell (0, 0), relative to the grid centre.
    pub fn origin(&self) -> (f32, f32) {
        (-(self.cols as f32) * self.resolution / 2.0, -(self.rows as f32) * self.resolution / 2.0)
    }

    /// The cell (row, col) that contains (x, y) in the grid frame, if any.
    pub fn cell_of(&self, x: f32, y: f32) -> Option<(usize, usize)> {
        let (x0, y0) = self.origin();
        let col = (x - x0) / self.resolution;
        let row = (y - y0) / self.resolution;
        // `!(a >= 0)` also rejects NaN. In [0, cols) truncation is the floor (and cheaper: without
        // SSE4.1 `floor` is a libm call, millions per accumulated grid).
        if !(col >= 0.0 && row >= 0.0) || col >= self.cols as f32 || row >= self.rows as f32 {
            return None;
        }
        Some((row as usize, col as usize))
    }

    /// The pose of the min corner of cell (0, 0) for a grid centred at `center`.
    pub fn corner_pose(&self, center: &Pose) -> Pose {
        let (dx, dy) = self.origin();
        let yaw = center.orientation.yaw();
        let (s, c) = yaw.sin_cos();
        let (dx, dy) = (dx as f64, dy as f64);
        Pose {
            position: Point { x: center.position.x + c * dx - s * dy, y: center.position.y + s * dx + c * dy, z: center.position.z },
            orientation: Quaternion::from_yaw(yaw),
        }
    }

    /// (x, y) of the centre of cell (row, col) in the grid frame.
    pub fn cell_center(&self, row: usize, col: usize) -> (f32, f32) {
        let (x0, y0) = self.origin();
        (x0 + (col as f32 + 0.5) * self.resolution, y0 + (row as f32 + 0.5) * self.resolution)
    }

    /// (x, y) of the centre of the cell of row-major index `k`.
    pub fn center_of(&self, k: usize) -> (f32, f32) {
        self.cell_center(k / self.cols, k % self.cols)
    }

    /// How far the centre of cell `k` is from the vehicle (the grid centre), in metres.
    pub fn distance_from_vehicle(&self, k: usize) -> f32 {
        let (x, y) = self.center_of(k);
        range(x, y)
    }
}

/// How far the point `(x, y)` of the vehicle's frame is from the vehicle (m): the one formula
/// for it, so that calibration, evaluation and the node put a cell on the same side of every
/// radius and band edge (`hypot` and this can differ in the last bit).
pub fn range(x: f32, y: f32) -> f32 {
    (x * x + y * y).sqrt()
}

/// Lidar features of one frame: `CHANNELS.len()` planes of `spec.cells()` values, channel-major
/// (the network's NCHW layout for batch 1), with the frame they were measured in.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureGrid {
    /// Stamp and frame of the measurement; the cost map inherits both.
    pub header: Header,
    /// Pose of the grid centre in `header.frame_id` (identity for an egocentric grid).
    pub center: Pose,
    /// Where the grid centre (the vehicle) stood in the odometry frame at the stamp, for grids
    /// accumulated from point clouds: what a map published in that frame is placed by.
    pub odometry: Option<Placement>,
    pub spec: GridSpec,
    pub data: Vec<f32>,
}

/// A planar pose in a named frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Placement {
    pub frame_id: String,
    pub pose: crate::pose::Pose2,
}

impl FeatureGrid {
    /// An all-unobserved grid centred on the frame's origin.
    pub fn empty(header: Header, spec: GridSpec) -> FeatureGrid {
        FeatureGrid { header, center: Pose::default(), odometry: None, spec, data: vec![0.0; CHANNELS.len() * spec.cells()] }
    }

    /// The plane of channel `c` (an index from [`channel`]).
    pub fn channel(&self, c: usize) -> &[f32] {
        let n = self.spec.cells();
        &self.data[c * n..(c + 1) * n]
    }

    pub fn channel_mut(&mut self, c: usize) -> &mut [f32] {
        let n = self.spec.cells();
        &mut self.data[c * n..(c + 1) * n]
    }

    /// The pose of the min corner of cell (0, 0) in `header.frame_id`: an OccupancyGrid's
    /// `info.origin` for this grid.
    pub fn corner_pose(&self) -> Pose {
        self.spec.corner_pose(&self.center)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    #[error("PointCloud2 has no `{0}` field (it has: {1})")]
    MissingField(&'static str, String),
    #[error("PointCloud2 field `{name}` has unsupported datatype {datatype}")]
    FieldType { name: String, datatype: u8 },
    #[error("PointCloud2 field `{name}` at offset {offset} ({size} bytes) does not fit in point_step {point_step}")]
    FieldOutsidePoint { name: String, offset: u32, size: u32, point_step: u32 },
    #[error("PointCloud2 point_step {point_step} with width {width} needs row_step >= {needed}, got {row_step}")]
    BadStep { point_step: u32, width: u32, row_step: u32, needed: u64 },
    #[error("PointCloud2 declares {width} x {height} points ({needed} bytes) but its data holds {len} bytes")]
    ShortData { width: u32, height: u32, needed: u64, len: usize },
    #[error("GridMap lacks layer(s) {missing:?} (it has {present:?})")]
    MissingLayers { missing: Vec<String>, present: Vec<String> },
    #[error("GridMap has {layers} layer names but {arrays} data arrays")]
    LayerCount { layers: usize, arrays: usize },
    #[error("GridMap resolution {0} is not a positive finite number")]
    BadResolution(f64),
    #[error("GridMap of {length_x} m x {length_y} m at {resolution} m is {cells} cells, more than the {max} allowed")]
    TooLarge { length_x: f64, length_y: f64, resolution: f64, cells: f64, max: usize },
    #[error("GridMap layer `{layer}` holds {len} values after offset {offset}, expected {expected} ({size_x} x {size_y})")]
    LayerSize { layer: String, len: usize, offset: usize, expected: usize, size_x: usize, size_y: usize },
    #[error("GridMap layer `{layer}` has layout {labels:?}; expected column_index,row_index (or row_index,column_index) of sizes {size_x} x {size_y}")]
    Layout { layer: String, labels: Vec<String>, size_x: usize, size_y: usize },
    #[error(
        "GridMap layer `{layer}` has {count} values that are infinite or not below 65504 in magnitude (first at cell row {row}, col {col})"
    )]
    NonFinite { layer: String, count: usize, row: usize, col: usize },
    #[error("GridMap start indices ({outer}, {inner}) outside its {size_x} x {size_y} cells")]
    StartIndex { outer: u16, inner: u16, size_x: usize, size_y: usize },
}
