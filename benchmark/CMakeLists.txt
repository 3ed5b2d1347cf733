# benchmark library: protocols, the episode runner, worker-process sweeps, records and GIF videos.
add_library(mjbench_benchmark
  checkpoint_hash.cc
  episode_runner.cc
  gif.cc
  protocol.cc
  record.cc
  sweep.cc)
target_include_directories(mjbench_benchmark PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mjbench_benchmark PRIVATE
  MJBENCH_PROTOCOL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/protocols"
  MJBENCH_VERSION="${PROJECT_VERSION}")
find_package(Threads REQUIRED)
target_link_libraries(mjbench_benchmark
  PUBLIC mjbench_policy mjbench_perturbations mjbench_tasks mjbench_sim nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads)
