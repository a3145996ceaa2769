//! rosbag2 bags in MCAP storage: a directory with `metadata.yaml` (version 9) and one or more
//! `.mcap` files, as `ros2 bag` and the `rosbags` Python library write and read them.
//!
//! The format rules that make the three agree (docs/design.md section 5): MCAP profile `ros2`;
//! schema name `pkg/msg/Type`, encoding `ros2msg`, text from [`crate::msgs::schema_text`];
//! channel encoding `cdr`; payloads with the 4-byte CDR encapsulation header; every topic in
//! `metadata.yaml` with `offered_qos_profiles` equal to its channel's metadata.
//!
//! Reading is a stream over the files' records ([`BagReader::messages`]): memory is bounded by
//! the largest chunk, not the bag. Errors name the file, the topic, the message and the byte
//! offset.

mod metadata;
mod reader;
mod writer;

pub use metadata::{BagMetadata, Durability, History, Qos, Reliability, TopicMetadata};
pub use reader::{BagInfo, BagMessage, BagReader, TopicInfo};
pub use writer::{BagWriter, Topic};

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum BagError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: not a rosbag2 metadata.yaml: {source}")]
    Metadata { path: PathBuf, source: serde_yaml_ng::Error },
    #[error("{bag}: metadata.yaml lists `{file}`, which does not exist")]
    MissingFile { bag: PathBuf, file: String },
    #[error("{path}: {what}")]
    Unsupported { path: PathBuf, what: String },
    #[error("{file} ({size} bytes): {source} (reading near byte {offset}; {messages} messages before it were read)")]
    Mcap { file: PathBuf, size: u64, offset: u64, messages: u64, source: mcap::McapError },
    #[error("{file}: topic {topic} has type {found}, expected {expected}")]
    SchemaMismatch { file: PathBuf, topic: String, expected: &'static str, found: String },
    #[error("{file}: topic {topic}, message #{index} (log time {log_time} ns): {source}")]
    Decode { file: PathBuf, topic: String, index: u64, log_time: u64, source: crate::msgs::CdrError },
    #[error("{path}: {what} exists already; rosbag2 bags are never overwritten")]
    Exists { path: PathBuf, what: &'static str },
    #[error("{file}: writing topic {topic}: {source}")]
    Encode { file: PathBuf, topic: String, source: crate::msgs::CdrError },
    #[error("{file}: writing: {source}")]
    Write { file: PathBuf, source: mcap::McapError },
}

impl BagError {
    fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> BagError {
        let path = path.into();
        move |source| BagError::Io { path, source }
    }
}
