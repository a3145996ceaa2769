# The hand-made cost function, the human prior (docs/design.md section 3).
/**:
  ros__parameters:
    height_threshold: 0.3   # an obstacle is taller than this (m): range_z by the manual rule, the
                            # surface interval's thickness by the expert rules
    inflation_radius: 0.6   # obstacles are inflated by the vehicle's half width (m)
    unknown_cost: 0.5       # cost of unobserved cells no inflation reaches
    rules: manual           # manual (the paper's) | expert (the rules below; `expert` in a model
                            # list takes them whatever this says)
    expert:
      step_min: 0.08        # a surface step to a neighbour from this ...
      step_max: 0.35        # ... to this is a riser (m); a taller step is an obstacle itself
      riser_cells: 2        # riser cells within riser_radius that put a cell on a flight of steps
      riser_radius: 0.5     # (m; a square)
      vegetation_intensity: 62.0  # mean intensity at and above which a cell is vegetation (0: off)
