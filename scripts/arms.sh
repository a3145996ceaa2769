#!/usr/bin/env bash
# Training arms side by side on the paper table's drives (scripts/seed_drives.sh), for the
# experiments of issue #65 and after: per seed, each arm NAME=MODE[:LAYER[,LAYER...]] is
# `costmap_train train --mode MODE` with those params layers over params/train.yaml (12 MEDIRL
# epochs, after 2 of the prior's regression for pretrained, the paper table's budget), then one
# report per held-out set with the rows `manual`, `expert` (the two hand-made priors) and every
# arm, and the seeds pooled (paired bootstrap intervals).
#   ARMS="pretrained=pretrained expert=pretrained:params/expert_prior.yaml" SEEDS="11 21 31" \
#     OUT=out/e112 bash scripts/arms.sh
# CITY_SECONDS (40, E89's) sets the training city drives. An arm whose model exists is kept, so
# a run resumes and arms can be added; a seed's drives are simulated once. DRIVES_FROM=DIR (an
# earlier series of the same CITY_SECONDS) links that series' drives of each seed instead of
# simulating them again, and its models of the arms' names (trained by its build: kept as they are).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
out=${OUT:?OUT=DIR}
bin=$out/bin
copy_build $bin
export BIN=$bin
seeds=${SEEDS:-11 21 31}
start=$(date +%s)
for seed in $seeds; do
  s=$out/s$seed
  from=${DRIVES_FROM:+$(realpath "$DRIVES_FROM")/s$seed}
  if [ ! -e $s/simulated ] && [ -n "$from" ] && [ -f "$from/simulated" ]; then
    link_drives "$from" "$s"
    for arm in $ARMS; do
      if [ -f "$from/${arm%%=*}.safetensors" ]; then ln -sfn "$from/${arm%%=*}.safetensors" "$s/${arm%%=*}.safetensors"; fi
    done
  fi
  if [ ! -e $s/simulated ]; then
    rm -rf "$s"
    mkdir -p "$s"
    simulate_seed $s $seed "${CITY_SECONDS:-40}"
    touch $s/simulated
  fi
  models=manual,expert
  for arm in ${ARMS:?ARMS=\"NAME=MODE[:LAYERS] ...\"}; do
    parse_arm "$arm" $bin/params
    if [ ! -f $s/$name.safetensors ]; then
      echo "== seed $seed, $name: $mode ${layers[*]} ($(( $(date +%s) - start )) s)"
      $bin/costmap_train train --mode $mode --bags $s/train --val-bags $s/val --test-fraction 0 --cache $s/samples \
        --out $s/$name.safetensors --epochs 12 --pretrain-epochs 2 --seed $seed "${layers[@]}" 2> $s/$name.log
      tail -n 3 $s/$name.log
    fi
    models+=,$s/$name.safetensors
  done
  for set in city corners; do
    $bin/costmap_train report --split all --models $models --bags $s/$set --out $s/report_$set \
      --params $bin/params/train.yaml --prior $bin/params/prior.yaml > /dev/null
  done
  echo "seed $seed done at $(( $(date +%s) - start )) s"
done
for set in city corners; do
  $bin/costmap_train pool --reports $(for seed in $seeds; do echo $out/s$seed/report_$set; done) --out $out/pooled_$set > /dev/null
done
echo "done in $(( $(date +%s) - start )) s: $out/pooled_{city,corners}/pooled.md"
