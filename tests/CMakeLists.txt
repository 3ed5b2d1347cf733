include(GoogleTest)

# mjbench_test(NAME SOURCE LIBS...): one GoogleTest binary per source, registered with ctest.
function(mjbench_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MJBENCH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

mjbench_test(sim_scene_test sim_scene_test.cc mjbench_sim)
mjbench_test(sim_render_test sim_render_test.cc mjbench_sim)
mjbench_test(planner_test planner_test.cc mjbench_planner)
# planner tests
mjbench_test(benchmark_records_test benchmark_records_test.cc mjbench_benchmark)
mjbench_test(benchmark_protocol_test benchmark_protocol_test.cc mjbench_benchmark)
mjbench_test(benchmark_runner_test benchmark_runner_test.cc mjbench_benchmark)
mjbench_test(benchmark_tables_test benchmark_tables_test.cc mjbench_results)
mjbench_test(benchmark_sweep_test benchmark_sweep_test.cc mjbench_benchmark)
target_compile_definitions(benchmark_sweep_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
add_dependencies(benchmark_sweep_test mjbench)
mjbench_test(tasks_test tasks_test.cc mjbench_tasks)
mjbench_test(tasks_demo_test tasks_demo_test.cc mjbench_tasks)
