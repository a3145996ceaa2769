# A layer over params/train.yaml: the cost anchor, the starting (pretrained) model's cost kept
# on the cells of each demonstration's window that neither the driver nor the policy visits
# (issue #65; src/learn/anchor.rs).
costmap_train:
  ros__parameters:
    anchor:
      cost: 1.0
