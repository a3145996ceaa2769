# Nav2 local costmap that plans on irl_costmap's learned cost map. Merge into your Nav2 params.
# Run the node with output.frame: odom (point-cloud input): its maps are then axis-aligned in
# odom, their origin on the 0.25 m lattice, as a mapper publishes. A rolling costmap's
# StaticLayer copies its map into the costmap through TF from the map's frame to global_frame
# looked up at the LATEST time, not at the map's stamp (nav2_costmap_2d StaticLayer::updateCosts,
# tf2::TimePointZero; checked on Nav2's main branch of 2026-08): with the map in odom and
# global_frame odom that transform is the identity, so nothing is misplaced. With output.frame
# base_link (GridMap input) the same lookup places a map made at its stamp by where the vehicle
# is now: off by the distance driven in the map's latency (about 0.1 m at 2.5 m/s and 40 ms).
# Do not feed either frame to a non-rolling (global) costmap's StaticLayer: it resizes the whole
# costmap whenever a map's origin moves, which a map that follows the vehicle does every frame.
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
      # The vehicle's half width, as the prior inflates obstacles by (prior.inflation_radius);
      # unset, Nav2 takes 0.1 m. The node never publishes cells within footprint_radius (2 m)
      # lethal: the vehicle stands there.
      robot_radius: 0.6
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
