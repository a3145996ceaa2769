costmap_train:
  ros__parameters:
    ranking.shadow_depth: 4.0
