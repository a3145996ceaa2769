#!/usr/bin/env bash
# Experiment E113d (issue #65 item 4; docs/experiments/residual_e113.md): the same trained
# models with the lethal line drawn by `threshold_rule: separation` (the demonstrated cells told
# apart from the expert prior's obstacles) instead of the recall rule: each model is copied as
# NAME_sep, recalibrated on its own training drives, and reported beside the original.
#   OUT=out/e113d FROM=out/e112 SEEDS="11" MODELS="scratch expert_cost_001" bash scripts/e113_separation.sh
# A model NAME is read from FROM/sSEED/NAME.safetensors, or from EXTRA_FROM's (a later series on
# the same drives) when FROM has none.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
out=${OUT:?OUT=DIR} from=$(realpath "${FROM:?FROM=SERIES}")
cargo build --release --bin costmap_train
bin=target/release
for seed in ${SEEDS:-11 21 31}; do
  s=$out/s$seed
  link_drives "$from/s$seed" "$s"
  models=manual,expert
  for name in ${MODELS:?MODELS=\"NAME ...\"}; do
    src=$from/s$seed/$name.safetensors
    [ -f "$src" ] || src=$(realpath "${EXTRA_FROM:?$src is missing}")/s$seed/$name.safetensors
    cp "$src" "$s/$name.safetensors"
    cp "$src" "$s/${name}_sep.safetensors"
    $bin/costmap_train calibrate --model "$s/${name}_sep.safetensors" --bags $s/train --val-bags $s/val --test-fraction 0 \
      --params params/train.yaml --params params/expert_prior.yaml --threshold-rule separation
    models+=,$s/$name.safetensors,$s/${name}_sep.safetensors
  done
  for set in city corners; do
    $bin/costmap_train report --split all --models $models --bags $s/$set --out $s/report_$set > /dev/null
  done
  echo "seed $seed done"
done
for set in city corners; do
  $bin/costmap_train pool --reports $(for seed in ${SEEDS:-11 21 31}; do echo $out/s$seed/report_$set; done) --out $out/pooled_$set > /dev/null
done
