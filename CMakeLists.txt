cmake_minimum_required(VERSION 3.25)
project(ipp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IPP_WERROR "Treat compiler warnings as errors" ON)
option(IPP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IPP_BUILD_TESTS "Build the tests" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings apply to project code only; generated protobuf code is built
# without them (see proto/).
set(IPP_WARNINGS -Wall -Wextra -Wpedantic)
if(IPP_WERROR)
  list(APPEND IPP_WARNINGS -Werror)
endif()

if(IPP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG QUIET)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenSSL REQUIRED)

# Adds a project library or executable with the project's warning flags.
function(ipp_warnings target)
  target_compile_options(${target} PRIVATE ${IPP_WARNINGS})
endfunction()

# Generates ${CMAKE_CURRENT_BINARY_DIR}/NAME.cpp defining NAME() in NAMESPACE:
# each of FILES' stems paired with its text (cmake/EmbedTextFiles.cmake).
# Sets NAME_source in the caller for the target's sources.
function(ipp_embed_text_files name namespace comment)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DNAME=${name} -DNAMESPACE=${namespace}
            "-DFILES=${ARGN}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
    DEPENDS ${ARGN} ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
    COMMENT "${comment}"
    VERBATIM)
  set(${name}_source ${output} PARENT_SCOPE)
endfunction()

include(GNUInstallDirs)

add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(sim_backend)
add_subdirectory(client)

# The mission files keep finding their worlds at ../worlds/ once installed.
install(DIRECTORY missions worlds DESTINATION ${CMAKE_INSTALL_DATADIR}/ipp)
# The contract, for clients that generate their stubs, and a client of it.
install(DIRECTORY proto/ipp DESTINATION ${CMAKE_INSTALL_DATADIR}/ipp/proto
        FILES_MATCHING PATTERN "*.proto")
install(PROGRAMS examples/python/explore_room.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ipp/examples/python)

if(IPP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
