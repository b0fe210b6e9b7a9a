# Volumetric exploration of the maze (paper §VII-A): the persistent RRT* tree
# rewarding unknown volume. Compare with `--planner rh-nbvp`.
scene: ../worlds/maze.xml
start: {position_m: [2.5, 2.5, 1.5], yaw_rad: 0}
bounds: {min_m: [-20, -20, 0], max_m: [20, 20, 3]}
duration_s: 1500            # the paper's maze runs explore fully within 25 minutes
planner: exploration
seed: 1
expansions_per_s: 30        # lock-step planning budget per simulated second
evaluation: {interval_s: 15, surface_spacing_m: 0.2, volume_spacing_m: 0.3}
# The mission's map.bt is converted from the TSDF at the end: no OctoMap
# layer costs time on every frame.
map_config: {octomap_enabled: false}
