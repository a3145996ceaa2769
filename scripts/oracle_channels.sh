#!/usr/bin/env bash
# Does a channel set carry what the free corner cases need? The supervised oracle (the MS-FCN
# regressed to the ground truth: what the features allow, never shipped) trained on the same
# drives with each channel set, then the corner-case table of each on held-out scenes
# (issue #49's first test of a channel set, before any MEDIRL run).
# Per seed s the paper table's drives (scripts/seed_drives.sh), but the training city drives
# CITY_SECONDS long (40 by default, against the table's 100).
# SEEDS="41" by default; SETS names the channel layers to compare (files in this script's
# layers, see below). Results in out/oracle_channels/s<seed>/report_{corners,city}.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
cargo build --release --bin costmap_sim --bin costmap_train
bin=target/release
out=out/oracle_channels
mkdir -p "$out"
start=$(date +%s)
seeds=${SEEDS:-41}
city_seconds=${CITY_SECONDS:-40}
# The channel sets: the heights alone (the shipped model's eight), and with the surfaces.
cat > "$out/heights.yaml" <<'YAML'
costmap_train:
  ros__parameters:
    channels: [max_z, min_z, mean_z, range_z, count, intensity, observed, recency]
YAML
cat > "$out/surfaces.yaml" <<'YAML'
costmap_train:
  ros__parameters:
    channels: [max_z, min_z, mean_z, range_z, count, intensity, observed, recency, surface_z, thickness, headroom, gap_below]
YAML
for seed in $seeds; do
  s=$out/s$seed
  if [ ! -e "$s/.simulated" ]; then
    rm -rf "$s"
    simulate_seed $s $seed $city_seconds
    touch "$s/.simulated"
    echo "seed $seed simulated at $(( $(date +%s) - start )) s"
  fi
  models=manual
  for set in ${SETS:-heights surfaces}; do
    [ -e "$s/oracle_$set.safetensors" ] || $bin/costmap_train train --mode supervised --bags $s/train --val-bags $s/val --test-fraction 0 \
      --out $s/oracle_$set.safetensors --epochs 4 --seed $seed --params params/train.yaml --params "$out/$set.yaml"
    models=$models,$s/oracle_$set.safetensors
    echo "seed $seed: oracle on $set at $(( $(date +%s) - start )) s"
  done
  $bin/costmap_train report --split all --models $models --bags $s/corners --out $s/report_corners
  $bin/costmap_train report --split all --models $models --bags $s/city --out $s/report_city
  echo "seed $seed done at $(( $(date +%s) - start )) s"
done
echo "done in $(( $(date +%s) - start )) s"
