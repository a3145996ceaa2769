#!/usr/bin/env bash
# Every benchmark in release, each side by side with its peer in one run, gathered into one
# table (Markdown). Peers run when installed: rosbags and numpy (pip), torch (pip, CPU is
# enough). The node benchmark needs root (it makes a network namespace); FLOOD_SECONDS
# shortens its 60 s flood. Then the scaling table of scripts/scaling.sh.
#
#     bash scripts/benchmarks.sh [> table.md]
set -euo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for bench in bags sim mdp forward train_step node; do
    echo "== cargo bench --bench $bench" >&2
    cargo bench --quiet --bench "$bench" 2>&2 | tee -a "$log" >&2
done
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
echo "Measured on $cpu, $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB, $(date -u +%Y-%m-%d):"
echo
echo "| benchmark | irl_costmap | peer | speed-up |"
echo "|---|---|---|---|"
grep '^| ' "$log"
echo
echo "Each stage at 1x, 4x and 16x the data (\`bash scripts/scaling.sh\`):"
echo
bash scripts/scaling.sh
