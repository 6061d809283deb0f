# Installation and Debian packages (cmake --install, cpack -G DEB; scripts/package):
#   swarm-bc-agent  what a robot computer runs: swarm_agent, the example bridge
#                   swarm_bridge_sim, swarm_estop, the QoS profiles, the systemd unit and
#                   the bridge library (static, with its headers) for robot integrators;
#   swarm-bc-world  the simulator and the tools: swarm_world, swarm_launch, swarm_observe,
#                   swarm_render, the scenarios and the host manifests.
include(GNUInstallDirs)

install(TARGETS swarm_agent swarm_bridge_sim swarm_estop RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/qos/swarm_profiles.xml ${PROJECT_SOURCE_DIR}/deploy/qos/discovery_server.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/swarm-bc/qos COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/swarm-agent@.service DESTINATION lib/systemd/system COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/agent.env.example
        DESTINATION ${CMAKE_INSTALL_DATADIR}/swarm-bc/systemd COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/docs/robot-bridge.md ${PROJECT_SOURCE_DIR}/docs/hosts.md ${PROJECT_SOURCE_DIR}/docs/security.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/../swarm-bc-agent COMPONENT agent)
# The bridge library: the robot's side of the seam (docs/robot-bridge.md), with what its
# headers include.
install(TARGETS swarm_bridge swarm_idl swarm_security swarm_common ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}/swarm-bc COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/bridge/robot_bridge.hpp ${PROJECT_SOURCE_DIR}/deploy/bridge/diff_drive.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarm-bc/deploy/bridge COMPONENT agent)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/common/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarm-bc/common COMPONENT agent
        FILES_MATCHING PATTERN "*.hpp")
# Every header of the wire layer: dds_node.hpp includes discovery_repair.hpp and
# writer_binding.hpp, and those their own.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/idl/dds/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarm-bc/idl/dds COMPONENT agent
        FILES_MATCHING PATTERN "*.hpp" PATTERN "swarm.idl")
install(DIRECTORY ${PROJECT_BINARY_DIR}/idl/dds/gen/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarm-bc COMPONENT agent
        FILES_MATCHING PATTERN "*.h")

if(SWARM_AGENT_ONLY)
  set(CPACK_COMPONENTS_ALL agent)
else()
install(TARGETS swarm_world swarm_launch swarm_observe swarm_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT world)
# The mission's DDS-Security keystore is made where the launcher runs (docs/security.md).
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/keystore DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME swarm_keystore
        COMPONENT world)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/swarm-bc/scenarios
        COMPONENT world FILES_MATCHING PATTERN "*.pbtxt")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/hosts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/swarm-bc/hosts
        COMPONENT world FILES_MATCHING PATTERN "*.pbtxt")
  set(CPACK_COMPONENTS_ALL agent world)
endif()

set(CPACK_PACKAGE_NAME swarm-bc)
set(CPACK_PACKAGE_VENDOR "swarm-bc")
set(CPACK_PACKAGE_CONTACT "swarm-bc developers <swarm-bc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Swarm search and trapping by bacterial chemotaxis, one DDS process per robot")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
# Without the debug information of RelWithDebInfo builds (50 MB a package otherwise).
set(CPACK_STRIP_FILES TRUE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_AGENT_PACKAGE_NAME swarm-bc-agent)
set(CPACK_DEBIAN_AGENT_PACKAGE_SECTION science)
set(CPACK_COMPONENT_AGENT_DESCRIPTION "swarm-bc agent for robot computers: swarm_agent, the systemd unit, QoS profiles, bridge library")
set(CPACK_DEBIAN_WORLD_PACKAGE_NAME swarm-bc-world)
set(CPACK_DEBIAN_WORLD_PACKAGE_SECTION science)
set(CPACK_COMPONENT_WORLD_DESCRIPTION "swarm-bc simulator, launcher and tools: swarm_world, swarm_launch, swarm_observe, swarm_render")
# The launcher starts agents (and discovery servers) on its own host too.
set(CPACK_DEBIAN_WORLD_PACKAGE_DEPENDS "swarm-bc-agent (= ${PROJECT_VERSION}), fastdds-tools, openssl, python3")
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()
include(CPack)
