# swarm_render: pictures, plots and video of a recorded run (core: the Cairo drawing).
add_subdirectory(core)
add_executable(swarm_render main.cpp)
target_link_libraries(swarm_render PRIVATE swarm_render_core swarm_view CLI11::CLI11 spdlog::spdlog)
target_compile_options(swarm_render PRIVATE ${SWARM_WARNINGS})
