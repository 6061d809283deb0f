# swarm_idl: the DDS topic types (generated at build time by Debian's fastddsgen 2.3.0,
# Fast CDR 1.x) and the thin participant/reader/writer helpers the nodes share.
find_program(FASTDDSGEN fastddsgen REQUIRED)
# DDS-Security: the enclave checks (security.cpp) read certificates and signed XML.
find_package(OpenSSL REQUIRED)
find_package(tinyxml2 REQUIRED)
# No DDS header: swarm_launch checks a mission's keystore with it before it starts anything.
add_library(swarm_security STATIC security.cpp)
target_include_directories(swarm_security PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_security PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2)
target_compile_options(swarm_security PRIVATE ${SWARM_WARNINGS})
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(GEN_FILES ${GEN_DIR}/swarm.h ${GEN_DIR}/swarm.cxx ${GEN_DIR}/swarmPubSubTypes.h ${GEN_DIR}/swarmPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${GEN_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/swarm.idl > /dev/null
  DEPENDS swarm.idl
  COMMENT "fastddsgen swarm.idl"
  VERBATIM)

add_library(swarm_idl STATIC ${GEN_DIR}/swarm.cxx ${GEN_DIR}/swarmPubSubTypes.cxx dds_node.cpp dds_setup.cpp mission_channel.cpp convert.cpp static_discovery.cpp discovery_repair.cpp writer_binding.cpp)
target_include_directories(swarm_idl PUBLIC ${PROJECT_SOURCE_DIR} ${GEN_DIR})
target_link_libraries(swarm_idl PUBLIC swarm_common swarm_security fastrtps fastcdr CLI11::CLI11 PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(swarm_idl PRIVATE SWARM_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/swarm_profiles.xml"
                                            SWARM_VERSION="${PROJECT_VERSION}")
set_source_files_properties(${GEN_DIR}/swarm.cxx ${GEN_DIR}/swarmPubSubTypes.cxx PROPERTIES COMPILE_OPTIONS "-w")
set_source_files_properties(dds_node.cpp dds_setup.cpp mission_channel.cpp convert.cpp static_discovery.cpp discovery_repair.cpp writer_binding.cpp PROPERTIES COMPILE_OPTIONS "${SWARM_WARNINGS}")
