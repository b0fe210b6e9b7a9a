# The paper's planner for accurate TSDF reconstruction: one persistent RRT*
# tree, the reconstruction gain g_rec and the global normalisation value.
planner:
  gain: reconstruction
  cost: execution-time
  value: global-normalization
  persistent_tree: true
  local_sampling: true
  rewiring: true
