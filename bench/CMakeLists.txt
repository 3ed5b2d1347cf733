add_executable(bench_sim bench_sim.cc)
target_link_libraries(bench_sim PRIVATE mjbench_sim)
