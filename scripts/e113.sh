#!/usr/bin/env bash
# Experiment E113 (issue #65; docs/experiments/residual_e113.md): the residual on the prior
# (`--mode residual`: cost = sigmoid(logit prior + f), f from zero) on the manual and the expert
# prior, with and without the cost anchor, beside E112's best arm and scratch, as arms of
# scripts/arms.sh on the paper table's drives (DRIVES_FROM reuses a series' simulated seeds).
#   OUT=out/e113b DRIVES_FROM=out/e112 SEEDS="11" bash scripts/e113.sh
set -euo pipefail
cd "$(dirname "$0")/.."
expert=params/expert_prior.yaml
arms="residual_manual=residual residual_expert=residual:$expert"
arms+=" residual_expert_cost=residual:$expert,params/anchor_cost.yaml"
arms+=" expert_cost_001=pretrained:$expert,params/anchor_cost.yaml scratch=scratch"
ARMS="${EXTRA_ARMS:-} $arms" bash scripts/arms.sh
