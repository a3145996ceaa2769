#!/usr/bin/env bash
# The shipped model (issue #51): trained on the drives of three simulator seeds as the paper
# table makes them (scripts/seed_drives.sh: thirteen city drivers and three drives of every
# corner-case scene a seed, grids at 1 Hz) with CITY_SECONDS=360 s city drives, about 15,000
# training samples; validated (early stopping, calibration) on those seeds' validation drives,
# never on their held-out drives, which `report` then scores for the model card. The mode is
# the one the validation drives chose at the largest size measured (MODE=scratch: E90, 3,000
# samples, 1.7-2.5 nats lower validation NLL than pretrained on both training seeds);
# PARAMS=FILE adds a parameter layer over params/train.yaml.
# It resumes: the drives and sample caches are kept, an interrupted training continues from
# its checkpoint, and a finished model is not trained again. Results in out/shipped/:
# model.safetensors (copy it to models/ once its card is written) and report/.
# SEEDS="101 111 121" picks the seeds; EPOCHS=30 the MEDIRL epochs at most (patience 8).
#
#     bash scripts/train_shipped.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
cargo build --release --bin costmap_sim --bin costmap_train
bin=$PWD/target/release
out=out/shipped
seeds=${SEEDS:-101 111 121}
start=$(date +%s)
for seed in $seeds; do
  s=$out/s$seed
  if [ ! -f $s/done ]; then
    echo "== simulating seed $seed ($(( $(date +%s) - start )) s)"
    rm -rf $s
    BIN=$bin simulate_seed $s $seed "${CITY_SECONDS:-360}"
    touch $s/done
  fi
done
layers=(--params params/train.yaml)
[ -z "${PARAMS:-}" ] || layers+=(--params "$PARAMS")
model=$out/model.safetensors
if [ ! -f $model ]; then
  resume=()
  [ -f $model.checkpoint.json ] && resume=(--resume)
  echo "== training ($(( $(date +%s) - start )) s)"
  $bin/costmap_train train "${layers[@]}" --mode "${MODE:-scratch}" --epochs "${EPOCHS:-30}" \
    --bags $(for seed in $seeds; do echo $out/s$seed/train; done) \
    --val-bags $(for seed in $seeds; do echo $out/s$seed/val; done) \
    --test-fraction 0 --cache $out/samples --out $model "${resume[@]}"
fi
echo "== held-out report ($(( $(date +%s) - start )) s)"
(cd $out && $bin/costmap_train report --split all --models manual,model.safetensors \
  --bags $(for seed in $seeds; do echo s$seed/city s$seed/corners; done) --out report > /dev/null)
echo "done in $(( $(date +%s) - start )) s: $model, $out/report/report.md"
