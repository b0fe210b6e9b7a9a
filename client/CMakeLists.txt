find_package(nlohmann_json REQUIRED)

# The plotting script runs with Debian's python3-matplotlib; it is embedded so
# that the ipp binary needs no files beside it.
ipp_embed_text_files(embedded_scripts ipp::client "Embedding the mission plotting script"
                     ${CMAKE_CURRENT_SOURCE_DIR}/mission/plot_mission.py)

# The client library: connections and the calls over them, downloads, and
# simulated missions.
add_library(ipp_client STATIC
  connection.cpp
  call_interruption.cpp
  interruption.cpp
  link_recovery.cpp
  output.cpp
  planner_calls.cpp
  result_file.cpp
  text_file.cpp
  mission/local_server.cpp
  mission/mission_report.cpp
  mission/mission_runner.cpp
  mission/mission_series.cpp
  mission/mission_spec.cpp
  mission/planner_link.cpp
  mission/subprocess.cpp
  mission/surface_error_cloud.cpp
  ${embedded_scripts_source}
)
ipp_warnings(ipp_client)
target_include_directories(ipp_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ipp_client PUBLIC ipp_proto ipp_sim fmt::fmt yaml-cpp
                      nlohmann_json::nlohmann_json)

add_executable(ipp
  ipp_main.cpp
  health_command.cpp
  map_commands.cpp
  mission_commands.cpp
  session_commands.cpp
  world_command.cpp
)
ipp_warnings(ipp)
target_link_libraries(ipp PRIVATE ipp_client CLI11::CLI11)
install(TARGETS ipp)
