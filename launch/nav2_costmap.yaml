# Nav2 local costmap that plans on irl_costmap's learned cost map. Merge into your Nav2 params.
# The map is egocentric (frame of the lidar grid, e.g. base_link) and follows the vehicle;
# the StaticLayer transforms it into the costmap's global frame with TF at the map's stamp.
local_costmap:
  local_costmap:
    ros__parameters:
      global_frame: odom
      robot_base_frame: base_link
      rolling_window: true
      width: 50            # m: the model's 200 x 200 cells at 0.25 m
      height: 50
      resolution: 0.25
      update_frequency: 10.0
      publish_frequency: 5.0
      track_unknown_space: true
      # Graded costs: irl_costmap publishes 0..98 below its threshold, 100 at and above it;
      # with trinary_costmap false Nav2 keeps the gradient instead of free/lethal only.
      trinary_costmap: false
      lethal_cost_threshold: 100
      plugins: ["learned_layer", "inflation_layer"]
      learned_layer:
        plugin: "nav2_costmap_2d::StaticLayer"
        map_topic: /irl_costmap/costmap
        # irl_costmap publishes reliable + transient local, depth 1: a latched map.
        map_subscribe_transient_local: true
        subscribe_to_updates: false
        footprint_clearing_enabled: false
      inflation_layer:
        plugin: "nav2_costmap_2d::InflationLayer"
        inflation_radius: 0.6
        cost_scaling_factor: 3.0
