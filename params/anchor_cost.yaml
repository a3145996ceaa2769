# A layer over params/train.yaml: the cost anchor, the starting (pretrained) model's cost kept
# on the cells of each demonstration's window that neither the driver nor the policy visits
# (issue #65; src/learn/anchor.rs). lambda 0.01, the setting E112 measured (1 keeps the prior
# whole and loses 50 nats).
costmap_train:
  ros__parameters:
    anchor:
      cost: 0.01
