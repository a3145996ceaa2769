# A layer over params/train.yaml: the cost's weight alpha at 20 instead of docs/design.md's default 10.
#   costmap_train train --params params/train.yaml --params params/alpha20.yaml ...
#   TRAIN_PARAMS=params/alpha20.yaml bash scripts/paper_table.sh
# At 20 the learned maps rank cells better against the ground truth at the same likelihood
# (docs/experiments/alpha20_e24_e38.md); docs/decisions/0011-the-cost-weight-alpha.md says why the
# default stays 10.
costmap_train:
  ros__parameters:
    mdp.alpha: 20.0
