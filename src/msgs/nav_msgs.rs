//! `nav_msgs`: the published cost map, odometry (the demonstrations) and paths.
use super::builtin_interfaces::Time;
use super::geometry_msgs::{Pose, PoseStamped, PoseWithCovariance, TwistWithCovariance};
use super::std_msgs::Header;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetaData {
    pub map_load_time: Time,
    pub resolution: f32,
    pub width: u32,
    pub height: u32,
    pub origin: Pose,
}

/// Row-major occupancy (0..100, -1 unknown); cell (0,0) is the corner at `info.origin`.
/// The cell values of an [`OccupancyGrid`], named once (as Nav2's `cost_values.hpp` names
/// its own): the node publishes [`LETHAL`] at its threshold, graded values up to
/// [`MAX_GRADED`] below it, [`UNKNOWN`] where it cannot tell; the simulator's ground truth is
/// [`LETHAL`] or [`FREE`].
pub mod occupancy {
    /// An obstacle: no plan may cross it.
    pub const LETHAL: i8 = 100;
    /// Free ground, at or below the free level.
    pub const FREE: i8 = 0;
    /// The costliest value that is not lethal: graded costs spread over `FREE..=MAX_GRADED`.
    pub const MAX_GRADED: i8 = 98;
    /// Never observed and beyond the trust radius (or outside the world).
    pub const UNKNOWN: i8 = -1;
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    pub header: Header,
    pub info: MapMetaData,
    #[serde(with = "super::cdr::i8_block")]
    pub data: Vec<i8>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    pub header: Header,
    pub poses: Vec<PoseStamped>,
}

super::ros_message!("nav_msgs", MapMetaData, OccupancyGrid, Odometry, Path);
