//! `grid_map_msgs`: the multi-layer lidar feature grid (see `grid::grid_map` for its index
//! convention).
use super::geometry_msgs::Pose;
use super::std_msgs::{Float32MultiArray, Header};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GridMapInfo {
    pub resolution: f64,
    pub length_x: f64,
    pub length_y: f64,
    pub pose: Pose,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GridMap {
    pub header: Header,
    pub info: GridMapInfo,
    pub layers: Vec<String>,
    pub basic_layers: Vec<String>,
    pub data: Vec<Float32MultiArray>,
    pub outer_start_index: u16,
    pub inner_start_index: u16,
}

super::ros_message!("grid_map_msgs", GridMapInfo, GridMap);
