add_executable(mjbench main.cc render_command.cc tasks_command.cc demos_command.cc policy_run_args.cc)
target_link_libraries(mjbench PRIVATE mjbench_tasks mjbench_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
target_sources(mjbench PRIVATE eval_command.cc sweep_command.cc tables_command.cc)
target_link_libraries(mjbench PRIVATE mjbench_benchmark mjbench_results mjbench_policy)
