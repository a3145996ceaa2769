#!/usr/bin/env bash
# Fuzz every target (tests/fuzz/targets.rs) for SECONDS each (60 by default) from SEED (1):
# the figures as a Markdown table on stdout; crashing inputs land in fuzz/corpus/TARGET/ and
# the script exits 1 (fix them, keep the inputs: `cargo test --test fuzz` replays them).
#   bash scripts/fuzz.sh [SECONDS] [SEED] [TARGET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
seed=${2:-1}
shift $(( $# > 2 ? 2 : $# ))
cargo build --release --example fuzz
target/release/examples/fuzz --seconds "$seconds" --seed "$seed" "$@"
