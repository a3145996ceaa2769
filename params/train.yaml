# costmap_train train: learning the cost map (docs/design.md section 3). Flags override these.
costmap_train:
  ros__parameters:
    mode: pretrained        # scratch (MEDIRL from random init) | pretrained (prior regression, then MEDIRL)
                            # | residual (MEDIRL on a correction f of the prior: sigmoid(logit prior + f), f from 0)
    epochs: 20              # MEDIRL epochs at most (early stopping may end sooner)
    pretrain_epochs: 4      # prior-regression epochs before MEDIRL (mode pretrained)
    lr: 0.003               # Adam learning rate for MEDIRL
    pretrain_lr: 0.003      # Adam learning rate for the prior regression
    pretrain_cells: all     # the cells the prior regression fits: all | observed (unobserved left to MEDIRL) | window (the MDP window, as MEDIRL: faster)
    weight_decay: 0.00001   # Adam weight decay
    batch_size: 4           # demonstrations per step
    patience: 8             # MEDIRL epochs without a better validation NLL before stopping
    average_epochs: 0.71    # > 0: validate and save a moving average of the weights over this many epochs
                            # (E54: held-out NLL 0.4-0.8 nats better, 11 of 12 runs); 0: the live weights
    seed: 0                 # initialisation and shuffling
    threshold_recall: 0.85  # the model file's lethal threshold is set just above the costliest cell of
                            # this share of the training demonstrations (the node's lethal = costlier
                            # than what most drivers drove over); 0.85 chosen on the validation drives
                            # of three seeds (docs/experiments/calibration_recall.md); 0.95 published half as many
                            # truly lethal cells lethal
    threshold_rule: recall  # recall (above) | separation: the cost that best tells the demonstrated cells from
                            # the prior's obstacles 0.6 m or more from them (src/learn/calibrate.rs)
    range_offsets: true     # calibrate the cost MEDIRL leaves by place around the vehicle, which the node
                            # takes off (docs/decisions/0012-range-offsets.md); false: docs/design.md section 2's
                            # published values exactly
    # threshold: 0.5        # a fixed lethal threshold instead
    channels: [max_z, min_z, mean_z, range_z, count, intensity, observed, recency,  # the feature channels
               surface_z, thickness, headroom, gap_below]  # the network reads, in its order (docs/design.md
                            # section 2); recorded in the model file
    net:                    # the MS-FCN
      in_channels: 12       # its input: as many as `channels`
      width: 16             # channels of every hidden layer
      activation: sigmoid   # sigmoid (as in the paper) | relu
    mdp:                    # the MaxEnt MDP on the grid
      alpha: 10.0           # weight of the cost in a step's reward (docs/design.md's default; params/alpha20.yaml
                            # layers 20 over this file: docs/decisions/0011-the-cost-weight-alpha.md)
      beta: 2.0             # cost per unit length; needs 4 e^-beta + 4 e^-(sqrt2 beta) < 1 (beta > 1.78)
      vi_max_iters: 1000    # most soft value iteration sweeps
      vi_tolerance: 0.0001  # sweeps stop when no value changes by more than this
      svf_steps_per_demo_cell: 4.0  # forward-pass steps per cell of demonstration
      svf_tolerance: 0.0001 # forward pass stops when less mass is left outside the goal
      window_margin_cells: 24  # each demonstration's MDP is solved on its bounding box grown by this
                            # many cells (6 m at 0.25 m), not the whole grid (~ for the whole grid);
                            # 24 moves the NLL by 5e-10 on simulated samples, 16 by 9e-3 (tests/mdp.rs)
    prior:                  # the hand-made cost function pretraining regresses to, or mode residual corrects
      height_threshold: 0.3
      inflation_radius: 0.6
      unknown_cost: 0.5
      rules: manual         # manual (the paper's range_z rule) | expert (the surface rules below;
                            # params/expert_prior.yaml layers them over this file)
      expert:               # the expert rules (src/prior.rs, docs/design.md section 3)
        step_min: 0.08      # a surface step to a neighbour from this ...
        step_max: 0.35      # ... to this is a riser (m); a taller step is an obstacle itself
        riser_cells: 2      # riser cells within riser_radius that put a cell on a flight of steps
        riser_radius: 0.5   # (m; a square)
        vegetation_intensity: 62.0  # mean intensity at and above which a cell is vegetation (0: off)
    residual_margin: 0.05   # mode residual: the prior's costs squeezed into [this, 1 - this] before their logit
    anchor:                 # what holds MEDIRL near the model it starts from where no demonstration
                            # decides a cell (src/learn/anchor.rs; 0 and 0: off, the paper)
      weights: 0.0          # L2-SP: lambda |theta - theta_0|^2 a step, theta_0 the starting weights
      cost: 0.0             # lambda sum (c - c_0)^2 over the window's cells that neither the
      silent_visits: 0.01   # demonstration nor the policy visit (mu_D + E[mu] below this)
    ranking:                # the prior's obstacles (observed, range_z above its height_threshold) ranked above
                            # the driven cells: a hinge beside MEDIRL's NLL (docs/decisions/0015-...; E67)
      weight: 0.0           # 0: MEDIRL alone (the paper); params/ranking.yaml layers 100 over this file
      margin: 0.3           # an obstacle cell must cost this much more than the mean driven cell
      demo_clearance: 0.6   # obstacle cells nearer than this to the demonstration are left out (m)
      shadow_depth: 0.0     # unobserved cells this far behind an obstacle, seen from the vehicle, ranked with
                            # it (m; the far sides of cars, the buildings behind walls); 0: observed cells only
    repeat: []              # training drives that come N times in every epoch (and in the calibration), as if
                            # recorded N times: "PATTERN=N" on the bag's name, e.g. ["slope_*=6"] (the last
                            # matching rule decides; validation drives come once; docs/design.md section 3)
    dataset:                # samples from bags
      grid_topic: /lidar/grid
      points_topic: /lidar/points   # gridded in the trainer when a bag has no grid_topic
      odom_topic: /odom
      tf_static_topic: /tf_static   # where the lidar sits on the vehicle (read with point clouds)
      tf_topic: /tf
      truth_topic: /ground_truth/cost
      corner_cases_topic: /ground_truth/corner_cases
      demo_length: 15.0     # metres of future path that make a demonstration
      sample_period: 1.0    # seconds of drive between samples, whatever the grid rate (0: every frame)
      base_frame: base_link # the vehicle frame: point clouds are moved into it by the bag's transforms
      # sensor_pose: [0.4, 0.0, 1.9, 0.0, 0.0524, 3.1416] # the clouds' frame in base_frame, x y z (m) roll
                            # pitch yaw (rad), standing in for the bag's /tf_static
      ground_z: 0.0         # ground plane height in the vehicle frame (m)
      accumulation:         # past revolutions fused into each grid with the odometry (docs/design.md section 2):
        window: 2.0         # seconds; what the bags' grids hold (costmap_sim's default), and how point
                            # clouds are accumulated; recorded in the model file
        max_scans: 32       # revolutions kept at most
        vehicle_height: 2.0 # a cell's surface is the lowest interval of its returns with this much free
                            # height above it (m): the surface channels; recorded in the model file
      odom_tolerance: 0.1   # a point cloud without odometry within this many seconds is an error (s)
      val_fraction: 0.2     # share of the drives held out for validation
      test_fraction: 0.2    # share of the drives held out for test
      split_seed: 0
      grid:
        rows: 200
        cols: 200
        resolution: 0.25
