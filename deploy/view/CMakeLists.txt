# swarm_view: the live view's HTTP server (cpp-httplib) and its page, built in.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(VIEW_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/view.js)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp
          -DINDEX=${CMAKE_CURRENT_SOURCE_DIR}/web/index.html -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/web/view.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${VIEW_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Building the live view's page into view_assets.cpp")
add_library(swarm_view STATIC view_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp)
target_include_directories(swarm_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_view PUBLIC swarm_scenario_io PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      spdlog::spdlog)
target_compile_options(swarm_view PRIVATE ${SWARM_WARNINGS})
