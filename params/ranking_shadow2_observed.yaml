# A layer over params/train.yaml: the hinge of params/ranking.yaml with shadows 2 m deep (the
# unobserved cells up to 2 m behind an observed obstacle ranked too; E77), and the prior
# regression fitted on observed cells only, so that MEDIRL does not first unlearn the prior's
# "unobserved = 0.5" (E78: the pretrained model closest to the issue's published targets; the
# docs/experiments/ranking_hinge_e75_e82.md).
#   costmap_train train --params params/train.yaml --params params/ranking_shadow2_observed.yaml ...
#   TRAIN_PARAMS=params/ranking_shadow2_observed.yaml bash scripts/paper_table.sh
costmap_train:
  ros__parameters:
    ranking.weight: 100.0
    ranking.shadow_depth: 2.0
    pretrain_cells: observed
