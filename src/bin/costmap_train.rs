//! costmap_train: the offline side of irl_costmap: inspect bags (and, as the project grows,
//! pretrain, refine, evaluate and report).

use clap::{Parser, Subcommand};
use irl_costmap::bag::BagReader;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(version, about = "Train and evaluate learned cost maps from rosbag2 MCAP bags")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect recorded bags.
    Bags {
        #[command(subcommand)]
        command: BagsCommand,
    },
}

#[derive(Subcommand)]
enum BagsCommand {
    /// Topics, types, message counts and time span of a bag (a rosbag2 directory or a .mcap
    /// file), from a full scan of its messages.
    Info {
        /// The bag directory (with metadata.yaml) or one .mcap file.
        bag: PathBuf,
    },
    /// Render one /lidar/grid frame as a PNG: max_z, range_z, intensity, and the ground truth
    /// (if recorded) with the path driven next and the vehicle.
    Frame {
        /// The bag directory (with metadata.yaml) or one .mcap file.
        bag: PathBuf,
        /// Which grid frame (0 = the first).
        #[arg(long, default_value_t = 0)]
        index: usize,
        /// Length of the driven path to draw (m).
        #[arg(long, default_value_t = 15.0)]
        demo_length: f32,
        /// Where to write the PNG.
        #[arg(long)]
        png: PathBuf,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // The library's errors carry their causes in one line.
            eprintln!("costmap_train: {err}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Bags { command: BagsCommand::Info { bag } } => {
            let reader = BagReader::open(&bag)?;
            let bar = irl_costmap::progress::bytes_bar("scanning");
            let info = reader
                .info(|done, total| {
                    bar.set_length(total);
                    bar.set_position(done);
                })?;
            bar.finish_and_clear();
            print!("{info}");
        }
        Command::Bags { command: BagsCommand::Frame { bag, index, demo_length, png } } => {
            let reader = BagReader::open(&bag)?;
            let picture = irl_costmap::viz::bag_frame(&reader, index, demo_length)?
                .ok_or_else(|| anyhow::anyhow!("{} has no /lidar/grid frame #{index}", bag.display()))?;
            picture.save(&png).map_err(|e| anyhow::anyhow!("{}: {e}", png.display()))?;
            println!("{}", png.display());
        }
    }
    Ok(())
}
