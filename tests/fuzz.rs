//! The fuzz targets in `cargo test` (issue #66): every input of the committed corpus
//! (`fuzz/corpus/TARGET/`, the inputs that once found a panic or an unbounded allocation,
//! kept after the fix) replayed, and a short campaign per target from a fixed seed. Long
//! campaigns: `scripts/fuzz.sh`. Its own test binary: it counts the whole process's
//! allocations.

#[path = "fuzz/mod.rs"]
mod fuzz;

use fuzz::targets::TARGETS;

#[global_allocator]
static ALLOCATOR: fuzz::Counting = fuzz::Counting;

/// The allocator counts the whole process: one test at a time, or one's allocations would be
/// counted against the other's inputs.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn the_committed_corpus_neither_panics_nor_allocates_without_bound() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    fuzz::quiet_panics();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut replayed = 0;
    for target in TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(target.name)) else { continue };
        for entry in entries {
            let path = entry.unwrap().path();
            let (outcome, growth) = fuzz::run(target, &std::fs::read(&path).unwrap());
            let fine = matches!(outcome, fuzz::Outcome::Accepted | fuzz::Outcome::Refused);
            assert!(fine, "{}: {outcome:?} ({growth} bytes)", path.display());
            replayed += 1;
        }
    }
    assert!(replayed > 0, "the corpus under {} is empty", root.display());
}

#[test]
fn a_short_campaign_per_target_finds_nothing_and_reaches_past_the_decoder() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    fuzz::quiet_panics();
    for target in TARGETS {
        for seed in (target.seeds)() {
            assert_eq!(fuzz::run(target, &seed).0, fuzz::Outcome::Accepted, "{}: a seed is accepted", target.name);
        }
        let found = fuzz::campaign(target, 66, 300, None);
        let crashes: Vec<_> = found.crashes.iter().map(|(input, how)| (input.len(), how)).collect();
        assert!(crashes.is_empty(), "{}: {crashes:?}", target.name);
        assert!(found.refused > 0, "{}: the mutations never made a bad input", target.name);
        assert!(found.peak_growth < fuzz::MAX_GROWTH);
    }
}
