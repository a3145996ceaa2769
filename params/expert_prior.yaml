# A layer over params/train.yaml: pretrain on the expert rules instead of the paper's manual
# rule (issue #65; src/prior.rs): costmap_train train --params params/train.yaml --params
# params/expert_prior.yaml
costmap_train:
  ros__parameters:
    prior:
      rules: expert
