# A layer over params/train.yaml: L2-SP, MEDIRL held near the weights it starts from (the
# pretrained ones) instead of decaying toward zero (issue #65; src/learn/anchor.rs).
costmap_train:
  ros__parameters:
    weight_decay: 0.0
    anchor:
      weights: 0.01
