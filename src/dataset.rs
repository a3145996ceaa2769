//! Training samples from bags: each grid frame with the demonstration that follows it
//! (DESIGN.md section 2), split into train / validation / test by drive, never by frame.

use crate::bag::{BagError, BagReader};
use crate::demo::Trajectory;
use crate::grid::{grid_points, FeatureGrid, GridError, GridSpec};
use crate::mdp::rasterize;
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav_msgs::OccupancyGrid;
use crate::msgs::sensor_msgs::PointCloud2;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DatasetConfig {
    /// GridMap input; used when the bag has it.
    pub grid_topic: String,
    /// PointCloud2 input, gridded with the node's code when the bag has no `grid_topic`.
    pub points_topic: String,
    pub odom_topic: String,
    /// Ground truth for evaluation (never used by training).
    pub truth_topic: String,
    pub corner_cases_topic: String,
    /// Metres of future path that make a demonstration.
    pub demo_length: f32,
    /// Take every n-th grid frame (neighbouring frames are nearly the same sample).
    pub frame_stride: usize,
    /// Grid geometry for gridding point clouds.
    pub grid: GridSpec,
    /// Height of the ground plane in the cloud's frame, for gridding point clouds.
    pub ground_z: f32,
    /// Shares of the drives held out for validation and test.
    pub val_fraction: f32,
    pub test_fraction: f32,
    /// Seed of the split.
    pub split_seed: u64,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        DatasetConfig {
            grid_topic: "/lidar/grid".into(),
            points_topic: "/lidar/points".into(),
            odom_topic: "/odom".into(),
            truth_topic: "/ground_truth/cost".into(),
            corner_cases_topic: "/ground_truth/corner_cases".into(),
            demo_length: 15.0,
            frame_stride: 10,
            grid: GridSpec::default(),
            ground_z: 0.0,
            val_fraction: 0.2,
            test_fraction: 0.2,
            split_seed: 0,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("{bag}: no odometry on {topic}: the demonstrations come from it (topics: {topics})")]
    NoOdometry { bag: PathBuf, topic: String, topics: String },
    #[error("{bag}: no grids on {grid} and no point clouds on {points} (topics: {topics})")]
    NoInput { bag: PathBuf, grid: String, points: String, topics: String },
    #[error("{bag}: {topic} message #{index}: {source}")]
    Grid { bag: PathBuf, topic: String, index: u64, source: GridError },
    #[error("{bag}: {topic} message #{index} is {got}, but the other frames are {expected}")]
    Geometry { bag: PathBuf, topic: String, index: u64, got: String, expected: String },
    #[error("need at least 3 drives (bags) to split by drive into train, validation and test; got {0}")]
    TooFewDrives(usize),
    #[error("no bags given")]
    NoBags,
}

/// One grid frame and the demonstration that starts there.
#[derive(Debug, Clone)]
pub struct Sample {
    pub features: FeatureGrid,
    /// The demonstration as an 8-connected cell path from the vehicle's cell.
    pub demo: Vec<usize>,
    /// The same path in metres, in the grid frame.
    pub demo_path: Vec<(f32, f32)>,
    pub truth: Option<OccupancyGrid>,
    pub corner_cases: Option<OccupancyGrid>,
}

/// The samples of one bag.
#[derive(Debug, Clone)]
pub struct Drive {
    pub bag: PathBuf,
    pub samples: Vec<Sample>,
    /// Grid frames skipped for lack of `demo_length` metres of future path.
    pub skipped_short: usize,
    pub frames: usize,
}

/// Train, validation and test drives.
#[derive(Debug, Clone, Default)]
pub struct Split {
    pub train: Vec<Drive>,
    pub val: Vec<Drive>,
    pub test: Vec<Drive>,
}

impl Split {
    pub fn samples(drives: &[Drive]) -> impl Iterator<Item = &Sample> {
        drives.iter().flat_map(|d| d.samples.iter())
    }
}

fn topic_list(reader: &BagReader) -> String {
    reader
        .metadata()
        .map(|m| m.topics_with_message_count.iter().map(|t| t.topic_metadata.name.clone()).collect::<Vec<_>>().join(", "))
        .unwrap_or_default()
}

fn has_topic(reader: &BagReader, topic: &str) -> bool {
    reader.metadata().is_some_and(|m| m.topics_with_message_count.iter().any(|t| t.topic_metadata.name == topic && t.message_count > 0))
}

impl DatasetConfig {
    /// Every bag directory under `paths` (a bag itself, or a folder of bags), sorted.
    pub fn find_bags(paths: &[PathBuf]) -> Result<Vec<PathBuf>, DatasetError> {
        let mut bags = Vec::new();
        for path in paths {
            if path.join("metadata.yaml").is_file() || path.is_file() {
                bags.push(path.clone());
            } else {
                let entries = std::fs::read_dir(path).map_err(|source| BagError::Io { path: path.clone(), source })?;
                let mut found: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.join("metadata.yaml").is_file()).collect();
                if found.is_empty() {
                    return Err(BagError::Io { path: path.clone(), source: std::io::Error::new(std::io::ErrorKind::NotFound, "no rosbag2 bags (directories with metadata.yaml) here") }.into());
                }
                bags.append(&mut found);
            }
        }
        bags.sort();
        bags.dedup();
        if bags.is_empty() {
            return Err(DatasetError::NoBags);
        }
        Ok(bags)
    }

    /// The samples of one bag.
    pub fn load_drive(&self, bag: &Path) -> Result<Drive, DatasetError> {
        let reader = BagReader::open(bag)?;
        if reader.metadata().is_some() && !has_topic(&reader, &self.odom_topic) {
            return Err(DatasetError::NoOdometry { bag: bag.into(), topic: self.odom_topic.clone(), topics: topic_list(&reader) });
        }
        let trajectory = Trajectory::from_bag(&reader, &self.odom_topic)?;
        if trajectory.is_empty() {
            return Err(DatasetError::NoOdometry { bag: bag.into(), topic: self.odom_topic.clone(), topics: topic_list(&reader) });
        }
        let by_stamp = |topic: &str| -> Result<HashMap<u64, OccupancyGrid>, DatasetError> {
            let mut out = HashMap::new();
            for msg in reader.messages(&[topic]) {
                let grid: OccupancyGrid = msg?.decode()?;
                out.insert(grid.header.stamp.as_nanos(), grid);
            }
            Ok(out)
        };
        let mut truths = by_stamp(&self.truth_topic)?;
        let mut corners = by_stamp(&self.corner_cases_topic)?;
        let use_points = !has_topic(&reader, &self.grid_topic) && has_topic(&reader, &self.points_topic);
        let topic = if use_points { &self.points_topic } else { &self.grid_topic };
        let mut drive = Drive { bag: bag.into(), samples: Vec::new(), skipped_short: 0, frames: 0 };
        let mut geometry: Option<GridSpec> = None;
        for (k, msg) in reader.messages(&[topic]).enumerate() {
            let msg = msg?;
            drive.frames += 1;
            if k % self.frame_stride.max(1) != 0 {
                continue;
            }
            let grid_error = |source| DatasetError::Grid { bag: bag.into(), topic: topic.clone(), index: msg.index, source };
            let features = if use_points {
                grid_points(&msg.decode::<PointCloud2>()?, self.grid, self.ground_z).map_err(grid_error)?
            } else {
                FeatureGrid::from_grid_map(&msg.decode::<GridMap>()?).map_err(grid_error)?
            };
            match geometry {
                None => geometry = Some(features.spec),
                Some(spec) if spec != features.spec => {
                    return Err(DatasetError::Geometry {
                        bag: bag.into(),
                        topic: topic.clone(),
                        index: msg.index,
                        got: features.spec.to_string(),
                        expected: spec.to_string(),
                    })
                }
                Some(_) => {}
            }
            let stamp = features.header.stamp.as_nanos();
            let Some(path) = trajectory.future_path(stamp, self.demo_length) else {
                drive.skipped_short += 1;
                continue;
            };
            let mut demo = rasterize(&path, &features.spec);
            // The goal is absorbing: a path that passed its last cell before ends there.
            if let Some(first) = demo.iter().position(|c| Some(c) == demo.last()) {
                demo.truncate(first + 1);
            }
            if demo.len() < 2 || demo[0] == demo[demo.len() - 1] {
                drive.skipped_short += 1;
                continue;
            }
            drive.samples.push(Sample { features, demo, demo_path: path, truth: truths.remove(&stamp), corner_cases: corners.remove(&stamp) });
        }
        if drive.frames == 0 {
            return Err(DatasetError::NoInput { bag: bag.into(), grid: self.grid_topic.clone(), points: self.points_topic.clone(), topics: topic_list(&reader) });
        }
        Ok(drive)
    }

    /// Splits drives (sorted by path, then shuffled with `split_seed`) into train, validation
    /// and test; each part gets at least one drive.
    pub fn split(&self, mut drives: Vec<Drive>) -> Result<Split, DatasetError> {
        let n = drives.len();
        if n < 3 {
            return Err(DatasetError::TooFewDrives(n));
        }
        drives.sort_by(|a, b| a.bag.cmp(&b.bag));
        drives.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(self.split_seed));
        let n_test = ((n as f32 * self.test_fraction).round() as usize).clamp(1, n - 2);
        let n_val = ((n as f32 * self.val_fraction).round() as usize).clamp(1, n - 1 - n_test);
        let test = drives.split_off(n - n_test);
        let val = drives.split_off(n - n_test - n_val);
        Ok(Split { train: drives, val, test })
    }
}
