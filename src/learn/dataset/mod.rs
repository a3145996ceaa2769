//! Training samples from bags: each grid frame with the demonstration that follows it
//! (docs/design.md section 2), split into train / validation / test by drive, never by frame.

mod cache;
mod repeat;

pub use cache::{bag_bytes, CacheState, SampleCache};
pub use repeat::{repeats, RepeatRule};

use crate::bag::{BagError, BagReader};
use crate::grid::{AccumulationConfig, AccumulationError, CloudAccumulator, FeatureGrid, GridError, GridSpec, GroundPose};
use crate::learn::demo::rasterize;
use crate::learn::demo::Trajectory;
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav_msgs::{OccupancyGrid, Odometry};
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::tf2_msgs::TFMessage;
use crate::tf::FramesConfig;
use crate::topics;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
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
    /// Where the lidar sits on the vehicle (`tf2_msgs/TFMessage`), read with point clouds.
    pub tf_static_topic: String,
    pub tf_topic: String,
    /// Ground truth for evaluation (never used by training).
    pub truth_topic: String,
    pub corner_cases_topic: String,
    /// Metres of future path that make a demonstration.
    pub demo_length: f32,
    /// Seconds of drive between samples (neighbouring frames are nearly the same sample): the
    /// first grid frame of each period since the bag's first one becomes a sample, whatever
    /// the rate the grids were recorded at (0: every frame).
    pub sample_period: f32,
    /// Grid geometry for gridding point clouds.
    pub grid: GridSpec,
    /// The vehicle frame: point clouds are moved into it (with `/tf_static` and `/tf` from
    /// the bag, or `sensor_pose`) before gridding.
    pub base_frame: String,
    /// Where the clouds' frame sits in the vehicle frame (x y z m, roll pitch yaw rad),
    /// standing in for the bag's `/tf_static`; absent: the bag's transforms.
    pub sensor_pose: Option<[f64; 6]>,
    /// Height of the ground plane in the vehicle frame, for gridding point clouds.
    pub ground_z: f32,
    /// The past revolutions each grid holds: what the bags' `grid_topic` holds (the
    /// simulator's default), and how point clouds are accumulated with the odometry.
    pub accumulation: AccumulationConfig,
    /// The most a point cloud's stamp may be from the odometry that places it (s).
    pub odom_tolerance: f32,
    /// Shares of the drives held out for validation and test.
    pub val_fraction: f32,
    pub test_fraction: f32,
    /// Seed of the split.
    pub split_seed: u64,
}

impl Default for DatasetConfig {
    fn default() -> Self {
        DatasetConfig {
            grid_topic: topics::GRID.into(),
            points_topic: topics::POINTS.into(),
            odom_topic: topics::ODOM.into(),
            tf_static_topic: topics::TF_STATIC.into(),
            tf_topic: topics::TF.into(),
            truth_topic: topics::TRUTH.into(),
            corner_cases_topic: topics::CORNER_CASES.into(),
            demo_length: 15.0,
            sample_period: 1.0,
            grid: GridSpec::default(),
            base_frame: FramesConfig::default().base_frame,
            sensor_pose: None,
            ground_z: 0.0,
            accumulation: AccumulationConfig::default(),
            odom_tolerance: 0.1,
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
    Grid { bag: PathBuf, topic: String, index: u64, source: Box<GridError> },
    #[error("{bag}: {topic} message #{index}: {source}")]
    Accumulation { bag: PathBuf, topic: String, index: u64, source: Box<AccumulationError> },
    #[error("{bag}: {topic} message #{index} is {got}, but the other frames are {expected}")]
    Geometry { bag: PathBuf, topic: String, index: u64, got: String, expected: String },
    #[error("need at least 3 drives (bags) to split by drive into train, validation and test; got {0}")]
    TooFewDrives(usize),
    #[error("no bags given")]
    NoBags,
    #[error("a test fraction of 0 needs validation drives of their own (--val-bags): a split of the drives alone holds out at least one test drive")]
    NoTestDrive,
    #[error("{0} is both a validation drive and one of the drives to split: a drive validates only what it did not train")]
    ValidationOverlap(PathBuf),
    #[error("{bag}: {topic} message #{index}: a feature value of {value} is out of the sample cache's f16 range (|v| < 65504)")]
    OutOfRange { bag: PathBuf, topic: String, index: u64, value: f32 },
    #[error("{path}: {why}")]
    Cache { path: PathBuf, why: String },
    #[error("repeat {0:?} matches none of the training drives' bags")]
    RepeatUnmatched(String),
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

/// What one pass over a bag found: frames kept as the caller chose (`H`), with their stamps.
struct Scan<H> {
    trajectory: Trajectory,
    truths: HashMap<u64, OccupancyGrid>,
    corners: HashMap<u64, OccupancyGrid>,
    frames: Vec<(u64, H)>,
    /// Input frames in the bag, those skipped by `sample_period` included.
    frames_seen: usize,
}

/// One input frame of a bag with what a picture of it shows.
#[derive(Debug, Clone)]
pub struct BagFrame {
    pub features: FeatureGrid,
    /// Its ground truth, where the bag records one (simulator bags).
    pub truth: Option<OccupancyGrid>,
    /// The path driven next (`demo_length` metres) in the grid's frame; `None` when the drive
    /// ends first.
    pub path: Option<Vec<(f32, f32)>>,
}

/// The vehicle's future path from a grid frame, in that grid's frame.
struct Demonstration {
    /// An 8-connected cell path from the vehicle's cell.
    cells: Vec<usize>,
    /// In metres.
    path: Vec<(f32, f32)>,
}

/// Train, validation and test drives (or, before they are read, their bags).
#[derive(Debug, Clone, Default)]
pub struct Split<T = Drive> {
    pub train: Vec<T>,
    pub val: Vec<T>,
    pub test: Vec<T>,
}

impl Split {
    pub fn samples(drives: &[Drive]) -> impl Iterator<Item = &Sample> {
        drives.iter().flat_map(|d| d.samples.iter())
    }
}

/// Samples by index: in memory (drives from [`DatasetConfig::load_drive`]) or read one at a
/// time from sample caches (a data set larger than memory).
pub trait SampleSet: Sync {
    fn len(&self) -> usize;
    fn get(&self, i: usize) -> Result<Cow<'_, Sample>, DatasetError>;

    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Samples of a set picked by index: a random subset ([`Selection::random`]) or the set with
/// some drives repeated ([`Selection::repeated`]).
pub struct Selection<'a> {
    set: &'a dyn SampleSet,
    indices: Vec<usize>,
}

impl<'a> Selection<'a> {
    /// At most `n` samples of `set`, drawn at random without replacement (seeded), in the
    /// set's order: the smaller training sets of a learning curve, from one set's caches.
    pub fn random(set: &'a dyn SampleSet, n: usize, seed: u64) -> Selection<'a> {
        let mut indices: Vec<usize> = (0..set.len()).collect();
        indices.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        indices.truncate(n);
        indices.sort_unstable();
        Selection { set, indices }
    }
}

impl SampleSet for Selection<'_> {
    fn len(&self) -> usize {
        self.indices.len()
    }

    fn get(&self, i: usize) -> Result<Cow<'_, Sample>, DatasetError> {
        self.set.get(self.indices[i])
    }
}

/// The drive holding sample `i` of the concatenation of `parts`, and its index there.
fn locate<T>(parts: &[T], len: impl Fn(&T) -> usize, mut i: usize) -> (&T, usize) {
    for part in parts {
        if i < len(part) {
            return (part, i);
        }
        i -= len(part);
    }
    panic!("sample index out of range")
}

impl SampleSet for Vec<Drive> {
    fn len(&self) -> usize {
        self.iter().map(|d| d.samples.len()).sum()
    }

    fn get(&self, i: usize) -> Result<Cow<'_, Sample>, DatasetError> {
        let (drive, i) = locate(self, |d| d.samples.len(), i);
        Ok(Cow::Borrowed(&drive.samples[i]))
    }
}

impl SampleSet for Vec<SampleCache> {
    fn len(&self) -> usize {
        self.iter().map(SampleCache::len).sum()
    }

    fn get(&self, i: usize) -> Result<Cow<'_, Sample>, DatasetError> {
        let (cache, i) = locate(self, SampleCache::len, i);
        Ok(Cow::Owned(cache.get(i)?))
    }
}

fn topic_list(reader: &BagReader) -> String {
    reader
        .metadata()
        .map(|m| m.topics_with_message_count.iter().map(|t| t.topic_metadata.name.clone()).collect::<Vec<_>>().join(", "))
        .unwrap_or_default()
}

/// Which input frames become samples: the first of each `period` since the first frame, by
/// the frames' own stamps, so that a bag with grids at 10 Hz and one with grids at 1 Hz of the
/// same drive give the same samples. A frame stamped in a period already taken (or before
/// it) is not.
struct SampleClock {
    period_ns: u64,
    first: Option<u64>,
    last_period: Option<u64>,
}

impl SampleClock {
    fn new(period: f32) -> SampleClock {
        SampleClock { period_ns: (period as f64 * 1e9).round() as u64, first: None, last_period: None }
    }

    fn takes(&mut self, stamp: u64) -> bool {
        let since = stamp.saturating_sub(*self.first.get_or_insert(stamp));
        // A period of 0 takes every later stamp.
        let period = since.checked_div(self.period_ns).unwrap_or(since);
        let taken = self.last_period.is_none_or(|last| period > last);
        if taken {
            self.last_period = Some(period);
        }
        taken
    }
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
                let mut found: Vec<PathBuf> =
                    entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.join("metadata.yaml").is_file()).collect();
                if found.is_empty() {
                    return Err(BagError::Io {
                        path: path.clone(),
                        source: std::io::Error::new(std::io::ErrorKind::NotFound, "no rosbag2 bags (directories with metadata.yaml) here"),
                    }
                    .into());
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

    /// The samples of one bag, in memory, with ground truth where the bag has it.
    pub fn load_drive(&self, bag: &Path) -> Result<Drive, DatasetError> {
        let mut scan = self.scan(bag, true, |features, _, _| Ok(features), |_| {})?;
        let mut drive = Drive { bag: bag.into(), samples: Vec::new(), skipped_short: 0, frames: scan.frames_seen };
        for (stamp, features) in scan.frames {
            match self.demonstration(&scan.trajectory, stamp, &features.spec) {
                None => drive.skipped_short += 1,
                Some(Demonstration { cells: demo, path: demo_path }) => {
                    let (truth, corner_cases) = (scan.truths.remove(&stamp), scan.corners.remove(&stamp));
                    drive.samples.push(Sample { features, demo, demo_path, truth, corner_cases });
                }
            }
        }
        Ok(drive)
    }

    /// Input frame `index` (0 = the first) of a bag, in one pass over it (a point-cloud bag's
    /// clouds accumulated as for training); `None` when the bag has fewer frames.
    pub fn frame(&self, bag: &Path, index: usize) -> Result<Option<BagFrame>, DatasetError> {
        let every_frame = DatasetConfig { sample_period: 0.0, ..self.clone() };
        let mut seen = 0;
        let keep = |features, _: &str, _| {
            seen += 1;
            Ok((seen - 1 == index).then_some(features))
        };
        let mut scan = every_frame.scan(bag, true, keep, |_| {})?;
        let Some((stamp, features)) = scan.frames.into_iter().find_map(|(stamp, f)| Some(stamp).zip(f)) else { return Ok(None) };
        let (truth, path) = (scan.truths.remove(&stamp), scan.trajectory.future_path(stamp, self.demo_length));
        Ok(Some(BagFrame { features, truth, path }))
    }

    /// The demonstration that starts at a grid frame of time `stamp`: the future path of
    /// `demo_length` metres as grid cells (cut at the goal's first visit) and in metres;
    /// `None` when the drive ends first or the path does not leave its first cell.
    fn demonstration(&self, trajectory: &Trajectory, stamp: u64, spec: &GridSpec) -> Option<Demonstration> {
        let path = trajectory.future_path(stamp, self.demo_length)?;
        let mut demo = rasterize(&path, spec);
        // The goal is absorbing: a path that passed its last cell before ends there.
        if let Some(first) = demo.iter().position(|c| Some(c) == demo.last()) {
            demo.truncate(first + 1);
        }
        (demo.len() >= 2 && demo[0] != demo[demo.len() - 1]).then_some(Demonstration { cells: demo, path })
    }

    /// One pass over a bag: its odometry, its ground truth by stamp (with `truth`), and the
    /// input frames of [`SampleClock`], each handed to `keep` as soon as it is decoded (with its
    /// topic and message index) so that a caller can store it compactly. `progress` gets the bytes read.
    fn scan<H>(
        &self,
        bag: &Path,
        truth: bool,
        mut keep: impl FnMut(FeatureGrid, &str, u64) -> Result<H, DatasetError>,
        mut progress: impl FnMut(u64),
    ) -> Result<Scan<H>, DatasetError> {
        let reader = BagReader::open(bag)?;
        if reader.metadata().is_some() && !reader.has_topic(&self.odom_topic) {
            return Err(DatasetError::NoOdometry { bag: bag.into(), topic: self.odom_topic.clone(), topics: topic_list(&reader) });
        }
        let use_points = !reader.has_topic(&self.grid_topic) && reader.has_topic(&self.points_topic);
        let input = if use_points { &self.points_topic } else { &self.grid_topic };
        let mut topics = vec![self.odom_topic.as_str(), input.as_str()];
        if use_points {
            topics.extend([self.tf_static_topic.as_str(), self.tf_topic.as_str()]);
        }
        if truth {
            topics.extend([self.truth_topic.as_str(), self.corner_cases_topic.as_str()]);
        }
        let mut scan =
            Scan { trajectory: Trajectory::default(), truths: HashMap::new(), corners: HashMap::new(), frames: Vec::new(), frames_seen: 0 };
        let (mut odometry, mut geometry) = (Vec::new(), None::<GridSpec>);
        let frames = FramesConfig { base_frame: self.base_frame.clone(), sensor_pose: self.sensor_pose };
        let mut clouds = CloudAccumulator::new(self.accumulation, self.grid, frames, self.ground_z, self.odom_tolerance);
        let mut clock = SampleClock::new(self.sample_period);
        let mut messages = reader.messages(&topics);
        while let Some(msg) = messages.next() {
            let msg = msg?;
            progress(messages.bytes_read());
            let topic = msg.topic();
            let refused =
                |source| DatasetError::Accumulation { bag: bag.into(), topic: topic.into(), index: msg.index, source: Box::new(source) };
            if topic == self.odom_topic {
                let odom: Odometry = msg.decode()?;
                let at = GroundPose::of_odometry(&odom).map_err(refused)?;
                let stamp = odom.header.stamp.as_nanos();
                clouds.odometry(stamp, at).map_err(refused)?;
                odometry.push((stamp, at.pose));
            } else if topic == self.tf_static_topic || topic == self.tf_topic {
                let transforms: TFMessage = msg.decode()?;
                clouds.transforms(&transforms, topic == self.tf_static_topic).map_err(refused)?;
            } else if topic == self.truth_topic || topic == self.corner_cases_topic {
                let grid: OccupancyGrid = msg.decode()?;
                let by_stamp = if topic == self.truth_topic { &mut scan.truths } else { &mut scan.corners };
                by_stamp.insert(grid.header.stamp.as_nanos(), grid);
            } else {
                scan.frames_seen += 1;
                let kept = clock.takes(msg.header()?.stamp.as_nanos());
                // Every cloud is accumulated; only the kept frames are gridded.
                let features = if use_points {
                    let error = |source| DatasetError::Accumulation {
                        bag: bag.into(),
                        topic: input.clone(),
                        index: msg.index,
                        source: Box::new(source),
                    };
                    clouds.push(&msg.decode::<PointCloud2>()?).map_err(error)?;
                    if !kept {
                        continue;
                    }
                    clouds.grid()
                } else {
                    if !kept {
                        continue;
                    }
                    let error =
                        |source| DatasetError::Grid { bag: bag.into(), topic: input.clone(), index: msg.index, source: Box::new(source) };
                    FeatureGrid::from_grid_map(&msg.decode::<GridMap>()?, &crate::grid::channel::ALL).map_err(error)?
                };
                match geometry {
                    None => geometry = Some(features.spec),
                    Some(spec) if spec != features.spec => {
                        return Err(DatasetError::Geometry {
                            bag: bag.into(),
                            topic: input.clone(),
                            index: msg.index,
                            got: features.spec.to_string(),
                            expected: spec.to_string(),
                        })
                    }
                    Some(_) => {}
                }
                let stamp = features.header.stamp.as_nanos();
                scan.frames.push((stamp, keep(features, input, msg.index)?));
            }
        }
        if scan.frames_seen == 0 {
            return Err(DatasetError::NoInput {
                bag: bag.into(),
                grid: self.grid_topic.clone(),
                points: self.points_topic.clone(),
                topics: topic_list(&reader),
            });
        }
        scan.trajectory = Trajectory::from_stamped(odometry);
        if scan.trajectory.is_empty() {
            return Err(DatasetError::NoOdometry { bag: bag.into(), topic: self.odom_topic.clone(), topics: topic_list(&reader) });
        }
        Ok(scan)
    }

    /// Splits drives (sorted by path, then shuffled with `split_seed`) into train, validation
    /// and test; each part gets at least one drive.
    pub fn split(&self, drives: Vec<Drive>) -> Result<Split, DatasetError> {
        self.split_by_drive(drives, |d| &d.bag)
    }

    /// The split of [`DatasetConfig::split`] over anything that names its bag (bag paths
    /// themselves, before any is read).
    pub fn split_by_drive<T>(&self, mut drives: Vec<T>, bag: impl Fn(&T) -> &Path) -> Result<Split<T>, DatasetError> {
        let n = drives.len();
        if n < 3 {
            return Err(DatasetError::TooFewDrives(n));
        }
        drives.sort_by(|a, b| bag(a).cmp(bag(b)));
        drives.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(self.split_seed));
        let n_test = ((n as f32 * self.test_fraction).round() as usize).clamp(1, n - 2);
        let n_val = ((n as f32 * self.val_fraction).round() as usize).clamp(1, n - 1 - n_test);
        let test = drives.split_off(n - n_test);
        let val = drives.split_off(n - n_test - n_val);
        Ok(Split { train: drives, val, test })
    }

    /// How training splits `bags` into training, validation and test drives (and
    /// `calibrate` finds the training drives again): by drive, or, given `val_bags`,
    /// validating on those ([`DatasetConfig::split_validating_on`]); `test_fraction`
    /// overrides the configured one.
    pub fn split_bags(&self, bags: Vec<PathBuf>, val_bags: &[PathBuf], test_fraction: Option<f32>) -> Result<Split<PathBuf>, DatasetError> {
        let config = DatasetConfig { test_fraction: test_fraction.unwrap_or(self.test_fraction), ..self.clone() };
        match val_bags.is_empty() {
            true if config.test_fraction <= 0.0 => Err(DatasetError::NoTestDrive),
            true => config.split_by_drive(bags, |b| b.as_path()),
            false => config.split_validating_on(bags, DatasetConfig::find_bags(val_bags)?),
        }
    }

    /// Every bag of `paths` (bags or folders of them) read into drives, with a progress bar.
    pub fn load_drives(&self, paths: &[PathBuf]) -> Result<Vec<Drive>, DatasetError> {
        let bags = DatasetConfig::find_bags(paths)?;
        let bar = crate::progress::count_bar(bags.len() as u64, "reading bags");
        let drives = bags.iter().map(|bag| self.load_drive(bag).inspect(|_| bar.inc(1))).collect();
        bar.finish_and_clear();
        drives
    }

    /// The split of `bags` by [`DatasetConfig::split_by_drive`], but validated on `val_bags`
    /// (e.g. drives of other places, so that early stopping judges the model where it was not
    /// trained): the validation share of `bags` trains instead, the test share stays held out;
    /// with a `test_fraction` of 0 all of `bags` train (the test drives are other bags too).
    pub fn split_validating_on(&self, bags: Vec<PathBuf>, val_bags: Vec<PathBuf>) -> Result<Split<PathBuf>, DatasetError> {
        let same_file = |b: &Path| b.canonicalize().unwrap_or_else(|_| b.to_path_buf());
        let given: std::collections::HashSet<PathBuf> = bags.iter().map(|b| same_file(b)).collect();
        if let Some(both) = val_bags.iter().find(|b| given.contains(&same_file(b))) {
            return Err(DatasetError::ValidationOverlap(both.clone()));
        }
        if self.test_fraction == 0.0 {
            return Ok(Split { train: bags, val: val_bags, test: Vec::new() });
        }
        let mut split = self.split_by_drive(bags, |b| b.as_path())?;
        split.train.append(&mut split.val);
        split.val = val_bags;
        Ok(split)
    }
}

#[cfg(test)]
mod tests {
    use super::SampleClock;

    fn taken(period: f32, stamps: &[u64]) -> Vec<u64> {
        let mut clock = SampleClock::new(period);
        stamps.iter().copied().filter(|&t| clock.takes(t)).collect()
    }

    const MS: u64 = 1_000_000;

    #[test]
    fn a_sample_a_second_whatever_the_grid_rate() {
        let at_10_hz: Vec<u64> = (0..35).map(|i| 5_000 * MS + i * 100 * MS).collect();
        let at_1_hz: Vec<u64> = (0..4).map(|i| 5_000 * MS + i * 1_000 * MS).collect();
        assert_eq!(taken(1.0, &at_10_hz), at_1_hz);
        assert_eq!(taken(1.0, &at_1_hz), at_1_hz);
        assert_eq!(taken(0.0, &at_10_hz), at_10_hz, "a period of 0 takes every frame");
    }

    #[test]
    fn jittered_stamps_give_one_sample_a_period_and_a_resend_none() {
        let stamps = [0, 98 * MS, 1_003 * MS, 1_101 * MS, 1_999 * MS, 2_000 * MS, 2_000 * MS, 1_500 * MS, 3_020 * MS];
        assert_eq!(taken(1.0, &stamps), [0, 1_003 * MS, 2_000 * MS, 3_020 * MS]);
        assert_eq!(taken(0.0, &stamps[4..7]), [1_999 * MS, 2_000 * MS], "the same stamp twice is one frame");
    }
}
