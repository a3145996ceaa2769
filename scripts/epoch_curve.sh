#!/usr/bin/env bash
# How the map changes with the MEDIRL epochs (E56 in issue #12's notes): on one seed of
# scripts/paper_table.sh's drives (run that first, e.g. SEEDS=11 bash scripts/paper_table.sh),
# one mode trained for 24 epochs, twice the table's budget (patience off; its first 12 epochs are
# the table's run, bit for bit), with every epoch's model kept
# (`--epoch-models`, each calibrated as the best one is), then all of them reported side by side
# on the seed's held-out city and corner drives beside the manual prior: the likelihood, the
# ranking against the truth, what the node publishes and how often the policy still steps on
# each corner case, epoch by epoch. About 30 min per mode on 2 cores.
# EPOCHS=N trains N epochs instead of 24; TRAIN_PARAMS=FILE layers FILE over params/train.yaml
# (E83: EPOCHS=12 TRAIN_PARAMS=params/ranking_shadow2_observed.yaml, the layer's 12-epoch run).
# SEED=11 MODE=pretrained bash scripts/epoch_curve.sh -> out/epochs/s11_pretrained/report_{city,corners}
# (with TRAIN_PARAMS, the directory's name ends in the file's: s41_pretrained_ranking_shadow2_observed)
set -euo pipefail
cd "$(dirname "$0")/.."
seed=${SEED:-11}
mode=${MODE:-pretrained}
epochs=${EPOCHS:-24}
s=out/eval/s$seed
d=out/epochs/s${seed}_$mode${TRAIN_PARAMS:+_$(basename "$TRAIN_PARAMS" .yaml)}
[ -d "$s/train" ] || { echo "no $s/train: run SEEDS=$seed bash scripts/paper_table.sh first" >&2; exit 1; }
cargo build --release --bin costmap_train
bin=target/release
rm -rf "$d"
$bin/costmap_train train --mode "$mode" --bags $s/train --val-bags $s/val --test-fraction 0 --cache $s/samples --out "$d/best.safetensors" \
  --epoch-models "$d/epochs" --epochs "$epochs" --patience "$epochs" --pretrain-epochs 2 --seed "$seed" \
  ${TRAIN_PARAMS:+--params params/train.yaml --params "$TRAIN_PARAMS"}
models=manual,$(ls "$d"/epochs/epoch_*.safetensors | paste -sd,)
for set in city corners; do
  $bin/costmap_train report --split all --models "$models" --bags $s/$set --out "$d/report_$set"
done
