//! irl_costmap: learned navigation cost maps for ROS 2.
//!
//! Data flows one way: bag/DDS -> lidar grid features -> model -> cost -> OccupancyGrid ->
//! bag/DDS. Each stage is a module of plain code; the binaries in `src/bin/` only parse
//! arguments and call into it.
//!
//! - [`msgs`]: the ROS 2 messages, CDR encoding and the schema text written into bags.
//! - [`bag`]: rosbag2 MCAP bags, read as a bounded-memory stream and written as rosbag2 does.
//! - [`grid`]: PointCloud2 -> per-cell lidar features, and those features <-> GridMap.
//! - [`progress`]: progress bars for long work.

pub mod bag;
pub mod grid;
pub mod msgs;
pub mod progress;
