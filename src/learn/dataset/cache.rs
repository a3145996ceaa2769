//! The training samples of a bag, written once into a compact file so that no epoch decodes a
//! bag again, and read back one sample at a time so that a data set far larger than memory
//! trains in little of it.
//!
//! A cache file (`<dir>/<bag name>.samples`) holds:
//! - a line `irl_costmap-samples/3`, then the [`CacheKey`] as one JSON line: the version of the
//!   gridding code, the bag's files with their sizes and modification times, and the dataset
//!   parameters that shape samples.
//!   A cache whose key differs from the bag's and parameters' of now is stale and rebuilt;
//! - each sample's features (and those of any frame without a demonstration between samples;
//!   the drive's last frames, with too little path ahead, are not kept): a `u32` count n of
//!   stored cells, a bitmask of the cells (those with any non-zero channel; the rest are all
//!   zero, as unobserved cells are), then per channel the n stored values as little-endian f16
//!   (0.5 mm at 1 m, 4 mm at 5 m);
//! - the sample table (JSON: each sample's offset and length, stamp, frame, demonstration), then its
//!   offset and length as two `u64` and the line again as an end mark. A file cut short has
//!   no end mark and is rebuilt.
//!
//! Files are written under a temporary name and renamed, so a cache is whole or absent.

use super::{DatasetConfig, DatasetError, Demonstration, Sample};
use crate::bag::BagError;
use crate::grid::{FeatureGrid, GridSpec, CHANNELS};
use crate::msgs::geometry_msgs::Pose;
use crate::msgs::std_msgs::Header;
use half::f16;
use serde::{Deserialize, Serialize};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

const MAGIC: &[u8] = b"irl_costmap-samples/3\n";

/// The version of the gridding code whose features a cache holds: raised whenever a feature
/// channel is added or computed otherwise, so that caches of older code are rebuilt, never read
/// as fresh (2: the surface channels).
pub const FEATURES_VERSION: u32 = 2;

/// What a cache was made from; any difference makes it stale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct CacheKey {
    /// [`FEATURES_VERSION`]; absent (0) in caches of the code before it.
    #[serde(default)]
    features: u32,
    bag_files: Vec<BagFile>,
    grid_topic: String,
    points_topic: String,
    odom_topic: String,
    #[serde(default)]
    tf_static_topic: String,
    #[serde(default)]
    tf_topic: String,
    demo_length: f32,
    /// Absent (NaN, never equal) in caches of the code that counted frames instead.
    #[serde(default = "nan")]
    sample_period: f32,
    grid: GridSpec,
    /// Absent in caches of the code before TF: their clouds were taken to be in `base_link`.
    #[serde(default = "base_link")]
    base_frame: String,
    #[serde(default)]
    sensor_pose: Option<[f64; 6]>,
    ground_z: f32,
    accumulation: crate::grid::AccumulationConfig,
    odom_tolerance: f32,
}

fn base_link() -> String {
    "base_link".into()
}

fn nan() -> f32 {
    f32::NAN
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BagFile {
    name: String,
    bytes: u64,
    modified_ns: u128,
}

/// One sample's place in the file and what is not features.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Entry {
    offset: u64,
    len: u64,
    header: Header,
    center: Pose,
    spec: GridSpec,
    demo: Vec<usize>,
    demo_path: Vec<(f32, f32)>,
}

/// How [`SampleCache::open`] found the cache.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheState {
    /// Up to date: used as it is.
    Fresh,
    /// There was none: built.
    Built,
    /// There was one, but not for this bag and these parameters (the reason): rebuilt.
    Rebuilt(String),
}

/// The samples of one bag, on disk; each [`SampleCache::get`] reads and decodes one.
#[derive(Debug)]
pub struct SampleCache {
    pub path: PathBuf,
    pub bag: PathBuf,
    file: std::fs::File,
    entries: Vec<Entry>,
    /// Grid frames of the bag without `demo_length` metres of future path.
    pub skipped_short: usize,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> DatasetError + '_ {
    move |source| BagError::Io { path: path.into(), source }.into()
}

/// The files of a bag (a rosbag2 directory's, sorted, or the one .mcap file) with their
/// metadata.
fn bag_files(bag: &Path) -> Result<Vec<(PathBuf, std::fs::Metadata)>, DatasetError> {
    let files: Vec<PathBuf> = if bag.is_dir() {
        let mut files: Vec<PathBuf> =
            std::fs::read_dir(bag).map_err(io(bag))?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
        files.sort();
        files
    } else {
        vec![bag.to_path_buf()]
    };
    files
        .into_iter()
        .map(|f| {
            let meta = std::fs::metadata(&f).map_err(io(&f))?;
            Ok((f, meta))
        })
        .collect()
}

/// The bytes of a bag's files: what building its cache reads.
pub fn bag_bytes(bag: &Path) -> Result<u64, DatasetError> {
    Ok(bag_files(bag)?.iter().map(|(_, meta)| meta.len()).sum())
}

impl CacheKey {
    fn of(bag: &Path, config: &DatasetConfig) -> Result<CacheKey, DatasetError> {
        let bag_files = bag_files(bag)?
            .iter()
            .map(|(f, meta)| {
                let modified_ns =
                    meta.modified().ok().and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok()).map_or(0, |d| d.as_nanos());
                BagFile {
                    name: f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
                    bytes: meta.len(),
                    modified_ns,
                }
            })
            .collect();
        Ok(CacheKey {
            features: FEATURES_VERSION,
            bag_files,
            grid_topic: config.grid_topic.clone(),
            points_topic: config.points_topic.clone(),
            odom_topic: config.odom_topic.clone(),
            tf_static_topic: config.tf_static_topic.clone(),
            tf_topic: config.tf_topic.clone(),
            demo_length: config.demo_length,
            sample_period: config.sample_period,
            grid: config.grid,
            base_frame: config.base_frame.clone(),
            sensor_pose: config.sensor_pose,
            ground_z: config.ground_z,
            accumulation: config.accumulation,
            odom_tolerance: config.odom_tolerance,
        })
    }

    /// What differs between a cache's key and this one, for the user.
    fn difference(&self, cached: &CacheKey) -> String {
        if self.features != cached.features {
            format!("features of version {} of the gridding code, not {}", cached.features, self.features)
        } else if self.bag_files != cached.bag_files {
            "the bag's files changed".into()
        } else {
            "the dataset parameters changed".into()
        }
    }
}

impl SampleCache {
    /// The caches of `bags` in `dir`, building what is missing or stale, with a bar over the
    /// bytes of the bags read and a line for each cache built or rebuilt (and why).
    pub fn open_all(dir: &Path, bags: &[PathBuf], config: &DatasetConfig) -> Result<Vec<SampleCache>, DatasetError> {
        let sizes = bags.iter().map(|bag| bag_bytes(bag)).collect::<Result<Vec<u64>, _>>()?;
        let bar = crate::progress::bytes_bar("sample cache");
        bar.set_length(sizes.iter().sum());
        let (mut caches, start, mut built, mut built_samples) = (Vec::new(), std::time::Instant::now(), 0, 0);
        for (bag, size) in bags.iter().zip(sizes) {
            let done = bar.position();
            let (cache, state) = SampleCache::open(dir, bag, config, |bytes| bar.set_position(done + bytes))?;
            bar.set_position(done + size);
            // suspend, not println: the line must show when the bar is hidden (no terminal).
            match &state {
                CacheState::Fresh => {}
                CacheState::Built => {
                    bar.suspend(|| eprintln!("{}: {} samples cached in {}", bag.display(), cache.len(), cache.path.display()))
                }
                CacheState::Rebuilt(why) => {
                    bar.suspend(|| eprintln!("{}: the cache was stale ({why}); rebuilt: {} samples", bag.display(), cache.len()))
                }
            }
            if state != CacheState::Fresh {
                (built, built_samples) = (built + 1, built_samples + cache.len());
            }
            caches.push(cache);
        }
        bar.finish_and_clear();
        if built > 0 {
            let secs = start.elapsed().as_secs_f64();
            eprintln!("{built} sample caches built in {secs:.1} s ({built_samples} samples, {:.1} samples/s)", built_samples as f64 / secs);
        }
        Ok(caches)
    }

    /// The cache of `bag` in `dir`: used if it is up to date, otherwise built by one pass over
    /// the bag (`progress` gets the bytes read). Returns how it was found.
    pub fn open(
        dir: &Path,
        bag: &Path,
        config: &DatasetConfig,
        progress: impl FnMut(u64),
    ) -> Result<(SampleCache, CacheState), DatasetError> {
        let name = bag.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "bag".into());
        let path = dir.join(format!("{name}.samples"));
        let key = CacheKey::of(bag, config)?;
        let state = match SampleCache::read(&path, bag) {
            Ok((cache, cached_key)) if cached_key == key => return Ok((cache, CacheState::Fresh)),
            Ok((_, cached_key)) => CacheState::Rebuilt(key.difference(&cached_key)),
            Err(_) if !path.exists() => CacheState::Built,
            Err(e) => CacheState::Rebuilt(format!("unreadable ({e})")),
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        SampleCache::write(&path, bag, &key, config, progress)?;
        let (cache, _) = SampleCache::read(&path, bag)?;
        Ok((cache, state))
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Sample `i`, read from the file (without ground truth: training does not use it).
    pub fn get(&self, i: usize) -> Result<Sample, DatasetError> {
        let entry = &self.entries[i];
        let mut bytes = vec![0u8; entry.len as usize];
        self.file.read_exact_at(&mut bytes, entry.offset).map_err(io(&self.path))?;
        let mut features = FeatureGrid::empty(entry.header.clone(), entry.spec);
        features.center = entry.center;
        decode_features(&bytes, &mut features).map_err(|why| self.corrupt(format!("sample {i}: {why}")))?;
        Ok(Sample { features, demo: entry.demo.clone(), demo_path: entry.demo_path.clone(), truth: None, corner_cases: None })
    }

    fn corrupt(&self, why: String) -> DatasetError {
        DatasetError::Cache { path: self.path.clone(), why }
    }

    /// One pass over the bag: features written as they are decoded, the table at the end.
    fn write(path: &Path, bag: &Path, key: &CacheKey, config: &DatasetConfig, progress: impl FnMut(u64)) -> Result<(), DatasetError> {
        let partial = path.with_extension("samples.partial");
        let file = std::fs::File::create(&partial).map_err(io(&partial))?;
        let mut out = BufWriter::with_capacity(1 << 20, file);
        out.write_all(MAGIC).map_err(io(&partial))?;
        writeln!(out, "{}", serde_json::to_string(key).expect("keys serialise")).map_err(io(&partial))?;
        let header_end = out.stream_position().map_err(io(&partial))?;
        let mut buffer = Vec::new();
        let scan = config.scan(
            bag,
            false,
            |features, topic, index| {
                if let Some(&value) = features.data.iter().find(|v| !(v.abs() < crate::grid::MAX_FEATURE_VALUE)) {
                    return Err(DatasetError::OutOfRange { bag: bag.into(), topic: topic.into(), index, value });
                }
                let offset = out.stream_position().map_err(io(&partial))?;
                encode_features(&features, &mut buffer);
                out.write_all(&buffer).map_err(io(&partial))?;
                Ok((offset, buffer.len() as u64, features.header, features.center, features.spec))
            },
            progress,
        )?;
        let mut entries = Vec::new();
        let mut skipped_short = 0;
        for (stamp, (offset, len, header, center, spec)) in scan.frames {
            match config.demonstration(&scan.trajectory, stamp, &spec) {
                Some(Demonstration { cells: demo, path: demo_path }) => {
                    entries.push(Entry { offset, len, header, center, spec, demo, demo_path })
                }
                None => skipped_short += 1,
            }
        }
        // Frames without a demonstration are mostly the drive's last (too little path ahead),
        // their features written before that was known: the table goes over those after the
        // last sample's.
        let table_offset = entries.iter().map(|e| e.offset + e.len).max().unwrap_or(header_end);
        out.seek(SeekFrom::Start(table_offset)).map_err(io(&partial))?;
        let table = serde_json::to_vec(&Table { entries, skipped_short }).expect("tables serialise");
        out.write_all(&table).map_err(io(&partial))?;
        out.write_all(&table_offset.to_le_bytes()).map_err(io(&partial))?;
        out.write_all(&(table.len() as u64).to_le_bytes()).map_err(io(&partial))?;
        out.write_all(MAGIC).map_err(io(&partial))?;
        let end = out.stream_position().map_err(io(&partial))?;
        let file = out.into_inner().map_err(|e| e.into_error()).map_err(io(&partial))?;
        file.set_len(end).map_err(io(&partial))?;
        file.sync_all().map_err(io(&partial))?;
        std::fs::rename(&partial, path).map_err(io(path))
    }

    fn read(path: &Path, bag: &Path) -> Result<(SampleCache, CacheKey), DatasetError> {
        let file = std::fs::File::open(path).map_err(io(path))?;
        let corrupt = |why: &str| DatasetError::Cache { path: path.into(), why: why.into() };
        let len = file.metadata().map_err(io(path))?.len();
        let mut head = vec![0u8; MAGIC.len()];
        file.read_exact_at(&mut head, 0).map_err(|_| corrupt("too short for a sample cache"))?;
        let trailer_len = 16 + MAGIC.len() as u64;
        if head != MAGIC || len < MAGIC.len() as u64 + trailer_len {
            return Err(corrupt("not an irl_costmap sample cache of this version"));
        }
        let mut trailer = vec![0u8; trailer_len as usize];
        file.read_exact_at(&mut trailer, len - trailer_len).map_err(io(path))?;
        if &trailer[16..] != MAGIC {
            return Err(corrupt("cut short (no end mark)"));
        }
        let table_offset = u64::from_le_bytes(trailer[..8].try_into().expect("8 bytes"));
        let table_len = u64::from_le_bytes(trailer[8..16].try_into().expect("8 bytes"));
        if table_offset.checked_add(table_len) != Some(len - trailer_len) {
            return Err(corrupt("its sample table is not where its end says"));
        }
        // The key line, read in pieces until its newline.
        let mut key_line = Vec::new();
        let mut at = MAGIC.len() as u64;
        while !key_line.contains(&b'\n') && at < table_offset {
            let mut piece = vec![0u8; 4096.min((table_offset - at) as usize)];
            file.read_exact_at(&mut piece, at).map_err(io(path))?;
            at += piece.len() as u64;
            key_line.extend(piece);
        }
        let end = key_line.iter().position(|&b| b == b'\n').ok_or_else(|| corrupt("no key line"))?;
        let key: CacheKey = serde_json::from_slice(&key_line[..end]).map_err(|e| corrupt(&format!("bad key: {e}")))?;
        let mut table = vec![0u8; table_len as usize];
        file.read_exact_at(&mut table, table_offset).map_err(io(path))?;
        let table: Table = serde_json::from_slice(&table).map_err(|e| corrupt(&format!("bad sample table: {e}")))?;
        if table.entries.iter().any(|e| e.offset.checked_add(e.len).is_none_or(|end| end > table_offset)) {
            return Err(corrupt("a sample lies outside the file's records"));
        }
        let cache = SampleCache { path: path.into(), bag: bag.into(), file, entries: table.entries, skipped_short: table.skipped_short };
        Ok((cache, key))
    }
}

#[derive(Serialize, Deserialize)]
struct Table {
    entries: Vec<Entry>,
    skipped_short: usize,
}

/// The compact record of a grid's features (see the module's documentation).
fn encode_features(grid: &FeatureGrid, out: &mut Vec<u8>) {
    let n = grid.spec.cells();
    let stored: Vec<usize> = (0..n).filter(|&k| (0..CHANNELS.len()).any(|c| grid.channel(c)[k] != 0.0)).collect();
    out.clear();
    out.extend((stored.len() as u32).to_le_bytes());
    let mut mask = vec![0u8; n.div_ceil(8)];
    stored.iter().for_each(|&k| mask[k / 8] |= 1 << (k % 8));
    out.extend(mask);
    for c in 0..CHANNELS.len() {
        let plane = grid.channel(c);
        out.extend(stored.iter().flat_map(|&k| f16::from_f32(plane[k]).to_le_bytes()));
    }
}

fn decode_features(bytes: &[u8], grid: &mut FeatureGrid) -> Result<(), String> {
    let n = grid.spec.cells();
    let count = bytes.get(..4).map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize).ok_or("no cell count")?;
    let mask = bytes.get(4..4 + n.div_ceil(8)).ok_or("cell mask cut short")?;
    let stored: Vec<usize> = (0..n).filter(|&k| mask[k / 8] & (1 << (k % 8)) != 0).collect();
    let values = &bytes[4 + mask.len()..];
    if stored.len() != count || values.len() != 2 * count * CHANNELS.len() {
        return Err(format!("{} stored cells and {} value bytes for a count of {count}", stored.len(), values.len()));
    }
    if count == 0 {
        return Ok(()); // a frame that saw nothing (chunks of 0 bytes do not exist)
    }
    for (c, plane) in values.chunks_exact(2 * count).enumerate() {
        let dst = grid.channel_mut(c);
        for (&k, v) in stored.iter().zip(plane.chunks_exact(2)) {
            dst[k] = f16::from_le_bytes([v[0], v[1]]).to_f32();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_that_saw_nothing_survives_the_compact_record() {
        let grid = FeatureGrid::empty(Header::default(), GridSpec { rows: 5, cols: 7, resolution: 0.25 });
        let mut bytes = Vec::new();
        encode_features(&grid, &mut bytes);
        let mut back = FeatureGrid::empty(Header::default(), grid.spec);
        back.data.fill(1.0);
        decode_features(&bytes, &mut back).unwrap();
        assert!(back.data.iter().all(|&v| v == 1.0), "nothing stored, nothing written");
    }

    #[test]
    fn features_survive_the_compact_record_to_f16_precision() {
        let spec = GridSpec { rows: 13, cols: 11, resolution: 0.25 };
        let mut grid = FeatureGrid::empty(Header::default(), spec);
        for c in 0..CHANNELS.len() {
            for k in (c..spec.cells()).step_by(5) {
                grid.channel_mut(c)[k] = (k as f32 * 0.37).sin() * 4.0;
            }
        }
        let mut bytes = Vec::new();
        encode_features(&grid, &mut bytes);
        let mut back = FeatureGrid::empty(Header::default(), spec);
        decode_features(&bytes, &mut back).unwrap();
        for (a, b) in grid.data.iter().zip(&back.data) {
            assert!((a - b).abs() <= a.abs() / 1024.0, "{a} -> {b}");
            assert_eq!(*a == 0.0, *b == 0.0, "zeros stay zeros, others stay non-zero");
        }
        assert!(decode_features(&bytes[..bytes.len() - 1], &mut back).is_err(), "a short record is an error");
    }
}
