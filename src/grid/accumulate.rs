//! Fusing the last lidar revolutions into the current egocentric grid (docs/design.md section 2,
//! accumulation), as an elevation-mapping node upstream of a cost-map node provides it: one
//! revolution observes a few per cent of the cells, a couple of seconds of driving most of
//! those near the vehicle. The simulator's `/lidar/grid`, the trainer's point-cloud bags and
//! the node's point-cloud input all grid through [`ScanHistory`].

use super::{CloudPoints, FeatureGrid, GridError, GridSpec};
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::pose::Pose2;
use crate::tf::{FramesConfig, PointTransform, SensorFrames, TfError};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// How a grid is made of the lidar's returns: how much of the past it holds, and the vehicle
/// height its surfaces must leave free. Recorded in the model file, since a network trained on
/// one sees other input on another.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AccumulationConfig {
    /// Seconds of revolutions before the newest that are fused into its grid (0: the newest
    /// alone).
    pub window: f32,
    /// At most this many revolutions are kept, whatever the lidar's rate: memory stays bounded.
    pub max_scans: usize,
    /// A cell's surface is the lowest interval of its returns with this much free height above
    /// it (m): the `surface_z`, `thickness`, `headroom` and `gap_below` channels.
    pub vehicle_height: f32,
}

impl Default for AccumulationConfig {
    fn default() -> Self {
        AccumulationConfig { window: 2.0, max_scans: 32, vehicle_height: 2.0 }
    }
}

impl AccumulationConfig {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.window.is_finite() && self.window >= 0.0) || self.max_scans == 0 {
            return Err(format!("an accumulation window of {} s over at most {} revolutions", self.window, self.max_scans));
        }
        if !(self.vehicle_height.is_finite() && self.vehicle_height > 0.0) {
            return Err(format!("a vehicle height of {} m", self.vehicle_height));
        }
        Ok(())
    }

    /// Whether grids of `self` are the input a network trained on grids of `trained` and
    /// reading `channels` expects (same window to the millisecond, and the same vehicle height
    /// if it reads a surface channel; the cap only bounds memory), else why not.
    pub fn accepts(&self, trained: &AccumulationConfig, channels: &[String]) -> Result<(), String> {
        if (self.window - trained.window).abs() >= 1e-3 {
            return Err(format!("a window of {} s, but the model was trained on grids of {} s", self.window, trained.window));
        }
        let surfaces = channels.iter().any(|c| !super::HEIGHT_CHANNELS.contains(&c.as_str()));
        if surfaces && (self.vehicle_height - trained.vehicle_height).abs() >= 1e-3 {
            return Err(format!(
                "surfaces for a vehicle height of {} m, but the model was trained on surfaces for {} m",
                self.vehicle_height, trained.vehicle_height
            ));
        }
        Ok(())
    }
}

/// Where a revolution was taken: the vehicle's odometry pose, and the height (in the odometry
/// frame) of the ground plane that the revolution's heights are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GroundPose {
    pub pose: Pose2,
    pub ground_z: f32,
}

impl GroundPose {
    /// Where an odometry message puts the vehicle: its planar pose, and its z as the ground.
    /// A position that is not finite, or an orientation that is no rotation (as tf2 judges a
    /// transform's), is refused: a NaN pose would move every return off the grid and leave a
    /// map with no obstacle in it.
    pub fn of_odometry(odom: &crate::msgs::nav_msgs::Odometry) -> Result<GroundPose, AccumulationError> {
        let pose = &odom.pose.pose;
        let p = &pose.position;
        let bad = |why: String| AccumulationError::Pose { stamp: odom.header.stamp.as_nanos(), why };
        if ![p.x, p.y, p.z].iter().all(|v| v.is_finite()) {
            return Err(bad(format!("position ({}, {}, {}) is not finite", p.x, p.y, p.z)));
        }
        crate::tf::unit_norm(&pose.orientation).map_err(bad)?;
        Ok(GroundPose { pose: Pose2::from_pose(pose), ground_z: p.z as f32 })
    }
}

/// One revolution, its points moved into the odometry frame once.
#[derive(Debug)]
struct Revolution {
    stamp: u64,
    /// Where the lidar was, in the odometry frame: the points' ranges are measured from here.
    origin: (f32, f32),
    /// `[x, y, z, intensity]` in the odometry frame.
    points: Vec<[f32; 4]>,
}

/// A revolution older than the newest one held.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a revolution stamped {stamp} ns arrived after one stamped {newest} ns")]
pub struct OutOfOrder {
    pub stamp: u64,
    pub newest: u64,
}

/// The revolutions of the accumulation window and the pose of the newest.
#[derive(Debug)]
pub struct ScanHistory {
    config: AccumulationConfig,
    revolutions: VecDeque<Revolution>,
    newest: GroundPose,
}

impl ScanHistory {
    pub fn new(config: AccumulationConfig) -> ScanHistory {
        ScanHistory { config, revolutions: VecDeque::new(), newest: GroundPose::default() }
    }

    pub fn config(&self) -> AccumulationConfig {
        self.config
    }

    /// Adds a revolution taken at `at` by a lidar at `sensor` (x, y in the vehicle frame: the
    /// returns' ranges are measured from there), its points `[x, y, z, intensity]` in the
    /// vehicle frame with heights above the ground plane; revolutions that fell out of the
    /// window go.
    pub fn push(
        &mut self,
        stamp: u64,
        at: GroundPose,
        sensor: (f32, f32),
        points: impl Iterator<Item = [f32; 4]>,
    ) -> Result<(), OutOfOrder> {
        if let Some(newest) = self.revolutions.back().map(|r| r.stamp).filter(|&n| n > stamp) {
            return Err(OutOfOrder { stamp, newest });
        }
        let frame = at.pose.frame();
        let points = points
            .map(|[x, y, z, intensity]| {
                let (ox, oy) = frame.to_parent(x, y);
                [ox, oy, z + at.ground_z, intensity]
            })
            .collect();
        let origin = frame.to_parent(sensor.0, sensor.1);
        self.revolutions.push_back(Revolution { stamp, origin, points });
        self.newest = at;
        let window_ns = (self.config.window as f64 * 1e9) as u64;
        while self.revolutions.len() > self.config.max_scans || self.revolutions.front().is_some_and(|r| r.stamp + window_ns < stamp) {
            self.revolutions.pop_front();
        }
        Ok(())
    }

    /// Adds a point cloud taken at `at` by a sensor at `mount` in the vehicle frame, whose
    /// ground plane is at height `ground_z` in the vehicle frame (the node's `input.ground_z`).
    pub fn push_cloud(
        &mut self,
        cloud: &crate::msgs::sensor_msgs::PointCloud2,
        at: GroundPose,
        mount: PointTransform,
        ground_z: f32,
    ) -> Result<(), AccumulationError> {
        let points = CloudPoints::new(cloud)?;
        let stamp = cloud.header.stamp.as_nanos();
        let [sx, sy, _] = mount.origin();
        let in_vehicle = points.iter().map(|[x, y, z, i]| {
            let [x, y, z] = mount.apply([x, y, z]);
            [x, y, z - ground_z, i]
        });
        self.push(stamp, at, (sx, sy), in_vehicle)?;
        Ok(())
    }

    /// The grid of every revolution held, in the frame of the newest (centred on the vehicle,
    /// heights above its ground), stamped `header`.
    pub fn grid(&self, header: Header, spec: GridSpec) -> FeatureGrid {
        let Some(newest) = self.revolutions.back().map(|r| r.stamp) else {
            return FeatureGrid::empty(header, spec);
        };
        let (here, ground_z) = (self.newest.pose.frame(), self.newest.ground_z);
        let returns = self.revolutions.iter().flat_map(move |revolution| {
            let age = (newest - revolution.stamp) as f32 * 1e-9;
            let (ox, oy) = revolution.origin;
            revolution.points.iter().map(move |&[x, y, z, intensity]| {
                let (lx, ly) = here.to_local(x, y);
                super::Return { x: lx, y: ly, z: z - ground_z, intensity, age, range: super::range(x - ox, y - oy) }
            })
        });
        super::grid_returns(spec, self.config.vehicle_height, header, returns)
    }
}

/// Why a point cloud was not accumulated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AccumulationError {
    #[error(transparent)]
    Cloud(#[from] GridError),
    #[error(transparent)]
    OutOfOrder(#[from] OutOfOrder),
    /// The cloud's frame is not placed in the vehicle frame: never gridded as if it were.
    #[error(transparent)]
    Frame(#[from] TfError),
    #[error("no odometry within {tolerance} s of the cloud stamped {stamp} ns ({odometry})")]
    NoOdometry { stamp: u64, tolerance: f32, odometry: String },
    #[error("odometry stamped {stamp} ns: {why}")]
    Pose { stamp: u64, why: String },
    /// A stamp later than the clock allows: taken, it would become the newest and hold every
    /// message of the right time back as out of order.
    #[error("a stamp {ahead:.3} s ahead of the clock ({stamp} ns; at most {limit} s)")]
    Future { stamp: u64, ahead: f64, limit: f32 },
}

/// Time going back by more than this is a jump (a bag played again, `--loop`, sim time reset),
/// not jitter: the histories are cleared, as tf2_ros clears its buffer when the clock jumps
/// back. With a clock (the node) it is the clock that is watched, so that a stale message
/// cannot wipe what the node holds; without one (a replay) the newest stamp taken.
pub const TIME_JUMP_BACK_NS: u64 = 1_000_000_000;

/// Where the input's time stands: the newest stamp taken and the clock that stamps are checked
/// against.
#[derive(Debug, Clone, Copy, Default)]
struct TimeLine {
    newest: Option<u64>,
    /// The node's clock (ns; none: no check, as when replaying a bag).
    now: Option<u64>,
    /// The most a stamp may be ahead of `now` (s).
    max_ahead: f32,
}

impl TimeLine {
    /// Takes `stamp`: refused when it is too far ahead of the clock. Without a clock, true
    /// when it is time going back, and the caller must clear what it holds.
    fn take(&mut self, stamp: u64) -> Result<bool, AccumulationError> {
        if let Some(now) = self.now {
            let ahead = stamp.saturating_sub(now) as f64 * 1e-9;
            if ahead > f64::from(self.max_ahead) {
                return Err(AccumulationError::Future { stamp, ahead, limit: self.max_ahead });
            }
        }
        let back = self.now.is_none() && self.newest.is_some_and(|newest| stamp.saturating_add(TIME_JUMP_BACK_NS) < newest);
        if back || self.newest.is_none_or(|newest| stamp > newest) {
            self.newest = Some(stamp);
        }
        Ok(back)
    }

    /// Moves the clock to `now`; true when it went back by more than a jump.
    fn set_clock(&mut self, now: u64, max_ahead: f32) -> bool {
        let back = self.now.is_some_and(|before| now.saturating_add(TIME_JUMP_BACK_NS) < before);
        (self.now, self.max_ahead) = (Some(now), max_ahead);
        if back {
            self.newest = None;
        }
        back
    }
}

/// How far ahead of the clock a stamp may be by default (s): clocks of one robot agree far
/// better; a bag's stamps replayed without sim time are decades behind, never ahead.
pub const DEFAULT_MAX_AHEAD: f32 = 1.0;

/// Odometry messages a [`CloudAccumulator`] keeps to find a cloud's pose: 4 s at 50 Hz.
const ODOMETRY_KEPT: usize = 200;

/// Point clouds accumulated with the odometry that places them and the transforms that place
/// their sensor on the vehicle: the node's and the trainer's `point_cloud` input. Memory is
/// bounded: [`ODOMETRY_KEPT`] poses, the window's revolutions and [`crate::tf`]'s bounds.
#[derive(Debug)]
pub struct CloudAccumulator {
    history: ScanHistory,
    odometry: VecDeque<(u64, GroundPose)>,
    frames: SensorFrames,
    spec: GridSpec,
    /// Height of the ground plane in the vehicle frame.
    ground_z: f32,
    /// The most a cloud's stamp may be from the odometry that places it (s).
    tolerance: f32,
    newest: Option<Header>,
    time: TimeLine,
    /// How often time went back and the histories were cleared.
    time_jumps: u64,
}

impl CloudAccumulator {
    pub fn new(config: AccumulationConfig, spec: GridSpec, frames: FramesConfig, ground_z: f32, tolerance: f32) -> CloudAccumulator {
        CloudAccumulator {
            history: ScanHistory::new(config),
            odometry: VecDeque::new(),
            frames: SensorFrames::new(frames),
            spec,
            ground_z,
            tolerance,
            newest: None,
            time: TimeLine { max_ahead: DEFAULT_MAX_AHEAD, ..TimeLine::default() },
            time_jumps: 0,
        }
    }

    /// Stamps more than `max_ahead` seconds ahead of `now` (ns) are refused from now on.
    /// (From the node's clock, ns.) The clock going back by more than [`TIME_JUMP_BACK_NS`]
    /// clears what [`Self::take_stamp`] clears on a jump.
    pub fn set_clock(&mut self, now: u64, max_ahead: f32) {
        let before = self.time.now;
        if self.time.set_clock(now, max_ahead) {
            self.time_went_back(before.unwrap_or(0), now);
        }
    }

    /// How often time went back and odometry, transforms and revolutions were cleared.
    pub fn time_jumps(&self) -> u64 {
        self.time_jumps
    }

    /// Takes a message's stamp; when it is time going back, clears odometry, the dynamic
    /// transforms and the revolutions (what the static transforms say still holds).
    fn take_stamp(&mut self, stamp: u64) -> Result<(), AccumulationError> {
        let newest = self.time.newest;
        if self.time.take(stamp)? {
            self.time_went_back(newest.unwrap_or(0), stamp);
        }
        Ok(())
    }

    /// Clears odometry, the dynamic transforms and the revolutions, saying so.
    fn time_went_back(&mut self, from: u64, to: u64) {
        log::warn!(
            "time went back from {:.3} s to {:.3} s: cleared the odometry, the transforms of /tf and the revolutions held",
            from as f64 * 1e-9,
            to as f64 * 1e-9
        );
        self.odometry.clear();
        self.frames.clear_dynamic();
        self.history = ScanHistory::new(self.history.config);
        self.newest = None;
        self.time_jumps += 1;
    }

    /// Stores the transforms of a `/tf_static` (`is_static`) or `/tf` message; a `/tf` message's
    /// stamps move the time line (a static transform holds at any time).
    pub fn transforms(&mut self, msg: &TFMessage, is_static: bool) -> Result<(), AccumulationError> {
        if !is_static {
            for t in &msg.transforms {
                self.take_stamp(t.header.stamp.as_nanos())?;
            }
        }
        Ok(self.frames.transforms(msg, is_static)?)
    }

    pub fn config(&self) -> AccumulationConfig {
        self.history.config()
    }

    /// Records where the vehicle was at `stamp` (odometry arrives in time order; a message
    /// slightly older than the newest is ignored, one from well before it is time going back).
    pub fn odometry(&mut self, stamp: u64, at: GroundPose) -> Result<(), AccumulationError> {
        self.take_stamp(stamp)?;
        if self.odometry.back().is_some_and(|&(t, _)| t >= stamp) {
            return Ok(());
        }
        if self.odometry.len() == ODOMETRY_KEPT {
            self.odometry.pop_front();
        }
        self.odometry.push_back((stamp, at));
        Ok(())
    }

    /// The pose at `stamp`: interpolated between the odometry around it, or the nearest
    /// message within the tolerance (no extrapolation beyond it).
    fn pose_at(&self, stamp: u64) -> Result<GroundPose, AccumulationError> {
        let i = self.odometry.partition_point(|&(t, _)| t < stamp);
        if let (Some(&(t0, a)), Some(&(t1, b))) = (i.checked_sub(1).and_then(|j| self.odometry.get(j)), self.odometry.get(i)) {
            let f = (stamp - t0) as f32 / (t1 - t0) as f32;
            return Ok(GroundPose { pose: a.pose.lerp(&b.pose, f), ground_z: a.ground_z + f * (b.ground_z - a.ground_z) });
        }
        let tolerance_ns = (self.tolerance as f64 * 1e9) as u64;
        let nearest = [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| self.odometry.get(j))
            .find(|(t, _)| t.abs_diff(stamp) <= tolerance_ns);
        nearest.map(|&(_, at)| at).ok_or_else(|| AccumulationError::NoOdometry {
            stamp,
            tolerance: self.tolerance,
            odometry: match (self.odometry.front(), self.odometry.back()) {
                (Some((first, _)), Some((last, _))) => format!("odometry held from {first} to {last} ns"),
                _ => "none received yet".into(),
            },
        })
    }

    /// Adds a cloud at the pose its stamp has, moved from its frame into the vehicle frame.
    pub fn push(&mut self, cloud: &crate::msgs::sensor_msgs::PointCloud2) -> Result<(), AccumulationError> {
        let stamp = cloud.header.stamp.as_nanos();
        self.take_stamp(stamp)?;
        let mount = self.frames.sensor_in_base(&cloud.header.frame_id, stamp, (self.tolerance as f64 * 1e9) as u64)?;
        let at = self.pose_at(stamp)?;
        self.history.push_cloud(cloud, at, mount.single(), self.ground_z)?;
        self.newest = Some(Header { stamp: cloud.header.stamp, frame_id: self.frames.base_frame().into() });
        Ok(())
    }

    /// The accumulated grid at the newest cloud, with that cloud's stamp, in the vehicle frame.
    pub fn grid(&self) -> FeatureGrid {
        self.history.grid(self.newest.clone().unwrap_or_default(), self.spec)
    }

    /// The vehicle's pose in the odometry frame at the newest cloud's stamp.
    pub fn pose(&self) -> crate::pose::Pose2 {
        self.history.newest.pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::channel;

    const SPEC: GridSpec = GridSpec { rows: 20, cols: 20, resolution: 1.0 };

    fn value(grid: &FeatureGrid, c: usize, x: f32, y: f32) -> f32 {
        let (row, col) = SPEC.cell_of(x, y).unwrap();
        grid.channel(c)[row * SPEC.cols + col]
    }

    #[test]
    fn an_older_revolution_lands_where_the_point_is_now() {
        let mut history = ScanHistory::new(AccumulationConfig { window: 1.0, max_scans: 8, ..Default::default() });
        // A post 5 m ahead, seen from the origin; then the vehicle drives 2 m forward, turns
        // left by 90 degrees and climbs 0.5 m: the post is now 3 m to its right, 0.5 m lower.
        let first = GroundPose { pose: Pose2::default(), ground_z: 0.0 };
        history.push(0, first, (0.0, 0.0), [[5.2, 0.3, 1.0, 0.7]].into_iter()).unwrap();
        let then = GroundPose { pose: Pose2 { x: 2.0, y: 0.0, yaw: std::f32::consts::FRAC_PI_2 }, ground_z: 0.5 };
        history.push(500_000_000, then, (0.0, 0.0), [[1.5, 1.5, 0.2, 0.1]].into_iter()).unwrap();
        let grid = history.grid(Header::default(), SPEC);
        let (x, y) = (0.3, -3.2);
        assert!((value(&grid, channel::MAX_Z, x, y) - 0.5).abs() < 1e-5, "heights above the newest ground");
        assert!((value(&grid, channel::RECENCY, x, y) - 1.0 / 1.5).abs() < 1e-5, "seen 0.5 s before the newest");
        assert_eq!(value(&grid, channel::RECENCY, 1.5, 1.5), 1.0, "seen by the newest");
        assert_eq!(grid.channel(channel::OBSERVED).iter().sum::<f32>(), 2.0);
    }

    #[test]
    fn the_window_and_the_cap_bound_what_is_kept() {
        let mut history = ScanHistory::new(AccumulationConfig { window: 1.0, max_scans: 3, ..Default::default() });
        let at = GroundPose::default();
        for (i, t) in [0u64, 400, 800, 1200, 1300].into_iter().enumerate() {
            history.push(t * 1_000_000, at, (0.0, 0.0), [[i as f32 - 4.5, 0.5, 0.0, 0.0]].into_iter()).unwrap();
        }
        // 1.3 s: the window keeps 0.4 s on, the cap the newest three (0.8, 1.2, 1.3 s).
        let grid = history.grid(Header::default(), SPEC);
        assert_eq!(grid.channel(channel::OBSERVED).iter().sum::<f32>(), 3.0);
        assert_eq!(value(&grid, channel::OBSERVED, -2.5, 0.5), 1.0, "0.8 s is kept");
        assert_eq!(value(&grid, channel::OBSERVED, -3.5, 0.5), 0.0, "0.4 s is beyond the cap");
        let err = history.push(1_000_000_000, at, (0.0, 0.0), std::iter::empty()).unwrap_err();
        assert_eq!(err, OutOfOrder { stamp: 1_000_000_000, newest: 1_300_000_000 });
    }

    /// An accumulator fed odometry every 0.2 s from `from` s for one second, driving +x.
    fn driven(acc: &mut CloudAccumulator, from: f64) {
        for i in 0..=5u64 {
            let pose = Pose2 { x: 0.4 * i as f32, y: 0.0, yaw: 0.0 };
            let stamp = (from * 1e9) as u64 + i * 200_000_000;
            acc.odometry(stamp, GroundPose { pose, ground_z: 0.0 }).unwrap();
        }
    }

    fn accumulator() -> CloudAccumulator {
        CloudAccumulator::new(
            AccumulationConfig { window: 1.0, max_scans: 8, ..Default::default() },
            SPEC,
            FramesConfig::default(),
            1.8,
            0.1,
        )
    }

    fn cloud(stamp_ns: u64, points: &[[f32; 4]]) -> crate::msgs::sensor_msgs::PointCloud2 {
        let header = Header { stamp: crate::msgs::builtin_interfaces::Time::from_nanos(stamp_ns), frame_id: "base_link".into() };
        crate::grid::point_cloud(header, points)
    }

    #[test]
    fn clouds_are_placed_by_the_odometry_at_their_stamp() {
        let mut acc = accumulator();
        let err = acc.push(&cloud(0, &[])).unwrap_err();
        assert!(matches!(err, AccumulationError::NoOdometry { stamp: 0, .. }), "{err}");
        // Driving +x at 2 m/s; odometry every 0.2 s.
        driven(&mut acc, 0.0);
        // A post seen 4 m ahead at 0.1 s (between two odometry messages: at x = 0.2), then
        // nothing new at 1.0 s (at x = 2.0): the post is now 2.2 m ahead. Heights are taken
        // from the ground plane 1.8 m below the vehicle frame's origin (`ground_z`).
        acc.push(&cloud(100_000_000, &[[4.1, 0.5, 2.3, 0.0]])).unwrap();
        acc.push(&cloud(1_000_000_000, &[])).unwrap();
        let grid = acc.grid();
        assert_eq!(grid.header.stamp.as_nanos(), 1_000_000_000, "the newest cloud's stamp");
        assert!((value(&grid, channel::MAX_Z, 2.3, 0.5) - 0.5).abs() < 1e-5);
        // A cloud 50 ms after the newest odometry uses it; 150 ms after, it is dropped.
        acc.push(&cloud(1_050_000_000, &[])).unwrap();
        let err = acc.push(&cloud(1_150_000_000, &[])).unwrap_err();
        assert_eq!(err.to_string(), "no odometry within 0.1 s of the cloud stamped 1150000000 ns (odometry held from 0 to 1000000000 ns)");
    }

    #[test]
    fn odometry_that_is_not_finite_or_not_a_rotation_is_refused() {
        use crate::msgs::nav_msgs::Odometry;
        let mut odom = Odometry::default();
        assert!(GroundPose::of_odometry(&odom).is_ok());
        odom.pose.pose.position.x = f64::NAN;
        let err = GroundPose::of_odometry(&odom).unwrap_err();
        assert!(err.to_string().contains("position (NaN, 0, 0) is not finite"), "{err}");
        odom.pose.pose.position.x = 0.0;
        odom.pose.pose.orientation.w = 0.0; // all zeros: no rotation
        let err = GroundPose::of_odometry(&odom).unwrap_err();
        assert!(err.to_string().contains("a rotation quaternion of norm 0.0000, not 1"), "{err}");
        odom.pose.pose.orientation.w = f64::INFINITY;
        assert!(GroundPose::of_odometry(&odom).is_err());
    }

    #[test]
    fn time_going_back_clears_what_is_held_and_the_clouds_of_the_new_time_are_gridded() {
        // A bag played twice in a row: 100-101 s, then 0-1 s again. Before the time line, the
        // second pass was refused cloud by cloud as out of order (and its odometry ignored).
        let mut acc = accumulator();
        driven(&mut acc, 100.0);
        acc.push(&cloud(100_100_000_000, &[[4.1, 0.5, 2.3, 0.0]])).unwrap();
        assert_eq!(acc.grid().channel(channel::OBSERVED).iter().sum::<f32>(), 1.0);
        driven(&mut acc, 0.0);
        assert_eq!(acc.time_jumps(), 1);
        acc.push(&cloud(500_000_000, &[[3.1, -0.5, 2.3, 0.0]])).unwrap();
        let grid = acc.grid();
        assert_eq!(grid.header.stamp.as_nanos(), 500_000_000);
        assert_eq!(grid.channel(channel::OBSERVED).iter().sum::<f32>(), 1.0, "the first pass's revolution is gone");
        assert!((value(&grid, channel::MAX_Z, 3.1, -0.5) - 0.5).abs() < 1e-5, "placed by the second pass's odometry");
        // A message a little late (within the jump's second) is not time going back.
        acc.push(&cloud(300_000_000, &[])).unwrap_err();
        assert_eq!(acc.time_jumps(), 1);
    }

    #[test]
    fn one_stamp_from_the_future_is_refused_by_the_clock_and_does_not_lock_the_input_out() {
        let mut acc = accumulator();
        acc.set_clock(10_000_000_000, DEFAULT_MAX_AHEAD);
        driven(&mut acc, 9.5);
        // One odometry message stamped in 2038.
        let future = 2_145_916_800 * 1_000_000_000;
        let err = acc.odometry(future, GroundPose::default()).unwrap_err();
        assert!(matches!(err, AccumulationError::Future { stamp, .. } if stamp == future), "{err}");
        acc.push(&cloud(10_000_000_000, &[[4.1, 0.5, 2.3, 0.0]])).unwrap();
        assert_eq!(acc.grid().channel(channel::OBSERVED).iter().sum::<f32>(), 1.0);
        // Without a clock (a replay) the same stamp is taken, and the next message of the right
        // time is time going back from it: one clear, then the input flows again.
        let mut replayed = accumulator();
        driven(&mut replayed, 9.5);
        replayed.odometry(future, GroundPose::default()).unwrap();
        driven(&mut replayed, 10.0);
        replayed.push(&cloud(10_500_000_000, &[[4.1, 0.5, 2.3, 0.0]])).unwrap();
        assert_eq!(replayed.time_jumps(), 1);
        assert_eq!(replayed.grid().channel(channel::OBSERVED).iter().sum::<f32>(), 1.0);
    }

    #[test]
    fn with_a_clock_a_stale_message_is_out_of_order_and_the_clock_going_back_clears() {
        let mut acc = accumulator();
        acc.set_clock(100_500_000_000, DEFAULT_MAX_AHEAD);
        driven(&mut acc, 100.0);
        acc.push(&cloud(100_100_000_000, &[[4.1, 0.5, 2.3, 0.0]])).unwrap();
        // A cloud 20 s stale (a lagging driver): refused, and nothing held is lost.
        let err = acc.push(&cloud(80_000_000_000, &[])).unwrap_err();
        assert!(matches!(err, AccumulationError::NoOdometry { .. } | AccumulationError::OutOfOrder(_)), "{err}");
        assert_eq!((acc.time_jumps(), acc.grid().channel(channel::OBSERVED).iter().sum::<f32>()), (0, 1.0));
        // The clock itself going back (sim time from a bag played again) is the jump.
        acc.set_clock(500_000_000, DEFAULT_MAX_AHEAD);
        assert_eq!(acc.time_jumps(), 1);
        driven(&mut acc, 0.0);
        acc.push(&cloud(500_000_000, &[[3.1, -0.5, 2.3, 0.0]])).unwrap();
        assert_eq!(acc.grid().channel(channel::OBSERVED).iter().sum::<f32>(), 1.0, "the first pass's revolution is gone");
    }

    #[test]
    fn a_time_jump_keeps_the_static_transforms_and_takes_the_new_passes_dynamic_ones() {
        use crate::msgs::geometry_msgs::TransformStamped;
        use crate::tf::Rigid;
        let edge = |child: &str, stamp: u64| TFMessage {
            transforms: vec![TransformStamped {
                header: Header { frame_id: "base_link".into(), stamp: crate::msgs::builtin_interfaces::Time::from_nanos(stamp) },
                child_frame_id: child.into(),
                transform: Rigid::IDENTITY.to_msg(),
            }],
        };
        let in_frame = |acc: &mut CloudAccumulator, frame: &str, stamp: u64| {
            let mut c = cloud(stamp, &[[4.1, 0.5, 2.3, 0.0]]);
            c.header.frame_id = frame.into();
            acc.push(&c)
        };
        let mut acc = accumulator();
        acc.transforms(&edge("lidar_mount", 0), true).unwrap();
        acc.transforms(&edge("velodyne", 100_000_000_000), false).unwrap();
        driven(&mut acc, 100.0);
        in_frame(&mut acc, "velodyne", 100_000_000_000).unwrap();
        driven(&mut acc, 0.0);
        in_frame(&mut acc, "lidar_mount", 200_000_000).unwrap();
        // Held beside the first pass's edge at 100 s, this one was dropped as out of order.
        acc.transforms(&edge("velodyne", 400_000_000), false).unwrap();
        in_frame(&mut acc, "velodyne", 400_000_000).unwrap();
        assert_eq!(acc.time_jumps(), 1);
    }

    #[test]
    fn a_window_of_zero_keeps_the_newest_revolution_alone() {
        let mut history = ScanHistory::new(AccumulationConfig { window: 0.0, max_scans: 8, ..Default::default() });
        history.push(0, GroundPose::default(), (0.0, 0.0), [[1.0, 1.0, 0.0, 0.0]].into_iter()).unwrap();
        history.push(1, GroundPose::default(), (0.0, 0.0), [[3.0, 3.0, 0.0, 0.0]].into_iter()).unwrap();
        let grid = history.grid(Header::default(), SPEC);
        assert_eq!(grid.channel(channel::OBSERVED).iter().sum::<f32>(), 1.0);
    }

    #[test]
    fn a_cloud_in_its_sensor_frame_grids_as_the_same_cloud_in_the_vehicle_frame() {
        use crate::msgs::geometry_msgs::TransformStamped;
        use crate::tf::Rigid;
        let config = AccumulationConfig { window: 1.0, max_scans: 8, ..Default::default() };
        // A lidar 1.9 m up and 0.4 m ahead, turned round and pitched 3 degrees.
        let mount = Rigid::from_xyz_rpy([0.4, 0.0, 1.9, 0.0, 3f64.to_radians(), std::f64::consts::PI]);
        let in_vehicle = [[5.3, 0.5, 0.4, 10.0], [-3.6, 2.2, 1.5, 20.0], [7.2, -4.1, 0.05, 30.0]];
        let in_sensor: Vec<[f32; 4]> = in_vehicle
            .iter()
            .map(|&[x, y, z, i]| {
                let [x, y, z] = mount.inverse().apply([x as f64, y as f64, z as f64]);
                [x as f32, y as f32, z as f32, i]
            })
            .collect();
        let accumulator = || CloudAccumulator::new(config, SPEC, FramesConfig::default(), 0.0, 0.1);
        let (mut by_vehicle, mut by_tf) = (accumulator(), accumulator());
        by_vehicle.odometry(0, GroundPose::default()).unwrap();
        by_tf.odometry(0, GroundPose::default()).unwrap();
        by_vehicle.push(&cloud(0, &in_vehicle)).unwrap();
        let mut sensor_cloud = cloud(0, &in_sensor);
        sensor_cloud.header.frame_id = "velodyne".into();
        let err = by_tf.push(&sensor_cloud).unwrap_err();
        assert_eq!(err.to_string(), "no transform from `velodyne` to `base_link` (no transforms held)", "never gridded as the vehicle's");
        let tf_static = TFMessage {
            transforms: vec![TransformStamped {
                header: Header { frame_id: "base_link".into(), ..Default::default() },
                child_frame_id: "velodyne".into(),
                transform: mount.to_msg(),
            }],
        };
        by_tf.transforms(&tf_static, true).unwrap();
        by_tf.push(&sensor_cloud).unwrap();
        let (a, b) = (by_vehicle.grid(), by_tf.grid());
        assert_eq!(b.header.frame_id, "base_link", "published in the vehicle frame");
        for c in 0..crate::grid::CHANNELS.len() {
            for (u, v) in a.channel(c).iter().zip(b.channel(c)) {
                assert!((u - v).abs() < 1e-5, "{}: {u} against {v}", crate::grid::CHANNELS[c]);
            }
        }
        assert_eq!(b.channel(channel::OBSERVED).iter().sum::<f32>(), 3.0);
    }
}
