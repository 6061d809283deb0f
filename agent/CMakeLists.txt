# swarm_agent: one robot process (DDS node around agent/core, and its main).
add_subdirectory(core)
add_executable(swarm_agent main.cpp agent_node.cpp agent_node_rejoin.cpp agent_node_wall.cpp replica_trace.cpp)
target_link_libraries(swarm_agent PRIVATE swarm_agent_core swarm_idl swarm_scenario_io CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_agent PRIVATE ${SWARM_WARNINGS})
