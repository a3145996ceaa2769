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
    }
    Ok(())
}
