//! `nav2_msgs`: Nav2's raw cost map (0..252 graded, 254 lethal, 255 unknown).
use super::builtin_interfaces::Time;
use super::geometry_msgs::Pose;
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

/// The cell values of a [`Costmap`], as Nav2's `nav2_costmap_2d/cost_values.hpp` names them.
pub mod cost {
    /// An obstacle.
    pub const LETHAL_OBSTACLE: u8 = 254;
    /// Within the robot's inscribed radius of an obstacle: a planner treats it as one.
    pub const INSCRIBED_INFLATED_OBSTACLE: u8 = 253;
    /// Not known.
    pub const NO_INFORMATION: u8 = 255;
    /// The costliest value that is not an obstacle: graded costs spread over `0..=MAX_NON_OBSTACLE`.
    pub const MAX_NON_OBSTACLE: u8 = 252;
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CostmapMetaData {
    pub map_load_time: Time,
    pub update_time: Time,
    pub layer: String,
    pub resolution: f32,
    pub size_x: u32,
    pub size_y: u32,
    pub origin: Pose,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Costmap {
    pub header: Header,
    pub metadata: CostmapMetaData,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

super::ros_message!("nav2_msgs", CostmapMetaData, Costmap);
