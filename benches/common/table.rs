//! One row format for every benchmark, so `scripts/benchmarks.sh` gathers them into one table:
//! `| benchmark | irl_costmap | peer | speed-up |`, the speed-up being peer time / our time.

#![allow(dead_code)] // each benchmark uses what it needs

/// A time measured side by side with a peer (`None`: the peer is not installed).
pub fn timed(what: &str, ours: std::time::Duration, peer: Option<(&str, std::time::Duration)>) {
    let fmt = |d: std::time::Duration| {
        let ms = d.as_secs_f64() * 1e3;
        if ms >= 1000.0 {
            format!("{:.2} s", ms / 1e3)
        } else if ms < 1.0 {
            format!("{ms:.2} ms")
        } else {
            format!("{ms:.1} ms")
        }
    };
    match peer {
        Some((name, p)) => println!("| {what} | {} | {name} {} | {:.2}x |", fmt(ours), fmt(p), p.as_secs_f64() / ours.as_secs_f64()),
        None => println!("| {what} | {} | (peer not installed) | |", fmt(ours)),
    }
}

/// A figure without a peer (a rate, a latency distribution, memory).
pub fn figure(what: &str, value: &str) {
    println!("| {what} | {value} | | |");
}

/// `BENCH_QUICK=1`: every benchmark once at its smallest, as CI runs them (a panic fails CI;
/// no time is judged, and the numbers mean nothing).
pub fn quick() -> bool {
    std::env::var_os("BENCH_QUICK").is_some_and(|v| v != "0")
}

/// `full` repetitions, or one in quick mode.
pub fn runs(full: usize) -> usize {
    if quick() {
        1
    } else {
        full
    }
}

pub fn secs(s: f64) -> std::time::Duration {
    std::time::Duration::from_secs_f64(s)
}
