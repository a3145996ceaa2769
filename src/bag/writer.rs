//! Writing rosbag2 MCAP bags.

use super::metadata::{BagMetadata, FileInfo, MetadataFile, Nanoseconds, NanosecondsSinceEpoch, Qos, TopicMetadata, TopicWithCount};
use super::BagError;
use crate::msgs::{self, RosMessage};
use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

/// A topic added to a [`BagWriter`]; it only accepts messages of its type.
#[derive(Debug)]
pub struct Topic<T> {
    index: usize,
    _type: PhantomData<fn(&T)>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Topic<T> {}

struct TopicState {
    metadata: TopicMetadata,
    channel_id: u16,
    count: u64,
}

/// Writes one rosbag2 bag: `DIR/metadata.yaml` and `DIR/<name>_0.mcap`, zstd-compressed chunks.
///
/// ```no_run
/// use irl_costmap::bag::{BagWriter, Qos};
/// use irl_costmap::msgs::rosgraph_msgs::Clock;
/// # fn main() -> Result<(), irl_costmap::bag::BagError> {
/// let mut bag = BagWriter::create("out_bag")?;
/// let clock = bag.add_topic::<Clock>("/clock", &[Qos::reliable(10)])?;
/// bag.write(clock, 1_000_000_000, &Clock::default())?;
/// bag.finish()?;
/// # Ok(()) }
/// ```
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    mcap: mcap::Writer<BufWriter<File>>,
    topics: Vec<TopicState>,
    schemas: BTreeMap<&'static str, u16>,
    buf: Vec<u8>,
    first_time: u64,
    last_time: u64,
}

impl BagWriter {
    /// Creates the bag directory; like `ros2 bag record`, refuses an existing one.
    pub fn create(dir: impl AsRef<Path>) -> Result<BagWriter, BagError> {
        let dir = dir.as_ref().to_path_buf();
        if dir.exists() {
            return Err(BagError::Exists { path: dir, what: "the bag directory" });
        }
        fs::create_dir_all(&dir).map_err(BagError::io(&dir))?;
        let stem = dir.file_name().and_then(|n| n.to_str()).unwrap_or("bag");
        let file_name = format!("{stem}_0.mcap");
        let path = dir.join(&file_name);
        let file = File::create(&path).map_err(BagError::io(&path))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("irl_costmap-", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd));
        let mcap = options.create(BufWriter::with_capacity(1 << 20, file)).map_err(|source| BagError::Write { file: path, source })?;
        Ok(BagWriter {
            dir,
            file_name,
            mcap,
            topics: Vec::new(),
            schemas: BTreeMap::new(),
            buf: Vec::new(),
            first_time: u64::MAX,
            last_time: 0,
        })
    }

    fn file_path(&self) -> PathBuf {
        self.dir.join(&self.file_name)
    }

    /// Adds a topic of message type `T`, offered with `qos`.
    pub fn add_topic<T: RosMessage>(&mut self, name: &str, qos: &[Qos]) -> Result<Topic<T>, BagError> {
        let schema_id = match self.schemas.get(T::TYPE_NAME) {
            Some(&id) => id,
            None => {
                let text = T::schema_text();
                let id = self
                    .mcap
                    .add_schema(T::TYPE_NAME, "ros2msg", text.as_bytes())
                    .map_err(|source| BagError::Write { file: self.file_path(), source })?;
                self.schemas.insert(T::TYPE_NAME, id);
                id
            }
        };
        let qos_yaml = Qos::profiles_yaml(qos);
        let channel_metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos_yaml.clone())]);
        let channel_id = self
            .mcap
            .add_channel(schema_id, name, "cdr", &channel_metadata)
            .map_err(|source| BagError::Write { file: self.file_path(), source })?;
        self.topics.push(TopicState {
            metadata: TopicMetadata {
                name: name.to_string(),
                type_name: T::TYPE_NAME.to_string(),
                serialization_format: "cdr".to_string(),
                offered_qos_profiles: serde_yaml_ng::from_str(&qos_yaml).expect("our own QoS YAML parses"),
                type_description_hash: String::new(),
            },
            channel_id,
            count: 0,
        });
        Ok(Topic { index: self.topics.len() - 1, _type: PhantomData })
    }

    /// Writes `msg` on `topic` at `log_time` (nanoseconds; also its publish time).
    pub fn write<T: RosMessage>(&mut self, topic: Topic<T>, log_time: u64, msg: &T) -> Result<(), BagError> {
        let mut buf = std::mem::take(&mut self.buf);
        let result = match msgs::encode_into(msg, &mut buf) {
            Ok(()) => self.write_raw(topic.index, log_time, &buf),
            Err(source) => Err(BagError::Encode { file: self.file_path(), topic: self.topics[topic.index].metadata.name.clone(), source }),
        };
        self.buf = buf;
        result
    }

    /// Writes a message already serialised (CDR with its encapsulation header, as a bag or
    /// DDS carries it) on `topic` at `log_time`, byte for byte, without decoding it.
    pub fn write_serialized<T: RosMessage>(&mut self, topic: Topic<T>, log_time: u64, payload: &[u8]) -> Result<(), BagError> {
        self.write_raw(topic.index, log_time, payload)
    }

    fn write_raw(&mut self, topic: usize, log_time: u64, payload: &[u8]) -> Result<(), BagError> {
        let state = &mut self.topics[topic];
        let header =
            mcap::records::MessageHeader { channel_id: state.channel_id, sequence: state.count as u32, log_time, publish_time: log_time };
        state.count += 1;
        self.first_time = self.first_time.min(log_time);
        self.last_time = self.last_time.max(log_time);
        let result = self.mcap.write_to_known_channel(&header, payload);
        result.map_err(|source| BagError::Write { file: self.file_path(), source })
    }

    /// Closes the MCAP file (summary, indexes) and writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagMetadata, BagError> {
        let metadata = self.metadata();
        let yaml = serde_yaml_ng::to_string(&MetadataFile { rosbag2_bagfile_information: metadata.clone() })
            .expect("bag metadata always serialises");
        let file = self.file_path();
        // rosbag2's MCAP plugin also keeps the metadata inside the file.
        let record = mcap::records::Metadata {
            name: "rosbag2".to_string(),
            metadata: BTreeMap::from([("serialized_metadata".to_string(), yaml.clone())]),
        };
        self.mcap.write_metadata(&record).map_err(|source| BagError::Write { file: file.clone(), source })?;
        self.mcap.finish().map_err(|source| BagError::Write { file: file.clone(), source })?;
        let meta_path = self.dir.join("metadata.yaml");
        fs::write(&meta_path, yaml).map_err(BagError::io(meta_path))?;
        Ok(metadata)
    }

    fn metadata(&self) -> BagMetadata {
        let message_count = self.topics.iter().map(|t| t.count).sum();
        let start = if message_count == 0 { 0 } else { self.first_time };
        let duration = Nanoseconds { nanoseconds: self.last_time.saturating_sub(start) };
        let starting_time = NanosecondsSinceEpoch { nanoseconds_since_epoch: start };
        BagMetadata {
            version: 9,
            storage_identifier: "mcap".to_string(),
            duration,
            starting_time,
            message_count,
            topics_with_message_count: self
                .topics
                .iter()
                .map(|t| TopicWithCount { message_count: t.count, topic_metadata: t.metadata.clone() })
                .collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![self.file_name.clone()],
            files: vec![FileInfo { path: self.file_name.clone(), starting_time, duration, message_count }],
            custom_data: None,
            ros_distro: "humble".to_string(),
        }
    }
}
