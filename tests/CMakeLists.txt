find_package(GTest REQUIRED)
include(GoogleTest)

# Exact synthetic scenes (no MuJoCo) for map and planner tests and benchmarks.
add_library(ipp_test_support STATIC support/analytic_scene.cpp)
ipp_warnings(ipp_test_support)
target_include_directories(ipp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ipp_test_support PUBLIC ipp_map)

# Unit tests of the map library.
add_executable(map_unit_tests
  unit/map/distance_field_test.cpp
  unit/map/mesh_layer_test.cpp
  unit/map/obstacle_snapshot_test.cpp
  unit/map/occupancy_layer_test.cpp
  unit/map/reusable_queue_test.cpp
  unit/map/tsdf_integrator_test.cpp
)
ipp_warnings(map_unit_tests)
target_link_libraries(map_unit_tests PRIVATE ipp_test_support GTest::gtest_main)
gtest_discover_tests(map_unit_tests PROPERTIES LABELS unit)

# Unit tests of the planning library.
add_executable(planning_unit_tests
  unit/planning/budget_clock_test.cpp
  unit/planning/clearance_rule_test.cpp
  unit/planning/farthest_point_directions_test.cpp
  unit/planning/motion_model_test.cpp
  unit/planning/planner_test.cpp
  unit/planning/planning_tree_test.cpp
  unit/planning/spatial_index_test.cpp
  unit/planning/value_function_test.cpp
  unit/planning/visibility_test.cpp
)
ipp_warnings(planning_unit_tests)
target_link_libraries(planning_unit_tests PRIVATE ipp_planning ipp_test_support GTest::gtest_main)
gtest_discover_tests(planning_unit_tests PROPERTIES LABELS unit)

# Unit tests of the simulator backend: real MuJoCo rendering through OSMesa.
add_executable(sim_unit_tests
  unit/sim/depth_camera_test.cpp
  unit/sim/ground_truth_test.cpp
  unit/sim/evaluation_test.cpp
  unit/sim/geom_bounds_test.cpp
  unit/sim/seed_streams_test.cpp
  unit/sim/sensor_noise_test.cpp
  unit/sim/top_view_test.cpp
  unit/sim/trajectory_follower_test.cpp
)
ipp_warnings(sim_unit_tests)
target_link_libraries(sim_unit_tests PRIVATE ipp_sim GTest::gtest_main)
gtest_discover_tests(sim_unit_tests PROPERTIES LABELS unit)

# Unit tests of the client library (connections, downloads, mission files).
add_executable(client_unit_tests
  unit/client/connection_test.cpp
  unit/client/file_download_test.cpp
  unit/client/local_server_test.cpp
  unit/client/mission_report_test.cpp
  unit/client/output_test.cpp
  unit/client/mission_spec_test.cpp
  unit/client/number_range_test.cpp
  unit/client/result_file_test.cpp
  unit/client/subprocess_test.cpp
)
ipp_warnings(client_unit_tests)
target_link_libraries(client_unit_tests PRIVATE ipp_client GTest::gtest_main)
gtest_discover_tests(client_unit_tests PROPERTIES LABELS unit)

# Unit tests of the service library (validation, configuration, sessions)
# and of how it parses requests (proto/parsing/).
add_executable(service_unit_tests
  unit/proto/request_parse_traits_test.cpp
  unit/proto/unparsable_message_test.cpp
  unit/service/access_tokens_test.cpp
  unit/service/certificate_client_test.cpp
  unit/service/concurrency_limit_test.cpp
  unit/service/config_conversion_test.cpp
  unit/service/request_validation_test.cpp
  unit/service/sequence_tracker_test.cpp
  unit/service/server_config_test.cpp
  unit/service/session_config_test.cpp
  unit/service/session_registry_test.cpp
  unit/service/session_scales_test.cpp
  unit/service/yaml_message_test.cpp
)
ipp_warnings(service_unit_tests)
target_link_libraries(service_unit_tests PRIVATE ipp_service GTest::gtest_main)
gtest_discover_tests(service_unit_tests PROPERTIES LABELS unit)

# Requests edited at random against a real server on loopback: apart from
# the integration tests so that scripts/test-sanitizers.sh builds and runs
# them too, where a memory error a bad request causes shows.
add_executable(service_fuzz_tests
  integration/mutated_requests_test.cpp
  integration/raw_call.cpp
  integration/sensor_frames.cpp
  support/message_mutator.cpp
)
ipp_warnings(service_fuzz_tests)
target_include_directories(service_fuzz_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(service_fuzz_tests PRIVATE ipp_service ipp_test_support GTest::gtest_main)
gtest_discover_tests(service_fuzz_tests PROPERTIES LABELS fuzz TIMEOUT 600)

# Integration tests: the real server on loopback, driven through the stubs,
# the ipp-server and ipp binaries as processes.
add_executable(service_integration_tests
  integration/child_process.cpp
  integration/link_cutter.cpp
  integration/link_loss_test.cpp
  integration/map_service_test.cpp
  integration/planner_rpc_test.cpp
  integration/planner_service_test.cpp
  integration/raw_call.cpp
  integration/secured_server_test.cpp
  integration/sensor_frames.cpp
  integration/server_process_test.cpp
  integration/unparsable_requests_test.cpp
)
ipp_warnings(service_integration_tests)
target_include_directories(service_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(service_integration_tests PRIVATE ipp_service ipp_client ipp_test_support
                      GTest::gtest_main)
target_compile_definitions(service_integration_tests PRIVATE
  IPP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" IPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(service_integration_tests ipp-server ipp)
gtest_discover_tests(service_integration_tests PROPERTIES LABELS integration)

# Interop: a second gRPC implementation (Debian's python3-grpcio) talks to
# ipp-server: health, reflection and CreateSession; and the Python client
# example explores a room through stubs generated from the contract.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(python_gen ${CMAKE_CURRENT_BINARY_DIR}/python_gen)
file(MAKE_DIRECTORY ${python_gen})
set(python_stubs ${python_gen}/ipp/v1/planner_service_pb2_grpc.py)
set(contract_protos)
foreach(proto ${IPP_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "_pb2.py" stub ${proto})
  list(APPEND python_stubs ${python_gen}/${stub})
  list(APPEND contract_protos ${PROJECT_SOURCE_DIR}/proto/${proto})
endforeach()
add_custom_command(
  OUTPUT ${python_stubs}
  COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR}/proto --python_out=${python_gen}
          --grpc_out=${python_gen} --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN}
          ${contract_protos}
  DEPENDS ${contract_protos}
  COMMENT "protoc --python_out, --grpc_out for the interop tests"
  VERBATIM)
add_custom_target(interop_python_stubs ALL DEPENDS ${python_stubs})
add_test(NAME interop.python_grpcio
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/python_client.py
          --server-binary $<TARGET_FILE:ipp-server> --stubs ${python_gen})
set_tests_properties(interop.python_grpcio PROPERTIES LABELS integration TIMEOUT 60)
add_test(NAME interop.python_example
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/python/explore_room.py
          --server-binary $<TARGET_FILE:ipp-server> --stubs ${python_gen})
set_tests_properties(interop.python_example PROPERTIES LABELS integration TIMEOUT 120)

# Deployment: the agreement of the image, Compose and Kubernetes files with
# each other and with the server; the image's packages against the libraries
# the binaries load; the installed tree in use.
add_executable(deploy_tests deploy/deployment_files_test.cpp integration/child_process.cpp)
ipp_warnings(deploy_tests)
target_include_directories(deploy_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deploy_tests PRIVATE ipp_service ipp_client GTest::gtest_main)
target_compile_definitions(deploy_tests PRIVATE
  IPP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IPP_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(deploy_tests PROPERTIES LABELS deploy)
add_test(NAME deploy.runtime_packages
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/runtime_packages_test.sh
          ${PROJECT_SOURCE_DIR}/docker/runtime-packages $<TARGET_FILE:ipp> $<TARGET_FILE:ipp-server>)
add_test(NAME deploy.installed_tree
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/installed_tree_test.sh ${CMAKE_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.runtime_packages deploy.installed_tree PROPERTIES
  LABELS deploy TIMEOUT 120)

# Benchmarks: figures as ratios against a baseline measured in the same run.
add_executable(ipp-bench-map bench/map_bench.cpp)
ipp_warnings(ipp-bench-map)
target_link_libraries(ipp-bench-map PRIVATE ipp_test_support)

add_executable(ipp-bench-planner bench/planner_bench.cpp)
ipp_warnings(ipp-bench-planner)
target_link_libraries(ipp-bench-planner PRIVATE ipp_planning ipp_test_support)

# End to end: missions flown by the ipp CLI in MuJoCo against ipp-server.
find_package(nlohmann_json REQUIRED)
add_executable(e2e_tests
  e2e/mission_test.cpp
  integration/child_process.cpp
  integration/link_cutter.cpp
)
ipp_warnings(e2e_tests)
target_include_directories(e2e_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(e2e_tests PRIVATE octomap nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(e2e_tests PRIVATE
  IPP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  IPP_E2E_DIR="${CMAKE_CURRENT_SOURCE_DIR}/e2e")
add_dependencies(e2e_tests ipp-server ipp)
gtest_discover_tests(e2e_tests PROPERTIES LABELS e2e TIMEOUT 900)
