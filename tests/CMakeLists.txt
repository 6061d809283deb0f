# Tests: gtest unit tests of the cores and the sample validators, and process tests that
# start real swarm_world / swarm_agent processes through swarm_launch (bounded in time).

# Each core alone: its own tests, built and run against that library and swarm_common only.
add_executable(swarm_agent_core_tests
  unit/test_agent_parts.cpp
  unit/test_balanced_partition.cpp
  unit/test_sweep_plan.cpp
  unit/test_baselines.cpp
  unit/test_bc_controller.cpp
  unit/test_coverage.cpp
  unit/test_obstacle_map.cpp
  unit/test_swarm_frame.cpp
  unit/test_trapping.cpp
  unit/test_voronoi.cpp
  unit/test_work_sharing.cpp
)
target_link_libraries(swarm_agent_core_tests PRIVATE swarm_agent_core GTest::gtest_main)
add_executable(swarm_world_core_tests
  unit/test_area_sensing.cpp
  unit/test_coverage_metrics.cpp
)
target_link_libraries(swarm_world_core_tests PRIVATE swarm_world_core GTest::gtest_main)
foreach(core_tests swarm_agent_core_tests swarm_world_core_tests)
  target_compile_options(${core_tests} PRIVATE ${SWARM_WARNINGS})
endforeach()

# Everything together: the wire, the scenario, the drivers, the tools.
add_executable(swarm_unit_tests
  unit/test_controller_registry.cpp
  unit/test_localization.cpp
  unit/test_security.cpp
  unit/test_lanes.cpp
  unit/test_obstacles.cpp
  unit/test_scenario.cpp
  unit/test_samples.cpp
  unit/test_inproc.cpp
  unit/test_waker.cpp
  unit/test_deferred_samples.cpp
  unit/test_checkpoint.cpp
  unit/test_rejoin.cpp
  unit/test_recording.cpp
  unit/test_render.cpp
  unit/test_view_server.cpp
  unit/test_coordination.cpp
  unit/test_bridge.cpp
  unit/test_replica_trace.cpp
  unit/test_process.cpp
  unit/test_host_manifest.cpp
  unit/test_discovery.cpp
  unit/test_static_discovery.cpp
  ${PROJECT_SOURCE_DIR}/agent/replica_trace.cpp
)
target_link_libraries(swarm_unit_tests PRIVATE swarm_run_recorder swarm_bridge swarm_agent_core swarm_world_core swarm_scenario_io swarm_idl swarm_deploy swarm_render_core swarm_view
                      GTest::gtest_main)
target_link_libraries(swarm_unit_tests PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json protobuf::libprotobuf)
# tinyxml2 (a dependency of Fast DDS) parses the static discovery XML in test_static_discovery.
target_link_libraries(swarm_unit_tests PRIVATE tinyxml2)
# The recording's generated Protobuf classes, to write hostile frames.
target_include_directories(swarm_unit_tests PRIVATE ${PROJECT_BINARY_DIR}/idl/proto)
target_compile_options(swarm_unit_tests PRIVATE ${SWARM_WARNINGS})
target_compile_definitions(swarm_unit_tests PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
foreach(unit_tests swarm_agent_core_tests swarm_world_core_tests swarm_unit_tests)
  gtest_discover_tests(${unit_tests} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
endforeach()

find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(PROCESS_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/process_tests.py)
# process.NAME runs `SCRIPT NAME` against this build's binaries and scenarios, alone (the
# tests share the machine's cores and DDS domains), within TIMEOUT s. With SKIPPABLE,
# exit code 77 says skipped (scripts/test lists those; in CI a skip fails).
function(swarm_process_tests script timeout)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "SKIPPABLE" "" "NAMES")
  foreach(name ${ARG_NAMES})
    add_test(NAME process.${name}
             COMMAND ${Python3_EXECUTABLE} ${script} ${name} --bin-dir $<TARGET_FILE_DIR:swarm_launch>
                     --scenarios ${PROJECT_SOURCE_DIR}/scenarios)
    set_tests_properties(process.${name} PROPERTIES TIMEOUT ${timeout} RUN_SERIAL TRUE)
    if(ARG_SKIPPABLE)
      set_tests_properties(process.${name} PROPERTIES SKIP_RETURN_CODE 77)
    endif()
  endforeach()
endfunction()
swarm_process_tests(${PROCESS_TEST} 120 NAMES
        five_agents_full_coverage same_seed_same_summary multiprocess_equals_inproc malformed_scenario
        ctrl_c_cleans_up crashed_agent_fails_the_run timeout_fails_the_run busy_domain_is_refused trapping_8_agents
        kill_during_trapping obstacles_6_agents kill_during_search hostile_samples_are_rejected stop_during_search
        world_kill_and_resume resume_refuses_bad_checkpoints unscheduled_kill_is_taken_over
        unscheduled_stop_is_declared_lost stopped_until_the_end_is_no_failure agent_restart_rejoins
        static_discovery_equals_inproc process_stats_of_a_failed_run rejoin_by_hand record_and_render
        dds_floor_counts_deliveries)
# The same lockstep tests with every agent's delta sent to every agent instead of relayed by
# the world (Lockstep.coverage_relay false; relayed is the default): the same summaries, the
# same failure behaviour.
foreach(name multiprocess_equals_inproc kill_during_search stop_during_search unscheduled_kill_is_taken_over
             unscheduled_stop_is_declared_lost agent_restart_rejoins world_kill_and_resume trapping_8_agents
             obstacles_6_agents rejoin_by_hand hostile_samples_are_rejected)
  add_test(NAME process.direct.${name}
           COMMAND ${Python3_EXECUTABLE} ${PROCESS_TEST} ${name} --bin-dir $<TARGET_FILE_DIR:swarm_launch>
                   --scenarios ${PROJECT_SOURCE_DIR}/scenarios --launch-set "lockstep { coverage_relay: false }")
  set_tests_properties(process.direct.${name} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endforeach()
# The wall-clock mode (tests/process/wall_tests.py).
set(WALL_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/wall_tests.py)
swarm_process_tests(${WALL_TEST} 120 NAMES
        wall_8_agents_full_coverage wall_10_percent_loss wall_slow_agent_stalls_nobody wall_balanced_partition)
# Robot bridges, no world (tests/process/bridge_tests.py).
set(BRIDGE_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/bridge_tests.py)
swarm_process_tests(${BRIDGE_TEST} 120 NAMES
        bridges_8_agents_full_coverage bridges_10_percent_loss bridge_watchdog_and_estop bridge_kill_takeover)
# DDS-Security (tests/process/security_tests.py).
set(SECURITY_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/security_tests.py)
swarm_process_tests(${SECURITY_TEST} 180 NAMES
        secure_mission_equals_inproc auto_keystore_is_made_and_removed bad_keystores_are_refused_before_the_start
        rogues_are_refused)
# localization { mode: RELATIVE } over DDS (tests/process/localization_tests.py).
swarm_process_tests(${CMAKE_CURRENT_SOURCE_DIR}/process/localization_tests.py 120 NAMES
        relative_mission_equals_inproc unconnected_range_graph_fails_at_the_start)
# Across hosts: network namespaces reached through the manifest (tests/process/hosts_tests.py).
set(HOSTS_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/hosts_tests.py)
swarm_process_tests(${HOSTS_TEST} 150 SKIPPABLE NAMES
        three_hosts_lockstep_equals_inproc three_hosts_secure_lockstep_equals_inproc three_hosts_wall_clock_full_coverage
        host_link_cut_is_taken_over_and_rejoins discovery_server_kill_is_survived unreachable_host_fails_fast
        ssh_hosts_lockstep_equals_inproc)
# Robot computers: agents that await their mission by DDS (tests/process/robot_computer_tests.py).
set(ROBOT_COMPUTER_TEST ${CMAKE_CURRENT_SOURCE_DIR}/process/robot_computer_tests.py)
swarm_process_tests(${ROBOT_COMPUTER_TEST} 180 SKIPPABLE NAMES
        awaiting_agents_take_the_published_mission awaiting_agent_refuses_another_build
        arm64_agents_under_qemu_equal_x86)
# The Debian packages, and the arm64 agent package (build-arm64, made by scripts/test) run
# under qemu-aarch64 (tests/process/package_tests.py).
swarm_process_tests(${CMAKE_CURRENT_SOURCE_DIR}/process/package_tests.py 300 SKIPPABLE NAMES
        debian_packages_install_and_run arm64_agent_package_runs_under_qemu)
# The video of swarm_render; needs ffmpeg, says "skipped" (exit 77) without it.
swarm_process_tests(${PROCESS_TEST} 120 SKIPPABLE NAMES render_video)
# Cuts of 10 s and 60 s; needs root and ip netns, says "skipped" (exit 77) otherwise.
# A skipped test is listed at the end of scripts/test, and fails the run in CI (CI=true).
swarm_process_tests(${PROCESS_TEST} 240 SKIPPABLE NAMES partition_heals)

# The live view in headless Chromium (scripts/setup --test installs it; "skipped", exit 77,
# without it); screenshots go to build/tests/artifacts.
foreach(name live_view_in_browser replay_in_browser)
  add_test(NAME browser.${name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/process/browser_tests.py ${name}
                   --bin-dir $<TARGET_FILE_DIR:swarm_launch> --scenarios ${PROJECT_SOURCE_DIR}/scenarios
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  set_tests_properties(browser.${name} PROPERTIES TIMEOUT 150 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endforeach()

# The benchmark suite itself runs (one seed of each fast experiment), so a broken
# scripts/bench cannot hide until someone needs its numbers.
foreach(experiment E1 E7 E9 E10)
  add_test(NAME bench.${experiment}_one_seed
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench ${experiment} --seeds 1 --bin-dir $<TARGET_FILE_DIR:swarm_launch>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/bench_${experiment}_one_seed.json)
  set_tests_properties(bench.${experiment}_one_seed PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endforeach()
# The speed benchmark too, on a tiny run (its numbers come from `scripts/bench speed`).
add_test(NAME bench.speed_tiny
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench speed --robots 4 --steps 100 --repeat 1
                 --bin-dir $<TARGET_FILE_DIR:swarm_launch> --out ${CMAKE_CURRENT_BINARY_DIR}/bench_speed_tiny.json)
set_tests_properties(bench.speed_tiny PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

# The result tables of the README and docs/ are made from bench/results/*.json (scripts/bench readme):
# this fails when a table and its file disagree, a file is missing, or the files are of
# different commits.
add_test(NAME bench.readme_tables_match_results COMMAND ${PROJECT_SOURCE_DIR}/scripts/bench readme --check)

# libFuzzer targets (configure with clang and -DSWARM_FUZZ=ON: scripts/fuzz does this in
# build-fuzz/). In the regular build, ctest runs scripts/fuzz --quick, a short bounded run.
if(SWARM_FUZZ)
  foreach(target fuzz_scenario fuzz_samples fuzz_snapshot fuzz_recording)
    add_executable(${target} fuzz/${target}.cpp)
    target_compile_options(${target} PRIVATE ${SWARM_WARNINGS})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_link_libraries(fuzz_scenario PRIVATE swarm_scenario_io)
  target_link_libraries(fuzz_samples PRIVATE swarm_idl)
  target_link_libraries(fuzz_snapshot PRIVATE swarm_scenario_io swarm_agent_core)
  target_link_libraries(fuzz_recording PRIVATE swarm_scenario_io)
else()
  add_test(NAME fuzz.quick COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --quick)
  set_tests_properties(fuzz.quick PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()
