include(GoogleTest)

# mjbench_test(NAME SOURCE LIBS...): one GoogleTest binary per source, registered with ctest. Its
# tests are named NAME.Suite.Test, so `ctest -R NAME` (or a part of it: close_jar) runs that
# binary's tests.
#
# Their main (mujoco_warning_check.cc) fails any test during which MuJoCo printed a warning.
add_library(mjbench_test_main STATIC mujoco_warning_check.cc)
target_link_libraries(mjbench_test_main PUBLIC mjbench_sim GTest::gtest)
target_include_directories(mjbench_test_main PUBLIC ${PROJECT_SOURCE_DIR})
function(mjbench_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} mjbench_test_main GTest::gtest)
  # Flow2Act's tests are compiled with libtorch's flags, which the shared header does not match.
  if(NOT name MATCHES "^flow2act_")
    mjbench_use_precompiled_headers(${name} TEST)
  endif()
  target_compile_definitions(${name} PRIVATE MJBENCH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

mjbench_test(sim_scene_test sim_scene_test.cc mjbench_sim)
mjbench_test(sim_render_test sim_render_test.cc mjbench_sim)
mjbench_test(planner_test planner_test.cc mjbench_planner)
mjbench_test(benchmark_records_test benchmark_records_test.cc mjbench_benchmark)
mjbench_test(benchmark_protocol_test benchmark_protocol_test.cc mjbench_benchmark)
mjbench_test(benchmark_runner_test benchmark_runner_test.cc mjbench_benchmark)
mjbench_test(benchmark_video_test benchmark_video_test.cc mjbench_benchmark)
# The video tests read the videos back with OpenCV (found in benchmark/CMakeLists.txt).
foreach(target benchmark_runner_test benchmark_video_test)
  target_include_directories(${target} SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
  target_link_libraries(${target} PRIVATE ${OPENCV_VIDEOIO_LIBRARY} ${OPENCV_IMGCODECS_LIBRARY}
                                          ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
endforeach()
mjbench_test(benchmark_tables_test benchmark_tables_test.cc mjbench_results)
# The report through the mjbench binary, its pages opened in headless Chromium (skipped without
# it); the screenshot stays in tests/artefacts/ of the build tree.
mjbench_test(report_test report_test.cc mjbench_results)
target_compile_definitions(report_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>"
                                               MJBENCH_TEST_ARTEFACTS="${CMAKE_CURRENT_BINARY_DIR}/artefacts")
add_dependencies(report_test mjbench)
mjbench_test(benchmark_sweep_test benchmark_sweep_test.cc mjbench_benchmark)
target_compile_definitions(benchmark_sweep_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
add_dependencies(benchmark_sweep_test mjbench)
mjbench_test(benchmark_inputs_test benchmark_inputs_test.cc mjbench_results)
target_compile_definitions(benchmark_inputs_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
add_dependencies(benchmark_inputs_test mjbench)
mjbench_test(benchmark_rlbench_export_test benchmark_rlbench_export_test.cc mjbench_benchmark)
target_compile_definitions(benchmark_rlbench_export_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
add_dependencies(benchmark_rlbench_export_test mjbench)
# --slurm's job array script, run here as Slurm would run its array tasks, and `mjbench status`.
mjbench_test(cli_slurm_test cli_slurm_test.cc mjbench_benchmark)
target_compile_definitions(cli_slurm_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
add_dependencies(cli_slurm_test mjbench)
# Per-task tests: every task_<name>_test.cc, without a line here.
file(GLOB MJBENCH_TASK_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/task_*_test.cc)
foreach(source ${MJBENCH_TASK_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mjbench_test(${stem} ${source} mjbench_tasks)
endforeach()
mjbench_test(tasks_test tasks_test.cc mjbench_tasks)
mjbench_test(conditions_test conditions_test.cc mjbench_tasks)
mjbench_test(spawn_boundary_test spawn_boundary_test.cc mjbench_tasks)
mjbench_test(tasks_demo_test tasks_demo_test.cc mjbench_tasks)
# The demo tests write malformed HDF5 files with HDF5 itself.
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(tasks_demo_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(tasks_demo_test PRIVATE ${HDF5_C_LIBRARIES})
# Perturbation tests: every perturbations*_test.cc.
file(GLOB MJBENCH_PERTURBATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perturbations*_test.cc)
foreach(source ${MJBENCH_PERTURBATION_TESTS})
  get_filename_component(stem ${source} NAME_WE)
  mjbench_test(${stem} ${source} mjbench_perturbations)
endforeach()

# Flow2Act (policy/flow2act): one binary per piece, and the model as a whole (builds with libtorch only).
if(MJBENCH_WITH_TORCH)
  # The CLI maps libtorch only for Flow2Act (policy/flow2act/register.h); the module loads on its own.
  mjbench_test(flow2act_module_test flow2act_module_test.cc mjbench_flow2act_loader)
  target_compile_definitions(flow2act_module_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
  add_dependencies(flow2act_module_test mjbench mjbench_flow2act_module)
  mjbench_test(flow2act_ssd_test flow2act_ssd_test.cc flow2act_ssd)
  mjbench_test(flow2act_meanflow_test flow2act_meanflow_test.cc flow2act_meanflow)
  mjbench_test(flow2act_radio_test flow2act_radio_test.cc flow2act_radio)
  mjbench_test(flow2act_model_test flow2act_model_test.cc mjbench_flow2act)
  target_compile_definitions(flow2act_model_test PRIVATE MJBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Data-parallel training through the mjbench binary (--nproc, --srun).
  mjbench_test(flow2act_distributed_test flow2act_distributed_test.cc mjbench_flow2act)
  target_compile_definitions(flow2act_distributed_test PRIVATE MJBENCH_CLI="$<TARGET_FILE:mjbench>")
  add_dependencies(flow2act_distributed_test mjbench)
endif()

# `mjbench sweep --slurm` on a single-node Slurm that the test starts and stops (munged, slurmctld,
# slurmd; tests/slurm_cluster_test.py): needs root (skipped, saying so, without it), fails saying
# why when Slurm cannot start. About 70 s on a busy 2-core machine. Only in the main build: the
# sanitizer build runs mjbench's --slurm code in cli_slurm_test; this test's time goes to daemons.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  find_program(MJBENCH_PYTHON3 python3 REQUIRED)
  add_test(NAME slurm_cluster COMMAND ${MJBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.py
                                      $<TARGET_FILE:mjbench>)
  set_tests_properties(slurm_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)
endif()
