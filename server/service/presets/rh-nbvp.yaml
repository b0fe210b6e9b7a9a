# Baseline receding-horizon next-best-view planner (Bircher et al.): an RRT
# grown from scratch at every step with global sampling only, unknown volume
# gain and the exponential value.
planner:
  gain: unknown-volume
  cost: execution-time
  value: exponential
  persistent_tree: false
  local_sampling: false
  rewiring: false
