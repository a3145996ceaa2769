# A layer over params/train.yaml: the prior's obstacles ranked above the driven cells, beside
# MEDIRL's NLL (src/learn/ranking.rs; docs/decisions/0015-the-prior-s-obstacles-as-a-ranking.md).
#   costmap_train train --params params/train.yaml --params params/ranking.yaml ...
#   TRAIN_PARAMS=params/ranking.yaml bash scripts/paper_table.sh
costmap_train:
  ros__parameters:
    ranking.weight: 100.0
