#!/usr/bin/env bash
# How the map changes with the MEDIRL epochs (E56 in issue #12's notes): on one seed of
# scripts/paper_table.sh's drives (run that first, e.g. SEEDS=11 bash scripts/paper_table.sh),
# one mode trained for 24 epochs, twice the table's budget (patience off; its first 12 epochs are
# the table's run, bit for bit), with every epoch's model kept
# (`--epoch-models`, each calibrated as the best one is), then all of them reported side by side
# on the seed's held-out city and corner drives: the likelihood, the ranking against the truth
# and what the node publishes, epoch by epoch. About 30 min per mode on 2 cores.
# SEED=11 MODE=pretrained bash scripts/epoch_curve.sh -> out/epochs/s11_pretrained/report_{city,corners}
set -euo pipefail
cd "$(dirname "$0")/.."
seed=${SEED:-11}
mode=${MODE:-pretrained}
s=out/eval/s$seed
d=out/epochs/s${seed}_$mode
[ -d "$s/train" ] || { echo "no $s/train: run SEEDS=$seed bash scripts/paper_table.sh first" >&2; exit 1; }
cargo build --release --bin costmap_train
bin=target/release
rm -rf "$d"
$bin/costmap_train train --mode "$mode" --bags $s/train --val-bags $s/val --test-fraction 0 --cache $s/samples --out "$d/best.safetensors" \
  --epoch-models "$d/epochs" --epochs 24 --patience 24 --pretrain-epochs 2 --seed "$seed"
models=$(ls "$d"/epochs/epoch_*.safetensors | paste -sd,)
for set in city corners; do
  $bin/costmap_train report --split all --models "$models" --bags $s/$set --out "$d/report_$set"
done
