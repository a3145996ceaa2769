//! costmap_node: lidar grids in, navigation cost maps out, as a ROS 2 node beside a planner
//! (`costmap_node --ros-args ...`) or over a recorded bag (`costmap_node replay ...`).

use clap::Parser;
use irl_costmap::node::{self, dds, replay, ros_args};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Learned navigation cost maps for ROS 2: subscribes to lidar grids (grid_map_msgs/GridMap
/// on /lidar/grid, or sensor_msgs/PointCloud2 on /lidar/points), runs the MS-FCN model and
/// publishes nav_msgs/OccupancyGrid on ~/costmap (reliable, transient local).
///
/// ROS arguments follow `--ros-args`: `-p name:=value`, `--params-file FILE`, `-r from:=to`,
/// `-r __node:=NAME`, `-r __ns:=NS`, `--log-level LEVEL`. `costmap_node parameters` lists every
/// parameter.
#[derive(Parser)]
#[command(version, after_help = "Example: costmap_node --ros-args --params-file params/costmap_node.yaml -p use_sim_time:=true")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Runs the node's pipeline over a bag, without DDS: writes a bag with the input topic and
    /// the cost maps the node would publish, with the input's stamps.
    Replay {
        /// The bag to read (a rosbag2 directory or an .mcap file).
        #[arg(long)]
        bag: PathBuf,
        /// The bag to write (a new directory).
        #[arg(long)]
        out: PathBuf,
    },
    /// Prints every parameter with its default, the values it takes and what it does: a
    /// Markdown table, or with --yaml the complete params file (params/costmap_node.yaml).
    Parameters {
        #[arg(long)]
        yaml: bool,
    },
}

fn main() -> ExitCode {
    // Fail points exist in test builds only (a dev-dependency turns them on); there FAILPOINTS
    // sets them, e.g. `inference=panic`. A release build never reads the variable.
    let _failpoints = fail::has_failpoints().then(fail::FailScenario::setup);
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("costmap_node: {}", irl_costmap::error_chain(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let (own, ros) = ros_args::split(std::env::args_os())?;
    let configure = || node::configure(&ros, &irl_costmap::device());
    match Cli::parse_from(own).command {
        None => {
            let shutdown = Arc::new(AtomicBool::new(false));
            let flag = shutdown.clone();
            ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))?;
            let log_level = ros.log_level.unwrap_or(ros_args::LogLevel::Info);
            let named = node::read_params(&ros)?;
            if named.params.lifecycle {
                dds::run_managed(&ros, &irl_costmap::device(), named, log_level, shutdown)?;
            } else {
                dds::run(configure()?, log_level, shutdown)?;
            }
        }
        Some(Command::Replay { bag, out }) => {
            let mut configured = configure()?;
            for warning in &configured.warnings {
                eprintln!("costmap_node: warning: {warning}");
            }
            let bar = irl_costmap::progress::count_bar(0, "replaying");
            let summary = replay::replay(&mut configured, &bag, &out, |done, total| {
                bar.set_length(total);
                bar.set_position(done);
            })?;
            bar.finish_and_clear();
            for why in &summary.dropped {
                eprintln!("costmap_node: dropped {why}");
            }
            if summary.time_jumps > 0 {
                eprintln!("costmap_node: time went back {} times; the histories were cleared each time", summary.time_jumps);
            }
            println!(
                "{}: {} frames of {} -> {} cost maps on {} ({} dropped)",
                out.display(),
                summary.frames,
                summary.input_topic,
                summary.published,
                summary.costmap_topic,
                summary.dropped.len()
            );
        }
        Some(Command::Parameters { yaml: true }) => print!("{}", node::parameters::params_file("models/shipped.safetensors")),
        Some(Command::Parameters { yaml: false }) => print!("{}", node::parameters::markdown_table()),
    }
    Ok(())
}
