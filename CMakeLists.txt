cmake_minimum_required(VERSION 3.25)
project(swarm_bc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings as errors for the project's own code (generated code gets its own flags).
set(SWARM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
# GCC 12 at -O3 (Release) reports std::string concatenation in libstdc++ itself under
# -Wrestrict (GCC bug 105329, a false positive): kept as a warning, not an error there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND SWARM_WARNINGS -Wno-error=restrict)
endif()

# libFuzzer builds (scripts/fuzz): every library instrumented, address and undefined
# behaviour sanitizers on; only with clang.
option(SWARM_FUZZ "build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(SWARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SWARM_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Only what a robot computer runs (swarm_agent, the bridges, their libraries): the arm64
# cross build of scripts/build --arch arm64 needs no test, view or rendering library.
option(SWARM_AGENT_ONLY "build only the agent package's targets (robot computers)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(SWARM_AGENT_ONLY)
  add_subdirectory(common)
  add_subdirectory(agent)
  add_subdirectory(world/core)
  add_subdirectory(idl/proto)
  add_subdirectory(idl/dds)
  add_subdirectory(deploy/bridge)
  if(CMAKE_CROSSCOMPILING)
    # For running the arm64 agent under qemu-user in the tests only (not installed).
    add_library(qemu_setsockopt_shim SHARED tests/qemu/setsockopt_shim.cpp)
    target_link_libraries(qemu_setsockopt_shim PRIVATE dl)
  endif()
  include(deploy/packaging.cmake)
  return()
endif()
find_package(GTest REQUIRED)

enable_testing()

add_subdirectory(common)
add_subdirectory(agent)
add_subdirectory(world)
add_subdirectory(idl/proto)
add_subdirectory(idl/dds)
add_subdirectory(deploy)
add_subdirectory(tools)
add_subdirectory(tests)
include(deploy/packaging.cmake)
