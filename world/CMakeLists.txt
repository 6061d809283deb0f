# swarm_world: the simulator process (DDS node around world/core, and its main).
add_subdirectory(core)
add_executable(swarm_world main.cpp world_node.cpp world_node_wall.cpp mission_announcer.cpp)
target_link_libraries(swarm_world PRIVATE swarm_world_core swarm_idl swarm_scenario_io swarm_view CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_world PRIVATE ${SWARM_WARNINGS})
