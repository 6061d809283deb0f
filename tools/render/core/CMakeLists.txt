# swarm_render_core: pictures and plots of a recorded run and of the bench tables (Cairo).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg)
add_library(swarm_render_core STATIC picture.cpp plot.cpp run_plots.cpp)
target_include_directories(swarm_render_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_render_core PUBLIC swarm_scenario_io PkgConfig::CAIRO PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(swarm_render_core PRIVATE ${SWARM_WARNINGS})
