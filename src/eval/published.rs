//! What a node published, judged against the simulator's ground truth (docs/design.md section
//! 3, "Metrics"): the maps of a bag of them (`costmap_node replay`'s output, or a recording made
//! beside the running node) paired by stamp with the grid, the truth and the corner-case labels
//! of the drive they were made from. `eval` and `report` compute the same shares from a cost
//! function through the node's own output code; here they are read off the maps themselves, so
//! that what is judged is the node binary with its parameters and its model file, as a user
//! runs it.

use crate::bag::{BagError, BagReader};
use crate::grid::{channel, FeatureGrid, GridError};
use crate::learn::dataset::DatasetConfig;
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav_msgs::occupancy::{FREE, LETHAL};
use crate::msgs::nav_msgs::OccupancyGrid;
use crate::topics::CornerCase;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum PublishedError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("{bag}: {topic} message #{index}: {source}")]
    Grid { bag: PathBuf, topic: String, index: u64, source: Box<GridError> },
    #[error("{bag}: no maps on {topic}")]
    NoMaps { bag: PathBuf, topic: String },
    #[error("{maps}: none of its {count} maps has the stamp of a grid with ground truth in {drive} (is it the replay of that drive?)")]
    Unmatched { maps: PathBuf, drive: PathBuf, count: usize },
    #[error("{maps}: its input grid stamped {stamp} ns is not {drive}'s: the maps were made from another drive")]
    OtherDrive { maps: PathBuf, drive: PathBuf, stamp: u64 },
    #[error("{maps}: the map stamped {stamp} ns has {got} cells, the grid it was made from {expected}")]
    Size { maps: PathBuf, stamp: u64, got: usize, expected: usize },
    #[error("{drive}: the truth or the corner-case labels stamped {stamp} ns are not of its grid's {expected} cells")]
    TruthSize { drive: PathBuf, stamp: u64, expected: usize },
    #[error("{maps} bags of maps and {drives} drives: each bag of maps needs the drive it was made from")]
    Pairs { maps: usize, drives: usize },
}

/// Cells of one kind and how many of them the maps publish lethal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LethalCount {
    pub cells: u64,
    pub lethal: u64,
}

impl LethalCount {
    fn add(&mut self, value: i8) {
        self.cells += 1;
        self.lethal += (value == LETHAL) as u64;
    }

    /// The share published lethal (none of no cells).
    pub fn share(&self) -> Option<f32> {
        (self.cells > 0).then(|| self.lethal as f32 / self.cells as f32)
    }

    fn merge(&mut self, other: &LethalCount) {
        self.cells += other.cells;
        self.lethal += other.lethal;
    }
}

/// One corner case's observed cells, anywhere and within the demonstration radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseCount {
    pub case: String,
    /// Whether the truth calls these cells lethal.
    pub lethal_truth: bool,
    pub observed: LethalCount,
    pub inside: LethalCount,
}

/// The observed cells within the demonstration radius of one drive's maps (or of several).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    pub maps: u64,
    pub truly_lethal: LethalCount,
    /// The truly free cells' published values, as counts of each value 0..=100.
    pub free_values: Vec<u64>,
    /// Per [`CornerCase::ALL`], where the drive labels them.
    pub cases: Vec<CaseCount>,
}

impl Default for Tally {
    fn default() -> Tally {
        Tally {
            maps: 0,
            truly_lethal: LethalCount::default(),
            free_values: vec![0; LETHAL as usize + 1],
            cases: CornerCase::ALL
                .iter()
                .map(|c| CaseCount {
                    case: c.name().into(),
                    lethal_truth: c.lethal(),
                    observed: Default::default(),
                    inside: Default::default(),
                })
                .collect(),
        }
    }
}

impl Tally {
    /// The truly free cells: how many, and how many published lethal.
    pub fn truly_free(&self) -> LethalCount {
        LethalCount { cells: self.free_values.iter().sum(), lethal: self.free_values[LETHAL as usize] }
    }

    /// The truly free cells' median published value (the upper one of an even count, as
    /// `eval`'s median), if any.
    pub fn free_median(&self) -> Option<u8> {
        let n = self.truly_free().cells;
        let mut below = 0;
        (n > 0).then(|| {
            let at = self.free_values.iter().position(|&count| {
                below += count;
                below > n / 2
            });
            at.expect("the counts sum to n") as u8
        })
    }

    fn merge(&mut self, other: &Tally) {
        self.maps += other.maps;
        self.truly_lethal.merge(&other.truly_lethal);
        self.free_values.iter_mut().zip(&other.free_values).for_each(|(a, b)| *a += b);
        for (a, b) in self.cases.iter_mut().zip(&other.cases) {
            a.observed.merge(&b.observed);
            a.inside.merge(&b.inside);
        }
    }

    /// Adds one map: `values` published over `observed` cells with `truth` (and `labels`).
    fn add(&mut self, map: &Frame, values: &[i8], demo_radius: f32) {
        self.maps += 1;
        let spec = map.spec;
        for k in 0..spec.cells() {
            let (truth, value) = (map.truth[k], values[k]);
            if !map.observed[k] || truth < 0 {
                continue;
            }
            let inside = spec.distance_from_vehicle(k) <= demo_radius;
            if inside && truth == LETHAL {
                self.truly_lethal.add(value);
            } else if inside {
                // Values outside 0..=100 are unknown (-1): never published on an observed cell.
                self.free_values[value.clamp(FREE, LETHAL) as usize] += 1;
            }
            let case = map.labels.as_ref().map_or(CornerCase::None, |l| CornerCase::from_code(l[k]));
            if let Some(i) = CornerCase::ALL.iter().position(|&c| c == case) {
                self.cases[i].observed.add(value);
                if inside {
                    self.cases[i].inside.add(value);
                }
            }
        }
    }
}

/// The score of the maps of several drives, and of each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedReport {
    pub demo_radius_m: f32,
    pub total: Tally,
    /// `total`'s truly free cells and their median value, written out for the JSON's readers
    /// (`scripts/check_shipped.sh`) so that none has to count them again.
    pub truly_free: LethalCount,
    pub free_median: Option<u8>,
    /// Per pair of bags: the bag of maps and its tally.
    pub drives: Vec<(String, Tally)>,
}

/// A grid frame of the drive with its truth, once all of it has been read.
struct Frame {
    spec: crate::grid::GridSpec,
    observed: Vec<bool>,
    truth: Vec<i8>,
    labels: Option<Vec<i8>>,
}

/// What has been read of a grid frame so far (its messages come in any order).
#[derive(Default)]
struct Pending {
    grid: Option<(crate::grid::GridSpec, Vec<bool>)>,
    truth: Option<Vec<i8>>,
    labels: Option<Vec<i8>>,
}

/// Scores each bag of `maps` (on `map_topic`) against the drive bag it was made from (same
/// position in `drives`, read with `dataset`'s topics), over the observed cells within the
/// demonstration radius (`dataset.demo_length`) of the vehicle. `progress(done, total)` counts
/// the pairs.
pub fn score(
    maps: &[PathBuf],
    drives: &[PathBuf],
    map_topic: &str,
    dataset: &DatasetConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<PublishedReport, PublishedError> {
    let demo_radius = dataset.demo_length;
    if maps.len() != drives.len() {
        return Err(PublishedError::Pairs { maps: maps.len(), drives: drives.len() });
    }
    let (mut total, mut scored) = (Tally::default(), Vec::new());
    for (i, (m, d)) in maps.iter().zip(drives).enumerate() {
        let tally = score_drive(m, d, map_topic, dataset, demo_radius)?;
        total.merge(&tally);
        scored.push((m.display().to_string(), tally));
        progress(i + 1, maps.len());
    }
    Ok(PublishedReport {
        demo_radius_m: demo_radius,
        truly_free: total.truly_free(),
        free_median: total.free_median(),
        total,
        drives: scored,
    })
}

/// One bag of maps against its drive: the maps are read first (by stamp), then the drive is
/// streamed, each grid frame scored as soon as its grid, truth and labels are in. Every drive
/// of a simulation starts at the same time, so stamps alone cannot tell drives apart: where the
/// bag of maps holds the input grids too (`replay` copies them), each must be the drive's.
fn score_drive(maps: &Path, drive: &Path, map_topic: &str, dataset: &DatasetConfig, demo_radius: f32) -> Result<Tally, PublishedError> {
    let (mut by_stamp, mut input_grids) = (HashMap::<u64, Vec<i8>>::new(), HashMap::<u64, u64>::new());
    for msg in BagReader::open(maps)?.messages(&[map_topic, &dataset.grid_topic]) {
        let msg = msg?;
        if msg.topic() == map_topic {
            let map: OccupancyGrid = msg.decode()?;
            by_stamp.insert(map.header.stamp.as_nanos(), map.data);
        } else {
            input_grids.insert(msg.header()?.stamp.as_nanos(), digest(&msg.data));
        }
    }
    if by_stamp.is_empty() {
        return Err(PublishedError::NoMaps { bag: maps.into(), topic: map_topic.into() });
    }
    let count = by_stamp.len();
    let reader = BagReader::open(drive)?;
    // Without metadata.yaml nothing says whether labels come: a frame waits for them until the end.
    let labelled = reader.metadata().is_none() || reader.has_topic(&dataset.corner_cases_topic);
    let topics = [dataset.grid_topic.as_str(), &dataset.truth_topic, &dataset.corner_cases_topic];
    let mut pending: HashMap<u64, Pending> = HashMap::new();
    let mut tally = Tally::default();
    let mut finish = |stamp: u64, frame: Pending, tally: &mut Tally| -> Result<(), PublishedError> {
        let (Some((spec, observed)), Some(truth)) = (frame.grid, frame.truth) else { return Ok(()) };
        let Some(values) = by_stamp.remove(&stamp) else { return Ok(()) };
        if values.len() != spec.cells() {
            return Err(PublishedError::Size { maps: maps.into(), stamp, got: values.len(), expected: spec.cells() });
        }
        if truth.len() != spec.cells() || frame.labels.as_ref().is_some_and(|l| l.len() != spec.cells()) {
            return Err(PublishedError::TruthSize { drive: drive.into(), stamp, expected: spec.cells() });
        }
        tally.add(&Frame { spec, observed, truth, labels: frame.labels }, &values, demo_radius);
        Ok(())
    };
    for msg in reader.messages(&topics) {
        let msg = msg?;
        let stamp;
        if msg.topic() == dataset.grid_topic {
            stamp = msg.header()?.stamp.as_nanos();
            if input_grids.get(&stamp).is_some_and(|&d| d != digest(&msg.data)) {
                return Err(PublishedError::OtherDrive { maps: maps.into(), drive: drive.into(), stamp });
            }
            let grid = msg.decode::<GridMap>()?;
            let error = |source| PublishedError::Grid {
                bag: drive.into(),
                topic: dataset.grid_topic.clone(),
                index: msg.index,
                source: Box::new(source),
            };
            let features = FeatureGrid::from_grid_map(&grid, &[channel::OBSERVED]).map_err(error)?;
            let observed = features.channel(channel::OBSERVED).iter().map(|&o| o > 0.0).collect();
            pending.entry(stamp).or_default().grid = Some((features.spec, observed));
        } else {
            let grid = msg.decode::<OccupancyGrid>()?;
            stamp = grid.header.stamp.as_nanos();
            let frame = pending.entry(stamp).or_default();
            match msg.topic() == dataset.truth_topic {
                true => frame.truth = Some(grid.data),
                false => frame.labels = Some(grid.data),
            }
        }
        let frame = &pending[&stamp];
        if frame.grid.is_some() && frame.truth.is_some() && (frame.labels.is_some() || !labelled) {
            let frame = pending.remove(&stamp).expect("just read");
            finish(stamp, frame, &mut tally)?;
        }
    }
    // Frames whose labels never came are scored without them.
    for (stamp, frame) in pending.drain() {
        finish(stamp, frame, &mut tally)?;
    }
    if tally.maps == 0 {
        return Err(PublishedError::Unmatched { maps: maps.into(), drive: drive.into(), count });
    }
    Ok(tally)
}

/// A digest of a message's bytes, to tell whether two bags hold the same message.
fn digest(bytes: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    bytes.hash(&mut hasher);
    hasher.finish()
}

impl PublishedReport {
    /// The report as Markdown: the city numbers, the corner cases, and each drive's shares.
    pub fn markdown(&self) -> String {
        let pct = |s: Option<f32>| s.map_or("n/a".into(), |s| format!("{:.1} %", 100.0 * s));
        let r = self.demo_radius_m;
        let mut md = String::new();
        let _ = writeln!(md, "| observed cells within {r} m | maps | truly lethal cells | published lethal | truly free cells | published lethal | truly free: median value |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|");
        let mut row = |name: &str, t: &Tally| {
            let free = t.truly_free();
            let median = t.free_median().map_or("n/a".into(), |m| m.to_string());
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {} | {median} |",
                t.maps,
                t.truly_lethal.cells,
                pct(t.truly_lethal.share()),
                free.cells,
                pct(free.share())
            );
        };
        row("all", &self.total);
        for (name, tally) in &self.drives {
            row(name, tally);
        }
        let _ =
            writeln!(md, "\n| corner case (observed cells) | truth | cells | published lethal | cells within {r} m | published lethal |");
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        for c in self.total.cases.iter().filter(|c| c.observed.cells > 0) {
            let truth = if c.lethal_truth { "lethal" } else { "free" };
            let _ = writeln!(
                md,
                "| {} | {truth} | {} | {} | {} | {} |",
                c.case,
                c.observed.cells,
                pct(c.observed.share()),
                c.inside.cells,
                pct(c.inside.share())
            );
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    fn spec() -> GridSpec {
        GridSpec { rows: 4, cols: 4, resolution: 1.0 }
    }

    #[test]
    fn a_tally_counts_observed_cells_with_truth_inside_the_radius_and_the_cases_anywhere() {
        let spec = spec();
        // Truth: row 0 lethal, the rest free, one unknown; the last column unobserved.
        let truth: Vec<i8> = (0..16)
            .map(|k| {
                if k == 5 {
                    -1
                } else if k < 4 {
                    LETHAL
                } else {
                    0
                }
            })
            .collect();
        let observed: Vec<bool> = (0..16).map(|k| k % 4 != 3).collect();
        let labels: Vec<i8> = (0..16).map(|k| if k == 0 { CornerCase::Grass as i8 } else { 0 }).collect();
        // Published: lethal on cells 0, 1 and 6, 40 elsewhere (20 on cell 8).
        let values: Vec<i8> = (0..16)
            .map(|k| {
                if [0, 1, 6].contains(&k) {
                    LETHAL
                } else if k == 8 {
                    20
                } else {
                    40
                }
            })
            .collect();
        let frame = Frame { spec, observed, truth, labels: Some(labels) };
        let mut everywhere = Tally::default();
        everywhere.add(&frame, &values, 100.0);
        // Lethal: cells 0, 1, 2 observed (3 is not); 0 and 1 published lethal.
        assert_eq!(everywhere.truly_lethal, LethalCount { cells: 3, lethal: 2 });
        // Free: rows 1-3, columns 0-2, less the unknown cell 5: 8 cells, one lethal (6).
        assert_eq!(everywhere.truly_free(), LethalCount { cells: 8, lethal: 1 });
        // Values 40 x 6, 20, 100: the upper median of 8 is the fifth smallest.
        assert_eq!(everywhere.free_median(), Some(40));
        let grass = &everywhere.cases[CornerCase::ALL.iter().position(|&c| c == CornerCase::Grass).unwrap()];
        assert_eq!((grass.observed, grass.inside), (LethalCount { cells: 1, lethal: 1 }, LethalCount { cells: 1, lethal: 1 }));
        // Within 1.5 m of the vehicle at the grid's centre lie the centres of the four middle
        // cells (0.71 m; the others are 1.58 m or more away): of them 6, 9 and 10 are observed,
        // known and free, 6 published lethal; the grass still counts among all observed cells.
        let mut near = Tally::default();
        near.add(&frame, &values, 1.5);
        assert_eq!(near.truly_lethal.cells, 0);
        assert_eq!(near.truly_free(), LethalCount { cells: 3, lethal: 1 });
        let grass = &near.cases[CornerCase::ALL.iter().position(|&c| c == CornerCase::Grass).unwrap()];
        assert_eq!((grass.observed.cells, grass.inside.cells), (1, 0));
        // Merging is adding.
        let mut both = everywhere.clone();
        both.merge(&near);
        assert_eq!(both.maps, 2);
        assert_eq!(both.truly_free().cells, everywhere.truly_free().cells + near.truly_free().cells);
    }

    #[test]
    fn the_free_median_is_the_upper_middle_value_as_eval_takes_it() {
        let mut t = Tally::default();
        assert_eq!(t.free_median(), None);
        t.free_values[0] = 2;
        t.free_values[7] = 2;
        let values = vec![0.0, 0.0, 7.0, 7.0];
        assert_eq!(t.free_median().map(f32::from), crate::eval::metrics::median(values));
        t.free_values[0] = 3;
        assert_eq!(t.free_median(), Some(0));
    }
}
