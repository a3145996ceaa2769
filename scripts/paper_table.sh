#!/usr/bin/env bash
# The paper's comparison on simulator data, on three simulator seeds. Per seed s: thirteen 100 s
# city drives (13 drivers) and three 80 s drives of each corner-case scene of seed s+2 to train
# on (2,209-2,237 samples at E74, all of them trained on: the test drives are other seeds');
# validation (early stopping, calibration) on
# places never trained on: two 50 s city drives of seed s+4 and one 50 s drive of each
# corner-case scene of seed s+5 (`--val-bags`); evaluated on scenes of seeds never trained or
# validated on: three 50 s city drives of seed s+3 and two 20 s drives of each corner-case scene
# of seed s+1. Models: the manual prior, a scratch model, a pretrained model (the prior
# regression, then MEDIRL) and the supervised oracle (regression to the ground truth: what the
# features allow, never shipped), evaluated side by side; then the seeds pooled (paired
# bootstrap intervals over all their held-out demonstrations). MEDIRL runs at most 12 epochs,
# after 2 of the prior's regression for pretrained: as many steps as the 24 and 3 of the table
# before, on 50 s drives (1,111-1,142 samples; patience 8 then stopped seed 31's two at 12 and
# 14, and the script took 92 min); the oracle 4: on those drives its fit to the truth improved
# by under 2 % an epoch after the 6th (6,900 sample steps; 4 epochs now are 8,800), so it
# would use any budget, and its whole-grid regression is the costliest training.
# SEEDS="21" runs one seed; CITY_SECONDS=40 shortens the training city drives (100 s); TRAIN_PARAMS=FILE trains with that parameter file instead of
# params/train.yaml (the manual row and the reports keep the defaults).
# Results in out/eval/: s<seed>/report_{city,corners}, pooled_*. A seed whose reports exist and
# whose settings (s<seed>/settings: CITY_SECONDS, TRAIN_PARAMS; s<seed>/commit says which code made it) match is kept, so an
# interrupted run resumes and SEEDS="21 31" adds seeds beside an earlier seed 11; a seed with
# other settings is made again. A seed's bags and sample caches took about 8 GB with grids at
# 10 Hz; at 1 Hz (scripts/seed_drives.sh) a training sample costs 0.23 MB of bag (cargo bench
# --bench sim) and 0.34 MB of cache (E90's), about 1.3 GB a seed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
cargo build --release --bin costmap_sim --bin costmap_train
bin=target/release
out=out/eval
start=$(date +%s)
seeds=${SEEDS:-11 21 31}
settings="city_seconds=${CITY_SECONDS:-100} train_params=${TRAIN_PARAMS:-}"
for seed in $seeds; do
  s=$out/s$seed
  if [ -d $s/report_city ] && [ -d $s/report_corners ] && [ "$(cat $s/settings 2>/dev/null)" = "$settings" ]; then
    echo "seed $seed: kept (its reports exist with these settings)"
    continue
  fi
  rm -rf "$s"
  mkdir -p "$s"
  simulate_seed $s $seed "${CITY_SECONDS:-100}"
  # One sample cache for the seed's models (the oracle reads the bags: the caches hold no truth).
  for mode in scratch pretrained supervised; do
    epochs=12
    [ $mode = supervised ] && epochs=4
    $bin/costmap_train train --mode $mode --bags $s/train --val-bags $s/val --test-fraction 0 --cache $s/samples --out $s/$mode.safetensors \
      --epochs $epochs --pretrain-epochs 2 --seed $seed ${TRAIN_PARAMS:+--params params/train.yaml --params "$TRAIN_PARAMS"}
  done
  models=manual,$s/scratch.safetensors,$s/pretrained.safetensors,$s/supervised.safetensors
  $bin/costmap_train report --split all --models $models --bags $s/city --out $s/report_city
  $bin/costmap_train report --split all --models $models --bags $s/corners --out $s/report_corners
  echo "$settings" > $s/settings
  git rev-parse --short HEAD > $s/commit
  echo "seed $seed done at $(( $(date +%s) - start )) s"
done
for set in city corners; do
  $bin/costmap_train pool --reports $(for seed in $seeds; do echo $out/s$seed/report_$set; done) --out $out/pooled_$set
done
echo "done in $(( $(date +%s) - start )) s"
