#!/usr/bin/env bash
# The learning curve (issue #50): scratch against pretrained at 100, 300, 1,000 and 3,000
# training samples, two training seeds each, on the drives of one simulator seed made as the
# paper table makes them (scripts/seed_drives.sh) with 180 s city drives: about 3,100 training
# samples, so that the smaller sets are random subsets of one set of sample caches
# (`--max-samples`, drawn with the training seed). Validation drives (early stopping,
# calibration) and the held-out city and corner drives are the paper table's. Each size gets
# max(12, 12,000 / N) MEDIRL epochs at most (patience 8): every set is offered at least 12,000
# sample steps, the small ones to convergence. Per size and training seed one `report` on the
# held-out city and corner drives together (the models named alike in every folder), pooled
# over the two training seeds: the paired intervals then resample the same held-out
# demonstrations twice, once per training seed, so they carry the seeds' spread but are
# narrower than two independent test sets would give. Then `costmap_train curve`.
# SEED=11 picks the simulator seed, SIZES="100 300" and TRAIN_SEEDS="1 2" the points;
# CITY_SECONDS=180 the training drives. A finished model is kept and a cut-off one continues
# from its checkpoint: rerunning resumes.
# STEPS=12000 (issue #65 item 5) gives every size the same optimizer steps instead: STEPS / N
# MEDIRL epochs (at least 1) with patience as long, so no size stops early. ARMS="NAME=MODE[:LAYER,...]
# ..." names the models as scripts/arms.sh does (default: scratch and pretrained); OUT=DIR
# (default out/curve) keeps a series apart; its binaries and params are copied into OUT/bin.
# Results: OUT/n<N>/t<seed>/report, OUT/n<N>/pooled, and the curve in OUT/curve (curve.md,
# curve.png).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seed_drives.sh
out=${OUT:-out/curve}
bin=$PWD/$out/bin
copy_build $bin
sizes=${SIZES:-100 300 1000 3000}
arms=${ARMS:-scratch=scratch pretrained=pretrained}
train_seeds=${TRAIN_SEEDS:-1 2}
drives=$out/drives
start=$(date +%s)
[ -d $drives/corners ] || BIN=$bin simulate_seed $drives "${SEED:-11}" "${CITY_SECONDS:-180}"
points=()
for n in $sizes; do
  if [ -n "${STEPS:-}" ]; then
    epochs=$(( STEPS / n > 1 ? STEPS / n : 1 ))
    patience=(--patience $epochs)
  else
    epochs=$(( 12000 / n > 12 ? 12000 / n : 12 )) patience=()
  fi
  for t in $train_seeds; do
    d=$out/n$n/t$t
    mkdir -p $d
    models=manual
    for arm in $arms; do
      parse_arm "$arm" $bin/params
      # A run cut off mid-way continues from its checkpoint.
      resume=(); [ -f $d/$name.safetensors.checkpoint.json ] && resume=(--resume)
      [ -f $d/$name.safetensors ] || $bin/costmap_train train --mode $mode --bags $drives/train --val-bags $drives/val \
        --test-fraction 0 --cache $drives/samples --out $d/$name.safetensors --max-samples $n --seed $t \
        --epochs $epochs "${patience[@]}" --pretrain-epochs 2 "${layers[@]}" "${resume[@]}"
      models+=,$(realpath $d/$name.safetensors)
    done
    [ -f $d/report/report.json ] || (cd $d && $bin/costmap_train report --split all --models $models \
      --bags ../../drives/city ../../drives/corners --out report \
      --params $bin/params/train.yaml --prior $bin/params/prior.yaml > /dev/null)
  done
  $bin/costmap_train pool --reports $(for t in $train_seeds; do echo $out/n$n/t$t/report; done) --out $out/n$n/pooled > /dev/null
  points+=("$n=$out/n$n/pooled/pooled.json")
  echo "$n samples done at $(( $(date +%s) - start )) s"
done
$bin/costmap_train curve --point "${points[@]}" --out $out/curve
echo "done in $(( $(date +%s) - start )) s"
