# A layer over params/train.yaml: the MS-FCN twice as wide (E96: the three-seed corner oracle
# at width 32 fits the truth a little better, but publishes more of the bollard gaps lethal;
# docs/experiments/oracle_corners_e95_e96.md). Four times the forward pass's cost.
#   costmap_train train --params params/train.yaml --params params/width32.yaml ...
costmap_train:
  ros__parameters:
    net.width: 32
