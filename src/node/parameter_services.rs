//! The ROS 2 parameter services over DDS (`~/list_parameters`, `~/get_parameters`,
//! `~/get_parameter_types`, `~/describe_parameters`, `~/set_parameters`,
//! `~/set_parameters_atomically`), answered from a [`ParameterTable`], and each change
//! announced on `/parameter_events` as rclcpp does (what `ros2 param` tools and
//! `ParameterEventHandler`s listen to).
//!
//! A DDS service is a request and a reply topic; how a reply names its request differs by
//! vendor (ros2-client's service mappings): Fast DDS (and Connext) carry the request's identity
//! in the sample's metadata (`Enhanced`), rmw_cyclonedds in a header before the payload
//! (`Cyclone`). A server speaks one of them, so the node picks it from `RMW_IMPLEMENTATION`,
//! the variable a ROS 2 system sets for all its nodes (unset: Fast DDS, ROS 2's default).

use super::endpoint::{dds, typed_topic, NodeError};
use super::log::{warn_throttled, Throttle};
use super::parameters::{ParameterTable, Tunables};
use crate::msgs::builtin_interfaces::Time;
use ros2_client::dds::rustdds::mio1::{Interest, Registry, Token};
use ros2_client::parameters::raw;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::rcl_interfaces::*;
use ros2_client::service::{Server, ServiceMapping};
use ros2_client::{Message, Name, Node, Parameter, ParameterValue, Publisher, QosProfile, ServiceTypeName};
use std::time::Duration;

/// rclcpp's services QoS: reliable, volatile, the last 10.
const SERVICES: QosProfile = QosProfile {
    reliability: Reliability::Reliable { when_full: WhenFull::DEFAULT },
    durability: Durability::Volatile,
    history: History::KeepLast { depth: 10 },
    ..QosProfile::publisher_default()
};

/// rclcpp's parameter events QoS: reliable, volatile, the last 1000.
const PARAMETER_EVENTS: QosProfile = QosProfile { history: History::KeepLast { depth: 1000 }, ..SERVICES };

const WARN_EVERY: Duration = Duration::from_secs(5);

/// The service mapping of the RMW named by `RMW_IMPLEMENTATION`.
pub fn service_mapping(rmw: Option<&str>) -> Result<ServiceMapping, NodeError> {
    match rmw.map(str::trim).unwrap_or_default() {
        "" | "rmw_fastrtps_cpp" | "rmw_fastrtps_dynamic_cpp" | "rmw_connextdds" => Ok(ServiceMapping::Enhanced),
        "rmw_cyclonedds_cpp" => Ok(ServiceMapping::Cyclone),
        other => Err(NodeError::Rmw(other.into())),
    }
}

/// The six parameter servers of one node and its `/parameter_events` publisher.
pub struct ParameterServices {
    fq_name: String,
    events: Publisher<raw::ParameterEvent>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    get: Server<GetParametersRequest, GetParametersResponse>,
    types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
}

fn server<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut Node,
    mapping: ServiceMapping,
    fq_name: &str,
    service: &str,
    type_name: &str,
) -> Result<Server<Req, Resp>, NodeError> {
    let what = || format!("service {fq_name}/{service}");
    let name = Name::new(fq_name, service).map_err(|e| dds(what(), format!("{e:?}")))?;
    node.create_server(mapping, &name, &ServiceTypeName::new("rcl_interfaces", type_name), SERVICES, SERVICES).map_err(|e| dds(what(), e))
}

impl ParameterServices {
    pub fn create(node: &mut Node, fq_name: &str, mapping: ServiceMapping) -> Result<ParameterServices, NodeError> {
        let events_topic = typed_topic(node, "/parameter_events", ("rcl_interfaces", "ParameterEvent"), &PARAMETER_EVENTS)?;
        Ok(ParameterServices {
            fq_name: fq_name.into(),
            events: node.create_publisher(&events_topic, Some(PARAMETER_EVENTS)).map_err(|e| dds("publisher on /parameter_events", e))?,
            list: server(node, mapping, fq_name, "list_parameters", "ListParameters")?,
            get: server(node, mapping, fq_name, "get_parameters", "GetParameters")?,
            types: server(node, mapping, fq_name, "get_parameter_types", "GetParameterTypes")?,
            describe: server(node, mapping, fq_name, "describe_parameters", "DescribeParameters")?,
            set: server(node, mapping, fq_name, "set_parameters", "SetParameters")?,
            set_atomically: server(node, mapping, fq_name, "set_parameters_atomically", "SetParametersAtomically")?,
        })
    }

    /// Wakes the poll with `token` on every request.
    pub fn register(&mut self, registry: &Registry, token: Token) -> std::io::Result<()> {
        registry.register(&mut self.list, token, Interest::READABLE)?;
        registry.register(&mut self.get, token, Interest::READABLE)?;
        registry.register(&mut self.types, token, Interest::READABLE)?;
        registry.register(&mut self.describe, token, Interest::READABLE)?;
        registry.register(&mut self.set, token, Interest::READABLE)?;
        registry.register(&mut self.set_atomically, token, Interest::READABLE)
    }

    /// Answers every waiting request; a change is published as a `ParameterEvent` stamped
    /// `now`. Returns the settings if a request changed them.
    pub fn serve(&self, table: &mut ParameterTable, throttle: &Throttle, now: Time) -> Option<Tunables> {
        answer(&self.list, throttle, |r| ListParametersResponse { result: table.list(&r.prefixes, r.depth) });
        answer(&self.get, throttle, |r| GetParametersResponse { values: table.get(&r.names) });
        answer(&self.types, throttle, |r| GetParameterTypesResponse { values: table.types(&r.names) });
        answer(&self.describe, throttle, |r| DescribeParametersResponse { values: table.describe(&r.names) });
        let mut changed = None;
        // One by one, each with its own result and event (rclcpp's SetParameters).
        answer(&self.set, throttle, |r| SetParametersResponse {
            results: r.parameter.into_iter().map(|p| outcome(self.set(table, vec![p.into()], now, throttle), &mut changed)).collect(),
        });
        answer(&self.set_atomically, throttle, |r| SetParametersAtomicallyResponse {
            result: outcome(self.set(table, r.parameter.into_iter().map(Parameter::from).collect(), now, throttle), &mut changed),
        });
        changed
    }

    /// Sets `changes`, logs what happened and publishes what changed.
    fn set(&self, table: &mut ParameterTable, changes: Vec<Parameter>, now: Time, throttle: &Throttle) -> Result<Tunables, String> {
        let names: Vec<&str> = changes.iter().map(|p| p.name.as_str()).collect();
        let result = table.set(&changes);
        match &result {
            Ok(_) => {
                log::info!(
                    "parameters set: {}",
                    changes.iter().map(|p| format!("{} = {}", p.name, shown(&p.value))).collect::<Vec<_>>().join(", ")
                );
                let event = raw::ParameterEvent {
                    stamp: ros2_client::builtin_interfaces::Time::new(now.sec, now.nanosec),
                    node: self.fq_name.clone(),
                    new_parameters: Vec::new(),
                    changed_parameters: changes.into_iter().map(raw::Parameter::from).collect(),
                    deleted_parameters: Vec::new(),
                };
                if let Err(e) = self.events.publish(event) {
                    warn_throttled!(throttle, "parameter_events", WARN_EVERY, "could not publish a parameter event: {e:?}");
                }
            }
            Err(why) => log::warn!("refused to set {}: {why}", names.join(", ")),
        }
        result
    }
}

/// A value as `ros2 param get` prints it.
fn shown(value: &ParameterValue) -> String {
    match value {
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(d) => d.to_string(),
        ParameterValue::String(s) => s.clone(),
        other => format!("{other:?}"),
    }
}

fn outcome(result: Result<Tunables, String>, changed: &mut Option<Tunables>) -> raw::SetParametersResult {
    match result {
        Ok(t) => {
            *changed = Some(t);
            raw::SetParametersResult { successful: true, reason: String::new() }
        }
        Err(reason) => raw::SetParametersResult { successful: false, reason },
    }
}

/// Answers the requests waiting at `server` (bounded, so that a flood cannot stall the node).
fn answer<Req: Message + 'static, Resp: Message + 'static>(
    server: &Server<Req, Resp>,
    throttle: &Throttle,
    mut respond: impl FnMut(Req) -> Resp,
) {
    for _ in 0..100 {
        match server.receive_request() {
            Ok(Some((id, request))) => {
                if let Err(e) = server.send_response(id, respond(request)) {
                    warn_throttled!(throttle, "parameter_reply", WARN_EVERY, "could not answer a parameter request: {e:?}");
                }
            }
            Ok(None) => return,
            Err(e) => warn_throttled!(throttle, "parameter_request", WARN_EVERY, "dropped a parameter request that does not decode: {e:?}"),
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
