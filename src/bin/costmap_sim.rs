//! costmap_sim: synthetic drives with the paper's corner cases, recorded as rosbag2 bags with
//! ground truth. One bag per driver under `--out`.

use anyhow::Context;
use clap::Parser;
use irl_costmap::params::set_from_flag;
use irl_costmap::sim::{Scene, SimConfig};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(version, about = "Simulate drives through a synthetic world and record them as rosbag2 MCAP bags")]
struct Cli {
    /// Scene preset: the city mix or one corner case.
    #[arg(long, value_enum)]
    scene: Option<Scene>,
    /// Seed of the world and the drives: the same seed gives the same bags.
    #[arg(long)]
    seed: Option<u64>,
    /// Seconds of driving per driver.
    #[arg(long)]
    duration: Option<f32>,
    /// Number of drivers, each with its own style and its own bag.
    #[arg(long)]
    drivers: Option<usize>,
    /// Grids recorded per second (a divisor of the lidar's 10 Hz; params `grid_rate`): 1 for
    /// training drives, whose samples are a second apart.
    #[arg(long, value_name = "HZ")]
    grid_rate: Option<u32>,
    /// Also record the raw point clouds on /lidar/points (about 0.5 MB a frame).
    #[arg(long)]
    points: bool,
    /// Record /lidar/points in this frame (the lidar's), its pose on the vehicle on /tf_static.
    #[arg(long, value_name = "FRAME", requires = "points")]
    sensor_frame: Option<String>,
    /// Where the lidar sits in base_link: x y z (m), roll pitch yaw (rad); params `lidar.mount`.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "ROLL", "PITCH", "YAW"])]
    sensor_pose: Option<Vec<f64>>,
    /// Directory for the bags (created; existing bags are never overwritten).
    #[arg(long)]
    out: PathBuf,
    /// Parameter file (ROS 2 layout, section `costmap_sim`); flags override it.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/params/sim.yaml"))]
    params: PathBuf,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("costmap_sim: {}", irl_costmap::error_chain(err.as_ref()));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let mut config: SimConfig = irl_costmap::params::load(&cli.params, "costmap_sim")?;
    set_from_flag(&mut config.scene, cli.scene);
    set_from_flag(&mut config.seed, cli.seed);
    set_from_flag(&mut config.duration, cli.duration);
    set_from_flag(&mut config.drivers, cli.drivers);
    set_from_flag(&mut config.grid_rate, cli.grid_rate);
    config.points |= cli.points;
    if cli.sensor_frame.is_some() {
        config.sensor_frame = cli.sensor_frame;
    }
    if let Some(pose) = cli.sensor_pose {
        config.lidar.mount = pose.try_into().expect("clap takes six values");
    }
    config.validate().map_err(anyhow::Error::msg)?;

    std::fs::create_dir_all(&cli.out).with_context(|| cli.out.display().to_string())?;
    let total = config.revolutions_per_driver() * config.drivers as u64;
    let bar = irl_costmap::progress::count_bar(total, &format!("{} seed {}", config.scene.name(), config.seed));
    let start = Instant::now();
    let bags = config.run(&cli.out, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    for bag in &bags {
        println!("{}", bag.display());
    }
    let drivers = if bags.len() == 1 { "driver" } else { "drivers" };
    let grids = config.grids_per_driver() * config.drivers as u64;
    eprintln!(
        "{total} revolutions, {grids} grids, from {} {drivers} in {secs:.1} s ({:.1} revolutions/s)",
        bags.len(),
        total as f64 / secs
    );
    Ok(())
}
