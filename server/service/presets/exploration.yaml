# The paper's planner for volumetric exploration: one persistent RRT* tree
# rewarding unknown volume, with the global normalisation value.
planner:
  gain: unknown-volume
  cost: execution-time
  value: global-normalization
  persistent_tree: true
  local_sampling: true
  rewiring: true
