# Generates the C++ protobuf and gRPC code of the ipp.v1 contract.
set(IPP_PROTO_FILES
  ipp/v1/geometry.proto
  ipp/v1/config.proto
  ipp/v1/session.proto
  ipp/v1/sensing.proto
  ipp/v1/planning.proto
  ipp/v1/mapping.proto
  ipp/v1/stats.proto
  ipp/v1/planner_service.proto
  grpc/health/v1/health.proto
)
set(IPP_GRPC_PROTO_FILES ipp/v1/planner_service.proto grpc/health/v1/health.proto)
# For the tests' Python stubs.
set(IPP_PROTO_FILES ${IPP_PROTO_FILES} PARENT_SCOPE)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
set(gen_sources)
set(all_proto_paths)
foreach(proto ${IPP_PROTO_FILES})
  list(APPEND all_proto_paths ${CMAKE_CURRENT_SOURCE_DIR}/${proto})
endforeach()

foreach(proto ${IPP_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outputs ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h)
  set(grpc_args)
  if(proto IN_LIST IPP_GRPC_PROTO_FILES)
    list(APPEND outputs ${gen_dir}/${stem}.grpc.pb.cc ${gen_dir}/${stem}.grpc.pb.h)
    set(grpc_args --grpc_out=${gen_dir}
                  --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>)
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${gen_dir} ${grpc_args} ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${all_proto_paths} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND gen_sources ${outputs})
endforeach()

# parsing/: how the server parses requests (see request_parse_traits.h).
set(parsing_sources parsing/buffer_bytes.cpp parsing/request_parse_traits.cpp
                    parsing/unparsable_message.cpp)
# calls/: what server and client calls both need beyond gRPC's own.
set(calls_sources calls/stall_watchdog.cpp)
add_library(ipp_proto STATIC ${gen_sources} ${parsing_sources} ${calls_sources})
set_source_files_properties(${parsing_sources} ${calls_sources} PROPERTIES COMPILE_OPTIONS "${IPP_WARNINGS}")
# Every file that sees the generated code sees the request traits first, as
# the one definition rule asks of a specialisation. Quoted within the
# group, which SHELL: splits as a shell would: a checkout's path may hold
# spaces.
target_compile_options(ipp_proto PUBLIC
  "SHELL:-include \"${CMAKE_CURRENT_SOURCE_DIR}/parsing/request_parse_traits.h\"")
target_include_directories(ipp_proto SYSTEM PUBLIC ${gen_dir})
# conversion/: header-only Eigen bindings of the wire types.
target_include_directories(ipp_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ipp_proto PUBLIC protobuf::libprotobuf gRPC::grpc++ Eigen3::Eigen)
set_target_properties(ipp_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Server reflection (grpcurl) describes services from the descriptor pool,
# which holds a .proto only when its generated code is linked: nothing
# would pull in planner_service.proto's, which defines no message, nor
# health.proto's into a server whose health service is gRPC's own.
# (--require-defined fails the link should protobuf name the tables otherwise.)
target_link_options(ipp_proto INTERFACE
  "LINKER:--require-defined=descriptor_table_ipp_2fv1_2fplanner_5fservice_2eproto"
  "LINKER:--require-defined=descriptor_table_grpc_2fhealth_2fv1_2fhealth_2eproto")
