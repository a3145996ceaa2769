//! `rosgraph_msgs`: the simulation clock on `/clock`.
use super::builtin_interfaces::Time;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}

super::ros_message!("rosgraph_msgs", Clock);
