# sim_backend: the MuJoCo vehicle (talks to the server only over gRPC).
find_package(mujoco CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# Link OSMesa alone: with libEGL linked, MuJoCo's GL loader picks EGL and fails.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(ipp_sim STATIC
  depth_camera.cpp
  evaluation.cpp
  geom_bounds.cpp
  ground_truth.cpp
  mujoco_world.cpp
  sensor_noise.cpp
  top_view.cpp
  trajectory_follower.cpp
)
ipp_warnings(ipp_sim)
target_include_directories(ipp_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ipp_sim PUBLIC mujoco::mujoco PkgConfig::OSMESA Eigen3::Eigen)
