# swarm_deploy: drivers of a whole mission (in-process, and multi-process with DDS).
add_library(swarm_deploy STATIC
  inproc_driver.cpp
  progress.cpp
  local_launcher.cpp
  process.cpp
  supervisor.cpp
  domain_hygiene.cpp
  host_plan.cpp
  mission_security.cpp
)
target_include_directories(swarm_deploy PUBLIC ${PROJECT_SOURCE_DIR})
find_package(OpenSSL REQUIRED)
target_link_libraries(swarm_deploy PUBLIC swarm_common swarm_agent_core swarm_world_core PRIVATE swarm_security spdlog::spdlog
                      OpenSSL::Crypto)
target_compile_options(swarm_deploy PRIVATE ${SWARM_WARNINGS})

add_subdirectory(view)
add_subdirectory(bridge)
add_subdirectory(launch)
