//! irl_costmap: learned navigation cost maps for ROS 2.
//!
//! Data flows one way: bag/DDS -> lidar grid features -> model -> cost -> OccupancyGrid ->
//! bag/DDS. Each stage is a module of plain code; the binaries in `src/bin/` only parse
//! arguments and call into it.
//!
//! The online half, what the node runs:
//! - [`msgs`]: the ROS 2 messages, their cell values, CDR encoding and the schema text
//!   written into bags.
//! - [`bag`]: rosbag2 MCAP bags, read as a bounded-memory stream and written as rosbag2 does.
//! - [`grid`]: PointCloud2 -> per-cell lidar features (accumulated with odometry), and those
//!   features <-> GridMap.
//! - [`prior`]: the manual cost function (the human prior).
//! - [`model`]: the MS-FCN in burn, its plain-Rust passes and the model file.
//! - [`pipeline`]: one frame in, its cost maps out: features, costs (model or prior),
//!   OccupancyGrid / Nav2 Costmap with the input's stamp and frame.
//! - [`node`]: the ROS 2 node (DDS, `--ros-args`, parameters, sim time, diagnostics) and bag
//!   replay, both thin adapters around the pipeline.
//!
//! The offline half, what makes and judges the models:
//! - [`sim`]: the synthetic world, lidar and drivers that make our data set, with ground truth.
//! - [`learn`]: samples and demonstrations from bags, the MaxEnt MDP, training and calibration.
//! - [`eval`]: metrics, the comparison of models, pictures.
//!
//! Shared by both: [`params`] (ROS 2 parameter files into typed configs, and the ranges their
//! values keep), [`topics`], [`pose`], [`tf`] (frames and the transforms between them),
//! [`progress`].

pub mod bag;
pub mod eval;
mod fastmath;
pub mod files;
pub mod grid;
pub mod learn;
pub mod model;
pub mod msgs;
pub mod node;
pub mod params;
pub mod pipeline;
pub mod pose;
pub mod prior;
pub mod progress;
pub mod sim;
pub mod tf;
pub mod topics;

/// The compute device for the network: with the `wgpu` feature the GPU wgpu picks (burn's
/// wgpu runtime; `CUBECL_WGPU_DEFAULT_DEVICE` overrides), otherwise burn's pure-Rust CPU
/// backend (`flex`), the one that is usable on CPUs (its convolutions use every core).
pub fn device() -> burn::tensor::Device {
    #[cfg(feature = "wgpu")]
    let device = burn::tensor::Device::wgpu(burn::tensor::DeviceKind::DefaultDevice);
    #[cfg(not(feature = "wgpu"))]
    let device = burn::tensor::Device::flex();
    device
}

/// An error and its causes in one line, as the binaries print it. The library's errors name
/// their cause in their own message and also return it as `source()`; a cause already written
/// out is not repeated (anyhow's `{:#}` would print each twice).
pub fn error_chain(err: &(dyn std::error::Error + 'static)) -> String {
    let mut line = String::new();
    for cause in std::iter::successors(Some(err), |e| e.source()) {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_error_chain_names_each_cause_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let model = crate::model::ModelError::Io { path: "m.safetensors".into(), source: io };
        let err = anyhow::Error::new(model).context("parameter `model`");
        assert_eq!(super::error_chain(err.as_ref()), "parameter `model`: m.safetensors: no such file");
    }
}
