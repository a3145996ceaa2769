//! The ROS 2 parameter services over DDS (`~/list_parameters`, `~/get_parameters`,
//! `~/get_parameter_types`, `~/describe_parameters`, `~/set_parameters`,
//! `~/set_parameters_atomically`), answered from a [`ParameterTable`], and each change
//! announced on `/parameter_events` as rclcpp does (what `ros2 param` tools and
//! `ParameterEventHandler`s listen to).

use super::endpoint::{answer, dds, server, typed_topic, NodeError, SERVICES};
use super::log::{warn_throttled, Throttle};
use super::parameters::{ParameterTable, Tunables};
use crate::msgs::builtin_interfaces::Time;
use ros2_client::dds::rustdds::mio1::event::Source;
use ros2_client::parameters::raw;
use ros2_client::qos::History;
use ros2_client::rcl_interfaces::*;
use ros2_client::service::{Server, ServiceMapping};
use ros2_client::{Node, Parameter, ParameterValue, Publisher, QosProfile};
use std::time::Duration;

/// The services' package.
const RCL: &str = "rcl_interfaces";

/// rclcpp's parameter events QoS: reliable, volatile, the last 1000.
const PARAMETER_EVENTS: QosProfile = QosProfile { history: History::KeepLast { depth: 1000 }, ..SERVICES };

const WARN_EVERY: Duration = Duration::from_secs(5);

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

impl ParameterServices {
    pub fn create(node: &mut Node, fq_name: &str, mapping: ServiceMapping) -> Result<ParameterServices, NodeError> {
        let events_topic = typed_topic(node, "/parameter_events", ("rcl_interfaces", "ParameterEvent"), &PARAMETER_EVENTS)?;
        Ok(ParameterServices {
            fq_name: fq_name.into(),
            events: node.create_publisher(&events_topic, Some(PARAMETER_EVENTS)).map_err(|e| dds("publisher on /parameter_events", e))?,
            list: server(node, mapping, fq_name, "list_parameters", RCL, "ListParameters")?,
            get: server(node, mapping, fq_name, "get_parameters", RCL, "GetParameters")?,
            types: server(node, mapping, fq_name, "get_parameter_types", RCL, "GetParameterTypes")?,
            describe: server(node, mapping, fq_name, "describe_parameters", RCL, "DescribeParameters")?,
            set: server(node, mapping, fq_name, "set_parameters", RCL, "SetParameters")?,
            set_atomically: server(node, mapping, fq_name, "set_parameters_atomically", RCL, "SetParametersAtomically")?,
        })
    }

    /// Every server, for the poll.
    pub fn sources(&mut self) -> Vec<&mut dyn Source> {
        vec![&mut self.list, &mut self.get, &mut self.types, &mut self.describe, &mut self.set, &mut self.set_atomically]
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
