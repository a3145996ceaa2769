//! The DDS endpoints the node's topics and services are made of: the node's DDS error, its
//! domain, the QoS profiles of its topics, typed topics, publishers and subscriptions, and
//! service servers. [`super::dds`] (the node), [`super::parameter_services`] and
//! [`super::lifecycle`] build on it.
//!
//! A DDS service is a request and a reply topic; how a reply names its request differs by
//! vendor (ros2-client's service mappings): Fast DDS (and Connext) carry the request's identity
//! in the sample's metadata (`Enhanced`), rmw_cyclonedds in a header before the payload
//! (`Cyclone`). A server speaks one of them, so the node picks it from `RMW_IMPLEMENTATION`,
//! the variable a ROS 2 system sets for all its nodes (unset: Fast DDS, ROS 2's default).

use super::log::{warn_throttled, Throttle};
use crate::msgs::RosMessage;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::service::{Server, ServiceMapping};
use ros2_client::{Message, MessageTypeName, Name, Node, Publisher, QosProfile, ServiceTypeName, Subscription};
use std::time::Duration;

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

/// rclcpp's services QoS: reliable, volatile, the last 10.
pub(super) const SERVICES: QosProfile = QosProfile {
    reliability: Reliability::Reliable { when_full: WhenFull::DEFAULT },
    durability: Durability::Volatile,
    history: History::KeepLast { depth: 10 },
    ..QosProfile::publisher_default()
};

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

/// The service mapping of the RMW named by `RMW_IMPLEMENTATION`.
pub fn service_mapping(rmw: Option<&str>) -> Result<ServiceMapping, NodeError> {
    match rmw.map(str::trim).unwrap_or_default() {
        "" | "rmw_fastrtps_cpp" | "rmw_fastrtps_dynamic_cpp" | "rmw_connextdds" => Ok(ServiceMapping::Enhanced),
        "rmw_cyclonedds_cpp" => Ok(ServiceMapping::Cyclone),
        other => Err(NodeError::Rmw(other.into())),
    }
}

/// The server of the node's service `service` (`~/service`), of type `pkg/srv/type_name`.
pub(super) fn server<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut Node,
    mapping: ServiceMapping,
    fq_name: &str,
    service: &str,
    pkg: &str,
    type_name: &str,
) -> Result<Server<Req, Resp>, NodeError> {
    let what = || format!("service {fq_name}/{service}");
    let name = Name::new(fq_name, service).map_err(|e| dds(what(), format!("{e:?}")))?;
    node.create_server(mapping, &name, &ServiceTypeName::new(pkg, type_name), SERVICES, SERVICES).map_err(|e| dds(what(), e))
}

/// Answers the requests waiting at `server` (bounded, so that a flood cannot stall the node).
pub(super) fn answer<Req: Message + 'static, Resp: Message + 'static>(
    server: &Server<Req, Resp>,
    throttle: &Throttle,
    mut respond: impl FnMut(Req) -> Resp,
) {
    const WARN_EVERY: Duration = Duration::from_secs(5);
    for _ in 0..100 {
        match server.receive_request() {
            Ok(Some((id, request))) => {
                if let Err(e) = server.send_response(id, respond(request)) {
                    warn_throttled!(throttle, "service_reply", WARN_EVERY, "could not answer a service request: {e:?}");
                }
            }
            Ok(None) => return,
            Err(e) => warn_throttled!(throttle, "service_request", WARN_EVERY, "dropped a service request that does not decode: {e:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mapping_follows_the_rmw() {
        assert!(matches!(service_mapping(None), Ok(ServiceMapping::Enhanced)), "unset: Fast DDS, ROS 2's default");
        assert!(matches!(service_mapping(Some("rmw_fastrtps_cpp")), Ok(ServiceMapping::Enhanced)));
        assert!(matches!(service_mapping(Some("rmw_cyclonedds_cpp")), Ok(ServiceMapping::Cyclone)));
        let err = service_mapping(Some("rmw_zenoh_cpp")).err().unwrap().to_string();
        assert!(err.contains("rmw_zenoh_cpp") && err.contains("rmw_cyclonedds_cpp"), "{err}");
    }
}
