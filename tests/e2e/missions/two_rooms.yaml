# The end-to-end tests' mission: a minute in a small world of every geom type.
scene: ../worlds/two_rooms.xml
start: {position_m: [-3, 0, 1.5], yaw_rad: 0}
bounds: {min_m: [-5.9, -3.9, 0], max_m: [5.9, 3.9, 3]}   # the rooms inside their walls
duration_s: 60
planner: exploration
seed: 7
expansions_per_s: 30
camera: {width_px: 320, height_px: 240}
evaluation: {interval_s: 5, surface_spacing_m: 0.1, volume_spacing_m: 0.2}
map_config: {octomap_enabled: false}
