# swarm_bridge: the robot's side of the agent-robot seam (docs/robot-bridge.md), a small
# library for robot integrators; swarm_bridge_sim, an example bridge simulating a
# differential-drive robot; swarm_observe, the referee of a mission without a simulator.
add_library(swarm_bridge STATIC robot_bridge.cpp diff_drive.cpp peer_track.cpp command_watchdog.cpp)
target_include_directories(swarm_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_bridge PUBLIC swarm_idl swarm_common PRIVATE spdlog::spdlog)
target_compile_options(swarm_bridge PRIVATE ${SWARM_WARNINGS})

add_executable(swarm_bridge_sim sim_main.cpp)
target_link_libraries(swarm_bridge_sim PRIVATE swarm_bridge swarm_world_core swarm_scenario_io CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_bridge_sim PRIVATE ${SWARM_WARNINGS})

add_executable(swarm_observe observe_main.cpp)
target_link_libraries(swarm_observe PRIVATE swarm_idl swarm_world_core swarm_scenario_io CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_observe PRIVATE ${SWARM_WARNINGS})

add_executable(swarm_estop estop_main.cpp)
target_link_libraries(swarm_estop PRIVATE swarm_idl CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_estop PRIVATE ${SWARM_WARNINGS})
