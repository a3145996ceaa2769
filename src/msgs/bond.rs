//! `bond`: the heartbeat a managed node and its lifecycle manager exchange on `bond`, so that
//! each learns when the other is gone (Nav2's lifecycle manager waits for it after activating a
//! node; `node::lifecycle` sends it).
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Status {
    pub header: Header,
    /// The bond's name: the managed node's name (without its namespace).
    pub id: String,
    /// This side's own, unique for the life of the bond.
    pub instance_id: String,
    /// False when this side breaks the bond.
    pub active: bool,
    /// Seconds without a heartbeat after which a side takes the bond as broken.
    pub heartbeat_timeout: f32,
    /// Seconds between heartbeats.
    pub heartbeat_period: f32,
}

super::ros_message!("bond", Status);
