#!/usr/bin/env bash
# Experiment E112 (issue #65; docs/experiments/prior_kept_e112.md): the expert prior and the
# two anchors of MEDIRL toward the model it starts from, as arms of scripts/arms.sh on the
# paper table's drives. The anchors' weights (lambda) are layers written here; the binaries
# are the ones the series started with (OUT/bin).
#   OUT=out/e112 SEEDS="11" bash scripts/e112.sh          # every arm, seed 11
#   OUT=out/e112 SEEDS="21 31" ARM_SET=confirm bash scripts/e112.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:?OUT=DIR}
mkdir -p "$out/layers"
layer() { # NAME KEY VALUE [weight_decay 0]: a params layer of anchor.KEY = VALUE
  { echo "costmap_train:"; echo "  ros__parameters:"
    [ "$2" = weights ] && echo "    weight_decay: 0.0"
    echo "    anchor:"; echo "      $2: $3"; } > "$out/layers/$1.yaml"
  echo "$out/layers/$1.yaml"
}
expert=params/expert_prior.yaml
arms=""
for lambda in 1 0.1 0.01; do
  n=${lambda/./}
  arms+=" expert_cost_$n=pretrained:$expert,$(layer cost_$n cost $lambda)"
  arms+=" expert_weights_$n=pretrained:$expert,$(layer weights_$n weights $lambda)"
done
case ${ARM_SET:-all} in
  all) arms+=" expert_pre=pretrained:$expert pretrained=pretrained scratch=scratch" ;;
  confirm) arms="${CONFIRM_ARMS:?CONFIRM_ARMS=\"NAME=MODE:LAYERS ...\"} expert_pre=pretrained:$expert pretrained=pretrained scratch=scratch" ;;
esac
ARMS="$arms" OUT=$out bash scripts/arms.sh
