# swarm_scenario_io: the scenario schema (Protobuf) and its loader into MissionConfig, and
# the world's checkpoint (a journal of applied commands), and the replica snapshot a
# restarted agent takes from a peer, and the recording of a run.
add_library(swarm_scenario_io STATIC scenario_loader.cpp command_journal.cpp snapshot_codec.cpp recording.cpp
            host_manifest_loader.cpp hosts.proto
            scenario.proto checkpoint.proto snapshot.proto recording.proto)
protobuf_generate(TARGET swarm_scenario_io LANGUAGE cpp PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(swarm_scenario_io PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(swarm_scenario_io PUBLIC swarm_common CLI11::CLI11 PRIVATE protobuf::libprotobuf)
target_compile_options(swarm_scenario_io PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SWARM_WARNINGS}>)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/scenario.pb.cc ${CMAKE_CURRENT_BINARY_DIR}/checkpoint.pb.cc
                            ${CMAKE_CURRENT_BINARY_DIR}/snapshot.pb.cc ${CMAKE_CURRENT_BINARY_DIR}/recording.pb.cc
                            ${CMAKE_CURRENT_BINARY_DIR}/hosts.pb.cc
                            PROPERTIES COMPILE_OPTIONS "-Wno-error;-w")
