//! Reading rosbag2 MCAP bags as a stream of messages.

use super::metadata::{BagMetadata, MetadataFile};
use super::BagError;
use crate::msgs::{self, RosMessage};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Largest record (or decompressed chunk) the reader accepts: the MCAP reader allocates what
/// a record's length field (or a chunk's uncompressed size) declares before the data arrive, so
/// a corrupt or forged field must not make it allocate gigabytes (the fuzzer found 3.7 GB at
/// the earlier 1 GiB). rosbag2's MCAP chunks are 768 KiB and a 128-beam lidar's cloud 10-20 MB.
const RECORD_LENGTH_LIMIT: usize = 64 << 20;

/// An opened bag: a rosbag2 directory (`metadata.yaml` + its `.mcap` files) or one `.mcap` file.
#[derive(Debug, Clone)]
pub struct BagReader {
    path: PathBuf,
    files: Vec<PathBuf>,
    metadata: Option<BagMetadata>,
}

impl BagReader {
    /// Opens a bag directory, checking that metadata.yaml parses, names the MCAP storage and
    /// lists files that exist; or a bare `.mcap` file.
    pub fn open(path: impl AsRef<Path>) -> Result<BagReader, BagError> {
        let path = path.as_ref().to_path_buf();
        if path.is_file() {
            return Ok(BagReader { files: vec![path.clone()], path, metadata: None });
        }
        let meta_path = path.join("metadata.yaml");
        let text = std::fs::read_to_string(&meta_path).map_err(BagError::io(&meta_path))?;
        let metadata = serde_yaml_ng::from_str::<MetadataFile>(&text)
            .map_err(|source| BagError::Metadata { path: meta_path.clone(), source })?
            .rosbag2_bagfile_information;
        if metadata.storage_identifier != "mcap" {
            return Err(BagError::Unsupported {
                path: meta_path,
                what: format!("storage `{}` (only `mcap` is read; convert with `ros2 bag convert`)", metadata.storage_identifier),
            });
        }
        if !metadata.compression_mode.is_empty() {
            return Err(BagError::Unsupported {
                path: meta_path,
                what: format!(
                    "rosbag2 {} compression `{}` (MCAP chunk compression is read; re-record without --compression-mode)",
                    metadata.compression_mode, metadata.compression_format
                ),
            });
        }
        let mut files = Vec::with_capacity(metadata.relative_file_paths.len());
        for name in &metadata.relative_file_paths {
            let file = path.join(name);
            if !file.is_file() {
                return Err(BagError::MissingFile { bag: path, file: name.clone() });
            }
            files.push(file);
        }
        Ok(BagReader { path, files, metadata: Some(metadata) })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `.mcap` files, in recording order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// metadata.yaml, `None` for a bare `.mcap` file.
    pub fn metadata(&self) -> Option<&BagMetadata> {
        self.metadata.as_ref()
    }

    /// Whether metadata.yaml counts messages on `topic` (false for a bare `.mcap` file, which
    /// has none to say so without a scan).
    pub fn has_topic(&self, topic: &str) -> bool {
        self.metadata().is_some_and(|m| m.topics_with_message_count.iter().any(|t| t.topic_metadata.name == topic && t.message_count > 0))
    }

    /// Streams the messages of `topics` (every topic when empty) in file order. An error (a
    /// truncated file, a corrupt chunk) is yielded after the messages before it, and reading
    /// goes on with the next file.
    pub fn messages(&self, topics: &[&str]) -> Messages {
        Messages { files: self.files.clone(), next_file: 0, current: None, topics: topics.iter().map(|t| t.to_string()).collect() }
    }

    /// Scans the whole bag: topics, types, message counts and time span. `progress` is called
    /// with the bytes read so far and the total.
    pub fn info(&self, mut progress: impl FnMut(u64, u64)) -> Result<BagInfo, BagError> {
        let total: u64 = self.files.iter().filter_map(|f| f.metadata().ok()).map(|m| m.len()).sum();
        let mut topics: BTreeMap<String, TopicInfo> = BTreeMap::new();
        let mut messages = self.messages(&[]);
        while let Some(msg) = messages.next() {
            let msg = msg?;
            let entry = topics.entry(msg.topic().to_string()).or_insert_with(|| TopicInfo {
                name: msg.topic().to_string(),
                type_name: msg.type_name().to_string(),
                count: 0,
                first_time: u64::MAX,
                last_time: 0,
                frames: BTreeSet::new(),
            });
            entry.count += 1;
            for frame in msg.frames() {
                if entry.frames.len() < MAX_FRAMES_SHOWN {
                    entry.frames.insert(frame);
                }
            }
            entry.first_time = entry.first_time.min(msg.log_time);
            entry.last_time = entry.last_time.max(msg.log_time);
            if msg.index % 256 == 0 {
                progress(messages.bytes_read(), total);
            }
        }
        progress(total, total);
        Ok(BagInfo { path: self.path.clone(), files: self.files.clone(), bytes: total, topics: topics.into_values().collect() })
    }
}

/// One message of a bag, its payload still CDR-encoded.
#[derive(Debug, Clone)]
pub struct BagMessage {
    channel: Arc<mcap::Channel<'static>>,
    file: Arc<PathBuf>,
    /// Position of the message in its file (0-based), for error reports.
    pub index: u64,
    /// Nanoseconds, as recorded.
    pub log_time: u64,
    pub publish_time: u64,
    /// The CDR payload, encapsulation header included.
    pub data: Vec<u8>,
}

impl BagMessage {
    pub fn topic(&self) -> &str {
        &self.channel.topic
    }

    /// The schema name, `pkg/msg/Type`.
    pub fn type_name(&self) -> &str {
        self.channel.schema.as_ref().map(|s| s.name.as_str()).unwrap_or("")
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The frames this message is stamped in: its header's (when its type starts with a
    /// `std_msgs/Header`), or each `parent <- child` of a `tf2_msgs/TFMessage`; none when it
    /// does not decode.
    pub fn frames(&self) -> Vec<String> {
        if self.type_name() == crate::msgs::tf2_msgs::TFMessage::TYPE_NAME {
            let transforms = self.decode::<crate::msgs::tf2_msgs::TFMessage>().map(|m| m.transforms).unwrap_or_default();
            return transforms.iter().map(|t| format!("{} <- {}", t.header.frame_id, t.child_frame_id)).collect();
        }
        let schema = self.channel.schema.as_ref().map(|s| String::from_utf8_lossy(&s.data)).unwrap_or_default();
        let first_field = schema.lines().map(|l| l.split('#').next().unwrap_or("").trim()).find(|l| !l.is_empty());
        if first_field.is_some_and(|l| l.split_whitespace().next() == Some("std_msgs/Header")) {
            if let Ok((header, _)) = crate::msgs::decode_prefix::<crate::msgs::std_msgs::Header>(&self.data) {
                return vec![header.frame_id];
            }
        }
        Vec::new()
    }

    /// Decodes the payload as `T`, after checking that the topic's schema is `T`.
    pub fn decode<T: RosMessage>(&self) -> Result<T, BagError> {
        if self.type_name() != T::TYPE_NAME || self.channel.message_encoding != "cdr" {
            return Err(BagError::SchemaMismatch {
                file: self.file.to_path_buf(),
                topic: self.topic().to_string(),
                expected: T::TYPE_NAME,
                found: format!("{} ({} encoded)", self.type_name(), self.channel.message_encoding),
            });
        }
        msgs::decode::<T>(&self.data).map_err(|source| self.decode_error(source))
    }

    /// The `std_msgs/Header` a stamped message (a grid, a cloud) starts with, the rest of the
    /// payload not decoded: what a reader needs to decide whether it wants the message.
    pub fn header(&self) -> Result<crate::msgs::std_msgs::Header, BagError> {
        msgs::decode_prefix(&self.data).map(|(header, _)| header).map_err(|source| self.decode_error(source))
    }

    fn decode_error(&self, source: msgs::CdrError) -> BagError {
        BagError::Decode {
            file: self.file.to_path_buf(),
            topic: self.topic().to_string(),
            index: self.index,
            log_time: self.log_time,
            source,
        }
    }
}

/// Counts the bytes a reader has handed out, so errors can say where they happened.
struct CountingReader<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

struct OpenFile {
    path: Arc<PathBuf>,
    size: u64,
    reader: mcap::io::MessageReader<CountingReader<BufReader<File>>>,
    bytes_read: Arc<AtomicU64>,
    count: u64,
}

/// The message stream of [`BagReader::messages`].
pub struct Messages {
    files: Vec<PathBuf>,
    next_file: usize,
    current: Option<OpenFile>,
    topics: Vec<String>,
}

impl Messages {
    /// Bytes read so far from the file being read plus the files before it.
    pub fn bytes_read(&self) -> u64 {
        let before: u64 = self.files[..self.next_file.saturating_sub(1)].iter().filter_map(|f| f.metadata().ok()).map(|m| m.len()).sum();
        before + self.current.as_ref().map_or(0, |c| c.bytes_read.load(Ordering::Relaxed))
    }

    fn open_next(&mut self) -> Option<Result<(), BagError>> {
        let path = self.files.get(self.next_file)?.clone();
        self.next_file += 1;
        let file = match File::open(&path) {
            Ok(f) => f,
            Err(source) => return Some(Err(BagError::Io { path, source })),
        };
        let size = file.metadata().map(|m| m.len()).unwrap_or(0);
        let bytes_read = Arc::new(AtomicU64::new(0));
        let source = CountingReader { inner: BufReader::with_capacity(1 << 16, file), count: bytes_read.clone() };
        let options = mcap::sans_io::LinearReaderOptions {
            // Check a chunk before yielding any of its messages: nothing corrupt gets out.
            prevalidate_chunk_crcs: true,
            record_length_limit: Some(RECORD_LENGTH_LIMIT),
            ..Default::default()
        };
        self.current = Some(OpenFile {
            path: Arc::new(path),
            size,
            reader: mcap::io::MessageReader::new_with_options(source, options),
            bytes_read,
            count: 0,
        });
        Some(Ok(()))
    }
}

impl Iterator for Messages {
    type Item = Result<BagMessage, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let Some(file) = self.current.as_mut() else {
                match self.open_next()? {
                    Ok(()) => continue,
                    Err(e) => return Some(Err(e)),
                }
            };
            match file.reader.next() {
                None => self.current = None,
                Some(Err(source)) => {
                    let err = BagError::Mcap {
                        file: file.path.to_path_buf(),
                        size: file.size,
                        offset: file.bytes_read.load(Ordering::Relaxed),
                        messages: file.count,
                        source,
                    };
                    self.current = None;
                    return Some(Err(err));
                }
                Some(Ok(msg)) => {
                    let index = file.count;
                    file.count += 1;
                    if !self.topics.is_empty() && !self.topics.iter().any(|t| *t == msg.channel.topic) {
                        continue;
                    }
                    return Some(Ok(BagMessage {
                        channel: msg.channel,
                        file: file.path.clone(),
                        index,
                        log_time: msg.log_time,
                        publish_time: msg.publish_time,
                        data: msg.data.into_owned(),
                    }));
                }
            }
        }
    }
}

/// What `costmap_train bags info` prints.
#[derive(Debug, Clone)]
pub struct BagInfo {
    pub path: PathBuf,
    pub files: Vec<PathBuf>,
    pub bytes: u64,
    pub topics: Vec<TopicInfo>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    pub name: String,
    pub type_name: String,
    pub count: u64,
    /// Log times of the first and last message, nanoseconds.
    pub first_time: u64,
    pub last_time: u64,
    /// The frames its messages are stamped in (`parent <- child` for transforms), at most
    /// [`MAX_FRAMES_SHOWN`]: why a bag's clouds cannot be placed.
    pub frames: BTreeSet<String>,
}

/// The distinct frames `bags info` lists per topic.
pub const MAX_FRAMES_SHOWN: usize = 16;

impl BagInfo {
    pub fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }

    /// (first, last) log time over all topics, `None` for an empty bag.
    pub fn time_span(&self) -> Option<(u64, u64)> {
        let first = self.topics.iter().map(|t| t.first_time).min()?;
        let last = self.topics.iter().map(|t| t.last_time).max()?;
        Some((first, last))
    }
}

impl fmt::Display for BagInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let secs = |ns: u64| ns as f64 * 1e-9;
        writeln!(f, "Bag:       {}", self.path.display())?;
        writeln!(f, "Files:     {} ({:.1} MiB)", self.files.len(), self.bytes as f64 / (1u64 << 20) as f64)?;
        writeln!(f, "Messages:  {}", self.message_count())?;
        match self.time_span() {
            Some((first, last)) => writeln!(f, "Time span: {:.3} s .. {:.3} s ({:.3} s)", secs(first), secs(last), secs(last - first))?,
            None => writeln!(f, "Time span: (no messages)")?,
        }
        let width = self.topics.iter().map(|t| t.name.len()).max().unwrap_or(5).max(5);
        let type_width = self.topics.iter().map(|t| t.type_name.len()).max().unwrap_or(4).max(4);
        writeln!(f, "{:<width$}  {:<type_width$}  {:>9}  {:>10}  {:>8}", "topic", "type", "messages", "span (s)", "rate (Hz)")?;
        for t in &self.topics {
            let span = secs(t.last_time - t.first_time);
            let rate = if span > 0.0 { (t.count - 1) as f64 / span } else { 0.0 };
            writeln!(f, "{:<width$}  {:<type_width$}  {:>9}  {:>10.3}  {:>8.2}", t.name, t.type_name, t.count, span, rate)?;
            if !t.frames.is_empty() {
                writeln!(f, "{:<width$}  frames: {}", "", t.frames.iter().cloned().collect::<Vec<_>>().join(", "))?;
            }
        }
        Ok(())
    }
}
