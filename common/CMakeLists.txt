# swarm_common: pure types and geometry shared by agent, world and tools.
# No Fast DDS or Protobuf header may appear here.
add_library(swarm_common STATIC
  grid.cpp
  cell_owners.cpp
  disk_sweep.cpp
  obstacle_geometry.cpp
  summary.cpp
  host_manifest.cpp
  controller_names.cpp
)
target_include_directories(swarm_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_common PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(swarm_common PRIVATE ${SWARM_WARNINGS})
