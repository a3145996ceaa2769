# A layer over params/train.yaml: params/ranking.yaml's hinge, which also ranks the unobserved
# cells up to 1 m behind an observed obstacle, seen from the vehicle (src/grid/shadow.rs; E71 in
# docs/experiments/table_50s_e11_e73.md: the ground-truth ranking up, the likelihood and the corner cases not).
#   costmap_train train --params params/train.yaml --params params/ranking_shadow.yaml ...
#   TRAIN_PARAMS=params/ranking_shadow.yaml bash scripts/paper_table.sh
costmap_train:
  ros__parameters:
    ranking.weight: 100.0
    ranking.shadow_depth: 1.0
