//! The node as a managed (lifecycle) node, with `lifecycle: true`: the state machine of
//! rcl_lifecycle's default (the one every rclcpp_lifecycle node and Nav2's lifecycle manager
//! speak), its services (`~/change_state`, `~/get_state`, `~/get_available_states`,
//! `~/get_available_transitions`, `~/get_transition_graph`), `~/transition_event`, and the bond
//! heartbeat Nav2's lifecycle manager waits for after activating a node (docs/node.md, "A
//! managed node").
//!
//! [`Machine`] is plain code: which transitions each state offers and where each leads. The DDS
//! loop ([`super::dds`]) does the work a transition stands for (configure loads the model and
//! opens the topics, activate starts publishing, deactivate stops, cleanup closes them) and tells
//! the machine how it went.

use super::endpoint::{answer, dds, publisher, server, NodeError};
use super::log::Throttle;
use crate::msgs::bond::Status;
use crate::msgs::builtin_interfaces::Time;
use crate::msgs::lifecycle_msgs::{State, Transition, TransitionDescription, TransitionEvent};
use crate::msgs::std_msgs::Header;
use ros2_client::dds::rustdds::mio1::event::Source;
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::service::{Server, ServiceMapping};
use ros2_client::{Message, Node, Publisher, QosProfile};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// The primary and the transition states, by their `lifecycle_msgs/State` ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LifecycleState {
    Unknown = 0,
    Unconfigured = 1,
    Inactive = 2,
    Active = 3,
    Finalized = 4,
    Configuring = 10,
    CleaningUp = 11,
    ShuttingDown = 12,
    Activating = 13,
    Deactivating = 14,
    ErrorProcessing = 15,
}

use LifecycleState::*;

impl LifecycleState {
    /// Every state, in the order rcl_lifecycle registers them (`get_available_states`).
    pub const ALL: [LifecycleState; 11] = [
        Unknown,
        Unconfigured,
        Inactive,
        Active,
        Finalized,
        Configuring,
        CleaningUp,
        ShuttingDown,
        Activating,
        Deactivating,
        ErrorProcessing,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Unknown => "unknown",
            Unconfigured => "unconfigured",
            Inactive => "inactive",
            Active => "active",
            Finalized => "finalized",
            Configuring => "configuring",
            CleaningUp => "cleaningup",
            ShuttingDown => "shuttingdown",
            Activating => "activating",
            Deactivating => "deactivating",
            ErrorProcessing => "errorprocessing",
        }
    }

    pub fn msg(self) -> State {
        State { id: self as u8, label: self.label().into() }
    }
}

/// One edge of the state machine: a transition's id and label, and the states it joins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    pub id: u8,
    pub label: &'static str,
    pub start: LifecycleState,
    pub goal: LifecycleState,
}

impl Edge {
    pub fn description(&self) -> TransitionDescription {
        TransitionDescription {
            transition: Transition { id: self.id, label: self.label.into() },
            start_state: self.start.msg(),
            goal_state: self.goal.msg(),
        }
    }
}

const fn edge(id: u8, label: &'static str, start: LifecycleState, goal: LifecycleState) -> Edge {
    Edge { id, label, start, goal }
}

/// rcl_lifecycle's default state machine, in its order (`get_transition_graph`): each request
/// leads into a transition state, and the node's work there leads on by its outcome.
pub const EDGES: [Edge; 25] = [
    edge(1, "configure", Unconfigured, Configuring),
    edge(10, "transition_success", Configuring, Inactive),
    edge(11, "transition_failure", Configuring, Unconfigured),
    edge(12, "transition_error", Configuring, ErrorProcessing),
    edge(2, "cleanup", Inactive, CleaningUp),
    edge(20, "transition_success", CleaningUp, Unconfigured),
    edge(21, "transition_failure", CleaningUp, Inactive),
    edge(22, "transition_error", CleaningUp, ErrorProcessing),
    edge(3, "activate", Inactive, Activating),
    edge(30, "transition_success", Activating, Active),
    edge(31, "transition_failure", Activating, Inactive),
    edge(32, "transition_error", Activating, ErrorProcessing),
    edge(4, "deactivate", Active, Deactivating),
    edge(40, "transition_success", Deactivating, Inactive),
    edge(41, "transition_failure", Deactivating, Active),
    edge(42, "transition_error", Deactivating, ErrorProcessing),
    edge(5, "shutdown", Unconfigured, ShuttingDown),
    edge(6, "shutdown", Inactive, ShuttingDown),
    edge(7, "shutdown", Active, ShuttingDown),
    edge(50, "transition_success", ShuttingDown, Finalized),
    edge(51, "transition_failure", ShuttingDown, Finalized),
    edge(52, "transition_error", ShuttingDown, ErrorProcessing),
    edge(60, "transition_success", ErrorProcessing, Unconfigured),
    edge(61, "transition_failure", ErrorProcessing, Finalized),
    edge(62, "transition_error", ErrorProcessing, Finalized),
];

/// How the node's work in a transition state went (rclcpp's `CallbackReturn`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Done: on to the goal state.
    Success,
    /// Not done, nothing broken: back to where it started (a configure whose model does not load).
    Failure,
    /// Broken: to error processing, which cleans up.
    Error,
}

/// The state of a managed node and the transitions it may take.
#[derive(Debug)]
pub struct Machine {
    state: LifecycleState,
}

impl Default for Machine {
    /// A node starts unconfigured (rcl_lifecycle's `create` transition taken).
    fn default() -> Self {
        Machine { state: Unconfigured }
    }
}

impl Machine {
    pub fn state(&self) -> LifecycleState {
        self.state
    }

    /// The transitions a request may ask from the current state.
    pub fn available(&self) -> Vec<TransitionDescription> {
        EDGES.iter().filter(|e| e.start == self.state && !is_outcome(e)).map(Edge::description).collect()
    }

    /// Takes the requested transition (by its label if it has one, as rclcpp looks it up, else
    /// by its id) into its transition state; the edge taken says which work to do there.
    pub fn request(&mut self, transition: &Transition) -> Result<Edge, String> {
        let offered = |e: &&Edge| e.start == self.state && !is_outcome(e);
        let found = match transition.label.as_str() {
            "" => EDGES.iter().filter(offered).find(|e| e.id == transition.id),
            label => EDGES.iter().filter(offered).find(|e| e.label == label),
        };
        let edge = *found.ok_or_else(|| {
            let asked = if transition.label.is_empty() { format!("id {}", transition.id) } else { format!("`{}`", transition.label) };
            let offered: Vec<String> = self.available().iter().map(|d| d.transition.label.clone()).collect();
            format!("no transition {asked} from {}: it offers {}", self.state.label(), offered.join(", "))
        })?;
        self.state = edge.goal;
        Ok(edge)
    }

    /// Leaves the transition state by the work's outcome.
    pub fn finish(&mut self, outcome: Outcome) -> Edge {
        let label = match outcome {
            Outcome::Success => "transition_success",
            Outcome::Failure => "transition_failure",
            Outcome::Error => "transition_error",
        };
        let edge =
            *EDGES.iter().find(|e| e.start == self.state && e.label == label).expect("every transition state has an edge for each outcome");
        self.state = edge.goal;
        edge
    }
}

fn is_outcome(edge: &Edge) -> bool {
    edge.id >= 10
}

/// `lifecycle_msgs/srv/ChangeState`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    pub transition: Transition,
}
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    pub success: bool,
}

/// The request of `GetState`, `GetAvailableStates` and `GetAvailableTransitions`: an IDL
/// struct may not be empty, so rosidl gives it one byte.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EmptyRequest {
    pub structure_needs_at_least_one_member: u8,
}
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GetStateResponse {
    pub current_state: State,
}
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    pub available_states: Vec<State>,
}
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    pub available_transitions: Vec<TransitionDescription>,
}

impl Message for ChangeStateRequest {}
impl Message for ChangeStateResponse {}
impl Message for EmptyRequest {}
impl Message for GetStateResponse {}
impl Message for GetAvailableStatesResponse {}
impl Message for GetAvailableTransitionsResponse {}

/// rcl_lifecycle's `~/transition_event` publisher: rcl's default, reliable, volatile, the last 10.
const TRANSITION_EVENTS: QosProfile = QosProfile {
    reliability: Reliability::Reliable { when_full: WhenFull::DEFAULT },
    durability: Durability::Volatile,
    history: History::KeepLast { depth: 10 },
    ..QosProfile::publisher_default()
};

/// bondcpp's publisher: reliable, volatile, the last 5.
const BOND: QosProfile = QosProfile { history: History::KeepLast { depth: 5 }, ..TRANSITION_EVENTS };

/// Nav2's managed nodes' heartbeat: every 0.1 s, broken after 4 s without one (nav2_util's
/// LifecycleNode and the lifecycle manager's `bond_timeout` default).
const BOND_PERIOD: Duration = Duration::from_millis(100);
const BOND_TIMEOUT: f32 = 4.0;

/// The lifecycle servers of one node, its transition events and its bond.
pub struct LifecycleServices {
    change_state: Server<ChangeStateRequest, ChangeStateResponse>,
    get_state: Server<EmptyRequest, GetStateResponse>,
    available_states: Server<EmptyRequest, GetAvailableStatesResponse>,
    available_transitions: Server<EmptyRequest, GetAvailableTransitionsResponse>,
    transition_graph: Server<EmptyRequest, GetAvailableTransitionsResponse>,
    events: Publisher<TransitionEvent>,
    bond: Publisher<Status>,
    /// The bond's name (the node's name) and this side's id in it.
    bond_id: String,
    instance_id: String,
    next_heartbeat: Option<Instant>,
}

const PKG: &str = "lifecycle_msgs";

impl LifecycleServices {
    /// The servers under `fq_name`, the events on `events_topic` and the bond on `bond_topic`
    /// (the node's `~/transition_event` and `bond`, resolved).
    pub fn create(
        node: &mut Node,
        mapping: ServiceMapping,
        (fq_name, name): (&str, &str),
        events_topic: &str,
        bond_topic: &str,
    ) -> Result<LifecycleServices, NodeError> {
        Ok(LifecycleServices {
            change_state: server(node, mapping, fq_name, "change_state", PKG, "ChangeState")?,
            get_state: server(node, mapping, fq_name, "get_state", PKG, "GetState")?,
            available_states: server(node, mapping, fq_name, "get_available_states", PKG, "GetAvailableStates")?,
            available_transitions: server(node, mapping, fq_name, "get_available_transitions", PKG, "GetAvailableTransitions")?,
            transition_graph: server(node, mapping, fq_name, "get_transition_graph", PKG, "GetAvailableTransitions")?,
            events: publisher(node, events_topic, TRANSITION_EVENTS)?,
            bond: publisher(node, bond_topic, BOND)?,
            bond_id: name.into(),
            instance_id: instance_id(),
            next_heartbeat: None,
        })
    }

    /// Every server, for the poll.
    pub fn sources(&mut self) -> Vec<&mut dyn Source> {
        vec![
            &mut self.change_state,
            &mut self.get_state,
            &mut self.available_states,
            &mut self.available_transitions,
            &mut self.transition_graph,
        ]
    }

    /// Answers every waiting request: `change` does the work of a transition state and says
    /// how it went. Each edge taken is published on `~/transition_event`, stamped `now`.
    pub fn serve(
        &self,
        machine: &mut Machine,
        throttle: &Throttle,
        now: impl Fn() -> Time,
        mut change: impl FnMut(Edge) -> Outcome,
    ) -> Result<(), NodeError> {
        let mut failed = None;
        answer(&self.change_state, throttle, |request| {
            let success = match machine.request(&request.transition) {
                Ok(taken) => {
                    log::info!("lifecycle: {} -> {}", taken.label, taken.goal.label());
                    self.publish(&taken, &now, &mut failed);
                    // As rclcpp: the request succeeds if the work of its transition did.
                    let outcome = change(taken);
                    let mut done = machine.finish(outcome);
                    self.publish(&done, &now, &mut failed);
                    // Error processing: the work of a cleanup, then unconfigured (or finalized).
                    if done.goal == ErrorProcessing {
                        done = machine.finish(change(done));
                        self.publish(&done, &now, &mut failed);
                    }
                    log::info!("lifecycle: now {}", done.goal.label());
                    outcome == Outcome::Success
                }
                Err(why) => {
                    log::warn!("lifecycle: refused: {why}");
                    false
                }
            };
            ChangeStateResponse { success }
        });
        answer(&self.get_state, throttle, |_| GetStateResponse { current_state: machine.state().msg() });
        answer(&self.available_states, throttle, |_| GetAvailableStatesResponse {
            available_states: LifecycleState::ALL.iter().map(|s| s.msg()).collect(),
        });
        answer(&self.available_transitions, throttle, |_| GetAvailableTransitionsResponse { available_transitions: machine.available() });
        answer(&self.transition_graph, throttle, |_| GetAvailableTransitionsResponse {
            available_transitions: EDGES.iter().map(Edge::description).collect(),
        });
        failed.map_or(Ok(()), Err)
    }

    fn publish(&self, edge: &Edge, now: &impl Fn() -> Time, failed: &mut Option<NodeError>) {
        let t = now();
        let event = TransitionEvent {
            timestamp: (t.sec.max(0) as u64) * 1_000_000_000 + t.nanosec as u64,
            transition: Transition { id: edge.id, label: edge.label.into() },
            start_state: edge.start.msg(),
            goal_state: edge.goal.msg(),
        };
        if let Err(e) = self.events.publish(event) {
            failed.get_or_insert(dds("publishing on ~/transition_event", e));
        }
    }

    /// While `active`, a heartbeat on the bond every [`BOND_PERIOD`]; on leaving it, one that
    /// breaks the bond (as bondcpp does when a node deactivates).
    pub fn heartbeat(&mut self, active: bool, stamp: Time) {
        let due = match self.next_heartbeat {
            None => active,
            Some(next) => !active || Instant::now() >= next,
        };
        if !due {
            return;
        }
        let status = Status {
            header: Header { stamp, frame_id: String::new() },
            id: self.bond_id.clone(),
            instance_id: self.instance_id.clone(),
            active,
            heartbeat_timeout: BOND_TIMEOUT,
            heartbeat_period: BOND_PERIOD.as_secs_f32(),
        };
        if let Err(e) = self.bond.publish(status) {
            log::warn!("could not publish on the bond: {e}");
        }
        self.next_heartbeat = active.then(|| Instant::now() + BOND_PERIOD);
    }
}

/// A random (version 4) UUID, as bondcpp names each side of a bond.
fn instance_id() -> String {
    let b: [u8; 16] = rand::random();
    let hex = |r: std::ops::Range<usize>| b[r].iter().map(|x| format!("{x:02x}")).collect::<String>();
    let (v, n) = (0x40 | (b[6] & 0x0f), 0x80 | (b[8] & 0x3f));
    format!("{}-{}-{v:02x}{}-{n:02x}{}-{}", hex(0..4), hex(4..6), hex(7..8), hex(9..10), hex(10..16))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ask(m: &mut Machine, id: u8, label: &str) -> Result<Edge, String> {
        m.request(&Transition { id, label: label.into() })
    }

    #[test]
    fn configure_activate_deactivate_cleanup_shutdown_as_nav2s_manager_drives_them() {
        let mut m = Machine::default();
        assert_eq!(m.state(), Unconfigured);
        let offered = |m: &Machine| m.available().iter().map(|d| (d.transition.id, d.transition.label.clone())).collect::<Vec<_>>();
        assert_eq!(offered(&m), [(1, "configure".to_string()), (5, "shutdown".to_string())]);
        assert_eq!(ask(&mut m, 1, "").unwrap().goal, Configuring);
        assert_eq!(m.finish(Outcome::Success).goal, Inactive);
        assert_eq!(offered(&m).iter().map(|(id, _)| *id).collect::<Vec<_>>(), [2, 3, 6]);
        assert_eq!(ask(&mut m, 0, "activate").unwrap().id, 3, "by label, as rclcpp looks a labelled request up");
        assert_eq!(m.finish(Outcome::Success).goal, Active);
        assert_eq!(offered(&m).iter().map(|(id, _)| *id).collect::<Vec<_>>(), [4, 7]);
        assert_eq!((ask(&mut m, 4, "").unwrap().goal, m.finish(Outcome::Success).goal), (Deactivating, Inactive));
        assert_eq!((ask(&mut m, 2, "").unwrap().goal, m.finish(Outcome::Success).goal), (CleaningUp, Unconfigured));
        assert_eq!((ask(&mut m, 5, "shutdown").unwrap().id, m.finish(Outcome::Success).goal), (5, Finalized));
        assert!(m.available().is_empty());
        let refused = ask(&mut m, 1, "").unwrap_err();
        assert!(refused.contains("from finalized"), "{refused}");
    }

    #[test]
    fn a_failed_configure_stays_unconfigured_and_an_error_goes_through_error_processing() {
        let mut m = Machine::default();
        ask(&mut m, 1, "").unwrap();
        assert_eq!(m.finish(Outcome::Failure), edge(11, "transition_failure", Configuring, Unconfigured));
        ask(&mut m, 1, "").unwrap();
        assert_eq!(m.finish(Outcome::Error).goal, ErrorProcessing);
        assert_eq!(m.finish(Outcome::Success).goal, Unconfigured);
    }

    #[test]
    fn a_transition_the_state_does_not_offer_is_refused_and_changes_nothing() {
        let mut m = Machine::default();
        let why = ask(&mut m, 3, "").unwrap_err();
        assert_eq!(why, "no transition id 3 from unconfigured: it offers configure, shutdown");
        assert!(ask(&mut m, 0, "transition_success").is_err(), "outcomes are the node's, not a request's");
        assert_eq!(m.state(), Unconfigured);
    }

    #[test]
    fn the_graph_has_every_outcome_of_every_transition_state() {
        for s in [Configuring, CleaningUp, Activating, Deactivating, ShuttingDown, ErrorProcessing] {
            let out: Vec<&str> = EDGES.iter().filter(|e| e.start == s).map(|e| e.label).collect();
            assert_eq!(out, ["transition_success", "transition_failure", "transition_error"], "{s:?}");
        }
        assert!(EDGES.iter().all(|e| LifecycleState::ALL.contains(&e.start) && LifecycleState::ALL.contains(&e.goal)));
    }

    #[test]
    fn an_instance_id_is_a_version_4_uuid() {
        let id = instance_id();
        let parts: Vec<&str> = id.split('-').collect();
        assert_eq!(parts.iter().map(|p| p.len()).collect::<Vec<_>>(), [8, 4, 4, 4, 12], "{id}");
        assert!(parts[2].starts_with('4') && "89ab".contains(&parts[3][..1]), "{id}");
        assert_ne!(id, instance_id());
    }
}
