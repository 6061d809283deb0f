# Test tools: swarm_hostile publishes broken and forged samples into a running mission.
add_executable(swarm_hostile hostile/main.cpp)
target_link_libraries(swarm_hostile PRIVATE swarm_idl swarm_scenario_io CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_hostile PRIVATE ${SWARM_WARNINGS})

# swarm_rogue: tries to join a secure mission as someone it is not (docs/security.md).
add_executable(swarm_rogue rogue/main.cpp)
target_link_libraries(swarm_rogue PRIVATE swarm_idl swarm_scenario_io CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_options(swarm_rogue PRIVATE ${SWARM_WARNINGS})

add_subdirectory(render)

# swarm_discovery_probe: bare participants, for scripts/discovery_probe (docs/hosts.md).
add_executable(swarm_discovery_probe discovery_probe/main.cpp)
target_link_libraries(swarm_discovery_probe PRIVATE swarm_idl CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_discovery_probe PRIVATE ${SWARM_WARNINGS})

# swarm_controller_cost: the agents' decision time per agent step (scripts/bench E8, Table II).
add_executable(swarm_controller_cost controller_cost/main.cpp)
target_link_libraries(swarm_controller_cost PRIVATE swarm_deploy swarm_scenario_io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(swarm_controller_cost PRIVATE ${SWARM_WARNINGS})

# swarm_dds_floor: the lockstep's DDS traffic without the swarm logic (scripts/bench speed).
add_executable(swarm_dds_floor dds_floor/main.cpp)
target_link_libraries(swarm_dds_floor PRIVATE swarm_idl CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_options(swarm_dds_floor PRIVATE ${SWARM_WARNINGS})
