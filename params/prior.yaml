# The manual cost function, the human prior (docs/design.md section 3).
/**:
  ros__parameters:
    height_threshold: 0.3   # a cell is an obstacle when range_z exceeds this (m)
    inflation_radius: 0.6   # obstacles are inflated by the vehicle's half width (m)
    unknown_cost: 0.5       # cost of unobserved cells no inflation reaches
