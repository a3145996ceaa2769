# Parameters of costmap_node (node name irl_costmap), every one with its default; written by
# `costmap_node parameters --yaml` from the node's own table (docs/node.md has it too). Use with
#   costmap_node --ros-args --params-file params/costmap_node.yaml [-p name:=value ...]
# `-p` overrides win over this file; a `/**:` section applies to every node.
irl_costmap:
  ros__parameters:
    # A model file trained by costmap_train, `manual` for the hand-made prior alone, or `expert` for
    # it with the expert rules. Relative paths are relative to the working directory; launch files
    # pass absolute ones.
    model: models/shipped.safetensors
    input:
      # grid_map: grid_map_msgs/GridMap on /lidar/grid with a layer per feature channel (an
      # accumulated grid, as costmap_sim records it); point_cloud: sensor_msgs/PointCloud2 on
      # /lidar/points (x, y, z, intensity), accumulated with nav_msgs/Odometry on /odom and gridded
      # in the node. Remap the topics with -r.
      kind: grid_map
      # The vehicle frame (point_cloud input): each cloud is moved from its own frame into it (by
      # input.sensor_pose, or /tf_static and /tf) before gridding, and the maps are published in it.
      # Its z = 0 plane is the ground (a base_footprint-style frame), unless input.ground_z says
      # otherwise.
      base_frame: base_link
      # Where the point clouds' frame sits in input.base_frame, whatever their frame id: x y z (m),
      # roll pitch yaw (rad), as static_transform_publisher takes it. Absent: each cloud's frame is
      # looked up on /tf_static and /tf; a cloud without a transform is dropped with a warning.
      # sensor_pose: [0.4, 0.0, 1.9, 0.0, 0.0524, 3.1416]
      # Height of the ground plane in input.base_frame (m), for point_cloud input.
      ground_z: 0.0
      accumulation:
        # Seconds of past lidar revolutions fused into each grid: point clouds are accumulated over
        # it, a GridMap is declared to hold it. Absent: the model file's; a window other than the
        # model's is refused at start.
        # window: 2.0
        # At most this many revolutions are kept, whatever the lidar's rate.
        # max_scans: 32
        # A cell's surface is the lowest interval of its returns with this much free height above it
        # (m): the surface_z, thickness, headroom and gap_below channels. Absent: the model file's;
        # another than the model's is refused at start if the model reads those channels.
        # vehicle_height: 2.0
      # A point cloud without odometry within this many seconds of its stamp is dropped (s).
      odom_tolerance: 0.1
      # A cloud, odometry or /tf message stamped more than this many seconds ahead of the node's
      # clock (/clock with use_sim_time) is dropped, so that one stamp from the future cannot hold
      # the input back. The clock going back by more than 1 s (a bag played again with --clock)
      # clears the odometry, /tf and revolutions held, as tf2_ros does.
      max_stamp_ahead: 1.0
      layers:
        # The GridMap layer the max_z channel is read from (grid_map input): its own name by
        # default, as costmap_sim records it; a mapper's layer of the same meaning otherwise
        # (elevation_mapping: see docs/node.md). Each input.layers.<channel> likewise; the model's
        # channels must be there, the others are ignored.
        max_z: max_z
        # The GridMap layer of the min_z channel.
        min_z: min_z
        # The GridMap layer of the mean_z channel.
        mean_z: mean_z
        # The GridMap layer of the range_z channel.
        range_z: range_z
        # The GridMap layer of the count channel.
        count: count
        # The GridMap layer of the intensity channel.
        intensity: intensity
        # The GridMap layer of the observed channel.
        observed: observed
        # The GridMap layer of the recency channel.
        recency: recency
        # The GridMap layer of the surface_z channel.
        surface_z: surface_z
        # The GridMap layer of the thickness channel.
        thickness: thickness
        # The GridMap layer of the headroom channel.
        headroom: headroom
        # The GridMap layer of the gap_below channel.
        gap_below: gap_below
    grid:
      # Cells along y of every frame (frames of another size are dropped; point clouds are gridded
      # so). Absent: the model file's grid (200 x 200 at 0.25 m for `manual`).
      # rows: 200
      # Cells along x of every frame.
      # cols: 200
      # Metres per cell: the model's.
      # resolution: 0.25
    # Cost at and above which a cell is lethal (100). Absent: the model file's (costmap_train
    # calibrates it on the training demonstrations), or 1 for `manual` (its obstacles; its
    # unobserved cells, 0.5, are then graded 49).
    # threshold: 0.5
    # Cost at and below which a cell is free (0); graded values 0..98 spread from here to the
    # threshold. Absent: the model file's (the median cost of the training demonstrations' cells),
    # or 0 for `manual`.
    # free_level: 0.1
    # Free cells as 0 instead of graded 0..98 (Nav2 with trinary_costmap: true).
    trinary: false
    # Unobserved cells farther than this from the vehicle (m) are unknown (-1).
    trust_radius: 10.0
    # Cells within this of the vehicle (m) are never lethal (at most 98): the vehicle stands there
    # (Nav2 clears a robot's footprint the same way), the lidar's blind ring is there, and every
    # demonstration starts there, so a model's threshold is calibrated beyond it.
    footprint_radius: 2.0
    # What a cell whose cost is not a finite number (a poisoned model, an overflow) is published as:
    # lethal or unknown, never free.
    non_finite_cost: lethal
    # Also publish nav2_msgs/Costmap (0..252 graded, 254 lethal, 255 unknown) on ~/costmap_raw.
    publish_raw: false
    # Stamp logs and diagnostics with /clock (rosgraph_msgs/Clock) instead of the wall clock. Cost
    # maps always carry their input's stamp.
    use_sim_time: false
    output:
      # The frame the maps are published in: base_link, the vehicle frame (x ahead, centred on the
      # vehicle; input.base_frame, or the GridMap's frame), or odom, the odometry frame (the /odom
      # messages' frame): axis-aligned, the origin on a multiple of the resolution, centred on the
      # vehicle's cell, cells outside the vehicle's grid unknown, as a mapper publishes; for
      # input.kind point_cloud. Nav2's StaticLayer in a rolling local costmap whose global_frame is
      # odom then needs no transform at all (docs/node.md, Beside Nav2).
      frame: base_link
    # A managed node, as Nav2's lifecycle manager drives them: unconfigured at start; configure
    # loads the model and opens the topics, activate starts publishing, deactivate stops, cleanup
    # and shutdown close them (lifecycle_msgs services under the node's name, ~/transition_event,
    # and the bond heartbeat on `bond` while active). False: configured and publishing from the
    # start.
    lifecycle: false
    # Seconds between diagnostic_msgs/DiagnosticArray messages on /diagnostics.
    diagnostics_period: 1.0
    prior:
      # The hand-made prior (model: manual or expert): an obstacle is taller than this (m): range_z
      # by the manual rule, the surface interval's thickness by the expert rules.
      height_threshold: 0.3
      # The hand-made prior: obstacles are inflated by this (m), the vehicle's half width.
      inflation_radius: 0.6
      # The hand-made prior: the cost of unobserved cells that no inflation reaches.
      unknown_cost: 0.5
      # The rules of model: manual: manual (the paper's height range) or expert (the surface rules
      # below; model: expert takes them whatever this says).
      rules: manual
      expert:
        # The expert rules: the smallest step of the surface to a neighbour that is a riser (m).
        step_min: 0.08
        # The expert rules: the tallest riser; a taller step is an obstacle itself (m).
        step_max: 0.35
        # The expert rules: a cell with this many risers within riser_radius is on a flight of
        # steps, an obstacle.
        riser_cells: 2
        # The expert rules: how far a flight's risers are looked for (m).
        riser_radius: 0.5
        # The expert rules: an observed cell of this mean intensity or more is vegetation, an
        # obstacle (0: no such rule).
        vegetation_intensity: 62.0
