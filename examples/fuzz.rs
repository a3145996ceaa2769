//! Long fuzz campaigns (issue #66; `scripts/fuzz.sh` runs every target):
//!   cargo run --release --example fuzz -- --seconds 60 [--seed 1] [TARGET ...]
//! A crashing input is written to `fuzz/corpus/TARGET/crash-HASH` (replayed by `cargo test`
//! once fixed); one line of figures per target goes to stdout as a Markdown table row.

#[path = "../tests/fuzz/mod.rs"]
mod fuzz;

use clap::Parser;
use fuzz::targets::TARGETS;
use std::hash::{Hash, Hasher};
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOCATOR: fuzz::Counting = fuzz::Counting;

#[derive(Parser)]
struct Args {
    /// Seconds per target.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Run these files through the (one) target instead, saying what each does.
    #[arg(long, num_args = 1..)]
    replay: Vec<std::path::PathBuf>,
    /// Targets to run (all by default).
    targets: Vec<String>,
}

fn main() {
    let args = Args::parse();
    let unknown: Vec<&String> = args.targets.iter().filter(|t| !TARGETS.iter().any(|target| target.name == t.as_str())).collect();
    if !unknown.is_empty() {
        let known: Vec<&str> = TARGETS.iter().map(|t| t.name).collect();
        eprintln!("fuzz: unknown targets {unknown:?}; the targets are {known:?}");
        std::process::exit(2);
    }
    fuzz::quiet_panics();
    if !args.replay.is_empty() {
        let [name] = args.targets.as_slice() else {
            eprintln!("fuzz: --replay needs one target");
            std::process::exit(2);
        };
        let target = TARGETS.iter().find(|t| t.name == name).expect("checked above");
        for file in &args.replay {
            let (outcome, growth) = fuzz::run(target, &std::fs::read(file).expect("a readable file"));
            println!("{}: {outcome:?}, {:.1} MiB beyond the live", file.display(), growth as f64 / (1 << 20) as f64);
        }
        return;
    }
    println!("| target | inputs tried | per second | refused | crashes | peak allocation beyond the live (MiB) |");
    println!("|---|---|---|---|---|---|");
    let mut crashed = false;
    for target in TARGETS.iter().filter(|t| args.targets.is_empty() || args.targets.iter().any(|n| n == t.name)) {
        let until = Instant::now() + Duration::from_secs_f64(args.seconds);
        let found = fuzz::campaign(target, args.seed, u64::MAX, Some(until));
        for (input, how) in &found.crashes {
            let mut hasher = std::collections::hash_map::DefaultHasher::new();
            input.hash(&mut hasher);
            let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target.name);
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("crash-{:016x}", hasher.finish()));
            std::fs::write(&file, input).unwrap();
            eprintln!("fuzz: {}: {how:?}: {}", target.name, file.display());
            crashed = true;
        }
        println!(
            "| {} | {} | {:.0} | {:.1} % | {} | {:.1} |",
            target.name,
            found.tried,
            found.tried as f64 / found.elapsed.as_secs_f64(),
            100.0 * found.refused as f64 / found.tried.max(1) as f64,
            found.crashes.len(),
            found.peak_growth as f64 / (1 << 20) as f64
        );
    }
    if crashed {
        std::process::exit(1);
    }
}
