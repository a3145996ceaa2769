//! The cost-map pipeline, plain code with no DDS and no files (docs/design.md section 2): input
//! messages -> lidar features ([`FeatureSource`]: GridMaps as they are, point clouds
//! accumulated with the odometry) -> costs (a model, or the manual prior) ->
//! `nav_msgs/OccupancyGrid` (and Nav2's `nav2_msgs/Costmap`) ([`CostMapper`]). The node and
//! `replay` are thin adapters around it.

use crate::grid::{
    channel, range, AccumulationConfig, AccumulationError, CloudAccumulator, FeatureGrid, GridError, GridSpec, GroundPose, Placement,
    CHANNELS,
};
use crate::model::{CostModel, ModelError, RangeOffsets};
use crate::msgs::geometry_msgs::{Point, Pose, Quaternion};
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav2_msgs::{cost, Costmap, CostmapMetaData};
use crate::msgs::nav_msgs::{occupancy, MapMetaData, OccupancyGrid, Odometry};
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::prior::{PriorConfig, PriorRules};
use crate::tf::FramesConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Where costs come from: the manual prior, or a trained model.
#[derive(Debug)]
pub enum CostFunction {
    Manual(PriorConfig),
    Model(Box<CostModel>),
}

impl CostFunction {
    /// `manual` for the prior as `prior` says, `expert` for it with the expert rules,
    /// otherwise a model file.
    pub fn load(model: &str, prior: PriorConfig, device: &burn::tensor::Device) -> Result<CostFunction, ModelError> {
        match model {
            "manual" => Ok(CostFunction::Manual(prior)),
            "expert" => Ok(CostFunction::Manual(PriorConfig { rules: PriorRules::Expert, ..prior })),
            _ => Ok(CostFunction::Model(Box::new(CostModel::load(Path::new(model), device)?))),
        }
    }

    /// The cost of every cell of `grid`, row-major, in [0, 1].
    pub fn cost(&self, grid: &FeatureGrid) -> Result<Vec<f32>, ModelError> {
        match self {
            CostFunction::Manual(prior) => Ok(prior.cost(grid)),
            CostFunction::Model(model) => model.cost(grid),
        }
    }

    /// The grid a model was trained on (the default grid for the prior).
    pub fn grid(&self) -> GridSpec {
        match self {
            CostFunction::Manual(_) => GridSpec::default(),
            CostFunction::Model(model) => model.header.grid,
        }
    }

    /// The lethal threshold: the one a model file records; for the prior 1, its obstacles
    /// (at 0.5 its unobserved cells, cost `unknown_cost` 0.5, would all be lethal too, and a
    /// sparse scan would box the vehicle in).
    pub fn threshold(&self) -> f32 {
        match self {
            CostFunction::Manual(_) => 1.0,
            CostFunction::Model(model) => model.header.threshold,
        }
    }

    /// The channels this cost function reads (indices of [`crate::grid::CHANNELS`]), with
    /// `observed`, which the published map reads: a GridMap without them cannot be mapped.
    pub fn input_channels(&self) -> Vec<usize> {
        let mut channels = match self {
            CostFunction::Manual(prior) => prior.channels(),
            CostFunction::Model(model) => model.header.channels.iter().filter_map(|c| channel::index(c)).collect(),
        };
        if !channels.contains(&channel::OBSERVED) {
            channels.push(channel::OBSERVED);
        }
        channels
    }

    /// The names of the channels a model reads (`manual`: none; the prior does not depend on
    /// the window or the vehicle height), for [`AccumulationConfig::accepts`].
    pub fn model_channels(&self) -> &[String] {
        match self {
            CostFunction::Manual(_) => &[],
            CostFunction::Model(model) => &model.header.channels,
        }
    }

    /// Where the costs come from, as the node serves it (`model.trained_on`, `model.built_by`):
    /// the drives trained on, and the trainer with its command.
    pub fn provenance(&self) -> [String; 2] {
        match self {
            CostFunction::Manual(prior) => {
                [format!("nothing: the {} prior", prior.rules.name()), "irl_costmap's hand-made cost function".into()]
            }
            CostFunction::Model(model) => match &model.header.provenance {
                None => ["not recorded (a model file written before provenance was)".into(), "not recorded".into()],
                Some(p) => [crate::model::Provenance::summary(&p.trained_on), format!("{}: {}", p.built_by, p.command)],
            },
        }
    }

    /// The accumulation of the grids a model was trained on (`manual`: the caller's; the
    /// prior does not depend on it).
    pub fn accumulation(&self, manual: AccumulationConfig) -> AccumulationConfig {
        match self {
            CostFunction::Manual(_) => manual,
            CostFunction::Model(model) => model.header.accumulation,
        }
    }

    /// The cost published as 0: the one a model file records; 0 for the prior.
    pub fn free_level(&self) -> f32 {
        match self {
            CostFunction::Manual(_) => 0.0,
            CostFunction::Model(model) => model.header.free_level,
        }
    }

    /// What a model's costs carry by where a cell lies around the vehicle (none for the prior).
    pub fn range_offsets(&self) -> RangeOffsets {
        match self {
            CostFunction::Manual(_) => RangeOffsets::default(),
            CostFunction::Model(model) => model.header.range_offsets,
        }
    }

    /// How the node publishes this cost function's costs by default (graded, trust radius
    /// aside): its threshold, free level and range offsets.
    pub fn output(&self) -> OutputConfig {
        OutputConfig {
            threshold: self.threshold(),
            free_level: self.free_level(),
            range_offsets: self.range_offsets(),
            ..OutputConfig::default()
        }
    }
}

/// How costs become cell values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Cost at and above which a cell is lethal (100).
    pub threshold: f32,
    /// Cost at and below which a cell is free (0); graded values spread from here to the
    /// threshold.
    pub free_level: f32,
    /// Publish free cells as 0 instead of graded 0..98.
    pub trinary: bool,
    /// Unobserved cells farther than this from the vehicle (m) are unknown (-1).
    pub trust_radius: f32,
    /// Cells within this of the vehicle (m) are never lethal (at most 98): the vehicle stands
    /// there, as Nav2 clears a robot's footprint. Every demonstration starts there, so MEDIRL
    /// cannot learn their cost (demonstrated and expected visits cancel), and the lidar's
    /// blind ring around the vehicle looked like an obstacle's shadow to the network; the
    /// threshold is calibrated on the demonstration cells beyond it.
    pub footprint_radius: f32,
    /// What a cell whose cost is not a finite number is published as: never free
    /// (docs/design.md section 2, failing closed).
    pub non_finite: NonFiniteCost,
    /// Taken off each cell's cost by where it lies around the vehicle before the threshold and
    /// the free level apply: the model file's, never a parameter.
    #[serde(skip)]
    pub range_offsets: RangeOffsets,
}

/// What a non-finite cost (a poisoned weight, an overflow) is published as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NonFiniteCost {
    /// 100: the planner goes around it.
    Lethal,
    /// -1: the planner's `allow_unknown` / `track_unknown_space` decide.
    Unknown,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            threshold: 0.5,
            free_level: 0.0,
            trinary: false,
            trust_radius: 10.0,
            footprint_radius: 2.0,
            non_finite: NonFiniteCost::Lethal,
            range_offsets: RangeOffsets::default(),
        }
    }
}

/// What each output cell is, before it is encoded for a message type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cell {
    Unknown,
    Lethal,
    /// Graded cost in [0, 1]: where the cost lies from the free level to the threshold.
    Free(f32),
}

impl Cell {
    /// Its `nav_msgs/OccupancyGrid` value.
    fn occupancy(self) -> i8 {
        match self {
            Cell::Unknown => occupancy::UNKNOWN,
            Cell::Lethal => occupancy::LETHAL,
            Cell::Free(f) => (f32::from(occupancy::MAX_GRADED) * f).round() as i8,
        }
    }
}

impl OutputConfig {
    /// What a cell of cost `c`, range offset taken off, is at `distance` from the vehicle
    /// (m) when it is known (observed, or within the trust radius).
    fn known(&self, c: f32, distance: f32) -> Cell {
        if c >= self.threshold && distance >= self.footprint_radius {
            Cell::Lethal
        } else if c >= self.threshold {
            Cell::Free(1.0)
        } else if self.trinary {
            Cell::Free(0.0)
        } else {
            Cell::Free(((c - self.free_level) / (self.threshold - self.free_level)).clamp(0.0, 1.0))
        }
    }

    /// The OccupancyGrid value the node publishes for an observed cell of cost `c` at
    /// `(x, y)` in the vehicle's frame (m; what evaluation measures).
    pub fn observed_value(&self, c: f32, (x, y): (f32, f32)) -> i8 {
        self.cell(true, c, x, y, true).occupancy()
    }

    /// The OccupancyGrid value the node publishes for cell `k` of `grid` under `cost`.
    pub fn published_value(&self, grid: &FeatureGrid, cost: &[f32], k: usize) -> i8 {
        let observed = grid.channel(channel::OBSERVED)[k] != 0.0;
        let (x, y) = grid.spec.center_of(k);
        self.cell(observed, cost[k], x, y, true).occupancy()
    }

    /// What the node publishes for a cell of cost `c` at `(x, y)` (m), observed or not;
    /// `offsets`: whether to look its range offset up (a model without offsets has none to
    /// take off; a whole frame of its cells skips the lookup, a third of the per-cell work).
    fn cell(&self, observed: bool, c: f32, x: f32, y: f32, offsets: bool) -> Cell {
        let distance = range(x, y);
        if !observed && distance > self.trust_radius {
            Cell::Unknown
        } else if !c.is_finite() {
            // Before the footprint and the comparisons, which NaN fails (and -inf would pass
            // as free).
            match self.non_finite {
                NonFiniteCost::Lethal => Cell::Lethal,
                NonFiniteCost::Unknown => Cell::Unknown,
            }
        } else if offsets {
            self.known(c - self.range_offsets.at(x, y, distance), distance)
        } else {
            self.known(c, distance)
        }
    }

    /// Every cell of `grid` under `cost`, row-major, as `encode` makes it: the hot path of the
    /// node, one frame's 40,000 cells at the default grid.
    fn encoded<T>(&self, grid: &FeatureGrid, cost: &[f32], encode: impl Fn(Cell) -> T) -> Vec<T> {
        let (spec, observed, offsets) = (grid.spec, grid.channel(channel::OBSERVED), !self.range_offsets.is_zero());
        let mut out = Vec::with_capacity(spec.cells());
        for row in 0..spec.rows {
            let y = spec.cell_center(row, 0).1;
            for col in 0..spec.cols {
                let k = row * spec.cols + col;
                out.push(encode(self.cell(observed[k] != 0.0, cost[k], spec.cell_center(row, col).0, y, offsets)));
            }
        }
        out
    }

    /// The OccupancyGrid of `cost` over `grid`: 100 lethal, graded
    /// `round(98 clamp((c - free_level) / (threshold - free_level), 0, 1))` (0 if trinary), -1
    /// unknown; stamp and frame are the input's, never "now".
    pub fn occupancy_grid(&self, grid: &FeatureGrid, cost: &[f32]) -> OccupancyGrid {
        let data = self.encoded(grid, cost, Cell::occupancy);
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
        let data = self.encoded(grid, cost, |c| match c {
            Cell::Unknown => cost::NO_INFORMATION,
            Cell::Lethal => cost::LETHAL_OBSTACLE,
            Cell::Free(f) => (f32::from(cost::MAX_NON_OBSTACLE) * f).round() as u8,
        });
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

/// One input frame, as it arrives.
#[derive(Debug, Clone)]
pub enum Input {
    GridMap(GridMap),
    PointCloud(PointCloud2),
}

impl Input {
    pub fn header(&self) -> &crate::msgs::std_msgs::Header {
        match self {
            Input::GridMap(m) => &m.header,
            Input::PointCloud(m) => &m.header,
        }
    }
}

/// Why a frame was dropped.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(transparent)]
    Accumulation(#[from] AccumulationError),
    #[error("the grid is {got}, this node is configured for {expected}")]
    Geometry { got: String, expected: String },
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The same stamp and frame as the frame before it: a resend (a peer retrying until it sees
    /// the map, a topic relayed twice). Mapping it again would publish the map twice, and
    /// accumulating a cloud twice would count its returns twice.
    #[error("a resend of the frame before it (the same stamp, frame `{frame_id}`)")]
    Duplicate { frame_id: String },
    /// A map for the odometry frame of a grid whose pose there is unknown: never published in
    /// the vehicle frame under the odometry frame's name.
    #[error("the grid has no pose in the odometry frame: maps in it are made of point clouds placed by odometry")]
    NotPlaced,
}

impl FrameError {
    /// The kind of problem, for throttling its warnings apart: a stream of clouds whose frame
    /// has no transform must not hide another bad frame.
    pub fn kind(&self) -> &'static str {
        match self {
            FrameError::Accumulation(AccumulationError::Frame(_)) => "no_transform",
            FrameError::Accumulation(AccumulationError::NoOdometry { .. }) => "no_odometry",
            FrameError::Duplicate { .. } => "duplicate",
            _ => "bad_frame",
        }
    }
}

/// What one input frame becomes.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    pub costmap: OccupancyGrid,
    /// Nav2's raw costmap, when asked for.
    pub raw: Option<Costmap>,
    /// Where the time went: the node reports it per stage on `/diagnostics`.
    pub timing: OutputTiming,
}

/// How long [`CostMapper::process`] took for a frame, by stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OutputTiming {
    /// The costs: the network's forward pass (or the prior).
    pub cost: std::time::Duration,
    /// The published values and their messages, from the costs.
    pub values: std::time::Duration,
}

/// Input messages -> the lidar features of each frame: a GridMap is decoded as it is (its
/// accumulation was done upstream); point clouds are accumulated with the odometry.
#[derive(Debug)]
pub struct FeatureSource {
    /// The grid every frame must have (and point clouds are gridded on).
    pub grid: GridSpec,
    /// The channels a GridMap must carry (indices of [`crate::grid::CHANNELS`]): what the cost
    /// function reads.
    pub required: Vec<usize>,
    /// The GridMap layer each channel is read from ([`CHANNELS`]'s names unless a mapper's).
    layers: [String; CHANNELS.len()],
    clouds: CloudAccumulator,
    /// The odometry's frame (its messages' `header.frame_id`), where the clouds' grids are placed.
    odom_frame: String,
    /// The stamp and frame of the last frame that became features: the next one with both the
    /// same is a resend ([`FrameError::Duplicate`]).
    last: Option<crate::msgs::std_msgs::Header>,
}

impl FeatureSource {
    /// `frames`: how a point cloud's frame is placed in the vehicle frame; `ground_z`: the
    /// height of the ground plane in the vehicle frame; `odom_tolerance`: the most a cloud's
    /// stamp may be from the odometry (and a moving transform) that places it (s); `required`:
    /// the channels a GridMap must carry ([`CostFunction::input_channels`]).
    pub fn new(
        grid: GridSpec,
        accumulation: AccumulationConfig,
        frames: FramesConfig,
        ground_z: f32,
        odom_tolerance: f32,
        required: Vec<usize>,
    ) -> FeatureSource {
        let clouds = CloudAccumulator::new(accumulation, grid, frames, ground_z, odom_tolerance);
        FeatureSource { grid, required, layers: CHANNELS.map(String::from), clouds, odom_frame: String::new(), last: None }
    }

    /// Reads channel `c` of a GridMap from its layer `layers[c]`.
    pub fn with_layers(self, layers: [&str; CHANNELS.len()]) -> FeatureSource {
        FeatureSource { layers: layers.map(String::from), ..self }
    }

    pub fn accumulation(&self) -> AccumulationConfig {
        self.clouds.config()
    }

    /// Where the vehicle was: point clouds are placed with it. A pose that is not finite or
    /// not a rotation is refused (the clouds it would place find no odometry and are dropped).
    pub fn odometry(&mut self, odom: &Odometry) -> Result<(), AccumulationError> {
        self.clouds.odometry(odom.header.stamp.as_nanos(), GroundPose::of_odometry(odom)?)?;
        if self.odom_frame != odom.header.frame_id {
            self.odom_frame.clone_from(&odom.header.frame_id);
        }
        Ok(())
    }

    /// Where the sensors sit: a `/tf_static` (`is_static`) or `/tf` message.
    pub fn transforms(&mut self, msg: &TFMessage, is_static: bool) -> Result<(), AccumulationError> {
        self.clouds.transforms(msg, is_static)
    }

    /// The node's clock: stamps more than `max_ahead` seconds ahead of `now` are refused
    /// (docs/design.md section 2, failing closed); a replay sets none.
    pub fn set_clock(&mut self, now: crate::msgs::builtin_interfaces::Time, max_ahead: f32) {
        self.clouds.set_clock(now.as_nanos(), max_ahead);
    }

    /// How often time went back and the odometry, transform and revolution histories were
    /// cleared.
    pub fn time_jumps(&self) -> u64 {
        self.clouds.time_jumps()
    }

    /// The lidar features of a frame, checked against the configured grid. A frame stamped as
    /// the one before it, in the same frame, is refused as a resend; a different sensor's cloud
    /// of the same instant (another frame) is not.
    pub fn features(&mut self, input: &Input) -> Result<FeatureGrid, FrameError> {
        let header = input.header();
        if self.last.as_ref() == Some(header) {
            return Err(FrameError::Duplicate { frame_id: header.frame_id.clone() });
        }
        let grid = match input {
            Input::GridMap(msg) => FeatureGrid::from_grid_map_layers(msg, &self.required, &self.layers.each_ref().map(String::as_str))?,
            Input::PointCloud(msg) => {
                self.clouds.push(msg)?;
                let placement = Placement { frame_id: self.odom_frame.clone(), pose: self.clouds.pose() };
                FeatureGrid { odometry: Some(placement), ..self.clouds.grid() }
            }
        };
        let same = grid.spec.rows == self.grid.rows
            && grid.spec.cols == self.grid.cols
            && (grid.spec.resolution - self.grid.resolution).abs() <= 1e-6;
        if !same {
            return Err(FrameError::Geometry { got: grid.spec.to_string(), expected: self.grid.to_string() });
        }
        self.last = Some(header.clone());
        Ok(grid)
    }
}

/// The frame the cost maps are published in (docs/design.md section 2, the output frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputFrame {
    /// The input's: the vehicle frame, x ahead, the grid centred on the vehicle.
    #[default]
    BaseLink,
    /// The odometry frame, as a mapper publishes: axis-aligned, the origin on a multiple of
    /// the resolution (so that consecutive maps' cells coincide), centred on the vehicle's cell;
    /// each cell takes the vehicle-frame cell under its centre, unknown outside the vehicle's
    /// grid. For grids accumulated from point clouds (their pose in odometry is known).
    Odom,
}

/// Features -> cost -> output messages.
#[derive(Debug)]
pub struct CostMapper {
    pub cost: CostFunction,
    pub output: OutputConfig,
    pub publish_raw: bool,
    pub frame: OutputFrame,
}

impl CostMapper {
    /// The cost maps of one frame's features, in the output frame.
    pub fn process(&self, grid: &FeatureGrid) -> Result<Output, FrameError> {
        let start = std::time::Instant::now();
        let cost = self.cost.cost(grid)?;
        let costed = std::time::Instant::now();
        let mut costmap = self.output.occupancy_grid(grid, &cost);
        let mut raw = self.publish_raw.then(|| self.output.nav2_costmap(grid, &cost));
        if self.frame == OutputFrame::Odom {
            let placed = grid.odometry.as_ref().ok_or(FrameError::NotPlaced)?;
            let onto = OdometryGrid::new(grid.spec, placed);
            costmap.data = onto.resample(&costmap.data, occupancy::UNKNOWN);
            (costmap.header, costmap.info.origin) = (onto.header(&grid.header), onto.origin);
            if let Some(m) = raw.as_mut() {
                m.data = onto.resample(&m.data, cost::NO_INFORMATION);
                (m.header, m.metadata.origin) = (onto.header(&grid.header), onto.origin);
            }
        }
        Ok(Output { costmap, raw, timing: OutputTiming { cost: costed - start, values: costed.elapsed() } })
    }
}

/// A vehicle grid's cells laid axis-aligned in the odometry frame ([`OutputFrame::Odom`]).
struct OdometryGrid<'a> {
    placed: &'a Placement,
    /// The odometry-frame grid's corner (cell (0, 0)'s outer corner), identity orientation.
    origin: Pose,
    /// For each odometry-frame cell (row-major), the vehicle-frame cell under its centre, if
    /// the vehicle grid reaches it: found once, for the map and its raw twin alike.
    source: Vec<Option<usize>>,
}

impl<'a> OdometryGrid<'a> {
    fn new(spec: GridSpec, placed: &'a Placement) -> OdometryGrid<'a> {
        let res = spec.resolution as f64;
        // The vehicle's cell, on the odometry frame's lattice of cells.
        let snap = |v: f32| (v as f64 / res).floor() * res;
        let (x0, y0) = (snap(placed.pose.x) - (spec.cols / 2) as f64 * res, snap(placed.pose.y) - (spec.rows / 2) as f64 * res);
        let origin = Pose { position: Point { x: x0, y: y0, z: 0.0 }, orientation: Quaternion::from_yaw(0.0) };
        let vehicle = placed.pose.frame();
        let mut source = Vec::with_capacity(spec.cells());
        for row in 0..spec.rows {
            let y = (y0 + (row as f64 + 0.5) * res) as f32;
            for col in 0..spec.cols {
                let x = (x0 + (col as f64 + 0.5) * res) as f32;
                let (lx, ly) = vehicle.to_local(x, y);
                source.push(spec.cell_of(lx, ly).map(|(r, c)| r * spec.cols + c));
            }
        }
        OdometryGrid { placed, origin, source }
    }

    fn header(&self, input: &Header) -> Header {
        Header { stamp: input.stamp, frame_id: self.placed.frame_id.clone() }
    }

    /// The vehicle-frame `values` (row-major) at each odometry-frame cell's centre (nearest
    /// cell: a lethal cell stays lethal, no value is invented), `unknown` outside.
    fn resample<T: Copy>(&self, values: &[T], unknown: T) -> Vec<T> {
        self.source.iter().map(|k| k.map_or(unknown, |k| values[k])).collect()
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

    /// A vehicle-frame cell lands where the vehicle's pose puts it, on the odometry frame's
    /// lattice; cells the turned vehicle grid does not cover are unknown.
    #[test]
    fn an_odometry_grid_places_each_cell_by_the_vehicles_pose() {
        let spec = GridSpec { rows: 8, cols: 8, resolution: 1.0 };
        let placed = Placement { frame_id: "odom".into(), pose: crate::pose::Pose2 { x: 10.3, y: -4.1, yaw: std::f32::consts::FRAC_PI_2 } };
        let onto = OdometryGrid::new(spec, &placed);
        // The vehicle's cell [10, 11) x [-5, -4) is the one past the centre, as in the vehicle grid.
        assert_eq!((onto.origin.position.x, onto.origin.position.y), (6.0, -9.0));
        assert_eq!(onto.header(&grid().header), Header { stamp: grid().header.stamp, frame_id: "odom".into() });
        // One marked cell, 2.5 m ahead and 0.5 m left of the vehicle: facing +y, it lies at
        // (10.3 - 0.5, -4.1 + 2.5) in odom.
        let mut values = vec![0u8; spec.cells()];
        let (r, c) = spec.cell_of(2.5, 0.5).unwrap();
        values[r * spec.cols + c] = 7;
        let out = onto.resample(&values, 255);
        let marked: Vec<usize> = (0..out.len()).filter(|&k| out[k] == 7).collect();
        let (col, row) = ((9.8f64 - 6.0).floor() as usize, (-1.6f64 + 9.0).floor() as usize);
        assert_eq!(marked, [row * spec.cols + col]);
        // The vehicle grid reaches 4 m either way of the vehicle, y in [-8.1, -0.1]: the lattice's
        // bottom row, y in [-9, -8), lies beyond it.
        let unknown: Vec<usize> = (0..out.len()).filter(|&k| out[k] == 255).collect();
        assert_eq!(unknown, (0..8).collect::<Vec<_>>(), "{out:?}");
        let turned = Placement { pose: crate::pose::Pose2 { yaw: std::f32::consts::FRAC_PI_4, ..placed.pose }, ..placed.clone() };
        let corners = OdometryGrid::new(spec, &turned).resample(&values, 255);
        assert_eq!((corners[0], corners[spec.cells() - 1]), (255, 255), "an eighth turn leaves the corners unknown");
    }

    #[test]
    fn values_follow_the_design() {
        let cost = [0.0, 0.25, 0.5, 0.9, 0.1, 0.1];
        let g = grid();
        let near = OutputConfig { trust_radius: 3.0, footprint_radius: 0.0, ..Default::default() };
        assert_eq!(near.occupancy_grid(&g, &cost).data, [0, 49, 100, 100, 20, 20], "unobserved within the trust radius keep their cost");
        let far = OutputConfig { trust_radius: 1.0, ..near };
        let middle = OutputConfig { trust_radius: 2.0, ..near };
        assert_eq!(middle.occupancy_grid(&g, &cost).data, [0, 49, 100, 100, 20, -1]);
        let occ = far.occupancy_grid(&g, &cost);
        assert_eq!(occ.data, [0, 49, 100, 100, -1, -1]);
        assert_eq!(
            (occ.header.stamp, occ.header.frame_id.as_str()),
            (Time { sec: 42, nanosec: 7 }, "base_link"),
            "the input's stamp and frame"
        );
        assert_eq!((occ.info.width, occ.info.height, occ.info.origin.position.x), (6, 1, -3.0));
        let trinary = OutputConfig { trinary: true, ..far };
        assert_eq!(trinary.occupancy_grid(&g, &cost).data, [0, 0, 100, 100, -1, -1]);
        assert_eq!(far.nav2_costmap(&g, &cost).data, [0, 126, 254, 254, 255, 255]);
        // With a free level, cheaper cells are 0 and the band above it spreads over 0..98.
        let calibrated = OutputConfig { free_level: 0.1, ..near };
        assert_eq!(calibrated.occupancy_grid(&g, &cost).data, [0, 37, 100, 100, 0, 0]);
        // Where the vehicle stands nothing is lethal: the two cells 0.5 m out are 98.
        let footprint = OutputConfig { footprint_radius: 1.0, ..near };
        assert_eq!(footprint.occupancy_grid(&g, &cost).data, [0, 49, 98, 98, 20, 20]);
        assert_eq!(footprint.nav2_costmap(&g, &cost).data, [0, 126, 252, 252, 50, 50]);
        // A model's range offsets come off first: 0.3 within 1 m of the vehicle, where the
        // cells lie behind (x < 0) and ahead.
        let mut offsets = RangeOffsets::default();
        offsets.0[..2].iter_mut().for_each(|band| [band[0], band[4]] = [0.3, 0.3]);
        let offset = OutputConfig { range_offsets: offsets, ..near };
        assert_eq!(offset.occupancy_grid(&g, &cost).data, [0, 49, 39, 100, 20, 20]);
    }

    const SPEC: GridSpec = GridSpec { rows: 4, cols: 6, resolution: 1.0 };

    fn mapper(publish_raw: bool) -> CostMapper {
        // Lethal next to the vehicle too: these grids are a few metres wide.
        let output = OutputConfig { footprint_radius: 0.0, ..OutputConfig::default() };
        CostMapper { cost: CostFunction::Manual(PriorConfig::default()), output, publish_raw, frame: OutputFrame::BaseLink }
    }

    fn source() -> FeatureSource {
        FeatureSource::new(SPEC, AccumulationConfig::default(), FramesConfig::default(), 0.0, 0.1, crate::grid::channel::ALL.to_vec())
    }

    #[test]
    fn a_frame_of_the_configured_grid_becomes_its_maps() {
        let mut g = FeatureGrid::empty(grid().header, SPEC);
        g.channel_mut(channel::OBSERVED).fill(1.0);
        g.channel_mut(channel::RANGE_Z)[9] = 1.0;
        let features = source().features(&Input::GridMap(g.to_grid_map())).unwrap();
        assert_eq!(features, g);
        let out = mapper(true).process(&features).unwrap();
        assert_eq!(out.costmap.header, g.header);
        assert_eq!(out.costmap.data[9], 100, "a tall cell is lethal");
        assert_eq!(out.raw.unwrap().data[9], 254);
        assert!(mapper(false).process(&features).unwrap().raw.is_none());
    }

    #[test]
    fn a_frame_of_another_size_is_refused_by_name() {
        let g = FeatureGrid::empty(grid().header, GridSpec { rows: 4, cols: 5, resolution: 1.0 });
        let err = source().features(&Input::GridMap(g.to_grid_map())).unwrap_err();
        assert_eq!(err.to_string(), "the grid is 4x5 cells at 1 m, this node is configured for 4x6 cells at 1 m");
    }

    #[test]
    fn a_point_cloud_without_odometry_is_refused_and_one_with_it_is_gridded() {
        let mut source = source();
        let cloud = crate::grid::point_cloud(grid().header, &[[1.5, 0.5, 0.4, 0.0]]);
        let err = source.features(&Input::PointCloud(cloud.clone())).unwrap_err();
        assert!(matches!(err, FrameError::Accumulation(AccumulationError::NoOdometry { .. })), "{err}");
        source.odometry(&Odometry { header: grid().header, ..Default::default() }).unwrap();
        let features = source.features(&Input::PointCloud(cloud)).unwrap();
        assert_eq!((features.header.stamp, features.channel(channel::MAX_Z)[2 * 6 + 4]), (grid().header.stamp, 0.4));
    }

    #[test]
    fn a_resent_frame_is_refused_and_not_counted_twice() {
        let g = FeatureGrid::empty(grid().header, SPEC);
        let mut grids = source();
        grids.features(&Input::GridMap(g.to_grid_map())).unwrap();
        let err = grids.features(&Input::GridMap(g.to_grid_map())).unwrap_err();
        assert_eq!(err.to_string(), "a resend of the frame before it (the same stamp, frame `base_link`)");
        assert_eq!(err.kind(), "duplicate");
        let mut later = g.clone();
        later.header.stamp.nanosec += 1;
        assert!(grids.features(&Input::GridMap(later.to_grid_map())).is_ok());

        // A cloud sent twice is accumulated once: the next frame's grid is as if it came once.
        let odometry = |source: &mut FeatureSource| source.odometry(&Odometry { header: grid().header, ..Default::default() }).unwrap();
        let cloud = crate::grid::point_cloud(grid().header, &[[1.5, 0.5, 0.4, 0.0]]);
        let mut next = crate::grid::point_cloud(later.header.clone(), &[[0.5, 0.5, 0.2, 0.0]]);
        let (mut once, mut twice) = (source(), source());
        odometry(&mut once);
        odometry(&mut twice);
        once.features(&Input::PointCloud(cloud.clone())).unwrap();
        twice.features(&Input::PointCloud(cloud.clone())).unwrap();
        assert!(matches!(twice.features(&Input::PointCloud(cloud.clone())), Err(FrameError::Duplicate { .. })));
        let (a, b) = (once.features(&Input::PointCloud(next.clone())).unwrap(), twice.features(&Input::PointCloud(next.clone())).unwrap());
        assert_eq!(a, b);
        assert_eq!(a.channel(channel::COUNT)[2 * 6 + 4], 1f32.ln_1p(), "the first cloud's return, once");
        // The same instant from another sensor is not a resend: it is judged on its own (here
        // refused, as no transform places that sensor).
        next.header.frame_id = "velodyne_rear".into();
        let err = twice.features(&Input::PointCloud(next)).unwrap_err();
        assert!(matches!(err, FrameError::Accumulation(AccumulationError::Frame(_))), "{err}");
    }

    #[test]
    fn a_cost_that_is_not_finite_is_published_lethal_or_unknown_never_free() {
        let mut g = FeatureGrid::empty(grid().header, SPEC);
        g.channel_mut(channel::OBSERVED).fill(1.0);
        let mut cost = vec![0.0f32; SPEC.cells()];
        (cost[3], cost[4], cost[5]) = (f32::NAN, f32::NEG_INFINITY, f32::INFINITY);
        // Footprint 0 aside, the defaults: a NaN fails every comparison and graded as 0 it was
        // the free map a poisoned weight published.
        let lethal = mapper(true).output;
        let map = lethal.occupancy_grid(&g, &cost);
        assert_eq!(&map.data[3..6], &[100, 100, 100]);
        assert_eq!(map.data[0], 0);
        assert_eq!(&lethal.nav2_costmap(&g, &cost).data[3..6], &[254, 254, 254]);
        // Within the footprint, where even a lethal cost is published at most 98, too.
        let near = OutputConfig { footprint_radius: 100.0, ..lethal };
        assert_eq!(near.occupancy_grid(&g, &cost).data[3], 100);
        let unknown = OutputConfig { non_finite: NonFiniteCost::Unknown, ..lethal };
        assert_eq!(&unknown.occupancy_grid(&g, &cost).data[3..5], &[-1, -1]);
    }
}
