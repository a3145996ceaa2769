//! costmap_sim's library side: synthetic drives with the paper's corner cases, recorded as
//! rosbag2 bags with ground truth (docs/design.md section 4).
//!
//! A run builds one world for its scene and seed, then simulates each driver's drive on it
//! (in parallel) into its own bag: `/lidar/grid` (GridMap, 10 Hz or fewer), `/ground_truth/cost`
//! and `/ground_truth/corner_cases` (OccupancyGrid, same stamp and frame as the grid), `/odom`
//! (50 Hz), `/clock`, and optionally `/lidar/points` (every revolution). Everything is
//! deterministic for a seed.

mod driver;
mod lidar;
mod scenes;
mod world;

pub use crate::topics::CornerCase;
pub use driver::{wrap_angle, Drive, DriverStyle, PlanningMap, PLAN_RESOLUTION};
pub use lidar::{Blocks, LidarConfig};
pub use scenes::{corner_cases, Scene, WORLD_RESOLUTION};
pub use world::{Material, World};

use crate::bag::{BagError, BagWriter, Qos};
use crate::grid::{point_cloud, AccumulationConfig, GridSpec, GroundPose, ScanHistory};
use crate::msgs::builtin_interfaces::Time;
use crate::msgs::geometry_msgs::{Point, Pose, PoseWithCovariance, Quaternion, TransformStamped, Twist, TwistWithCovariance, Vector3};
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav_msgs::{occupancy, MapMetaData, OccupancyGrid, Odometry};
use crate::msgs::rosgraph_msgs::Clock;
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::std_msgs::Header;
use crate::msgs::tf2_msgs::TFMessage;
use crate::pose::Pose2;
use crate::topics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Sim time of the first message (ns): an ordinary epoch time, since 0 means "unset" in ROS.
pub const START_TIME_NS: u64 = 1_700_000_000_000_000_000;

/// Everything a run depends on; `params/sim.yaml` holds the defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    pub scene: Scene,
    pub seed: u64,
    /// Seconds of driving per driver.
    pub duration: f32,
    pub drivers: usize,
    /// Also record `/lidar/points` (large).
    pub points: bool,
    /// Record `/lidar/points` in this frame, the lidar's pose in it on `/tf_static` (as a
    /// robot's driver and `robot_state_publisher` do); absent: in `base_link`.
    pub sensor_frame: Option<String>,
    pub grid: GridSpec,
    /// How many past revolutions each `/lidar/grid` fuses (with the odometry).
    pub accumulation: AccumulationConfig,
    pub lidar: LidarConfig,
    /// Lidar revolutions per second, each one accumulated.
    pub frame_rate: u32,
    /// Grids recorded per second (with their ground truth), a divisor of `frame_rate`: every
    /// `frame_rate / grid_rate`-th revolution's accumulated grid. Training takes a sample a
    /// second, so drives recorded for it need 1: a tenth of the disk and of the gridding, the
    /// same samples (a grid depends on the revolutions before it, all of which are simulated).
    pub grid_rate: u32,
    /// Odometry (and simulation steps) per second.
    pub odom_rate: u32,
    /// Half the vehicle's width plus the clearance a careful driver keeps: how far the true
    /// lethal region reaches beyond an obstacle (less than the prior's 0.6 m inflation).
    pub lethal_inflation: f32,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            scene: Scene::City,
            seed: 7,
            duration: 60.0,
            drivers: 13,
            points: false,
            sensor_frame: None,
            grid: GridSpec::default(),
            accumulation: AccumulationConfig::default(),
            lidar: LidarConfig::default(),
            frame_rate: 10,
            grid_rate: 10,
            odom_rate: 50,
            lethal_inflation: 0.45,
        }
    }
}

/// The world of a run with what is derived from it once.
pub struct SimWorld {
    pub world: World,
    /// True lethal cells at world resolution.
    pub lethal: Vec<bool>,
    pub corner_cases: Vec<CornerCase>,
    pub planning: PlanningMap,
    pub blocks: Blocks,
}

impl SimWorld {
    pub fn new(config: &SimConfig) -> SimWorld {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let world = config.scene.build(&mut rng);
        let lethal = world.lethal_mask(config.lethal_inflation);
        let corner_cases = corner_cases(&world, &lethal);
        let planning = PlanningMap::new(&world, &lethal, &corner_cases);
        let blocks = Blocks::new(&world);
        SimWorld { world, lethal, corner_cases, planning, blocks }
    }

    /// The vehicle at `pose` with the height of the floor under it: where its odometry says
    /// it is (outside the world, the ground plane).
    pub fn ground_pose(&self, pose: Pose2) -> GroundPose {
        GroundPose { pose, ground_z: self.world.cell(pose.x, pose.y).map_or(0.0, |k| self.world.floor[k]) }
    }

    /// Samples a per-world-cell quantity at the centres of the vehicle's grid cells, as an
    /// OccupancyGrid in the vehicle frame; cells outside the world are -1.
    fn grid_of(&self, spec: GridSpec, pose: Pose2, header: &Header, value: impl Fn(usize) -> i8) -> OccupancyGrid {
        let mut data = Vec::with_capacity(spec.cells());
        let frame = pose.frame();
        for row in 0..spec.rows {
            for col in 0..spec.cols {
                let (vx, vy) = spec.cell_center(row, col);
                let (wx, wy) = frame.to_parent(vx, vy);
                data.push(self.world.cell(wx, wy).map_or(occupancy::UNKNOWN, &value));
            }
        }
        OccupancyGrid {
            header: header.clone(),
            info: MapMetaData {
                map_load_time: header.stamp,
                resolution: spec.resolution,
                width: spec.cols as u32,
                height: spec.rows as u32,
                origin: spec.corner_pose(&Pose::default()),
            },
            data,
        }
    }

    /// `/ground_truth/cost`: 100 where the truth is lethal, 0 where it is free.
    pub fn truth_grid(&self, spec: GridSpec, pose: Pose2, header: &Header) -> OccupancyGrid {
        self.grid_of(spec, pose, header, |k| if self.lethal[k] { occupancy::LETHAL } else { occupancy::FREE })
    }

    /// `/ground_truth/corner_cases`: the [`CornerCase`] code of each cell.
    pub fn corner_case_grid(&self, spec: GridSpec, pose: Pose2, header: &Header) -> OccupancyGrid {
        self.grid_of(spec, pose, header, |k| self.corner_cases[k] as i8)
    }
}

impl SimConfig {
    /// Rejects configurations that cannot run.
    pub fn validate(&self) -> Result<(), String> {
        if self.drivers == 0 || !(self.duration > 0.0) {
            return Err(format!("need at least one driver and a positive duration (got {} drivers, {} s)", self.drivers, self.duration));
        }
        if self.frame_rate == 0 || self.odom_rate == 0 || !self.odom_rate.is_multiple_of(self.frame_rate) {
            return Err(format!("odom_rate ({}) must be a positive multiple of frame_rate ({})", self.odom_rate, self.frame_rate));
        }
        if self.grid_rate == 0 || !self.frame_rate.is_multiple_of(self.grid_rate) {
            return Err(format!("grid_rate ({}) must divide frame_rate ({})", self.grid_rate, self.frame_rate));
        }
        if self.grid.cells() == 0 || !(self.grid.resolution > 0.0) {
            return Err(format!("grid {}x{} at {} m is empty", self.grid.rows, self.grid.cols, self.grid.resolution));
        }
        if let Some(frame) = &self.sensor_frame {
            if frame.trim_start_matches('/').is_empty() || frame == "base_link" {
                return Err(format!("sensor_frame `{frame}`: name the lidar's own frame, not the vehicle's"));
            }
        }
        if !self.lidar.mount.iter().all(|v| v.is_finite()) {
            return Err(format!("lidar.mount {:?}", self.lidar.mount));
        }
        self.accumulation.validate()
    }

    /// Lidar revolutions each driver's drive takes.
    pub fn revolutions_per_driver(&self) -> u64 {
        (self.duration * self.frame_rate as f32).round() as u64
    }

    /// Revolutions per recorded grid.
    fn revolutions_per_grid(&self) -> u64 {
        (self.frame_rate / self.grid_rate) as u64
    }

    /// Grids each driver's drive records: its first revolution's, then every
    /// [`SimConfig::revolutions_per_grid`]-th.
    pub fn grids_per_driver(&self) -> u64 {
        self.revolutions_per_driver().div_ceil(self.revolutions_per_grid())
    }

    /// Scans the lidar at `pose` (`frame_seed` seeds its noise) and adds the revolution,
    /// stamped `stamp`, to the accumulation window; returns its points in the vehicle frame.
    pub fn revolution(&self, sim: &SimWorld, history: &mut ScanHistory, pose: Pose2, stamp: u64, frame_seed: u64) -> Vec<[f32; 4]> {
        let points = self.lidar.scan(&sim.world, &sim.blocks, pose, frame_seed);
        let [sx, sy, _] = self.lidar.mount().single().origin();
        history
            .push(stamp, sim.ground_pose(pose), (sx, sy), points.iter().copied())
            .expect("the simulator's revolutions come in time order");
        points
    }

    /// A revolution's points as `/lidar/points` records them: in `sensor_frame` if set.
    fn cloud(&self, header: Header, points: &[[f32; 4]]) -> PointCloud2 {
        match &self.sensor_frame {
            None => point_cloud(header, points),
            Some(frame) => {
                let to_sensor = self.lidar.mount().inverse().single();
                let in_sensor: Vec<[f32; 4]> = points
                    .iter()
                    .map(|&[x, y, z, i]| {
                        let [x, y, z] = to_sensor.apply([x, y, z]);
                        [x, y, z, i]
                    })
                    .collect();
                point_cloud(Header { frame_id: frame.clone(), ..header }, &in_sensor)
            }
        }
    }

    /// The lidar's pose on the vehicle as `/tf_static` announces it.
    pub fn tf_static(&self, frame: &str) -> TFMessage {
        TFMessage {
            transforms: vec![TransformStamped {
                header: Header { stamp: Time::from_nanos(START_TIME_NS), frame_id: "base_link".into() },
                child_frame_id: frame.into(),
                transform: self.lidar.mount().to_msg(),
            }],
        }
    }

    /// Simulates every driver into `out/<scene>_s<seed>_d<NN>/`, calling `progress` once per
    /// revolution. Returns the bag directories.
    pub fn run(&self, out: &Path, progress: &(dyn Fn() + Sync)) -> Result<Vec<PathBuf>, BagError> {
        let sim = SimWorld::new(self);
        (0..self.drivers)
            .into_par_iter()
            .map(|d| {
                let bag = out.join(format!("{}_s{}_d{:02}", self.scene.name(), self.seed, d));
                self.drive(&sim, d, &bag, progress)?;
                Ok(bag)
            })
            .collect()
    }

    /// Driver `driver` of this run at its start, with the random numbers that drive it on
    /// (the same drive whether or not a bag is written).
    pub fn driver<'a>(&self, sim: &'a SimWorld, driver: usize) -> (Drive<'a>, ChaCha8Rng) {
        // The scene is part of the seed: the single-case yards are all the same size, so their
        // drivers, seeded alike, drove the same routes (grass_s12_d01 was stairs_s12_d01's).
        // The city's index is 0, so its drives are those recorded before.
        let scene = (self.scene as u64) << 32;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed.wrapping_mul(1000).wrapping_add(driver as u64 + 1) ^ scene);
        let style = DriverStyle::sample(&mut rng);
        (Drive::new(&sim.planning, style, &mut rng), rng)
    }

    /// One driver's drive, recorded into the bag `dir`.
    pub fn drive(&self, sim: &SimWorld, driver: usize, dir: &Path, progress: &(dyn Fn() + Sync)) -> Result<(), BagError> {
        let (mut drive, mut rng) = self.driver(sim, driver);
        let mut history = ScanHistory::new(self.accumulation);

        let mut bag = BagWriter::create(dir)?;
        let grid_topic = bag.add_topic::<GridMap>(topics::GRID, &[Qos::sensor_data(5)])?;
        let truth_topic = bag.add_topic::<OccupancyGrid>(topics::TRUTH, &[Qos::reliable(5)])?;
        let corner_topic = bag.add_topic::<OccupancyGrid>(topics::CORNER_CASES, &[Qos::reliable(5)])?;
        let odom_topic = bag.add_topic::<Odometry>(topics::ODOM, &[Qos::reliable(50)])?;
        let clock_topic = bag.add_topic::<Clock>(topics::CLOCK, &[Qos::reliable(1)])?;
        let points_topic = if self.points { Some(bag.add_topic::<PointCloud2>(topics::POINTS, &[Qos::sensor_data(5)])?) } else { None };
        if let Some(frame) = self.sensor_frame.as_deref().filter(|_| self.points) {
            // Once, first, as `ros2 bag record` catches robot_state_publisher's latched message.
            let tf_static = bag.add_topic::<TFMessage>(topics::TF_STATIC, &[Qos::latched()])?;
            bag.write(tf_static, START_TIME_NS, &self.tf_static(frame))?;
        }

        let steps_per_frame = (self.odom_rate / self.frame_rate) as u64;
        let steps_per_grid = steps_per_frame * self.revolutions_per_grid();
        let dt = 1.0 / self.odom_rate as f32;
        let step_ns = 1_000_000_000 / self.odom_rate as u64;
        for step in 0..self.revolutions_per_driver() * steps_per_frame {
            let time = START_TIME_NS + step * step_ns;
            let stamp = Time::from_nanos(time);
            bag.write(clock_topic, time, &Clock { clock: stamp })?;
            bag.write(odom_topic, time, &odometry(stamp, sim.ground_pose(drive.pose), drive.speed, drive.yaw_rate))?;
            if step % steps_per_frame == 0 {
                let header = Header { stamp, frame_id: "base_link".into() };
                let frame_seed = self.seed ^ ((driver as u64) << 40) ^ step;
                let points = self.revolution(sim, &mut history, drive.pose, time, frame_seed);
                if step % steps_per_grid == 0 {
                    bag.write(grid_topic, time, &history.grid(header.clone(), self.grid).to_grid_map())?;
                    bag.write(truth_topic, time, &sim.truth_grid(self.grid, drive.pose, &header))?;
                    bag.write(corner_topic, time, &sim.corner_case_grid(self.grid, drive.pose, &header))?;
                }
                if let Some(topic) = points_topic {
                    bag.write(topic, time, &self.cloud(header, &points))?;
                }
                progress();
            }
            drive.step(dt, &mut rng);
        }
        bag.finish()?;
        Ok(())
    }
}

/// The vehicle's odometry: its pose in `odom` (the world frame; z the floor under it) and its
/// body-frame twist.
fn odometry(stamp: Time, at: GroundPose, speed: f32, yaw_rate: f32) -> Odometry {
    let pose = at.pose;
    let mut covariance = [0.0; 36];
    for i in 0..6 {
        covariance[i * 7] = 1e-4;
    }
    Odometry {
        header: Header { stamp, frame_id: "odom".into() },
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point { x: pose.x as f64, y: pose.y as f64, z: at.ground_z as f64 },
                orientation: Quaternion::from_yaw(pose.yaw as f64),
            },
            covariance,
        },
        twist: TwistWithCovariance {
            twist: Twist { linear: Vector3 { x: speed as f64, y: 0.0, z: 0.0 }, angular: Vector3 { x: 0.0, y: 0.0, z: yaw_rate as f64 } },
            covariance,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::SimConfig;

    #[test]
    fn grids_are_recorded_at_a_divisor_of_the_lidar_rate() {
        let at = |grid_rate| SimConfig { grid_rate, ..Default::default() }.validate();
        assert_eq!((at(10), at(5), at(1)), (Ok(()), Ok(()), Ok(())));
        for refused in [0, 3, 20] {
            assert_eq!(at(refused), Err(format!("grid_rate ({refused}) must divide frame_rate (10)")));
        }
        // 25 revolutions at 10 Hz, a grid at the 1st, 11th and 21st.
        let short = SimConfig { duration: 2.5, grid_rate: 1, ..Default::default() };
        assert_eq!((short.revolutions_per_driver(), short.grids_per_driver()), (25, 3));
    }
}
