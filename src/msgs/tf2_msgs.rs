//! `tf2_msgs`: the transforms that `robot_state_publisher` and the drivers announce on `/tf`
//! and `/tf_static`.
use super::geometry_msgs::TransformStamped;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}

super::ros_message!("tf2_msgs", TFMessage);
