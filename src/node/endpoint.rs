//! The DDS endpoints the node's topics and its parameter services are made of: the node's
//! DDS error, its domain, the QoS profiles of its topics, and typed topics, publishers and
//! subscriptions. [`super::dds`] (the node) and [`super::parameter_services`] build on it.

use crate::msgs::RosMessage;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{MessageTypeName, Name, Node, Publisher, QosProfile, Subscription};

#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("ROS_DOMAIN_ID `{0}`: expected a number from 0 to 232")]
    DomainId(String),
    #[error("{what}: {why}")]
    Dds { what: String, why: String },
    #[error(transparent)]
    Names(#[from] super::ros_args::RosArgsError),
    #[error("the {thread} thread ended ({why}): no cost maps can be published any more")]
    ThreadEnded { thread: &'static str, why: String },
    #[error("RMW_IMPLEMENTATION `{0}`: this node speaks DDS with rmw_fastrtps_cpp (Fast DDS), rmw_cyclonedds_cpp and rmw_connextdds")]
    Rmw(String),
}

pub(super) fn dds(what: impl Into<String>, why: impl std::fmt::Display) -> NodeError {
    NodeError::Dds { what: what.into(), why: why.to_string() }
}

/// The DDS domain from `ROS_DOMAIN_ID` (unset or empty: 0).
pub fn domain_id() -> Result<u16, NodeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if v.trim().is_empty() => Ok(0),
        Ok(v) => v.trim().parse::<u16>().ok().filter(|&d| d <= 232).ok_or(NodeError::DomainId(v)),
        Err(_) => Ok(0),
    }
}

/// What the cost map topic needs for Nav2's StaticLayer and rviz2: reliable, transient local,
/// the last map only.
pub const LATCHED: QosProfile = QosProfile {
    reliability: Reliability::Reliable { when_full: WhenFull::DEFAULT },
    durability: Durability::TransientLocal,
    history: History::KeepLast { depth: 1 },
    ..QosProfile::subscription_default()
};

/// Inputs and `/clock`: best effort, the newest sample (matches reliable and best-effort
/// publishers alike, as rclcpp's SensorDataQoS and ClockQoS do).
pub(super) const SENSOR: QosProfile = QosProfile::subscription_default();

/// `/tf_static` as tf2_ros's listener takes it: reliable, transient local (robot_state_publisher
/// sends it once, latched), depth 100.
pub(super) const TF_STATIC: QosProfile = QosProfile { history: History::KeepLast { depth: 100 }, ..LATCHED };

/// `/tf` as tf2_ros's listener takes it: reliable, volatile, depth 100.
pub(super) const TF: QosProfile = QosProfile { history: History::KeepLast { depth: 100 }, ..QosProfile::publisher_default() };

/// `/diagnostics` as rclcpp publishes it: reliable, volatile, depth 10.
pub(super) const DIAGNOSTICS: QosProfile = QosProfile { history: History::KeepLast { depth: 10 }, ..QosProfile::publisher_default() };

pub(super) fn topic<M: RosMessage>(node: &Node, name: &str, qos: &QosProfile) -> Result<ros2_client::dds::rustdds::Topic, NodeError> {
    typed_topic(node, name, M::type_parts(), qos)
}

/// The topic `name` of the message type (`pkg`, `Type`), also for types that are not our own.
pub(super) fn typed_topic(
    node: &Node,
    name: &str,
    (pkg, ty): (&str, &str),
    qos: &QosProfile,
) -> Result<ros2_client::dds::rustdds::Topic, NodeError> {
    let ros_name = Name::parse(name).map_err(|e| dds(format!("topic {name}"), format!("{e:?}")))?;
    node.create_topic(&ros_name, MessageTypeName::new(pkg, ty), qos).map_err(|e| dds(format!("topic {name}"), e))
}

pub(super) fn publisher<M: RosMessage>(node: &mut Node, name: &str, qos: QosProfile) -> Result<Publisher<M>, NodeError> {
    let t = topic::<M>(node, name, &qos)?;
    node.create_publisher(&t, Some(qos)).map_err(|e| dds(format!("publisher on {name}"), e))
}

pub(super) fn subscription<M: RosMessage + 'static>(node: &mut Node, name: &str, qos: QosProfile) -> Result<Subscription<M>, NodeError> {
    let t = topic::<M>(node, name, &qos)?;
    node.create_subscription(&t, Some(qos)).map_err(|e| dds(format!("subscription to {name}"), e))
}
