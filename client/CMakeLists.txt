add_executable(ipp
  ipp_main.cpp
  connection.cpp
  health_command.cpp
  map_commands.cpp
  output.cpp
  session_commands.cpp
)
ipp_warnings(ipp)
target_include_directories(ipp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ipp PRIVATE ipp_proto CLI11::CLI11 fmt::fmt)
