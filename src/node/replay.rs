//! `costmap_node replay`: the node's pipeline over a recorded bag, without DDS. The output bag
//! holds the input topic and the cost maps the node would have published, each with its
//! input's log time and stamp, for looking at in rviz2/Foxglove or comparing models.

use super::{Configured, InputKind, COSTMAP_RAW_TOPIC, COSTMAP_TOPIC, ODOM_TOPIC, TF_STATIC_TOPIC, TF_TOPIC};
use crate::bag::{BagError, BagReader, BagWriter, Qos};
use crate::msgs::grid_map_msgs::GridMap;
use crate::msgs::nav2_msgs::Costmap;
use crate::msgs::nav_msgs::{OccupancyGrid, Odometry};
use crate::msgs::sensor_msgs::PointCloud2;
use crate::msgs::tf2_msgs::TFMessage;
use crate::pipeline::Input;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("{bag}: no topic {topic} to replay (the bag has: {found})")]
    NoInput { bag: String, topic: String, found: String },
    #[error(transparent)]
    Names(#[from] super::ros_args::RosArgsError),
}

/// What a replay did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplaySummary {
    pub input_topic: String,
    pub costmap_topic: String,
    pub frames: u64,
    pub published: u64,
    /// Messages that did not decode and frames the pipeline refused, as `message index: why`
    /// (the bag goes on, as the node does).
    pub dropped: Vec<String>,
    /// How often time went back in the bag (a bag of bags, a recording restarted) and the
    /// odometry, /tf and revolutions held were cleared.
    pub time_jumps: u64,
}

/// Replays the configured input topic of `bag` (with `/odom`, `/tf_static` and `/tf` for point clouds) through the
/// pipeline into a new bag `out`. `progress(done, total)` is called after each frame.
pub fn replay(node: &mut Configured, bag: &Path, out: &Path, mut progress: impl FnMut(u64, u64)) -> Result<ReplaySummary, ReplayError> {
    let input_topic = node.input_topic()?;
    let odom_topic = node.names.resolve(ODOM_TOPIC)?;
    let (tf_static_topic, tf_topic) = (node.names.resolve(TF_STATIC_TOPIC)?, node.names.resolve(TF_TOPIC)?);
    let reader = BagReader::open(bag)?;
    let counts: Vec<(String, u64)> = reader
        .metadata()
        .map(|m| m.topics_with_message_count.iter().map(|t| (t.topic_metadata.name.clone(), t.message_count)).collect())
        .unwrap_or_default();
    let total = counts.iter().find(|(t, _)| *t == input_topic).map(|(_, n)| *n);
    if total.is_none() && !counts.is_empty() {
        let found = counts.iter().map(|(t, _)| t.as_str()).collect::<Vec<_>>().join(", ");
        return Err(ReplayError::NoInput { bag: bag.display().to_string(), topic: input_topic, found });
    }
    let mut writer = BagWriter::create(out)?;
    let costmap_topic = node.names.resolve(COSTMAP_TOPIC)?;
    let costmap = writer.add_topic::<OccupancyGrid>(&costmap_topic, &[Qos::latched()])?;
    let raw = match node.params().publish_raw {
        true => Some(writer.add_topic::<Costmap>(&node.names.resolve(COSTMAP_RAW_TOPIC)?, &[Qos::latched()])?),
        false => None,
    };
    let mut summary = ReplaySummary { input_topic: input_topic.clone(), costmap_topic, ..Default::default() };
    enum InputTopic {
        Grid(crate::bag::Topic<GridMap>),
        Points(crate::bag::Topic<PointCloud2>),
    }
    let copy = match node.params().input.kind {
        InputKind::GridMap => InputTopic::Grid(writer.add_topic(&input_topic, &[Qos::sensor_data(5)])?),
        InputKind::PointCloud => InputTopic::Points(writer.add_topic(&input_topic, &[Qos::sensor_data(5)])?),
    };
    let topics: Vec<&str> = match node.params().input.kind {
        InputKind::GridMap => vec![&input_topic],
        InputKind::PointCloud => vec![&input_topic, &odom_topic, &tf_static_topic, &tf_topic],
    };
    for msg in reader.messages(&topics) {
        let msg = msg?;
        if msg.topic() == odom_topic {
            let stored =
                msg.decode::<Odometry>().map_err(|e| e.to_string()).and_then(|odom| node.source.odometry(&odom).map_err(|e| e.to_string()));
            if let Err(e) = stored {
                summary.dropped.push(format!("{odom_topic} message {}: {e}", msg.index));
            }
            continue;
        }
        if msg.topic() == tf_static_topic || msg.topic() == tf_topic {
            let stored = msg
                .decode::<TFMessage>()
                .map_err(|e| e.to_string())
                .and_then(|transforms| node.source.transforms(&transforms, msg.topic() == tf_static_topic).map_err(|e| e.to_string()));
            if let Err(e) = stored {
                summary.dropped.push(format!("{} message {}: {e}", msg.topic(), msg.index));
            }
            continue;
        }
        summary.frames += 1;
        // The input is copied as recorded, and what the node would drop (a message that does
        // not decode, a frame the pipeline refuses) is dropped and counted here too.
        let input = match &copy {
            InputTopic::Grid(t) => {
                writer.write_serialized(*t, msg.log_time, &msg.data)?;
                msg.decode::<GridMap>().map(Input::GridMap)
            }
            InputTopic::Points(t) => {
                writer.write_serialized(*t, msg.log_time, &msg.data)?;
                msg.decode::<PointCloud2>().map(Input::PointCloud)
            }
        };
        let output = input.map_err(|e| e.to_string()).and_then(|input| {
            let features = node.source.features(&input).map_err(|e| e.to_string())?;
            node.mapper.process(&features).map_err(|e| e.to_string())
        });
        match output {
            Ok(output) => {
                writer.write(costmap, msg.log_time, &output.costmap)?;
                if let (Some(t), Some(m)) = (raw, &output.raw) {
                    writer.write(t, msg.log_time, m)?;
                }
                summary.published += 1;
            }
            Err(e) => summary.dropped.push(format!("{input_topic} message {}: {e}", msg.index)),
        }
        progress(summary.frames, total.unwrap_or(summary.frames));
    }
    if summary.frames == 0 {
        return Err(ReplayError::NoInput { bag: bag.display().to_string(), topic: input_topic, found: "no messages on it".into() });
    }
    writer.finish()?;
    summary.time_jumps = node.source.time_jumps();
    Ok(summary)
}
