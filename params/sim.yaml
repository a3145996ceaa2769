# costmap_sim: synthetic drives (docs/design.md section 4). Flags override these.
costmap_sim:
  ros__parameters:
    scene: city            # city | stairs | bollards | grass | underpass | slope
    seed: 7                # same seed, same bags
    duration: 60.0         # seconds of driving per driver
    drivers: 13            # one bag per driver, each with its own style
    points: false          # also record /lidar/points (PointCloud2, large)
    # sensor_frame: lidar_link # record /lidar/points in this frame, the lidar's pose on /tf_static
    frame_rate: 10         # lidar revolutions per second (Hz), each one accumulated
    grid_rate: 10          # grids recorded per second (Hz, divides frame_rate; 1 for training drives)
    odom_rate: 50          # odometry and simulation steps per second (Hz)
    lethal_inflation: 0.45 # true lethal reach beyond an obstacle: half width + clearance (m)
    accumulation:          # each /lidar/grid fuses the revolutions of this window with the odometry
      window: 2.0          # seconds before the newest revolution (0: one revolution alone)
      max_scans: 32        # revolutions kept at most
      vehicle_height: 2.0  # the surface channels: a cell's surface is the lowest interval of its returns
                           # with this much free height above it (m; the underpass's deck is 2.6 m up)
    grid:                  # the egocentric feature grid (docs/design.md section 2)
      rows: 200            # cells along y
      cols: 200            # cells along x
      resolution: 0.25     # metres per cell
    lidar:                 # HDL-32E-like spinning lidar
      beams: 32
      min_elevation_deg: -30.67
      max_elevation_deg: 10.67
      azimuth_steps: 1024  # firings per revolution
      mount: [0.0, 0.0, 1.8, 0.0, 0.0, 0.0] # the sensor in base_link: x y z (m), roll pitch yaw (rad)
      max_range: 40.0      # m
      range_noise: 0.02    # std dev (m)
      intensity_noise: 0.05 # relative std dev
      dropout: 0.03        # probability a return is lost
