# swarm_launch: starts a mission (in-process, or world + N agent processes over DDS).
add_executable(swarm_launch main.cpp)
target_link_libraries(swarm_launch PRIVATE swarm_deploy swarm_run_recorder swarm_security swarm_view swarm_scenario_io CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
add_dependencies(swarm_launch swarm_world swarm_agent swarm_bridge_sim swarm_observe swarm_estop)
target_compile_options(swarm_launch PRIVATE ${SWARM_WARNINGS})
target_compile_definitions(swarm_launch PRIVATE SWARM_QOS_DIR="${PROJECT_SOURCE_DIR}/deploy/qos"
                                             SWARM_KEYSTORE_TOOL="${PROJECT_SOURCE_DIR}/scripts/keystore")
