# swarm_world: the simulator process (DDS node around world/core, and its main).
add_subdirectory(core)
# The world's recorder: WorldSim in, recording.proto frames out (swarm_scenario_io holds
# the codec and the reader, and links no core).
add_library(swarm_run_recorder STATIC run_recorder.cpp)
target_include_directories(swarm_run_recorder PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${PROJECT_BINARY_DIR}/idl/proto)
target_link_libraries(swarm_run_recorder PUBLIC swarm_world_core swarm_scenario_io PRIVATE protobuf::libprotobuf)
add_dependencies(swarm_run_recorder swarm_scenario_io)
target_compile_options(swarm_run_recorder PRIVATE ${SWARM_WARNINGS})
add_executable(swarm_world main.cpp world_node.cpp world_node_wall.cpp mission_announcer.cpp)
target_link_libraries(swarm_world PRIVATE swarm_world_core swarm_run_recorder swarm_idl swarm_scenario_io swarm_view CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_world PRIVATE ${SWARM_WARNINGS})
