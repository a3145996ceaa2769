//! `lifecycle_msgs`: the states and transitions of a managed (lifecycle) node, as its
//! `~/transition_event` topic and its lifecycle services carry them (`node::lifecycle`).
use serde::{Deserialize, Serialize};

/// A state by its id (`State.msg`'s constants) and label.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct State {
    pub id: u8,
    pub label: String,
}

/// A transition by its id (`Transition.msg`'s constants) and label.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Transition {
    pub id: u8,
    pub label: String,
}

#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TransitionDescription {
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

/// One transition taken, on `~/transition_event`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TransitionEvent {
    /// Nanoseconds on the node's clock.
    pub timestamp: u64,
    pub transition: Transition,
    pub start_state: State,
    pub goal_state: State,
}

super::ros_message!("lifecycle_msgs", State, Transition, TransitionDescription, TransitionEvent);
