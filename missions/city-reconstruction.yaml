# Accurate TSDF reconstruction of the city block's central building (paper
# §VII-B) with the reconstruction gain g_rec. Compare with `--planner rh-nbvp`.
scene: ../worlds/city.xml
start: {position_m: [-9, -9, 2], yaw_rad: 0.785}
bounds: {min_m: [-20, -20, 0], max_m: [20, 20, 12]}
target: {min_m: [-7, -5, 0], max_m: [7, 5, 10.5]}
duration_s: 1800            # the paper reports the building after 30 minutes
planner: reconstruction
seed: 1
expansions_per_s: 30
evaluation: {interval_s: 30, surface_spacing_m: 0.1, volume_spacing_m: 0.25}
# The roof's 6 cm antenna is thinner than a voxel: the rays passing beside it
# carve it from the TSDF, and without surface evidence a vehicle flew into it
# (README, Missions).
map_config: {octomap_enabled: false, surface_evidence_frames: 2}
