# swarm_agent_core: the robot's algorithm as a pure library (no DDS, no Protobuf).
add_library(swarm_agent_core STATIC
  voronoi.cpp
  coverage_replica.cpp
  bc_controller.cpp
  controller_kit.cpp
  controller.cpp
  agent_core.cpp
  work_sharing.cpp
  balanced_partition.cpp
  trapping.cpp
  grn_controller.cpp
  lanes.cpp
  apf_controller.cpp
  grid_paths.cpp
  sacodm_controller.cpp
  msac_controller.cpp
  rdpso_controller.cpp
  obstacle_map.cpp
  target_tracker.cpp
  membership.cpp
  health_monitor.cpp
  work_area.cpp
  sweep_plan.cpp
  swarm_frame.cpp
  localization.cpp
)
target_include_directories(swarm_agent_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_agent_core PUBLIC swarm_common Eigen3::Eigen PRIVATE CGAL::CGAL)
target_compile_options(swarm_agent_core PRIVATE ${SWARM_WARNINGS})
# CGAL is confined to voronoi.cpp; its headers trip -Wconversion/-Wshadow.
set_source_files_properties(voronoi.cpp PROPERTIES COMPILE_OPTIONS "-Wno-conversion;-Wno-shadow")
