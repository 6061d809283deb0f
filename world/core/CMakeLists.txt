# swarm_world_core: ground truth, kinematics, sensing and metrics (no DDS, no Protobuf).
add_library(swarm_world_core STATIC
  world_sim.cpp
  coverage_metrics.cpp
  area_sensing.cpp
  referee.cpp
  contact_watch.cpp
  relative_sensing.cpp
)
target_include_directories(swarm_world_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_world_core PUBLIC swarm_common)
target_compile_options(swarm_world_core PRIVATE ${SWARM_WARNINGS})
